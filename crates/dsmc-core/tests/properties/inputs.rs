//! Strategies for a step's inputs (mostly plausible, so that sequences go deep; each value
//! sometimes anything) and the checks every output must pass.

use dsmc_core::{Measurement, Model, Output, Real, ReferenceValues, State};
use proptest::prelude::*;

use crate::values::{cast, dt, mostly, wild};

/// A scalar step's inputs in f64: measurement, reference, model, dt.
#[derive(Clone, Copy, Debug)]
pub struct StepInputs {
    pub m: Measurement<f64>,
    pub r: ReferenceValues<f64>,
    pub model: Model<f64>,
    pub dt: f64,
}

impl StepInputs {
    pub fn measurement<R: Real>(&self) -> Measurement<R> {
        Measurement { x1: cast(self.m.x1), x2: cast(self.m.x2), acceleration: self.m.acceleration.map(cast) }
    }

    pub fn reference<R: Real>(&self) -> ReferenceValues<R> {
        let r = &self.r;
        ReferenceValues { r: cast(r.r), r1: cast(r.r1), r2: cast(r.r2), r3: cast(r.r3) }
    }

    pub fn model<R: Real>(&self) -> Model<R> {
        model_as(&self.model)
    }
}

pub fn model_as<R: Real>(m: &Model<f64>) -> Model<R> {
    Model {
        f: cast(m.f),
        b: cast(m.b),
        df_dx1: cast(m.df_dx1),
        df_dx2: cast(m.df_dx2),
        df_dt: cast(m.df_dt),
        db_dx1: cast(m.db_dx1),
        db_dx2: cast(m.db_dx2),
        db_dt: cast(m.db_dt),
    }
}

/// A value in [-a, a] mostly, anything one time in 16.
fn around(a: f64) -> impl Strategy<Value = f64> {
    mostly(-a..=a, 15)
}

/// An input gain: mostly 0.1 to 20 (either sign, mostly positive), sometimes anything.
pub fn input_gain() -> impl Strategy<Value = f64> {
    prop_oneof![12 => 0.1..20.0f64, 2 => -20.0..-0.1f64, 1 => 1e-10..1e-3f64, 1 => wild()]
}

pub fn measurement() -> impl Strategy<Value = Measurement<f64>> {
    (around(3.0), around(10.0), proptest::option::of(around(100.0)))
        .prop_map(|(x1, x2, acceleration)| Measurement { x1, x2, acceleration })
}

pub fn reference() -> impl Strategy<Value = ReferenceValues<f64>> {
    (around(1.0), around(5.0), around(10.0), around(20.0)).prop_map(|(r, r1, r2, r3)| ReferenceValues {
        r,
        r1,
        r2,
        r3,
    })
}

pub fn model() -> impl Strategy<Value = Model<f64>> {
    (around(50.0), input_gain(), proptest::array::uniform6(around(20.0))).prop_map(|(f, b, p)| Model {
        f,
        b,
        df_dx1: p[0],
        df_dx2: p[1],
        df_dt: p[2],
        db_dx1: p[3],
        db_dx2: p[4],
        db_dt: p[5],
    })
}

pub fn step_inputs() -> impl Strategy<Value = StepInputs> {
    (measurement(), reference(), model(), dt()).prop_map(|(m, r, model, dt)| StepInputs { m, r, model, dt })
}

/// Every value of an output finite.
pub fn output_finite<R: Real>(o: &Output<R>) -> bool {
    let l = &o.terminal;
    [
        o.u,
        o.u_dot,
        o.u_dot_equivalent,
        o.u_dot_reaching,
        o.u_dot_switching,
        o.e,
        o.e_dot,
        o.acceleration,
        l.l,
        l.l1,
        l.l2,
        l.l3,
        o.s,
        o.s_dot,
        o.sigma,
        o.chi_hat,
        o.chi_hat_dot,
    ]
    .iter()
    .all(|x| x.is_finite())
}

pub fn state_finite<R: Real>(s: &State<R>) -> bool {
    s.u.is_finite() && s.integral_s.is_finite() && s.chi_hat.is_finite()
}
