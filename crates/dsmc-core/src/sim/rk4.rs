//! The classical fourth-order Runge-Kutta step over fixed-size states.

use nalgebra::SMatrix;

use crate::Real;
use crate::control_law::Instant;
use crate::real::lit;

/// A state the integrator combines elementwise: `[R; N]` arrays and nalgebra's static matrices.
pub trait OdeState<R>: Copy {
    /// The elementwise combination `f(self[i], other[i])`.
    fn zip_with(&self, other: &Self, f: impl Fn(R, R) -> R) -> Self;
}

impl<R: Real, const N: usize> OdeState<R> for [R; N] {
    #[inline(always)]
    fn zip_with(&self, other: &Self, f: impl Fn(R, R) -> R) -> Self {
        core::array::from_fn(|i| f(self[i], other[i]))
    }
}

impl<R: Real, const M: usize, const N: usize> OdeState<R> for SMatrix<R, M, N> {
    #[inline(always)]
    fn zip_with(&self, other: &Self, f: impl Fn(R, R) -> R) -> Self {
        self.zip_map(other, f)
    }
}

/// One RK4 step of x' = rhs(t, x) from (t, x) over h, given k1 = rhs(t, x) already evaluated
/// (the continuous simulation records the outputs of that first stage).
/// Cost: three more `rhs` evaluations and about 10 flops per state element.
#[inline(always)]
pub fn rk4_from_k1<R: Real, X: OdeState<R>, E>(
    t: R,
    x: &X,
    h: R,
    k1: &X,
    mut rhs: impl FnMut(R, &X) -> Result<X, E>,
) -> Result<X, E> {
    let half = h * lit::<R>(0.5);
    let k2 = rhs(t + half, &x.zip_with(k1, |x, k| x + half * k))?;
    let k3 = rhs(t + half, &x.zip_with(&k2, |x, k| x + half * k))?;
    let k4 = rhs(t + h, &x.zip_with(&k3, |x, k| x + h * k))?;
    let (sixth, two) = (h / lit::<R>(6.0), lit::<R>(2.0));
    let slope = k1.zip_with(&k2.zip_with(&k3, |a, b| a + b), |a, b| a + two * b).zip_with(&k4, |a, b| a + b);
    Ok(x.zip_with(&slope, |x, s| x + sixth * s))
}

/// One RK4 step of x' = rhs(t, x) from (t, x) over h. Cost: four `rhs` evaluations.
#[inline(always)]
pub fn rk4<R: Real, X: OdeState<R>, E>(
    t: R,
    x: &X,
    h: R,
    mut rhs: impl FnMut(R, &X) -> Result<X, E>,
) -> Result<X, E> {
    let k1 = rhs(t, x)?;
    rk4_from_k1(t, x, h, &k1, rhs)
}

/// One step of x' = rhs(at, x) from elapsed time `a` to `b` by RK4, split at every breakpoint of
/// the law in between (`breakpoint(after)`: the first one after `after`, or `None`), given
/// k1 = rhs at `a`. Each segment is one RK4 step whose stages are told the segment's start, so a
/// law with a jump in time (l''' at T) is integrated at RK4's order across it.
/// Cost: three `rhs` evaluations, and four more per breakpoint inside (a, b).
#[inline]
pub fn rk4_segmented<R: Real, X: OdeState<R>, E>(
    a: R,
    b: R,
    x: &X,
    k1: &X,
    breakpoint: impl Fn(R) -> Option<R>,
    mut rhs: impl FnMut(Instant<R>, &X) -> Result<X, E>,
) -> Result<X, E> {
    let (mut start, mut x, mut k1) = (a, *x, *k1);
    loop {
        let end = match breakpoint(start) {
            Some(brk) if brk < b => brk,
            _ => b,
        };
        x = rk4_from_k1(start, &x, end - start, &k1, |elapsed, x| {
            rhs(Instant { elapsed, segment_start: start }, x)
        })?;
        if end >= b {
            return Ok(x);
        }
        start = end;
        k1 = rhs(Instant { elapsed: start, segment_start: start }, &x)?;
    }
}
