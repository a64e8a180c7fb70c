//! Conversions at the boundary, strict: real numbers (Python int or float, NumPy integer or
//! floating scalars), fixed-shape arrays of them (lists, tuples, real NumPy arrays of any int or
//! float dtype, views and array-likes), and integers in a range. Everything else (a bool, a complex,
//! a string, a dict, a set, bytes, a masked array, a generator, an infinite or huge iterable) is a
//! `DsmcError` naming the argument, found without iterating it. Also N-channel values (vectors,
//! the state (x1, x2), matrices and stacks of them) and back to NumPy arrays, and the trap that
//! carries a Python exception through the core's plain-value traits.

use std::cell::RefCell;

use dsmc_core::nalgebra::{SMatrix, SVector};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::type_object::PyTypeInfo;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyTuple};

use crate::errors::{shape_error, type_error, value_error};

/// One value per channel.
pub type Vector<const N: usize> = SVector<f64, N>;

/// An optional argument as pyo3 passes it (a keyword defaulting to None).
pub type Arg<'a> = Option<&'a Bound<'a, PyAny>>;

/// A real number: a Python float or int, or a NumPy floating or integer scalar (or 0-d array).
pub fn number(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<f64> {
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(f.value());
    }
    if obj.is_instance_of::<PyBool>() {
        return Err(type_error(argument, "a number", obj));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj
            .extract::<f64>()
            .map_err(|_| value_error(format!("{argument} = {} is out of the range of a float", short(obj))));
    }
    if real_kind(obj)? && obj.getattr("ndim").and_then(|d| d.extract::<usize>()).is_ok_and(|d| d == 0) {
        return obj.call_method0("__float__")?.extract::<f64>();
    }
    Err(type_error(argument, "a number", obj))
}

/// `None`, or a number.
pub fn optional_number(obj: Option<&Bound<'_, PyAny>>, argument: &str) -> PyResult<Option<f64>> {
    match obj {
        Some(o) if !o.is_none() => number(o, argument).map(Some),
        _ => Ok(None),
    }
}

/// A number, or `default` when `obj` is `None` or omitted.
pub fn number_or(obj: Arg<'_>, argument: &str, default: f64) -> PyResult<f64> {
    Ok(optional_number(obj, argument)?.unwrap_or(default))
}

/// An integer in `range` (a Python int or a NumPy integer; not a bool or a float), naming
/// `argument` and the range when it is not.
pub fn integer(
    obj: &Bound<'_, PyAny>,
    argument: &str,
    range: std::ops::RangeInclusive<u64>,
) -> PyResult<u64> {
    let integral = obj.is_instance_of::<PyInt>()
        || obj
            .getattr("dtype")
            .and_then(|d| d.getattr("kind"))
            .and_then(|k| k.extract::<String>())
            .is_ok_and(|k| k == "i" || k == "u");
    if obj.is_instance_of::<PyBool>() || !integral {
        return Err(type_error(argument, "an integer", obj));
    }
    let out_of_range = || {
        value_error(format!(
            "{argument} must be an integer in [{}, {}], not {}",
            range.start(),
            range.end(),
            short(obj)
        ))
    };
    let value = obj.call_method0("__index__")?.extract::<i128>().map_err(|_| out_of_range())?;
    u64::try_from(value).ok().filter(|v| range.contains(v)).ok_or_else(out_of_range)
}

/// `None`, or an integer in `range`.
pub fn optional_integer(
    obj: Option<&Bound<'_, PyAny>>,
    argument: &str,
    range: std::ops::RangeInclusive<u64>,
) -> PyResult<Option<u64>> {
    match obj {
        Some(o) if !o.is_none() => integer(o, argument, range).map(Some),
        _ => Ok(None),
    }
}

/// `obj`'s repr, cut to 40 characters, for messages.
fn short(obj: &Bound<'_, PyAny>) -> String {
    let text = obj.repr().map_or_else(|_| "?".to_owned(), |r| r.to_string());
    if text.chars().count() > 40 { format!("{}...", text.chars().take(40).collect::<String>()) } else { text }
}

/// True when `obj` has a NumPy dtype of kind int, unsigned or float; an error for a masked array.
fn real_kind(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    let Ok(dtype) = obj.getattr("dtype") else { return Ok(false) };
    let Ok(kind) = dtype.getattr("kind").and_then(|k| k.extract::<String>()) else { return Ok(false) };
    Ok(matches!(kind.as_str(), "i" | "u" | "f"))
}

/// True for a NumPy masked array, whose masked entries hold arbitrary values.
fn is_masked(obj: &Bound<'_, PyAny>) -> bool {
    obj.hasattr("mask").unwrap_or(false) && obj.hasattr("filled").unwrap_or(false)
}

/// The values of `obj` as a flat row-major `Vec` of the given `shape`: nested lists or tuples of
/// numbers, or a real array (NumPy, or anything with `__array__`) of that shape. `expected` says
/// what it should hold, for messages. Lengths are checked before anything is iterated.
pub fn real_array(
    obj: &Bound<'_, PyAny>,
    argument: &str,
    shape: &[usize],
    expected: &str,
) -> PyResult<Vec<f64>> {
    let mut out = Vec::with_capacity(shape.iter().product());
    read(obj, argument, shape, expected, &mut out)?;
    Ok(out)
}

fn read(
    obj: &Bound<'_, PyAny>,
    argument: &str,
    shape: &[usize],
    expected: &str,
    out: &mut Vec<f64>,
) -> PyResult<()> {
    let Some((&n, rest)) = shape.split_first() else {
        out.push(number(obj, argument)?);
        return Ok(());
    };
    if let Ok(list) = obj.cast::<PyList>() {
        check_length(argument, expected, n, list.len())?;
        return list
            .iter()
            .enumerate()
            .try_for_each(|(i, item)| read(&item, &format!("{argument}[{i}]"), rest, expected, out));
    }
    if let Ok(tuple) = obj.cast::<PyTuple>() {
        check_length(argument, expected, n, tuple.len())?;
        return tuple
            .iter()
            .enumerate()
            .try_for_each(|(i, item)| read(&item, &format!("{argument}[{i}]"), rest, expected, out));
    }
    if obj.hasattr("__array__")? || obj.hasattr("dtype")? {
        if is_masked(obj) {
            return Err(type_error(
                argument,
                &format!("{expected} (a masked array's hidden values would be used: pass .filled())"),
                obj,
            ));
        }
        let numpy = obj.py().import("numpy")?;
        let array = numpy.call_method1("asarray", (obj,))?;
        if !real_kind(&array)? {
            let dtype = array.getattr("dtype")?.str()?.to_string();
            return Err(type_error(
                argument,
                &format!("{expected} of real numbers (int or float dtype, not {dtype})"),
                obj,
            ));
        }
        let got: Vec<usize> = array.getattr("shape")?.extract()?;
        if got != shape {
            return Err(shape_error(argument, expected, &format!("an array of shape {got:?}")));
        }
        // numpy.require copies only what is not already C-contiguous, aligned native float64, so
        // such an array is copied once, by to_vec, not twice (3e7 samples: 0.3 s less).
        let numpy = obj.py().import("numpy")?;
        let flat = numpy.call_method1("require", (array, "float64", ("C", "A")))?.call_method0("ravel")?;
        let flat = flat.cast_into::<PyArray1<f64>>()?;
        out.extend(flat.to_vec()?);
        return Ok(());
    }
    Err(type_error(argument, &format!("a list, tuple or array of {expected}"), obj))
}

fn check_length(argument: &str, expected: &str, n: usize, len: usize) -> PyResult<()> {
    if len == n { Ok(()) } else { Err(shape_error(argument, expected, &format!("{len} entries"))) }
}

/// Exactly `N` numbers from `obj` (a list, a tuple or a 1-D real array), or an error naming
/// `argument` and what it should hold (`expected`, e.g. "2 entries (x1, x2)").
pub fn numbers<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str, expected: &str) -> PyResult<[f64; N]> {
    if let Ok(array) = obj.cast::<PyArray1<f64>>()
        && obj.get_type().is(numpy::PyUntypedArray::type_object(obj.py()))
    {
        // A 1-D float64 ndarray (the usual state in a step loop): read in place, strides honoured.
        // Only an exact ndarray: a subclass (a masked array) goes through real_array's checks.
        if array.len() != N {
            return Err(shape_error(argument, expected, &format!("{} entries", array.len())));
        }
        let mut out = [0.0; N];
        for (i, value) in out.iter_mut().enumerate() {
            *value = array
                .get_owned([i])
                .ok_or_else(|| shape_error(argument, expected, &format!("{i} entries")))?;
        }
        return Ok(out);
    }
    if let Ok(tuple) = obj.cast::<PyTuple>()
        && tuple.len() == N
    {
        let mut out = [0.0; N];
        for (i, item) in tuple.iter().enumerate() {
            out[i] = number(&item, &format!("{argument}[{i}]"))?;
        }
        return Ok(out);
    }
    let values = real_array(obj, argument, &[N], expected)?;
    values.try_into().map_err(|_| shape_error(argument, expected, "another length"))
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

    /// True once a callback has raised.
    pub fn sprung(&self) -> bool {
        self.error.borrow().is_some()
    }

    /// The kept exception, if a callback raised one.
    pub fn take(&self) -> Option<PyErr> {
        self.error.borrow_mut().take()
    }
}

/// A 1-D sequence of real numbers of any length (a list, a tuple or a 1-D real array).
pub fn real_vector(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<Vec<f64>> {
    let n = if let Ok(list) = obj.cast::<PyList>() {
        list.len()
    } else if let Ok(tuple) = obj.cast::<PyTuple>() {
        tuple.len()
    } else if obj.hasattr("__array__")? || obj.hasattr("dtype")? {
        let shape: Vec<usize> = obj.getattr("shape").and_then(|s| s.extract()).unwrap_or_default();
        match shape.as_slice() {
            [n] => *n,
            _ => {
                return Err(shape_error(
                    argument,
                    "one entry per sample (1-D)",
                    &format!("an array of shape {shape:?}"),
                ));
            }
        }
    } else {
        return Err(type_error(argument, "a 1-D list, tuple or array of numbers", obj));
    };
    real_array(obj, argument, &[n], "one entry per sample")
}

/// "N entries (one per channel)", or "1 entry ..." for N = 1.
pub fn per_channel(n: usize) -> String {
    let entries = if n == 1 { "entry" } else { "entries" };
    format!("{n} {entries} (one per channel)")
}

/// The number of entries of the sequence `obj` (a list, a tuple, an array's first axis).
pub fn length(obj: &Bound<'_, PyAny>, argument: &str, expected: &str) -> PyResult<usize> {
    obj.len().map_err(|_| type_error(argument, &format!("a sequence of {expected}"), obj))
}

/// The per-channel items of `argument` = `obj`: `obj` itself `n` times when `is_one` says it is one
/// `what` (shared by every channel), else its `n` items; a DsmcError saying what was expected.
pub fn channel_items<'py>(
    obj: &Bound<'py, PyAny>,
    argument: &str,
    what: &str,
    n: usize,
    is_one: impl Fn(&Bound<'py, PyAny>) -> bool,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if is_one(obj) {
        return Ok(vec![obj.clone(); n]);
    }
    let expected = format!("{}: {what} each", per_channel(n));
    if obj.cast::<pyo3::types::PyString>().is_ok() {
        return Err(type_error(argument, &format!("{what}, or a sequence of {expected}"), obj));
    }
    let got = length(obj, argument, &expected)?;
    if got != n {
        return Err(shape_error(argument, &expected, &format!("{got} entries")));
    }
    obj.try_iter()?.collect()
}

/// N numbers, one per channel.
pub fn vector<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<Vector<N>> {
    Ok(SVector::from(numbers::<N>(obj, argument, &per_channel(N))?))
}

/// The state x = (x1, x2): two rows of N numbers (shape (2, N)), positions first.
pub fn state<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<(Vector<N>, Vector<N>)> {
    let expected = format!("shape (2, {N}): the positions x1, then the velocities x2");
    let v = real_array(obj, argument, &[2, N], &expected)?;
    Ok((SVector::from_fn(|i, _| v[i]), SVector::from_fn(|i, _| v[N + i])))
}

/// An N x N matrix: N rows of N numbers.
pub fn matrix<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<SMatrix<f64, N, N>> {
    let v = real_array(obj, argument, &[N, N], &format!("shape ({N}, {N})"))?;
    Ok(SMatrix::from_fn(|i, j| v[i * N + j]))
}

/// N matrices N x N (shape (N, N, N)), entry k the derivative with respect to channel k's variable.
pub fn matrices<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<[SMatrix<f64, N, N>; N]> {
    let v = real_array(obj, argument, &[N, N, N], &format!("shape ({N}, {N}, {N})"))?;
    Ok(core::array::from_fn(|k| SMatrix::from_fn(|i, j| v[(k * N + i) * N + j])))
}

/// A vector as a 1-D NumPy array.
pub fn array1<'py, const N: usize>(py: Python<'py>, v: &Vector<N>) -> Bound<'py, PyArray1<f64>> {
    v.as_slice().to_vec().into_pyarray(py)
}

/// A matrix as a 2-D NumPy array (row i, column j).
pub fn array2<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// N matrices as a 3-D NumPy array, the first index choosing the matrix.
pub fn array3<'py, const N: usize>(
    py: Python<'py>,
    m: &[SMatrix<f64, N, N>; N],
) -> Bound<'py, PyArray3<f64>> {
    Array3::from_shape_fn((N, N, N), |(k, i, j)| m[k][(i, j)]).into_pyarray(py)
}

/// The state (x1, x2) as a (2, N) NumPy array, positions in row 0.
pub fn state_array<'py, const N: usize>(
    py: Python<'py>,
    x1: &Vector<N>,
    x2: &Vector<N>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((2, N), |(r, i)| if r == 0 { x1[i] } else { x2[i] }).into_pyarray(py)
}
