//! Every error the binding raises, in one place: the core's errors become `dsmc.DsmcError`
//! (a `ValueError`) with the core's message; wrong shapes and types name the argument.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    dsmc,
    DsmcError,
    PyValueError,
    "An error reported by the dsmc core: an invalid parameter, a non-finite input, a singular \
     input gain b(x, t), dt <= 0, or a step that would overflow. The message is the core's. \
     A step or simulation that raises it leaves the controller exactly as it was."
);

/// The core's error as a `DsmcError` carrying its `Display` message.
pub fn core_error(error: dsmc_core::Error) -> PyErr {
    DsmcError::new_err(error.to_string())
}

/// A simulation that stopped, with the step and time it stopped at.
pub fn simulation_error(error: dsmc_core::SimError<f64>) -> PyErr {
    DsmcError::new_err(error.to_string())
}

/// A broken invariant of the binding itself (a bug to report, not a user error).
pub fn internal_error(error: impl std::fmt::Display) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(format!("dsmc internal error: {error}"))
}

/// `argument` has the wrong number of entries.
pub fn shape_error(argument: &str, expected: &str, got: usize) -> PyErr {
    PyValueError::new_err(format!("{argument} must have {expected}, got {got} entries"))
}

/// `argument` is an array that is not 1-D.
pub fn shape_error_nd(argument: &str, expected: &str, shape: &[usize]) -> PyErr {
    PyValueError::new_err(format!("{argument} must be 1-D with {expected}, got an array of shape {shape:?}"))
}

/// `argument` is of a type the function does not take.
pub fn type_error(argument: &str, expected: &str, got: &Bound<'_, PyAny>) -> PyErr {
    let got = got.get_type().name().map_or_else(|_| "?".to_owned(), |n| n.to_string());
    PyTypeError::new_err(format!("{argument} must be {expected}, not {got}"))
}

/// A keyword that has no meaning together with the others given.
pub fn conflict_error(message: &str) -> PyErr {
    PyTypeError::new_err(message.to_owned())
}

/// A string option outside its choices.
pub fn choice_error(argument: &str, choices: &str, got: &str) -> PyErr {
    PyValueError::new_err(format!("{argument} must be one of {choices}, not {got:?}"))
}

/// `Ok(x)` when `x` is finite, else the core's `NonFinite(name)` as a `DsmcError`.
pub fn finite(x: f64, name: &'static str) -> PyResult<f64> {
    if x.is_finite() { Ok(x) } else { Err(core_error(dsmc_core::Error::NonFinite(name))) }
}

/// `Ok(x)` when `x` is finite and `> 0`, else the core's error as a `DsmcError`.
pub fn positive(x: f64, name: &'static str) -> PyResult<f64> {
    if finite(x, name)? > 0.0 { Ok(x) } else { Err(core_error(dsmc_core::Error::NotPositive(name))) }
}

/// `Ok(x)` when `x` is finite and `>= 0`, else the core's error as a `DsmcError`.
pub fn non_negative(x: f64, name: &'static str) -> PyResult<f64> {
    if finite(x, name)? >= 0.0 { Ok(x) } else { Err(core_error(dsmc_core::Error::Negative(name))) }
}

/// `argument` has `got` channels where the controller (or the other arguments) have `expected`.
pub fn channels_error(argument: &str, expected: usize, got: usize) -> PyErr {
    PyValueError::new_err(format!("{argument} has {got} channel(s), the controller {expected}"))
}

/// A channel count the binding is not built for (see `multi::CHANNELS`).
pub fn unsupported_channels(argument: &str, got: usize) -> PyErr {
    PyValueError::new_err(format!(
        "{argument}: {got} channels; dsmc supports {} channels",
        crate::multi::CHANNELS
    ))
}

/// `error`, raised while building channel `channel` of a multi-channel controller, with the
/// channel named (the type, and the core's message, are kept).
pub fn in_channel(py: Python<'_>, error: PyErr, channel: usize) -> PyErr {
    let message = error.value(py).str().map_or_else(|_| "?".to_owned(), |s| s.to_string());
    let message = format!("{message} (channel {channel})");
    if error.is_instance_of::<DsmcError>(py) {
        DsmcError::new_err(message)
    } else if error.is_instance_of::<PyTypeError>(py) {
        PyTypeError::new_err(message)
    } else if error.is_instance_of::<PyValueError>(py) {
        PyValueError::new_err(message)
    } else {
        error
    }
}
