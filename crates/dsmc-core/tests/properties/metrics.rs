//! `metrics`: finite metrics or an error; the accumulator unchanged by a failed push.

use dsmc_core::Real;
use dsmc_core::metrics::{Accumulator, Metrics, MetricsOptions, metrics};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::runner::check;
use crate::values::{cast, log_uniform, mostly, signed, wild};

#[derive(Clone, Debug)]
struct Series {
    t0: f64,
    dt: f64,
    jitter: Vec<f64>,
    e: Vec<f64>,
    u: Vec<f64>,
    options: [f64; 3],
}

fn series() -> impl Strategy<Value = Series> {
    let n = 0..80usize;
    n.prop_flat_map(|n| {
        (
            prop_oneof![4 => Just(0.0), 1 => signed(1e-3, 1e12), 1 => wild()],
            prop_oneof![6 => log_uniform(1e-5, 0.1), 1 => wild()],
            proptest::collection::vec(prop_oneof![20 => Just(0.0), 1 => signed(1e-12, 1.0)], n),
            proptest::collection::vec(
                prop_oneof![6 => -2.0..2.0f64, 1 => signed(1e100, 1e300), 1 => wild()],
                n,
            ),
            proptest::collection::vec(
                prop_oneof![6 => -50.0..50.0f64, 1 => signed(1e100, 1e300), 1 => wild()],
                n,
            ),
            (mostly(0.0..2.0f64, 8), mostly(0.0..0.1f64, 8), mostly(log_uniform(0.1, 1e3), 4)),
        )
    })
    .prop_map(|(t0, dt, jitter, e, u, (a, b, c))| Series { t0, dt, jitter, e, u, options: [a, b, c] })
}

fn all_finite<R: Real>(m: &Metrics<R>) -> bool {
    [
        m.iae,
        m.ise,
        m.itae,
        m.rms_after,
        m.max_after,
        m.control_energy,
        m.max_abs_u,
        m.total_variation_u,
        m.high_frequency_energy_u,
    ]
    .iter()
    .all(|x| x.is_finite())
        && m.settling_time.is_none_or(|t| t.is_finite())
}

fn accumulate<R: Real>(s: &Series) -> Result<u64, TestCaseError> {
    let [after, band, cutoff_hz] = s.options.map(cast::<R>);
    let options = MetricsOptions { after, band, cutoff_hz };
    let Ok(mut acc) = Accumulator::new(options) else { return Ok(1) };
    let t: Vec<R> = (0..s.e.len()).map(|k| cast(s.t0 + (k as f64 + s.jitter[k]) * s.dt)).collect();
    let (e, u): (Vec<R>, Vec<R>) =
        (s.e.iter().map(|&x| cast(x)).collect(), s.u.iter().map(|&x| cast(x)).collect());
    let mut failed = false;
    for k in 0..t.len() {
        let before = format!("{acc:?}");
        match acc.push(t[k], e[k], u[k]) {
            Ok(()) => prop_assert!(all_finite(&acc.finish()), "{:?}", acc.finish()),
            Err(_) => {
                failed = true;
                prop_assert_eq!(format!("{acc:?}"), before, "a failed push changed the accumulator");
            }
        }
    }
    // The slice form is the same accumulation, failing at the first bad sample.
    let whole = metrics(&t, &e, &u, options);
    match whole {
        Ok(m) => {
            prop_assert!(!failed && all_finite(&m));
            prop_assert_eq!(format!("{m:?}"), format!("{:?}", acc.finish()));
        }
        Err(_) => prop_assert!(failed),
    }
    Ok(t.len() as u64 + 2)
}

#[test]
fn metrics_are_finite_or_errors() {
    check("metrics_are_finite_or_errors", 400, series(), |s| {
        Ok(accumulate::<f64>(&s)? + accumulate::<f32>(&s)?)
    });
}
