//! The nominal N-channel model at one (x, t): f, B and their partial derivatives.

use dsmc_core::MultiModel;
use dsmc_core::nalgebra::{SMatrix, SVector};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::convert::{array1, array2, array3, length, matrices, matrix, vector};
use super::{any_of_n, each, for_channels, same};
use crate::errors::{channels_error, unsupported_channels};

any_of_n!(
    /// A [`MultiModel`] of any supported N.
    AnyModel(MultiModel)
);

impl AnyModel {
    /// The number of channels.
    pub fn channels(&self) -> usize {
        each!(self, AnyModel, m => m.f.len())
    }

    /// The model as N channels, or an error naming `argument` when it has another number.
    pub fn get<const N: usize>(&self, argument: &str) -> PyResult<MultiModel<f64, N>> {
        each!(self, AnyModel, m => same(m)).ok_or_else(|| channels_error(argument, N, self.channels()))
    }
}

/// The nominal model at one (x, t) of a plant with N channels, x1' = x2, x2' = f + B u + d
/// (x1, x2, u in R^N): f, B and their first partial derivatives.
///
/// MultiModel(*, f, b, df_dx1=None, df_dx2=None, df_dt=None, db_dx1=None, db_dx2=None,
/// db_dt=None). N = len(f) (1, 2 or 3); b, df_dx1 and df_dx2 are N x N (row i: channel i),
/// df_dt has N entries, db_dx1 and db_dx2 are N x N x N (db_dx1[k] = dB/dx1_k), db_dt is
/// N x N; an omitted partial is zero. Lists or NumPy arrays. The law forms
/// f' = (df/dx1) x2 + (df/dx2) x2' + df/dt and B' = sum_k (dB/dx1_k x2_k + dB/dx2_k x2'_k) + dB/dt.
/// Values are checked (finite, B invertible) when a controller uses them.
#[pyclass(name = "MultiModel", module = "dsmc", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMultiModel {
    pub inner: AnyModel,
}

/// `obj` converted by `parse`, or zero when omitted.
fn or_zero<T>(
    obj: Option<&Bound<'_, PyAny>>,
    zero: T,
    parse: impl FnOnce(&Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<T> {
    obj.map_or(Ok(zero), parse)
}

#[allow(clippy::too_many_arguments)]
fn build<const N: usize>(
    f: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
    df_dx1: Option<&Bound<'_, PyAny>>,
    df_dx2: Option<&Bound<'_, PyAny>>,
    df_dt: Option<&Bound<'_, PyAny>>,
    db_dx1: Option<&Bound<'_, PyAny>>,
    db_dx2: Option<&Bound<'_, PyAny>>,
    db_dt: Option<&Bound<'_, PyAny>>,
) -> PyResult<MultiModel<f64, N>> {
    let zero = SMatrix::<f64, N, N>::zeros();
    Ok(MultiModel {
        f: vector::<N>(f, "f")?,
        b: matrix::<N>(b, "b")?,
        df_dx1: or_zero(df_dx1, zero, |m| matrix::<N>(m, "df_dx1"))?,
        df_dx2: or_zero(df_dx2, zero, |m| matrix::<N>(m, "df_dx2"))?,
        df_dt: or_zero(df_dt, SVector::zeros(), |v| vector::<N>(v, "df_dt"))?,
        db_dx1: or_zero(db_dx1, [zero; N], |m| matrices::<N>(m, "db_dx1"))?,
        db_dx2: or_zero(db_dx2, [zero; N], |m| matrices::<N>(m, "db_dx2"))?,
        db_dt: or_zero(db_dt, zero, |m| matrix::<N>(m, "db_dt"))?,
    })
}

crate::pickle::pickle_by_keywords!(PyMultiModel, [f, b, df_dx1, df_dx2, df_dt, db_dx1, db_dx2, db_dt]);

#[pymethods]
impl PyMultiModel {
    /// Pickling (and copy.copy, copy.deepcopy): the constructor's keywords, checked on restore
    /// by the constructor.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

    #[new]
    #[pyo3(signature = (*, f, b, df_dx1=None, df_dx2=None, df_dt=None, db_dx1=None, db_dx2=None, db_dt=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        f: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
        df_dx1: Option<&Bound<'_, PyAny>>,
        df_dx2: Option<&Bound<'_, PyAny>>,
        df_dt: Option<&Bound<'_, PyAny>>,
        db_dx1: Option<&Bound<'_, PyAny>>,
        db_dx2: Option<&Bound<'_, PyAny>>,
        db_dt: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let n = length(f, "f", "numbers, one per channel")?;
        let inner = for_channels!(n, N => AnyModel::from(build::<N>(f, b, df_dx1, df_dx2, df_dt, db_dx1, db_dx2, db_dt)?),
            else return Err(unsupported_channels("f", n)));
        Ok(Self { inner })
    }

    /// The number of channels N.
    #[getter]
    fn channels(&self) -> usize {
        self.inner.channels()
    }

    /// f(x, t), shape (N,).
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyModel, m => array1(py, &m.f))
    }

    /// B(x, t), the input matrix, shape (N, N); the law solves with kd g2 B.
    #[getter]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        each!(&self.inner, AnyModel, m => array2(py, &m.b))
    }

    /// The Jacobian df/dx1, shape (N, N): entry (i, j) is df_i/dx1_j.
    #[getter]
    fn df_dx1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        each!(&self.inner, AnyModel, m => array2(py, &m.df_dx1))
    }

    /// The Jacobian df/dx2, shape (N, N).
    #[getter]
    fn df_dx2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        each!(&self.inner, AnyModel, m => array2(py, &m.df_dx2))
    }

    /// df/dt, shape (N,).
    #[getter]
    fn df_dt<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyModel, m => array1(py, &m.df_dt))
    }

    /// dB/dx1_k for each k, shape (N, N, N): db_dx1[k] is dB/dx1_k.
    #[getter]
    fn db_dx1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        each!(&self.inner, AnyModel, m => array3(py, &m.db_dx1))
    }

    /// dB/dx2_k for each k, shape (N, N, N).
    #[getter]
    fn db_dx2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        each!(&self.inner, AnyModel, m => array3(py, &m.db_dx2))
    }

    /// dB/dt, shape (N, N).
    #[getter]
    fn db_dt<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        each!(&self.inner, AnyModel, m => array2(py, &m.db_dt))
    }

    /// The nominal acceleration f + B u (d = 0) for the inputs u (N numbers).
    fn nominal_acceleration<'py>(
        &self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        each!(&self.inner, AnyModel, m => Ok(array1(py, &nominal(m, u)?)))
    }

    fn __repr__(&self) -> String {
        let n = self.inner.channels();
        let f = each!(&self.inner, AnyModel, m => format!("{:?}", m.f.as_slice()));
        format!("MultiModel({n} channels, f={f})")
    }
}

/// f + B u.
fn nominal<const N: usize>(m: &MultiModel<f64, N>, u: &Bound<'_, PyAny>) -> PyResult<SVector<f64, N>> {
    let u = vector::<N>(u, "u")?;
    Ok(m.f + m.b * u)
}
