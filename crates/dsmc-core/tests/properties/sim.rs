//! `simulate` (continuous and sampled, scalar and N-channel, the paper's controller and the
//! baselines): every recorded sample finite, times increasing, or an error that leaves the
//! controller as it was.

use dsmc_core::baselines::{Pid, PidGains, Smc, SmcGains, SuperTwisting, SuperTwistingGains};
use dsmc_core::control_law::ControlLaw;
use dsmc_core::nalgebra::SMatrix;
use dsmc_core::plant::Disturbance;
use dsmc_core::{
    AccelerationSource, Controller, InvertedPendulum, Mode, MultiConfig, MultiController, Real, SimConfig,
    Sine, TwoLinkArm, multi, simulate_while,
};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::inputs::output_finite;
use crate::runner::check;
use crate::values::{cast, config, config_as, log_uniform, mostly, signed, wild};

#[derive(Clone, Copy, Debug)]
struct Run {
    x0: [f64; 2],
    t0: f64,
    dt: f64,
    steps: usize,
    mode: Mode,
    measured: bool,
    divergence_bound: f64,
    pendulum: [f64; 4],
    sine: [f64; 4],
    stop_at: Option<usize>,
}

fn run_setup() -> impl Strategy<Value = Run> {
    let mode = prop_oneof![
        Just(Mode::Continuous),
        (0..6u32).prop_map(|plant_substeps| Mode::Sampled { plant_substeps }),
    ];
    let t0 = prop_oneof![6 => Just(0.0), 2 => signed(1e-3, 1e6), 1 => signed(1e6, 1e20), 1 => wild()];
    (
        [mostly(-1.0..1.0f64, 12), mostly(-3.0..3.0f64, 12)],
        t0,
        prop_oneof![8 => log_uniform(1e-5, 0.05), 1 => wild()],
        0..60usize,
        mode,
        any::<bool>(),
        prop_oneof![8 => Just(1e6), 1 => log_uniform(1e-3, 1e3), 1 => wild()],
        [
            mostly(0.5..2.0f64, 20),
            mostly(0.05..0.5f64, 20),
            mostly(0.2..1.0f64, 20),
            mostly(5.0..12.0f64, 20),
        ],
        [
            mostly(0.0..1.0f64, 20),
            mostly(0.1..3.0f64, 20),
            mostly(-3.0..3.0f64, 20),
            mostly(-0.5..0.5f64, 20),
        ],
        proptest::option::weighted(0.1, 0..60usize),
    )
        .prop_map(|(x0, t0, dt, steps, mode, measured, divergence_bound, pendulum, sine, stop_at)| Run {
            x0,
            t0,
            dt,
            steps,
            mode,
            measured,
            divergence_bound,
            pendulum,
            sine,
            stop_at,
        })
}

impl Run {
    fn sim<R: Real>(&self) -> SimConfig<R> {
        SimConfig {
            t0: cast(self.t0),
            dt: cast(self.dt),
            steps: self.steps,
            mode: self.mode,
            acceleration: if self.measured {
                AccelerationSource::Measured
            } else {
                AccelerationSource::Nominal
            },
            divergence_bound: cast(self.divergence_bound),
            actuator: dsmc_core::Actuator::ideal(),
        }
    }

    fn plant<R: Real>(&self) -> InvertedPendulum<R> {
        let [cart_mass, pole_mass, half_length, gravity] = self.pendulum.map(cast);
        InvertedPendulum { cart_mass, pole_mass, half_length, gravity, disturbance: Disturbance::paper() }
    }

    fn sine<R: Real>(&self) -> Sine<R> {
        let [amplitude, omega, phase, offset] = self.sine.map(cast);
        Sine { amplitude, omega, phase, offset }
    }
}

/// Runs `law` through `simulate_while`: on success every sample is finite with strictly increasing
/// times, and as many as asked; on failure the law is unchanged.
fn simulate_law<R: Real, C: ControlLaw<R> + PartialEq + core::fmt::Debug>(
    law: &mut C,
    run: &Run,
) -> Result<u64, TestCaseError> {
    let before = law.clone();
    let mut samples = Vec::new();
    let mut record_ok = Ok(());
    let result = simulate_while(law, &run.plant(), &run.sine(), run.x0.map(cast), &run.sim(), |s| {
        if !(output_finite(&s.output) && s.t.is_finite() && s.x1.is_finite() && s.x2.is_finite()) {
            record_ok = Err(format!("non-finite sample {s:?}"));
        }
        samples.push(s.t);
        run.stop_at != Some(samples.len())
    });
    record_ok.map_err(TestCaseError::fail)?;
    prop_assert!(
        samples.windows(2).all(|w| w[1] > w[0]),
        "sample times not increasing: {:?}",
        &samples[..samples.len().min(4)]
    );
    match result {
        Ok(x) => {
            prop_assert!(x.iter().all(|v| v.is_finite()));
            prop_assert_eq!(samples.len(), run.steps + 1);
            prop_assert!(law.states().iter().all(|v| v.is_finite()));
        }
        Err(e) => prop_assert_eq!(law, &before, "{} changed the law", e),
    }
    Ok(samples.len() as u64 + 1)
}

fn simulate_all<R: Real>(
    config: &dsmc_core::Config<f64>,
    kind: usize,
    run: &Run,
) -> Result<u64, TestCaseError> {
    match kind {
        0 => match Controller::<R>::new(config_as(config)) {
            Ok(mut c) => simulate_law(&mut c, run),
            Err(_) => Ok(1),
        },
        1 => simulate_law(
            &mut Smc::<R>::new(SmcGains::paper_like(dsmc_core::Switching::Sign), Some(cast(50.0))).unwrap(),
            run,
        ),
        2 => simulate_law(&mut SuperTwisting::<R>::new(SuperTwistingGains::paper_like(), None).unwrap(), run),
        _ => simulate_law(&mut Pid::<R>::new(PidGains::paper_like(), Some(cast(20.0))).unwrap(), run),
    }
}

#[test]
fn simulations() {
    check(
        "simulations",
        300,
        (config(), prop_oneof![5 => Just(0usize), 1 => 1..4usize], run_setup()),
        |(config, kind, run)| {
            Ok(simulate_all::<f64>(&config, kind, &run)? + simulate_all::<f32>(&config, kind, &run)?)
        },
    );
}

fn simulate_arm<R: Real>(configs: &[dsmc_core::Config<f64>; 2], run: &Run) -> Result<u64, TestCaseError> {
    let Ok(mut c) = MultiController::<R, 2>::new(MultiConfig { channels: configs.map(|c| config_as(&c)) })
    else {
        return Ok(1);
    };
    let before = c;
    let x0 =
        SMatrix::<R, 2, 2>::new(cast(run.x0[0]), cast(run.x0[1]), cast(-run.x0[0]), cast(0.5 * run.x0[1]));
    let references = [run.sine::<R>(), run.sine::<R>()];
    let mut times = Vec::new();
    let mut finite = true;
    let result =
        multi::simulate_while(&mut c, &TwoLinkArm::<R>::standard(), &references, x0, &run.sim(), |s| {
            finite &= s.outputs.iter().all(output_finite) && s.t.is_finite();
            finite &= s.x1.iter().chain(s.x2.iter()).all(|v| v.is_finite());
            times.push(s.t);
            run.stop_at != Some(times.len())
        });
    prop_assert!(finite, "a non-finite sample");
    prop_assert!(times.windows(2).all(|w| w[1] > w[0]), "sample times not increasing");
    match result {
        Ok(x) => {
            prop_assert!(x.iter().all(|v| v.is_finite()));
            prop_assert_eq!(times.len(), run.steps + 1);
        }
        Err(_) => prop_assert_eq!(c, before),
    }
    Ok(times.len() as u64 + 1)
}

#[test]
fn multi_simulations() {
    check("multi_simulations", 150, ([config(), config()], run_setup()), |(configs, run)| {
        Ok(simulate_arm::<f64>(&configs, &run)? + simulate_arm::<f32>(&configs, &run)?)
    });
}
