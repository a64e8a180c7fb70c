//! Gain schedules (the core's `Schedule`): gains at breakpoints of a scheduling variable, and the
//! controller's continuous change of gains that applies them.

use dsmc_core::{Gains, Schedule};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::number;
use crate::errors::{core_error, type_error};
use crate::gains::PyGains;

/// Gains at breakpoints of a scheduling variable (a speed, a load, a position), interpolated.
///
/// Schedule(breakpoints, gains): `breakpoints` strictly increasing numbers, `gains` a Gains for
/// each. `gains_at(p)` interpolates each gain linearly between the neighbouring breakpoints and
/// holds the first's below them, the last's above. Apply it every sample with
/// `controller.set_gains(schedule.gains_at(p))`: continuous in p, so s and sigma move
/// continuously and u (the integral of u') never jumps; no terminal-function refit (which would
/// restart int(s) at every change). Raises DsmcError for no breakpoint, lengths that differ,
/// breakpoints out of order or invalid gains.
#[pyclass(name = "Schedule", module = "dsmc", frozen)]
#[derive(Clone)]
pub struct PySchedule {
    breakpoints: Vec<f64>,
    gains: Vec<Gains<f64>>,
}

impl PySchedule {
    /// The core's view of it (validated at construction).
    fn schedule(&self) -> PyResult<Schedule<'_, f64>> {
        Schedule::new(&self.breakpoints, &self.gains).map_err(core_error)
    }
}

#[pymethods]
impl PySchedule {
    #[new]
    fn new(breakpoints: &Bound<'_, PyAny>, gains: &Bound<'_, PyAny>) -> PyResult<Self> {
        let points = breakpoints
            .try_iter()
            .map_err(|_| type_error("breakpoints", "a sequence of numbers", breakpoints))?
            .map(|p| number(&p?, "breakpoint"))
            .collect::<PyResult<Vec<f64>>>()?;
        let gains = gains
            .try_iter()
            .map_err(|_| type_error("gains", "a sequence of Gains", gains))?
            .map(|g| {
                let g = g?;
                Ok(Gains::from(*g.cast::<PyGains>().map_err(|_| type_error("gains", "Gains", &g))?.get()))
            })
            .collect::<PyResult<Vec<Gains<f64>>>>()?;
        let s = Self { breakpoints: points, gains };
        s.schedule()?;
        Ok(s)
    }

    /// The gains at the scheduling variable's value `p`. Raises DsmcError for a non-finite p.
    fn gains_at(&self, p: &Bound<'_, PyAny>) -> PyResult<PyGains> {
        let gains = self.schedule()?.gains_at(number(p, "p")?).map_err(core_error)?;
        Ok(gains.into())
    }

    /// The breakpoints.
    #[getter]
    fn breakpoints(&self) -> Vec<f64> {
        self.breakpoints.clone()
    }

    /// The gains at the breakpoints.
    #[getter]
    fn gains(&self) -> Vec<PyGains> {
        self.gains.iter().map(|&g| g.into()).collect()
    }

    /// Pickling (and copy.copy, copy.deepcopy): the constructor's arguments.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let s = slf.get();
        (py.get_type::<Self>(), (s.breakpoints(), s.gains())).into_pyobject(py)
    }

    fn __repr__(&self) -> String {
        format!("Schedule(breakpoints={:?}, {} gains)", self.breakpoints, self.gains.len())
    }
}
