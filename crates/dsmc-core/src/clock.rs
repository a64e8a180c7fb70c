//! The controller's own time base: the time elapsed since its terminal function was fitted, summed
//! from the dt of each step, so that the caller's absolute time never enters the law. A tick counter
//! that wraps, or an f32 seconds counter that has lost its resolution after days of uptime, cannot
//! disturb it.

use crate::Real;

/// Elapsed time tau since the last fit of the terminal function, saturated at its terminal time T.
///
/// The sum of the steps' dt is compensated (Kahan), so that in f32 tau stays within a few ulp of the
/// exact sum over the whole of [0, T] (1,000 steps of 1 ms: within 2.4e-7 s of 1 s, where a plain
/// sum strays by up to 6e-5 s). At T it stops: l and its derivatives are zero from there on, so tau
/// never grows past T however long the controller runs, and nothing is lost to rounding later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock<R> {
    tau: R,
    /// The low-order part of the sum that `tau` could not hold.
    carry: R,
}

impl<R: Real> Clock<R> {
    /// tau = 0.
    pub fn zero() -> Self {
        Self { tau: R::zero(), carry: R::zero() }
    }

    /// The clock at tau with compensation `carry` (from [`Clock::parts`]: a saved clock restored).
    /// Errors: a non-finite or negative tau, or a carry that is not finite or exceeds tau in
    /// magnitude (a real one is a rounding error of tau; a larger one could turn tau negative).
    pub fn from_parts(tau: R, carry: R) -> Result<Self, crate::Error> {
        crate::error::non_negative(tau, "tau")?;
        crate::error::finite(carry, "clock carry")?;
        if carry.abs() > tau {
            return Err(crate::Error::OutOfRange { name: "clock carry", range: "[-tau, tau]" });
        }
        Ok(Self { tau, carry })
    }

    /// tau and the low-order part of its sum, to save the clock.
    pub fn parts(&self) -> (R, R) {
        (self.tau, self.carry)
    }

    /// The elapsed time since the fit, at most T.
    #[inline(always)]
    pub fn tau(&self) -> R {
        self.tau
    }

    /// tau advanced by `dt` (> 0, checked by the caller), held at `terminal_time` once it gets there.
    /// Cost: four flops and a comparison.
    #[inline(always)]
    pub fn advanced(self, dt: R, terminal_time: R) -> Self {
        if self.tau >= terminal_time {
            return self;
        }
        let y = dt - self.carry;
        let sum = self.tau + y;
        let carry = (sum - self.tau) - y;
        if sum >= terminal_time {
            Self { tau: terminal_time, carry: R::zero() }
        } else {
            Self { tau: sum, carry }
        }
    }
}
