//! Conversions of N-channel values at the boundary: vectors, the state (x1, x2), matrices and stacks
//! of matrices from nested sequences or NumPy arrays, and back to NumPy arrays.

use dsmc_core::nalgebra::{SMatrix, SVector};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

use crate::convert::numbers;
use crate::errors::{shape_error, shape_error_nd, type_error};

/// "N entries (one per channel)", or "1 entry ..." for N = 1.
pub fn per_channel(n: usize) -> String {
    let entries = if n == 1 { "entry" } else { "entries" };
    format!("{n} {entries} (one per channel)")
}

/// The number of entries of the sequence `obj` (a list, a tuple, a NumPy array's first axis).
pub fn length(obj: &Bound<'_, PyAny>, argument: &str, expected: &str) -> PyResult<usize> {
    obj.len().map_err(|_| type_error(argument, &format!("a sequence of {expected}"), obj))
}

/// The `K` items of the sequence `obj`, each converted by `item(index, value)`, or an error naming
/// `argument`. A NumPy array must have `ndim` dimensions.
fn items<const K: usize, T>(
    obj: &Bound<'_, PyAny>,
    argument: &str,
    expected: &str,
    ndim: usize,
    mut item: impl FnMut(usize, &Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<[T; K]> {
    if let Ok(shape) = obj.getattr("shape")
        && let Ok(shape) = shape.extract::<Vec<usize>>()
    {
        if shape.len() != ndim {
            return Err(shape_error_nd_dims(argument, ndim, expected, &shape));
        }
        if shape[0] != K {
            return Err(shape_error(argument, expected, shape[0]));
        }
    }
    let iter = obj.try_iter().map_err(|_| type_error(argument, &format!("a sequence of {expected}"), obj))?;
    let mut out = Vec::with_capacity(K);
    for (index, value) in iter.enumerate() {
        let value = value?;
        if index < K {
            out.push(item(index, &value)?);
        } else {
            return Err(shape_error(
                argument,
                expected,
                length(obj, argument, expected).unwrap_or(index + 1),
            ));
        }
    }
    let count = out.len();
    out.try_into().map_err(|_| shape_error(argument, expected, count))
}

/// As [`shape_error_nd`], for arrays that must have `ndim` dimensions.
fn shape_error_nd_dims(argument: &str, ndim: usize, expected: &str, shape: &[usize]) -> PyErr {
    if ndim == 1 {
        shape_error_nd(argument, expected, shape)
    } else {
        pyo3::exceptions::PyValueError::new_err(format!(
            "{argument} must be {ndim}-D with {expected}, got an array of shape {shape:?}"
        ))
    }
}

/// N numbers, one per channel.
pub fn vector<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<SVector<f64, N>> {
    Ok(SVector::from(numbers::<N>(obj, argument, &per_channel(N))?))
}

/// The state x = (x1, x2): two rows of N numbers (shape (2, N)), positions first.
pub fn state<const N: usize>(
    obj: &Bound<'_, PyAny>,
    argument: &str,
) -> PyResult<(SVector<f64, N>, SVector<f64, N>)> {
    let expected = format!("2 rows (x1, x2) of {}", per_channel(N));
    let [x1, x2] = items::<2, _>(obj, argument, &expected, 2, |i, row| {
        let name = if i == 0 { "x1" } else { "x2" };
        vector::<N>(row, &format!("{argument}[{i}] ({name})"))
    })?;
    Ok((x1, x2))
}

/// An N x N matrix: N rows of N numbers.
pub fn matrix<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<SMatrix<f64, N, N>> {
    let expected = format!("{N} rows of {N} entries");
    let rows = items::<N, _>(obj, argument, &expected, 2, |i, row| {
        numbers::<N>(row, &format!("{argument}[{i}]"), &format!("{N} entries"))
    })?;
    Ok(SMatrix::from_fn(|i, j| rows[i][j]))
}

/// N matrices N x N (shape (N, N, N)), entry k the derivative with respect to channel k's variable.
pub fn matrices<const N: usize>(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<[SMatrix<f64, N, N>; N]> {
    let expected = format!("{N} matrices of {N} x {N} entries");
    items::<N, _>(obj, argument, &expected, 3, |k, m| matrix::<N>(m, &format!("{argument}[{k}]")))
}

/// A vector as a 1-D NumPy array.
pub fn array1<'py, const N: usize>(py: Python<'py>, v: &SVector<f64, N>) -> Bound<'py, PyArray1<f64>> {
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
    x1: &SVector<f64, N>,
    x2: &SVector<f64, N>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((2, N), |(r, i)| if r == 0 { x1[i] } else { x2[i] }).into_pyarray(py)
}
