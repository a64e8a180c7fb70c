//! `Controller::step` (and the bumpless changes around it) on arbitrary configurations and inputs,
//! in f64 or f32: no panic; a success gives finite outputs and state, |u| within its limit and the
//! clock within [0, T]; an error leaves the controller exactly as it was.

#![no_main]

use arbitrary::Arbitrary;
use dsmc_core::{Controller, Real};
use dsmc_core_fuzz::{ConfigSpec, Num, StepSpec, cast, output_finite};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
enum Op {
    Step(StepSpec),
    Reset,
    Retarget,
    StartFrom(Num),
    SetConfig(ConfigSpec),
}

#[derive(Arbitrary, Debug)]
struct Case {
    f32: bool,
    config: ConfigSpec,
    ops: Vec<Op>,
}

fn run<R: Real>(case: &Case) {
    let Ok(mut c) = Controller::<R>::new(case.config.config().map(cast)) else { return };
    for op in &case.ops {
        let before = c;
        let result = match op {
            Op::Step(s) => {
                let (m, r, model, dt) = s.inputs::<R>();
                c.step(&m, &r, &model, dt).map(Some)
            }
            Op::Reset => {
                c.reset();
                Ok(None)
            }
            Op::Retarget => {
                c.retarget();
                Ok(None)
            }
            Op::StartFrom(u) => c.start_from(cast(u.value())).map(|()| None),
            Op::SetConfig(spec) => c.set_config(spec.config().map(cast)).map(|()| None),
        };
        match result {
            Ok(out) => {
                let (s, config) = (c.state(), c.config());
                assert!(s.u.is_finite() && s.integral_s.is_finite() && s.chi_hat.is_finite(), "{s:?}");
                assert!(config.output_limit.is_none_or(|limit| s.u.abs() <= limit));
                assert!(s.chi_hat >= R::zero());
                if let Some(fit) = c.fit() {
                    assert!(fit.clock.tau() >= R::zero() && fit.clock.tau() <= config.terminal_time);
                }
                if let Some(out) = out {
                    assert!(output_finite(&out), "{op:?} gave {out:?}");
                    assert_eq!(out.u, s.u);
                }
            }
            Err(e) => assert_eq!(c, before, "a failed {op:?} ({e}) changed the controller"),
        }
    }
}

fuzz_target!(|case: Case| if case.f32 { run::<f32>(&case) } else { run::<f64>(&case) });
