//! Plants with N coupled channels: x1' = x2, x2' = f(x, t) + B(x, t) u + d with x1, x2, u in R^N.

use nalgebra::{SMatrix, SVector};

/// The nominal model at one (x, t): f, B and their first partial derivatives.
///
/// The law needs f' = (df/dx1) x2 + (df/dx2) x2' + df/dt and
/// B' = sum_k (dB/dx1_k x2_k + dB/dx2_k x2'_k) + dB/dt; the controller forms them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiModel<R: nalgebra::Scalar, const N: usize> {
    /// f(x, t).
    pub f: SVector<R, N>,
    /// B(x, t), the N x N input matrix.
    pub b: SMatrix<R, N, N>,
    /// Jacobian df/dx1: entry (i, j) is df_i / dx1_j.
    pub df_dx1: SMatrix<R, N, N>,
    /// Jacobian df/dx2.
    pub df_dx2: SMatrix<R, N, N>,
    /// df/dt.
    pub df_dt: SVector<R, N>,
    /// dB/dx1_k for each k.
    pub db_dx1: [SMatrix<R, N, N>; N],
    /// dB/dx2_k for each k.
    pub db_dx2: [SMatrix<R, N, N>; N],
    /// dB/dt.
    pub db_dt: SMatrix<R, N, N>,
}

/// A second-order plant with N channels.
pub trait MultiPlant<R: nalgebra::Scalar, const N: usize> {
    /// The nominal model at state (x1, x2) and time t.
    fn model(&self, t: R, x1: &SVector<R, N>, x2: &SVector<R, N>) -> MultiModel<R, N>;
    /// The true acceleration x2' = f + B u + d, disturbance included (for simulation).
    fn acceleration(&self, t: R, x1: &SVector<R, N>, x2: &SVector<R, N>, u: &SVector<R, N>) -> SVector<R, N>;
}
