//! Reference trajectories x1d(t) with the three derivatives the law needs.

use crate::Real;

/// x1d and its first three derivatives at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceValues<R> {
    /// x1d(t).
    pub r: R,
    /// x1d'(t) = x2d(t).
    pub r1: R,
    /// x1d''(t).
    pub r2: R,
    /// x1d'''(t), needed by the derivative law (13).
    pub r3: R,
}

/// A reference trajectory, three times differentiable.
pub trait Reference<R> {
    /// x1d and its derivatives at t.
    fn at(&self, t: R) -> ReferenceValues<R>;
}

/// x1d = offset + amplitude sin(omega t + phase); the paper's is 0.5 sin(t) (eq. 30).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sine<R> {
    /// Amplitude.
    pub amplitude: R,
    /// Angular frequency, rad/s.
    pub omega: R,
    /// Phase, rad.
    pub phase: R,
    /// Constant offset.
    pub offset: R,
}

impl<R: Real> Sine<R> {
    /// x1d = 0.5 sin(t), eq. (30).
    pub fn paper() -> Self {
        Self { amplitude: crate::real::lit(0.5), omega: R::one(), phase: R::zero(), offset: R::zero() }
    }
}

impl<R: Real> Reference<R> for Sine<R> {
    /// Cost: one sin_cos.
    #[inline]
    fn at(&self, t: R) -> ReferenceValues<R> {
        let (sin, cos) = (self.omega * t + self.phase).sin_cos();
        let a = self.amplitude;
        let w = self.omega;
        ReferenceValues {
            r: self.offset + a * sin,
            r1: a * w * cos,
            r2: -a * w * w * sin,
            r3: -a * w * w * w * cos,
        }
    }
}

/// A constant set point (all derivatives zero).
impl<R: Real> Reference<R> for R {
    #[inline]
    fn at(&self, _t: R) -> ReferenceValues<R> {
        ReferenceValues { r: *self, r1: R::zero(), r2: R::zero(), r3: R::zero() }
    }
}
