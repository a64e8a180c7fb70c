//! The baselines (Smc, SuperTwisting, Pid): gains in range build and step; out of range are
//! errors; random and non-finite inputs give finite outputs or an error that changes nothing.

use dsmc_core::baselines::{Pid, PidGains, Smc, SmcGains, SuperTwisting, SuperTwistingGains};
use dsmc_core::control_law::ControlLaw;
use dsmc_core::{Measurement, Model, Real, ReferenceValues, Switching};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::inputs::{StepInputs, output_finite, step_inputs};
use crate::runner::check;
use crate::values::{cast, gain, mostly, setting, switching};

/// Gains, sometimes anything (valid or not); the law, and an output limit.
#[derive(Clone, Copy, Debug)]
struct Baseline {
    kind: usize,
    gains: [f64; 3],
    switching: Switching<f64>,
    limit: Option<f64>,
}

fn baseline() -> impl Strategy<Value = Baseline> {
    let g = || mostly(gain(), 10);
    (0..3usize, (g(), g(), mostly(setting(), 10)), switching(), proptest::option::of(mostly(gain(), 10)))
        .prop_map(|(kind, (a, b, c), switching, limit)| Baseline { kind, gains: [a, b, c], switching, limit })
}

/// Whether every gain lies in its documented range: kp, c, k, lambda, alpha and phi in
/// [1e-9, 1e9], ki, kd in [0, 1e9], the limit in [1e-9, 1e9].
fn in_range(b: &Baseline) -> bool {
    let gain = |x: f64| (1e-9..=1e9).contains(&x);
    let setting = |x: f64| (0.0..=1e9).contains(&x);
    let phi = match b.switching {
        Switching::Saturation { phi } => gain(phi),
        Switching::Sign => true,
    };
    let gains = match b.kind {
        0 => gain(b.gains[0]) && gain(b.gains[1]) && phi,
        1 => b.gains.iter().all(|&x| gain(x)),
        _ => gain(b.gains[0]) && setting(b.gains[1]) && setting(b.gains[2]),
    };
    gains && b.limit.is_none_or(gain)
}

/// Runs `steps` on the baseline in precision R; returns the calls made.
fn run<R: Real, C: ControlLaw<R> + PartialEq + core::fmt::Debug + Copy>(
    law: Result<C, dsmc_core::Error>,
    steps: &[StepInputs],
) -> Result<u64, TestCaseError> {
    // The caller checks which gains build in f64; f32 may round an edge out of range.
    let Ok(mut law) = law else { return Ok(1) };
    // A law that builds takes a step at rest.
    let rest = law.clone().step(
        &Measurement { x1: R::zero(), x2: R::zero(), acceleration: None },
        &ReferenceValues { r: R::zero(), r1: R::zero(), r2: R::zero(), r3: R::zero() },
        &crate::inputs::model_as(&Model { b: 1.0, ..Model::default() }),
        cast(1e-3),
    );
    prop_assert!(rest.is_ok_and(|o| output_finite(&o)), "cannot step at rest: {rest:?}");
    for i in steps {
        let before = law;
        match law.step(&i.measurement(), &i.reference(), &i.model(), cast(i.dt)) {
            Ok(out) => {
                prop_assert!(output_finite(&out), "{i:?} gave {out:?}");
                prop_assert!(law.states().iter().all(|x| x.is_finite()));
                prop_assert!(law.held().is_finite());
            }
            Err(_) => prop_assert_eq!(law, before, "a failed step changed the law"),
        }
    }
    Ok(1 + steps.len() as u64)
}

fn run_in<R: Real>(b: &Baseline, steps: &[StepInputs]) -> Result<u64, TestCaseError> {
    let [a, k, c] = b.gains.map(cast::<R>);
    let limit = b.limit.map(cast::<R>);
    match b.kind {
        0 => run(Smc::new(SmcGains { c: a, k, switching: b.switching.map(cast) }, limit), steps),
        1 => run(SuperTwisting::new(SuperTwistingGains { c: a, lambda: k, alpha: c }, limit), steps),
        _ => run(Pid::new(PidGains { kp: a, ki: k, kd: c }, limit), steps),
    }
}

#[test]
fn baselines_build_and_step() {
    check(
        "baselines_build_and_step",
        400,
        (baseline(), proptest::collection::vec(step_inputs(), 1..24)),
        |(b, steps)| {
            let built = match b.kind {
                0 => Smc::new(SmcGains { c: b.gains[0], k: b.gains[1], switching: b.switching }, b.limit)
                    .is_ok(),
                1 => SuperTwisting::new(
                    SuperTwistingGains { c: b.gains[0], lambda: b.gains[1], alpha: b.gains[2] },
                    b.limit,
                )
                .is_ok(),
                _ => Pid::new(PidGains { kp: b.gains[0], ki: b.gains[1], kd: b.gains[2] }, b.limit).is_ok(),
            };
            prop_assert_eq!(built, in_range(&b), "construction disagrees with the documented ranges");
            Ok(run_in::<f64>(&b, &steps)? + run_in::<f32>(&b, &steps)?)
        },
    );
}
