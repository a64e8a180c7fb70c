//! The classical fourth-order Runge-Kutta step over fixed-size state arrays.

use crate::Real;
use crate::real::lit;

/// `x + h * k`, elementwise.
#[inline(always)]
fn axpy<R: Real, const N: usize>(x: &[R; N], h: R, k: &[R; N]) -> [R; N] {
    core::array::from_fn(|i| x[i] + h * k[i])
}

/// One RK4 step of x' = rhs(t, x) from (t, x) over h, given k1 = rhs(t, x) already evaluated
/// (the continuous simulation records the outputs of that first stage).
/// Cost: three more `rhs` evaluations and about 10 N flops.
#[inline]
pub fn rk4_from_k1<R: Real, const N: usize, E>(
    t: R,
    x: &[R; N],
    h: R,
    k1: &[R; N],
    mut rhs: impl FnMut(R, &[R; N]) -> Result<[R; N], E>,
) -> Result<[R; N], E> {
    let half = h * lit::<R>(0.5);
    let k2 = rhs(t + half, &axpy(x, half, k1))?;
    let k3 = rhs(t + half, &axpy(x, half, &k2))?;
    let k4 = rhs(t + h, &axpy(x, h, &k3))?;
    let sixth = h / lit::<R>(6.0);
    let two = lit::<R>(2.0);
    Ok(core::array::from_fn(|i| x[i] + sixth * (k1[i] + two * (k2[i] + k3[i]) + k4[i])))
}

/// One RK4 step of x' = rhs(t, x) from (t, x) over h. Cost: four `rhs` evaluations.
#[inline]
pub fn rk4<R: Real, const N: usize, E>(
    t: R,
    x: &[R; N],
    h: R,
    mut rhs: impl FnMut(R, &[R; N]) -> Result<[R; N], E>,
) -> Result<[R; N], E> {
    let k1 = rhs(t, x)?;
    rk4_from_k1(t, x, h, &k1, rhs)
}
