//! The N-channel controller with nearly singular input matrices: sequences of steps and changes.

use dsmc_core::nalgebra::{SMatrix, SVector};
use dsmc_core::{Config, MultiConfig, MultiController, MultiMeasurement, MultiModel, Real, ReferenceValues};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::inputs::{output_finite, reference, state_finite};
use crate::runner::check;
use crate::values::{any_config, cast, config, config_as, dt, log_uniform, mostly, wild};

/// B = R(theta) diag(s, s / kappa) R(phi)^T: condition number kappa from 1 to 1e20 (past f32's and
/// f64's limit), sometimes an entry replaced by anything.
#[derive(Clone, Copy, Debug)]
pub struct InputMatrix {
    scale: f64,
    condition: f64,
    angles: [f64; 2],
    spoiled: Option<(usize, f64)>,
}

fn input_matrix() -> impl Strategy<Value = InputMatrix> {
    (
        log_uniform(1e-3, 1e3),
        prop_oneof![2 => log_uniform(1.0, 1e3), 1 => log_uniform(1.0, 1e20)],
        [0.0..6.3f64, 0.0..6.3f64],
        proptest::option::weighted(0.1, (0..4usize, wild())),
    )
        .prop_map(|(scale, condition, angles, spoiled)| InputMatrix {
            scale,
            condition,
            angles,
            spoiled,
        })
}

impl InputMatrix {
    fn matrix(&self) -> SMatrix<f64, 2, 2> {
        let rotation = |a: f64| SMatrix::<f64, 2, 2>::new(a.cos(), -a.sin(), a.sin(), a.cos());
        let d = SMatrix::<f64, 2, 2>::new(self.scale, 0.0, 0.0, self.scale / self.condition);
        let mut b = rotation(self.angles[0]) * d * rotation(self.angles[1]).transpose();
        if let Some((i, v)) = self.spoiled {
            b[i] = v;
        }
        b
    }
}

#[derive(Clone, Copy, Debug)]
pub struct MultiStep {
    x: [f64; 4],
    acceleration: Option<[f64; 2]>,
    r: [ReferenceValues<f64>; 2],
    f: [f64; 2],
    b: InputMatrix,
    partials: [f64; 20],
    dt: f64,
}

fn around(a: f64) -> impl Strategy<Value = f64> {
    mostly(-a..=a, 15)
}

fn multi_step() -> impl Strategy<Value = MultiStep> {
    (
        [around(3.0), around(3.0), around(10.0), around(10.0)],
        proptest::option::of([around(100.0), around(100.0)]),
        [reference(), reference()],
        [around(50.0), around(50.0)],
        input_matrix(),
        proptest::array::uniform20(around(5.0)),
        dt(),
    )
        .prop_map(|(x, acceleration, r, f, b, partials, dt)| MultiStep {
            x,
            acceleration,
            r,
            f,
            b,
            partials,
            dt,
        })
}

impl MultiStep {
    fn inputs<R: Real>(&self) -> (MultiMeasurement<R, 2>, [ReferenceValues<R>; 2], MultiModel<R, 2>) {
        let v = |a: f64, b: f64| SVector::<R, 2>::new(cast(a), cast(b));
        let m = MultiMeasurement {
            x1: v(self.x[0], self.x[1]),
            x2: v(self.x[2], self.x[3]),
            acceleration: self.acceleration.map(|a| v(a[0], a[1])),
        };
        let r =
            self.r.map(|r| ReferenceValues { r: cast(r.r), r1: cast(r.r1), r2: cast(r.r2), r3: cast(r.r3) });
        let p = &self.partials;
        let mat = |k: usize| SMatrix::<R, 2, 2>::from_fn(|i, j| cast(p[k + 2 * i + j]));
        let model = MultiModel {
            f: v(self.f[0], self.f[1]),
            b: self.b.matrix().map(cast),
            df_dx1: mat(0),
            df_dx2: mat(4),
            df_dt: v(p[8], p[9]),
            db_dx1: [mat(10), mat(14)],
            db_dx2: [mat(16), SMatrix::zeros()],
            db_dt: SMatrix::from_fn(|i, j| cast(p[2 * i + j] * 0.1)),
        };
        (m, r, model)
    }
}

#[derive(Clone, Copy, Debug)]
enum MultiOp {
    Step(MultiStep),
    Reset,
    Retarget,
    StartFrom([f64; 2]),
    SetConfig([Config<f64>; 2]),
}

fn multi_op() -> impl Strategy<Value = MultiOp> {
    prop_oneof![
        24 => multi_step().prop_map(MultiOp::Step),
        1 => Just(MultiOp::Reset),
        1 => Just(MultiOp::Retarget),
        1 => [wild(), wild()].prop_map(MultiOp::StartFrom),
        1 => (any_config(), config()).prop_map(|((a, _), b)| MultiOp::SetConfig([a, b])),
    ]
}

fn invariants<R: Real>(c: &MultiController<R, 2>) -> Result<(), TestCaseError> {
    for (state, config) in c.states().iter().zip(&c.config().channels) {
        prop_assert!(state_finite(state), "state {state:?}");
        if let Some(limit) = config.output_limit {
            prop_assert!(state.u.abs() <= limit);
        }
        prop_assert!(state.chi_hat >= R::zero());
    }
    if let Some(fit) = c.fit() {
        let longest = c.config().channels.iter().fold(R::zero(), |a, c| a.max(c.terminal_time));
        prop_assert!(fit.clock.tau() >= R::zero() && fit.clock.tau() <= longest);
    }
    Ok(())
}

fn run<R: Real>(configs: [Config<f64>; 2], ops: &[MultiOp]) -> Result<u64, TestCaseError> {
    let Ok(mut c) = MultiController::<R, 2>::new(MultiConfig { channels: configs.map(|c| config_as(&c)) })
    else {
        return Ok(1);
    };
    for op in ops {
        let before = c;
        let result = match op {
            MultiOp::Step(s) => {
                let (m, r, model) = s.inputs::<R>();
                c.step(&m, &r, &model, cast(s.dt)).map(Some)
            }
            MultiOp::Reset => {
                c.reset();
                Ok(None)
            }
            MultiOp::Retarget => {
                c.retarget();
                Ok(None)
            }
            MultiOp::StartFrom(u) => c.start_from(u.map(cast)).map(|()| None),
            MultiOp::SetConfig(configs) => {
                c.set_config(MultiConfig { channels: configs.map(|c| config_as(&c)) }).map(|()| None)
            }
        };
        match result {
            Ok(outputs) => {
                invariants(&c)?;
                for (i, out) in outputs.iter().flatten().enumerate() {
                    prop_assert!(output_finite(out), "{op:?} gave {out:?}");
                    prop_assert_eq!(out.u, c.states()[i].u);
                }
            }
            Err(_) => prop_assert_eq!(c, before, "a failed {:?} changed the controller", op),
        }
    }
    Ok(ops.len() as u64)
}

#[test]
fn multi_controller_sequences() {
    check(
        "multi_controller_sequences",
        300,
        ([config(), config()], proptest::collection::vec(multi_op(), 1..30)),
        |(configs, ops)| Ok(run::<f64>(configs, &ops)? + run::<f32>(configs, &ops)?),
    );
}
