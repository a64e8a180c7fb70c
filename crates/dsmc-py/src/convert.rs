//! Conversions at the boundary: fixed-length vectors from any iterable of numbers (lists, tuples,
//! NumPy arrays), and the trap that carries a Python exception through the core's plain-value traits.

use std::cell::RefCell;

use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use crate::errors::{shape_error, shape_error_nd, type_error};

/// Exactly `N` numbers from `obj` (a list, a tuple, a 1-D NumPy array or any iterable), or an
/// error naming `argument` and what it should hold (`expected`, e.g. "2 entries (x1, x2)").
pub fn numbers<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str, expected: &str) -> PyResult<[f64; N]> {
    let mut out = [0.0; N];
    let mut count = 0;
    let mut put = |item: Bound<'_, PyAny>| -> PyResult<()> {
        if count < N {
            out[count] = item
                .extract::<f64>()
                .map_err(|_| type_error(&format!("{argument}[{count}]"), "a number", &item))?;
        }
        count += 1;
        Ok(())
    };
    if let Ok(array) = obj.cast::<PyArray1<f64>>() {
        // A 1-D float64 array (the usual state in a step loop): read its entries in place, strides
        // honoured, instead of iterating it into one NumPy scalar per entry (~0.6 us per call).
        if array.len() != N {
            return Err(shape_error(argument, expected, array.len()));
        }
        for (i, value) in out.iter_mut().enumerate() {
            *value = array.get_owned([i]).ok_or_else(|| shape_error(argument, expected, i))?;
        }
        return Ok(out);
    }
    if let Ok(tuple) = obj.cast::<PyTuple>() {
        tuple.iter().try_for_each(&mut put)?;
    } else if let Ok(list) = obj.cast::<PyList>() {
        list.iter().try_for_each(&mut put)?;
    } else {
        if let Ok(shape) = obj.getattr("shape")
            && let Ok(shape) = shape.extract::<Vec<usize>>()
            && shape.len() != 1
        {
            return Err(shape_error_nd(argument, expected, &shape));
        }
        let iter =
            obj.try_iter().map_err(|_| type_error(argument, &format!("a sequence of {expected}"), obj))?;
        for item in iter {
            put(item?)?;
        }
    }
    if count == N { Ok(out) } else { Err(shape_error(argument, expected, count)) }
}

/// Keeps the first Python exception raised inside a callback that the core calls through a
/// plain-value trait ([`dsmc_core::Plant`], [`dsmc_core::Reference`]). The callback then returns
/// NaN, which the core's next input check rejects; the caller re-raises the kept exception.
#[derive(Default)]
pub struct Trap {
    error: RefCell<Option<PyErr>>,
}

impl Trap {
    /// `call()`, or `fallback` if it fails (keeping its error) or an earlier call failed.
    pub fn guard<T>(&self, fallback: T, call: impl FnOnce() -> PyResult<T>) -> T {
        if self.error.borrow().is_some() {
            return fallback;
        }
        match call() {
            Ok(value) => value,
            Err(error) => {
                *self.error.borrow_mut() = Some(error);
                fallback
            }
        }
    }

    /// The kept exception, if a callback raised one.
    pub fn take(&self) -> Option<PyErr> {
        self.error.borrow_mut().take()
    }
}
