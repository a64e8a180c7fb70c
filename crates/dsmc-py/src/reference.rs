//! Reference trajectories x1d(t) with the three derivatives the law needs: the core's sine, a
//! constant set point, or a Python callable.

use dsmc_core::{Reference, ReferenceValues, Sine};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{Trap, number, numbers, optional_number};
use crate::errors::{finite, type_error, value_error};

/// x1d = offset + amplitude sin(omega t + phase); the paper's is 0.5 sin(t) (eq. 30).
#[pyclass(name = "Sine", module = "dsmc", frozen, eq, get_all)]
#[derive(Clone, Copy, PartialEq)]
pub struct PySine {
    /// Amplitude.
    amplitude: f64,
    /// Angular frequency, rad/s.
    omega: f64,
    /// Phase, rad.
    phase: f64,
    /// Constant offset.
    offset: f64,
}

impl From<PySine> for Sine<f64> {
    fn from(s: PySine) -> Self {
        Self { amplitude: s.amplitude, omega: s.omega, phase: s.phase, offset: s.offset }
    }
}

crate::pickle::pickle_by_keywords!(PySine, [amplitude, omega, phase, offset]);

#[pymethods]
impl PySine {
    /// Pickling (and copy.copy, copy.deepcopy): the constructor's keywords, checked on restore
    /// by the constructor.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

    /// Sine(amplitude, omega=1.0, phase=0.0, offset=0.0). Raises DsmcError for a non-finite value.
    #[new]
    #[pyo3(signature = (amplitude, omega=None, phase=None, offset=None))]
    fn new(
        amplitude: &Bound<'_, PyAny>,
        omega: Option<&Bound<'_, PyAny>>,
        phase: Option<&Bound<'_, PyAny>>,
        offset: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let bounded = |x: f64, name: &'static str| -> PyResult<f64> {
            if finite(x, name)?.abs() <= 1e9 {
                Ok(x)
            } else {
                Err(crate::errors::core_error(dsmc_core::Error::OutOfRange { name, range: "[-1e9, 1e9]" }))
            }
        };
        Ok(Self {
            amplitude: bounded(number(amplitude, "amplitude")?, "amplitude")?,
            omega: bounded(optional_number(omega, "omega")?.unwrap_or(1.0), "omega")?,
            phase: bounded(optional_number(phase, "phase")?.unwrap_or(0.0), "phase")?,
            offset: bounded(optional_number(offset, "offset")?.unwrap_or(0.0), "offset")?,
        })
    }

    /// x1d = 0.5 sin(t), eq. (30).
    #[staticmethod]
    fn paper() -> Self {
        let s = Sine::<f64>::paper();
        Self { amplitude: s.amplitude, omega: s.omega, phase: s.phase, offset: s.offset }
    }

    /// (x1d, x1d', x1d'', x1d''') at t.
    fn at(&self, t: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64, f64)> {
        let t = finite(number(t, "t")?, "t")?;
        let r = Sine::from(*self).at(t);
        if [r.r, r.r1, r.r2, r.r3].iter().all(|v| v.is_finite()) {
            Ok((r.r, r.r1, r.r2, r.r3))
        } else {
            Err(value_error(format!("the reference overflowed at t = {t:e}")))
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Sine(amplitude={:?}, omega={:?}, phase={:?}, offset={:?})",
            self.amplitude, self.omega, self.phase, self.offset
        )
    }
}

/// What the functions accept as a reference trajectory.
pub enum ReferenceArg<'py> {
    /// A [`PySine`].
    Sine(Sine<f64>),
    /// A number: a constant set point.
    Constant(f64),
    /// A callable t -> (x1d, x1d', x1d'', x1d''').
    Callable(PyReference<'py>),
}

/// The description used in error messages.
const EXPECTED: &str = "a Sine, a number (set point) or a callable t -> (x1d, x1d', x1d'', x1d''')";

impl<'py> ReferenceArg<'py> {
    /// `obj` as a trajectory, or a TypeError naming `reference`.
    pub fn new(obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        if let Ok(sine) = obj.cast::<PySine>() {
            return Ok(Self::Sine((*sine.get()).into()));
        }
        if obj.is_callable() {
            return Ok(Self::Callable(PyReference { function: obj.clone(), trap: Trap::default() }));
        }
        match number(obj, "reference") {
            Ok(constant) => Ok(Self::Constant(finite(constant, "reference")?)),
            Err(_) => Err(type_error("reference", EXPECTED, obj)),
        }
    }

    /// The reference values at t for one controller step; a callable's exception propagates.
    pub fn values_at(&self, t: f64) -> PyResult<ReferenceValues<f64>> {
        match self {
            Self::Sine(sine) => Ok(sine.at(t)),
            Self::Constant(c) => Ok(c.at(t)),
            Self::Callable(f) => f.call(t),
        }
    }
}

/// The reference given to a controller step: a trajectory (evaluated at t), or the four values
/// (x1d, x1d', x1d'', x1d''') at t as a sequence.
pub fn step_reference(obj: &Bound<'_, PyAny>, t: f64) -> PyResult<ReferenceValues<f64>> {
    if obj.cast::<PySine>().is_ok() || obj.is_callable() || number(obj, "reference").is_ok() {
        return ReferenceArg::new(obj)?.values_at(t);
    }
    let [r, r1, r2, r3] = numbers::<4>(obj, "reference", "4 entries (x1d, x1d', x1d'', x1d''')")?;
    Ok(ReferenceValues { r, r1, r2, r3 })
}

/// A reference written in Python, called by the core through [`Reference`].
pub struct PyReference<'py> {
    function: Bound<'py, PyAny>,
    /// The first exception the callable raised while the core was calling it.
    pub trap: Trap,
}

impl PyReference<'_> {
    fn call(&self, t: f64) -> PyResult<ReferenceValues<f64>> {
        let out = self.function.call1((t,))?;
        let [r, r1, r2, r3] =
            numbers::<4>(&out, "the value of reference(t)", "4 entries (x1d, x1d', x1d'', x1d''')")?;
        Ok(ReferenceValues { r, r1, r2, r3 })
    }
}

impl Reference<f64> for PyReference<'_> {
    fn at(&self, t: f64) -> ReferenceValues<f64> {
        let nan = ReferenceValues { r: f64::NAN, r1: f64::NAN, r2: f64::NAN, r3: f64::NAN };
        self.trap.guard(nan, || self.call(t))
    }
}
