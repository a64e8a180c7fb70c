//! The scalar controller: random sequences of steps and bumpless changes on random valid
//! configurations, random and non-finite inputs; restored states and clocks at or past T.

use dsmc_core::{Clock, Config, Controller, Fit, Real, State, TerminalFunction};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::checks::controller_invariants;
use crate::inputs::{StepInputs, output_finite, step_inputs};
use crate::runner::check;
use crate::values::{any_config, cast, config, config_as, log_uniform, to_f64, wild};

/// One call on a running controller.
#[derive(Clone, Copy, Debug)]
pub enum Op {
    Step(StepInputs),
    Reset,
    Retarget,
    StartFrom(f64),
    SetConfig(Config<f64>),
}

pub fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        24 => step_inputs().prop_map(Op::Step),
        1 => Just(Op::Reset),
        1 => Just(Op::Retarget),
        1 => wild().prop_map(Op::StartFrom),
        1 => any_config().prop_map(|(c, _)| Op::SetConfig(c)),
    ]
}

/// Applies `ops`: after each call, success leaves finite outputs and the invariants; failure
/// leaves the controller exactly as it was. Returns the calls made.
pub fn run_ops<R: Real>(mut c: Controller<R>, ops: &[Op]) -> Result<u64, TestCaseError> {
    controller_invariants(&c)?;
    for op in ops {
        let before = c;
        let result = match op {
            Op::Step(i) => c.step(&i.measurement(), &i.reference(), &i.model(), cast(i.dt)).map(Some),
            Op::Reset => {
                c.reset();
                Ok(None)
            }
            Op::Retarget => {
                c.retarget();
                Ok(None)
            }
            Op::StartFrom(u) => c.start_from(cast(*u)).map(|()| None),
            Op::SetConfig(config) => c.set_config(config_as(config)).map(|()| None),
        };
        match result {
            Ok(out) => {
                controller_invariants(&c)?;
                if let Some(out) = out {
                    prop_assert!(output_finite(&out), "{op:?} gave {out:?}");
                    prop_assert_eq!(out.u, c.state().u);
                    prop_assert!(c.fit().is_some());
                }
            }
            Err(_) => prop_assert_eq!(c, before, "a failed {:?} changed the controller", op),
        }
    }
    Ok(ops.len() as u64)
}

fn sequences() -> impl Strategy<Value = (Config<f64>, Vec<Op>)> {
    (config(), proptest::collection::vec(op(), 1..40))
}

#[test]
fn f64_controller_sequences() {
    check("f64_controller_sequences", 400, sequences(), |(config, ops)| {
        let c = Controller::<f64>::new(config).map_err(|e| TestCaseError::fail(format!("{e}")))?;
        run_ops(c, &ops)
    });
}

#[test]
fn f32_controller_sequences() {
    check("f32_controller_sequences", 400, sequences(), |(config, ops)| {
        match Controller::<f32>::new(config_as(&config)) {
            Ok(c) => run_ops(c, &ops),
            Err(_) => Ok(1),
        }
    });
}

/// A saved controller: any state, terminal function and clock (tau at, near or past T).
#[derive(Clone, Copy, Debug)]
struct Saved {
    config: Config<f64>,
    state: [f64; 3],
    coefficients: [f64; 6],
    tau: f64,
    carry: f64,
    fitted: bool,
}

fn saved() -> impl Strategy<Value = Saved> {
    let moderate = || prop_oneof![4 => -10.0..10.0f64, 1 => wild()];
    (
        config(),
        [moderate(), moderate(), moderate()],
        proptest::array::uniform6(moderate()),
        0..6usize,
        wild(),
        any::<bool>(),
        log_uniform(1e-9, 1.0),
    )
        .prop_map(|(config, state, coefficients, where_tau, carry, fitted, fraction)| {
            let t = config.terminal_time;
            let tau =
                [0.0, t * fraction, t * (1.0 - f64::EPSILON), t, t * (1.0 + fraction), 1e300][where_tau];
            let carry = if where_tau % 2 == 0 { carry } else { carry * 1e-20 };
            Saved { config, state: [state[0], state[1], state[2].abs()], coefficients, tau, carry, fitted }
        })
}

/// Restores `saved` in precision R; a restored controller holds the invariants and steps as any.
fn restore_and_run<R: Real>(saved: &Saved, ops: &[Op]) -> Result<u64, TestCaseError> {
    let config = config_as::<R>(&saved.config);
    let state =
        State { u: cast(saved.state[0]), integral_s: cast(saved.state[1]), chi_hat: cast(saved.state[2]) };
    let fit = match (
        TerminalFunction::from_coefficients(saved.coefficients.map(cast), config.terminal_time),
        Clock::from_parts(cast(saved.tau), cast(saved.carry)),
    ) {
        (Ok(terminal), Ok(clock)) if saved.fitted => Some(Fit { terminal, clock }),
        _ => None,
    };
    match Controller::from_parts(config, state, fit) {
        Ok(c) => Ok(1 + run_ops(c, ops)?),
        Err(_) => Ok(1),
    }
}

#[test]
fn restored_controllers_and_clocks() {
    check(
        "restored_controllers_and_clocks",
        400,
        (saved(), proptest::collection::vec(op(), 1..16)),
        |(saved, ops)| Ok(restore_and_run::<f64>(&saved, &ops)? + restore_and_run::<f32>(&saved, &ops)?),
    );
}

/// The controller's clock over a long run of steps: never decreasing, never past T, at T once the
/// steps sum past it, and within a few ulp of the exact sum (Kahan) before.
fn clock_run<R: Real>(terminal_time: f64, dt: f64, steps: usize) -> Result<u64, TestCaseError> {
    let (t, h): (R, R) = (cast(terminal_time), cast(dt));
    let (t64, h64) = (to_f64(t), to_f64(h));
    let mut clock = Clock::<R>::zero();
    for k in 1..=steps {
        let next = clock.advanced(h, t);
        let exact = k as f64 * h64;
        let tau = to_f64(next.tau());
        prop_assert!(next.tau() >= clock.tau() && next.tau() <= t, "tau {tau} after {:?}", clock);
        if exact >= t64 * (1.0 + 1e-12) {
            prop_assert!(next.tau() == t, "tau {tau} short of T {t64} after a sum of {exact}");
        } else if next.tau() < t {
            let ulp = to_f64(R::default_epsilon()) * t64;
            prop_assert!((tau - exact).abs() <= 4.0 * ulp, "tau {tau} vs exact {exact}");
        }
        clock = next;
    }
    Ok(steps as u64)
}

#[test]
fn clocks_over_long_runs() {
    check("clocks_over_long_runs", 100, (log_uniform(1e-6, 1e6), log_uniform(1e-9, 1.0)), |(t, fraction)| {
        // Steps of T * fraction for up to 2000 steps: to T and past it, or a long way toward it.
        let dt = t * fraction * 0.37;
        let steps = ((1.0 / (fraction * 0.37)) as usize + 5).min(2000);
        Ok(clock_run::<f64>(t, dt, steps)? + clock_run::<f32>(t, dt, steps)?)
    });
}
