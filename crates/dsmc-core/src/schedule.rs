//! Gain scheduling: gains at breakpoints of a scheduling variable (a speed, a load, a position),
//! interpolated linearly, applied with [`crate::Controller::set_gains`].

use crate::error::{Error, finite};
use crate::{Gains, Real};

/// Gains at breakpoints p_0 < p_1 < ... of a scheduling variable p, borrowed (no allocation):
/// between two breakpoints each gain is interpolated linearly, outside them held at the nearest.
///
/// Applied by [`crate::Controller::set_gains`] every sample, the interpolation is continuous in p,
/// so a slowly moving operating point moves the gains, s and sigma continuously; u, the integral
/// of u', never jumps (|u(t + dt) - u(t)| = |u'| dt whatever the gains do). The terminal-function
/// refit of [`crate::Controller::set_config`] is not used: refitting every sample would restart
/// l(t) and int(s) at every change of p and throw the integral action away.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule<'a, R> {
    breakpoints: &'a [R],
    gains: &'a [Gains<R>],
}

impl<'a, R: Real> Schedule<'a, R> {
    /// A schedule of `gains[i]` at `breakpoints[i]`. Errors: no breakpoint, lengths that differ
    /// ([`Error::LengthMismatch`]), a breakpoint not finite or not strictly after the one before,
    /// or invalid gains (each set as [`Gains::validate`]; their interpolations are then valid too,
    /// every bound being an interval). Cost: one [`Gains::validate`] per breakpoint.
    pub fn new(breakpoints: &'a [R], gains: &'a [Gains<R>]) -> Result<Self, Error> {
        if breakpoints.is_empty() {
            return Err(Error::NotPositive("the number of breakpoints"));
        }
        if breakpoints.len() != gains.len() {
            return Err(Error::LengthMismatch);
        }
        let mut before: Option<R> = None;
        for &p in breakpoints {
            finite(p, "breakpoint")?;
            if before.is_some_and(|b| p <= b) {
                return Err(Error::OutOfRange { name: "breakpoints", range: "strictly increasing values" });
            }
            before = Some(p);
        }
        gains.iter().try_for_each(Gains::validate)?;
        Ok(Self { breakpoints, gains })
    }

    /// The gains at `p`: interpolated linearly between the neighbouring breakpoints, the first's
    /// below them, the last's above. Errors: `p` not finite. Cost: a binary search over the
    /// breakpoints and 24 flops.
    pub fn gains_at(&self, p: R) -> Result<Gains<R>, Error> {
        finite(p, "scheduling variable")?;
        let (points, gains) = (self.breakpoints, self.gains);
        // The neighbours of p: the last breakpoint at or below it and the first above it.
        let above = points.partition_point(|&b| b <= p);
        let at = |i: usize| points.get(i).zip(gains.get(i));
        let ((p0, low), (p1, high)) = match (above.checked_sub(1).and_then(at), at(above)) {
            (Some(low), Some(high)) => (low, high),
            (Some((_, end)), None) | (None, Some((_, end))) => return Ok(*end),
            (None, None) => return Err(Error::NotPositive("the number of breakpoints")),
        };
        let w = (p - *p0) / (*p1 - *p0);
        // Clamped to [a, b]: a + w (b - a) can round past either end (w rounds to 1 just below p1),
        // which would give gains outside the range both neighbours were validated in.
        let mix = |a: R, b: R| (a + w * (b - a)).clamp(a.min(b), a.max(b));
        Ok(Gains {
            kp: mix(low.kp, high.kp),
            ki: mix(low.ki, high.ki),
            kd: mix(low.kd, high.kd),
            g1: mix(low.g1, high.g1),
            g2: mix(low.g2, high.g2),
            gamma: mix(low.gamma, high.gamma),
            kappa: mix(low.kappa, high.kappa),
            eta: mix(low.eta, high.eta),
        })
    }

    /// The breakpoints.
    pub fn breakpoints(&self) -> &'a [R] {
        self.breakpoints
    }

    /// The gains at the breakpoints.
    pub fn gains(&self) -> &'a [Gains<R>] {
        self.gains
    }
}
