//! Plants: the nominal model at one (x, t), the paper's inverted pendulum (eq. 29), and the adapter
//! that lets a plant written in Python serve the core's [`Plant`] trait.

use std::convert::Infallible;

use dsmc_core::plant::Disturbance;
use dsmc_core::sim::rk4;
use dsmc_core::{InvertedPendulum, Model, Plant};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{Trap, numbers};
use crate::errors::{finite, non_negative, positive, type_error};

/// The state argument `x` as (x1, x2).
pub fn state(x: &Bound<'_, PyAny>, argument: &str) -> PyResult<[f64; 2]> {
    numbers::<2>(x, argument, "2 entries (x1, x2)")
}

/// The nominal model at one (x, t): f, b and their first partial derivatives (eq. 2).
///
/// The law (13) needs the total derivatives f' = df/dx1 x2 + df/dx2 x2' + df/dt (likewise b');
/// the controller forms them from these partials and the acceleration it uses.
#[pyclass(name = "Model", module = "dsmc", frozen, eq, get_all)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyModel {
    /// f(x, t).
    f: f64,
    /// b(x, t), the input gain; the law divides by kd g2 b.
    b: f64,
    /// df/dx1.
    df_dx1: f64,
    /// df/dx2.
    df_dx2: f64,
    /// df/dt.
    df_dt: f64,
    /// db/dx1.
    db_dx1: f64,
    /// db/dx2.
    db_dx2: f64,
    /// db/dt.
    db_dt: f64,
}

impl From<Model<f64>> for PyModel {
    fn from(m: Model<f64>) -> Self {
        Self {
            f: m.f,
            b: m.b,
            df_dx1: m.df_dx1,
            df_dx2: m.df_dx2,
            df_dt: m.df_dt,
            db_dx1: m.db_dx1,
            db_dx2: m.db_dx2,
            db_dt: m.db_dt,
        }
    }
}

impl From<PyModel> for Model<f64> {
    fn from(m: PyModel) -> Self {
        Self {
            f: m.f,
            b: m.b,
            df_dx1: m.df_dx1,
            df_dx2: m.df_dx2,
            df_dt: m.df_dt,
            db_dx1: m.db_dx1,
            db_dx2: m.db_dx2,
            db_dt: m.db_dt,
        }
    }
}

#[pymethods]
impl PyModel {
    /// Model(*, f, b, df_dx1=0, df_dx2=0, df_dt=0, db_dx1=0, db_dx2=0, db_dt=0). Values are
    /// checked (finite) when a controller uses them.
    #[new]
    #[pyo3(signature = (*, f, b, df_dx1=0.0, df_dx2=0.0, df_dt=0.0, db_dx1=0.0, db_dx2=0.0, db_dt=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        f: f64,
        b: f64,
        df_dx1: f64,
        df_dx2: f64,
        df_dt: f64,
        db_dx1: f64,
        db_dx2: f64,
        db_dt: f64,
    ) -> Self {
        Self { f, b, df_dx1, df_dx2, df_dt, db_dx1, db_dx2, db_dt }
    }

    /// The nominal acceleration f + b u (eq. 2 with d = 0).
    fn nominal_acceleration(&self, u: f64) -> f64 {
        Model::from(*self).nominal_acceleration(u)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(f={:?}, b={:?}, df_dx1={:?}, df_dx2={:?}, df_dt={:?}, db_dx1={:?}, db_dx2={:?}, db_dt={:?})",
            self.f, self.b, self.df_dx1, self.df_dx2, self.df_dt, self.db_dx1, self.db_dx2, self.db_dt
        )
    }
}

/// The pendulum's disturbance d = state_amp cos(x1) + time_amp cos(time_freq t)
/// + input_amp sin(input_freq t) u; the defaults are the paper's (Section 4).
#[pyclass(name = "Disturbance", module = "dsmc", frozen, eq, get_all)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyDisturbance {
    /// Amplitude of the cos(x1) term (paper: 0.3).
    state_amp: f64,
    /// Amplitude of the time-varying term (paper: 0.2).
    time_amp: f64,
    /// Angular frequency of the time-varying term, rad/s (paper: pi).
    time_freq: f64,
    /// Amplitude of the input-gain uncertainty (paper: 0.1).
    input_amp: f64,
    /// Angular frequency of the input-gain uncertainty, rad/s (paper: 1.5).
    input_freq: f64,
}

impl From<Disturbance<f64>> for PyDisturbance {
    fn from(d: Disturbance<f64>) -> Self {
        Self {
            state_amp: d.state_amp,
            time_amp: d.time_amp,
            time_freq: d.time_freq,
            input_amp: d.input_amp,
            input_freq: d.input_freq,
        }
    }
}

impl From<PyDisturbance> for Disturbance<f64> {
    fn from(d: PyDisturbance) -> Self {
        Self {
            state_amp: d.state_amp,
            time_amp: d.time_amp,
            time_freq: d.time_freq,
            input_amp: d.input_amp,
            input_freq: d.input_freq,
        }
    }
}

#[pymethods]
impl PyDisturbance {
    /// Disturbance(*, state_amp=0.3, time_amp=0.2, time_freq=pi, input_amp=0.1, input_freq=1.5).
    /// Raises DsmcError for a non-finite value.
    #[new]
    #[pyo3(signature = (*, state_amp=0.3, time_amp=0.2, time_freq=std::f64::consts::PI, input_amp=0.1, input_freq=1.5))]
    fn new(state_amp: f64, time_amp: f64, time_freq: f64, input_amp: f64, input_freq: f64) -> PyResult<Self> {
        Ok(Self {
            state_amp: finite(state_amp, "state_amp")?,
            time_amp: finite(time_amp, "time_amp")?,
            time_freq: finite(time_freq, "time_freq")?,
            input_amp: finite(input_amp, "input_amp")?,
            input_freq: finite(input_freq, "input_freq")?,
        })
    }

    /// The paper's d = 0.3 cos(x1) + 0.2 cos(pi t) + 0.1 sin(1.5 t) u.
    #[staticmethod]
    fn paper() -> Self {
        Disturbance::paper().into()
    }

    /// No disturbance (d = 0): the plant then equals its nominal model.
    #[staticmethod]
    fn none() -> Self {
        Disturbance::none().into()
    }

    /// d(t, x1, u).
    fn __call__(&self, t: f64, x1: f64, u: f64) -> f64 {
        Disturbance::from(*self).eval(t, x1, u)
    }

    fn __repr__(&self) -> String {
        format!(
            "Disturbance(state_amp={:?}, time_amp={:?}, time_freq={:?}, input_amp={:?}, input_freq={:?})",
            self.state_amp, self.time_amp, self.time_freq, self.input_amp, self.input_freq
        )
    }
}

/// The inverted pendulum of eq. (29), the cart-pole of Barto, Sutton and Anderson: x1 the angle
/// from upright (rad), x2 its rate (rad/s), u the force on the cart (N). The defaults are the
/// paper's (Section 4). The disturbance enters the true acceleration, not the model.
#[pyclass(name = "InvertedPendulum", module = "dsmc", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyInvertedPendulum {
    pub inner: InvertedPendulum<f64>,
}

#[pymethods]
impl PyInvertedPendulum {
    /// InvertedPendulum(*, cart_mass=1.0, pole_mass=0.1, half_length=0.5, gravity=9.8,
    /// disturbance=Disturbance.paper()). Raises DsmcError unless cart_mass > 0, pole_mass >= 0,
    /// half_length > 0 and gravity is finite.
    #[new]
    #[pyo3(signature = (*, cart_mass=1.0, pole_mass=0.1, half_length=0.5, gravity=9.8, disturbance=None))]
    fn new(
        cart_mass: f64,
        pole_mass: f64,
        half_length: f64,
        gravity: f64,
        disturbance: Option<PyRef<'_, PyDisturbance>>,
    ) -> PyResult<Self> {
        let disturbance = disturbance.map_or_else(Disturbance::paper, |d| (*d).into());
        Ok(Self {
            inner: InvertedPendulum {
                cart_mass: positive(cart_mass, "cart_mass")?,
                pole_mass: non_negative(pole_mass, "pole_mass")?,
                half_length: positive(half_length, "half_length")?,
                gravity: finite(gravity, "gravity")?,
                disturbance,
            },
        })
    }

    /// The paper's pendulum and disturbance (Section 4).
    #[staticmethod]
    fn paper() -> Self {
        Self { inner: InvertedPendulum::paper() }
    }

    /// Cart mass m_c, kg (paper: 1).
    #[getter]
    fn cart_mass(&self) -> f64 {
        self.inner.cart_mass
    }

    /// Pole mass m_p, kg (paper: 0.1).
    #[getter]
    fn pole_mass(&self) -> f64 {
        self.inner.pole_mass
    }

    /// Pole half-length l_p, m (paper: 0.5).
    #[getter]
    fn half_length(&self) -> f64 {
        self.inner.half_length
    }

    /// Gravity g, m/s^2 (paper: 9.8).
    #[getter]
    fn gravity(&self) -> f64 {
        self.inner.gravity
    }

    /// The disturbance added to the true acceleration.
    #[getter]
    fn disturbance(&self) -> PyDisturbance {
        self.inner.disturbance.into()
    }

    /// The nominal model f, b and partials of eq. (29) at time t and state x = (x1, x2).
    fn model(&self, t: f64, x: &Bound<'_, PyAny>) -> PyResult<PyModel> {
        let [x1, x2] = state(x, "x")?;
        Ok(self.inner.model(t, x1, x2).into())
    }

    /// The true acceleration x2' = f + b u + d(x, t, u) at time t, state x = (x1, x2), input u.
    fn acceleration(&self, t: f64, x: &Bound<'_, PyAny>, u: f64) -> PyResult<f64> {
        let [x1, x2] = state(x, "x")?;
        Ok(self.inner.acceleration(t, x1, x2, u))
    }

    /// The state after one RK4 step of length dt from state x at time t, u held: a NumPy array
    /// (x1, x2). Raises DsmcError for dt <= 0 or a non-finite t, x, u or result.
    fn step<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: f64,
        t: f64,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = state(x, "x")?;
        positive(dt, "dt")?;
        finite(t, "t")?;
        finite(x[0], "x1")?;
        finite(x[1], "x2")?;
        finite(u, "u")?;
        let pendulum = &self.inner;
        let Ok(next) =
            rk4(t, &x, dt, |t, x| Ok::<_, Infallible>([x[1], pendulum.acceleration(t, x[0], x[1], u)]));
        finite(next[0], "x1 after the step")?;
        finite(next[1], "x2 after the step")?;
        Ok(next.to_vec().into_pyarray(py))
    }

    fn __repr__(&self) -> String {
        let p = &self.inner;
        format!(
            "InvertedPendulum(cart_mass={:?}, pole_mass={:?}, half_length={:?}, gravity={:?}, disturbance={})",
            p.cart_mass,
            p.pole_mass,
            p.half_length,
            p.gravity,
            PyDisturbance::from(p.disturbance).__repr__()
        )
    }
}

/// The nominal model a controller step uses at time `t` and state `x`: `plant` is a [`PyModel`]
/// (used as given), an [`PyInvertedPendulum`], or any object with a `model(t, x)` method.
pub fn model_of(plant: &Bound<'_, PyAny>, t: f64, [x1, x2]: [f64; 2]) -> PyResult<Model<f64>> {
    if let Ok(model) = plant.cast::<PyModel>() {
        return Ok((*model.get()).into());
    }
    if let Ok(pendulum) = plant.cast::<PyInvertedPendulum>() {
        return Ok(pendulum.get().inner.model(t, x1, x2));
    }
    let model =
        method(plant, "model", "a Model, an InvertedPendulum or an object with a model(t, x) method")?;
    call_model(&model, t, x1, x2)
}

/// The callable attribute `name` of `plant`, or a TypeError saying what `plant` must be.
fn method<'py>(plant: &Bound<'py, PyAny>, name: &str, expected: &str) -> PyResult<Bound<'py, PyAny>> {
    match plant.getattr_opt(name)? {
        Some(m) if m.is_callable() => Ok(m),
        _ => Err(type_error("plant", expected, plant)),
    }
}

/// `model(t, (x1, x2))`, checked to be a [`PyModel`].
fn call_model(model: &Bound<'_, PyAny>, t: f64, x1: f64, x2: f64) -> PyResult<Model<f64>> {
    let out = model.call1((t, (x1, x2)))?;
    let value = out
        .cast::<PyModel>()
        .map_err(|_| type_error("the value of plant.model(t, x)", "a dsmc.Model", &out))?;
    Ok((*value.get()).into())
}

/// A plant written in Python, for simulation: any object with `model(t, x)` returning a
/// [`PyModel`] and `acceleration(t, x, u)` returning a float, x passed as the tuple (x1, x2).
pub struct PyPlant<'py> {
    model: Bound<'py, PyAny>,
    acceleration: Bound<'py, PyAny>,
    /// The first exception a method raised while the core was calling it.
    pub trap: Trap,
}

/// The model the core sees after a Python plant failed: it rejects the NaN at once.
const NAN_MODEL: Model<f64> = Model {
    f: f64::NAN,
    b: f64::NAN,
    df_dx1: f64::NAN,
    df_dx2: f64::NAN,
    df_dt: f64::NAN,
    db_dx1: f64::NAN,
    db_dx2: f64::NAN,
    db_dt: f64::NAN,
};

impl<'py> PyPlant<'py> {
    /// Wraps `plant`, which must have callable `model` and `acceleration` attributes.
    pub fn new(plant: &Bound<'py, PyAny>) -> PyResult<Self> {
        let expected = "an InvertedPendulum or an object with model(t, x) and acceleration(t, x, u) methods";
        Ok(Self {
            model: method(plant, "model", expected)?,
            acceleration: method(plant, "acceleration", expected)?,
            trap: Trap::default(),
        })
    }

    /// `plant.acceleration(t, (x1, x2), u)` as a float.
    fn call_acceleration(&self, t: f64, x1: f64, x2: f64, u: f64) -> PyResult<f64> {
        let out = self.acceleration.call1((t, (x1, x2), u))?;
        out.extract::<f64>()
            .map_err(|_| type_error("the value of plant.acceleration(t, x, u)", "a number", &out))
    }
}

impl Plant<f64> for PyPlant<'_> {
    fn model(&self, t: f64, x1: f64, x2: f64) -> Model<f64> {
        self.trap.guard(NAN_MODEL, || call_model(&self.model, t, x1, x2))
    }

    fn acceleration(&self, t: f64, x1: f64, x2: f64, u: f64) -> f64 {
        self.trap.guard(f64::NAN, || self.call_acceleration(t, x1, x2, u))
    }
}
