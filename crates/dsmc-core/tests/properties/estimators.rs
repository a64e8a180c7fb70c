//! The estimators (Differentiator, Observer, FilteredDifference), alone and feeding the
//! controller: construction in range only; updates give finite estimates or an error that
//! changes nothing.

use dsmc_core::estimator::Estimator;
use dsmc_core::{Controller, Differentiator, FilteredDifference, Observer, Real};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::inputs::{StepInputs, model_as, output_finite, state_finite, step_inputs};
use crate::runner::check;
use crate::values::{cast, config, config_as, gain, log_uniform, mostly, wild};

#[derive(Clone, Copy, Debug)]
struct Design {
    kind: usize,
    order: usize,
    filtering: usize,
    lipschitz: f64,
    cutoff_hz: f64,
    dt: f64,
}

/// A size: mostly `small`, one time in eight an integer overflow (issue 24's E1: usize::MAX and
/// its neighbours, the 32-bit widths a C caller's order has on a 32-bit target, anything).
fn size(small: std::ops::Range<usize>) -> impl Strategy<Value = usize> {
    prop_oneof![
        7 => small,
        1 => prop_oneof![
            Just(usize::MAX),
            Just(usize::MAX - 1),
            Just(usize::MAX - 6),
            Just(u32::MAX as usize),
            Just(1usize << 63),
            any::<usize>(),
        ],
    ]
}

fn design() -> impl Strategy<Value = Design> {
    (
        0..3usize,
        size(0..9usize),
        size(0..4usize),
        mostly(gain(), 8),
        mostly(log_uniform(1e-3, 1e3), 8),
        mostly(log_uniform(1e-6, 0.1), 8),
    )
        .prop_map(|(kind, order, filtering, lipschitz, cutoff_hz, dt)| Design {
            kind,
            order,
            filtering,
            lipschitz,
            cutoff_hz,
            dt,
        })
}

impl Design {
    /// Whether the documented ranges admit it.
    fn valid(&self) -> bool {
        let l = (1e-9..=1e9).contains(&self.lipschitz);
        let orders = self.order.checked_add(self.filtering).is_some_and(|total| total <= 7);
        match self.kind {
            0 => l && orders && self.order >= 1,
            1 => l && orders && self.order >= 2,
            _ => {
                self.dt.is_finite()
                    && self.dt > 0.0
                    && self.cutoff_hz > 0.0
                    && self.cutoff_hz.is_finite()
                    && self.cutoff_hz * self.dt < 0.5
            }
        }
    }

    fn build<R: Real>(&self) -> Result<Estimator<R>, dsmc_core::Error> {
        Ok(match self.kind {
            0 => Estimator::Differentiator(Differentiator::filtering(
                self.order,
                self.filtering,
                cast(self.lipschitz),
            )?),
            1 => Estimator::Observer(Observer::filtering(self.order, self.filtering, cast(self.lipschitz))?),
            _ => Estimator::FilteredDifference(FilteredDifference::new(cast(self.cutoff_hz), cast(self.dt))?),
        })
    }
}

fn estimates<R: Real>(e: &Estimator<R>) -> Vec<R> {
    match e {
        Estimator::Differentiator(d) => (0..=d.order()).map(|i| d.derivative(i)).collect(),
        Estimator::Observer(o) => vec![o.velocity(), o.disturbance()],
        Estimator::FilteredDifference(f) => vec![f.estimates().0, f.estimates().1],
    }
}

/// Samples of x1 (a smooth signal, sometimes anything), with a model and u for the observer.
fn samples() -> impl Strategy<Value = Vec<(f64, StepInputs, f64)>> {
    proptest::collection::vec((mostly(-2.0..2.0f64, 12), step_inputs(), mostly(-10.0..10.0f64, 12)), 1..40)
}

fn updates<R: Real>(
    d: &Design,
    samples: &[(f64, StepInputs, f64)],
    same_dt: bool,
) -> Result<u64, TestCaseError> {
    let Ok(mut e) = d.build::<R>() else { return Ok(1) };
    for (k, (x1, inputs, u)) in samples.iter().enumerate() {
        // Mostly the designed step (the filtered difference needs it), sometimes the sample's.
        let dt = if same_dt || k % 5 != 4 { d.dt } else { inputs.dt };
        let before = e;
        match e.update(cast(*x1), cast(dt), &model_as(&inputs.model), cast(*u)) {
            Ok(()) => prop_assert!(estimates(&e).iter().all(|x| x.is_finite()), "{d:?}: {e:?}"),
            Err(_) => prop_assert_eq!(e, before),
        }
    }
    Ok(samples.len() as u64 + 1)
}

#[test]
fn estimators_build_and_update() {
    check(
        "estimators_build_and_update",
        400,
        (design(), samples(), any::<bool>()),
        |(d, samples, same_dt)| {
            prop_assert_eq!(d.build::<f64>().is_ok(), d.valid(), "{:?}", d.build::<f64>());
            Ok(updates::<f64>(&d, &samples, same_dt)? + updates::<f32>(&d, &samples, same_dt)?)
        },
    );
}

/// step_estimated: on error neither the controller nor the estimator changes.
fn estimated_run<R: Real>(
    config: &dsmc_core::Config<f64>,
    d: &Design,
    samples: &[(f64, StepInputs, f64)],
) -> Result<u64, TestCaseError> {
    let (Ok(mut c), Ok(mut e)) = (Controller::<R>::new(config_as(config)), d.build::<R>()) else {
        return Ok(1);
    };
    for (x1, i, _) in samples {
        let (c0, e0) = (c, e);
        let dt = if i.dt > 0.05 { i.dt } else { d.dt };
        match c.step_estimated(&mut e, cast(*x1), &i.reference(), &i.model(), cast(dt)) {
            Ok(out) => {
                prop_assert!(output_finite(&out) && state_finite(&c.state()));
                prop_assert!(estimates(&e).iter().all(|x| x.is_finite()));
            }
            Err(_) => {
                prop_assert_eq!(c, c0);
                prop_assert_eq!(e, e0);
            }
        }
    }
    Ok(samples.len() as u64)
}

#[test]
fn estimated_steps() {
    check("estimated_steps", 300, (config(), design(), samples()), |(config, d, samples)| {
        Ok(estimated_run::<f64>(&config, &d, &samples)? + estimated_run::<f32>(&config, &d, &samples)?)
    });
}

/// Values near where the filters' design overflows: cutoff and dt at the ends of f64.
#[test]
fn filtered_difference_extremes() {
    let pairs =
        (prop_oneof![wild(), log_uniform(1e-300, 1e300)], prop_oneof![wild(), log_uniform(1e-300, 1e300)]);
    check(
        "filtered_difference_extremes",
        400,
        (pairs, proptest::collection::vec(mostly(-2.0..2.0f64, 8), 1..8)),
        |((cutoff, dt), xs)| {
            let Ok(mut f) = FilteredDifference::<f64>::new(cutoff, dt) else { return Ok(1) };
            // A filter that builds takes samples at rest.
            prop_assert!(
                f.update(0.5, dt).is_ok() && f.update(0.5, dt).is_ok(),
                "{cutoff:e} Hz at {dt:e} s cannot filter"
            );
            for x in &xs {
                let before = f;
                match f.update(*x, dt) {
                    Ok(()) => prop_assert!(f.estimates().0.is_finite() && f.estimates().1.is_finite()),
                    Err(_) => prop_assert_eq!(f, before),
                }
            }
            Ok(3 + xs.len() as u64)
        },
    );
}
