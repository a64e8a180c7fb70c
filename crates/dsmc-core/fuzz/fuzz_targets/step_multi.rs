//! `MultiController::<_, 2>::step` on arbitrary per-channel configurations, inputs and input
//! matrices (nearly singular ones among them), in f64 or f32: no panic; a success gives finite
//! outputs and states; an error leaves the controller exactly as it was.

#![no_main]

use arbitrary::Arbitrary;
use dsmc_core::nalgebra::{SMatrix, SVector};
use dsmc_core::{MultiConfig, MultiController, MultiMeasurement, MultiModel, Real};
use dsmc_core_fuzz::{ConfigSpec, Num, StepSpec, cast, output_finite};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
enum InputMatrix {
    /// Any four entries.
    Entries([Num; 4]),
    /// [[a, a], [a, a (1 + delta)]]: singular as delta goes to 0.
    NearlySingular(Num, Num),
}

impl InputMatrix {
    fn matrix<R: Real>(&self) -> SMatrix<R, 2, 2> {
        match self {
            InputMatrix::Entries(e) => SMatrix::from_fn(|i, j| cast(e[2 * i + j].magnitude())),
            InputMatrix::NearlySingular(a, delta) => {
                let (a, d) = (a.magnitude(), delta.magnitude());
                SMatrix::<R, 2, 2>::new(cast(a), cast(a), cast(a), cast(a * (1.0 + d)))
            }
        }
    }
}

#[derive(Arbitrary, Debug)]
struct MultiStep {
    channels: [StepSpec; 2],
    b: InputMatrix,
    cross: [Num; 4],
}

#[derive(Arbitrary, Debug)]
enum Op {
    Step(MultiStep),
    Reset,
    Retarget,
    StartFrom([Num; 2]),
    SetConfig([ConfigSpec; 2]),
}

#[derive(Arbitrary, Debug)]
struct Case {
    f32: bool,
    configs: [ConfigSpec; 2],
    ops: Vec<Op>,
}

fn step_inputs<R: Real>(
    s: &MultiStep,
) -> (MultiMeasurement<R, 2>, [dsmc_core::ReferenceValues<R>; 2], MultiModel<R, 2>, R) {
    let [(m0, r0, p0, dt), (m1, r1, p1, _)] = [s.channels[0].inputs::<R>(), s.channels[1].inputs::<R>()];
    let v = |a: R, b: R| SVector::<R, 2>::new(a, b);
    let acceleration = match (m0.acceleration, m1.acceleration) {
        (Some(a), Some(b)) => Some(v(a, b)),
        _ => None,
    };
    let m = MultiMeasurement { x1: v(m0.x1, m1.x1), x2: v(m0.x2, m1.x2), acceleration };
    let c = s.cross.map(|n| cast::<R>(n.value()));
    let diag = |a: R, b: R| SMatrix::<R, 2, 2>::new(a, c[0], c[1], b);
    let model = MultiModel {
        f: v(p0.f, p1.f),
        b: s.b.matrix(),
        df_dx1: diag(p0.df_dx1, p1.df_dx1),
        df_dx2: diag(p0.df_dx2, p1.df_dx2),
        df_dt: v(p0.df_dt, p1.df_dt),
        db_dx1: [diag(p0.db_dx1, c[2]), diag(c[3], p1.db_dx1)],
        db_dx2: [diag(p0.db_dx2, R::zero()), diag(R::zero(), p1.db_dx2)],
        db_dt: diag(p0.db_dt, p1.db_dt),
    };
    (m, [r0, r1], model, dt)
}

fn run<R: Real>(case: &Case) {
    let config = |specs: &[ConfigSpec; 2]| MultiConfig { channels: specs.map(|s| s.config().map(cast::<R>)) };
    let Ok(mut c) = MultiController::<R, 2>::new(config(&case.configs)) else { return };
    for op in &case.ops {
        let before = c;
        let result = match op {
            Op::Step(s) => {
                let (m, r, model, dt) = step_inputs::<R>(s);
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
            Op::StartFrom(u) => c.start_from(u.map(|n| cast(n.value()))).map(|()| None),
            Op::SetConfig(specs) => c.set_config(config(specs)).map(|()| None),
        };
        match result {
            Ok(outputs) => {
                for (i, s) in c.states().iter().enumerate() {
                    assert!(s.u.is_finite() && s.integral_s.is_finite() && s.chi_hat.is_finite(), "{s:?}");
                    assert!(c.config().channels[i].output_limit.is_none_or(|limit| s.u.abs() <= limit));
                }
                for (i, out) in outputs.iter().flatten().enumerate() {
                    assert!(output_finite(out), "{op:?} gave {out:?}");
                    assert_eq!(out.u, c.states()[i].u);
                }
            }
            Err(e) => assert_eq!(c, before, "a failed {op:?} ({e}) changed the controller"),
        }
    }
}

fuzz_target!(|case: Case| if case.f32 { run::<f32>(&case) } else { run::<f64>(&case) });
