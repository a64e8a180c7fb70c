//! The dynamic sliding surface s (eq. 4, 16) and the PID sliding manifold sigma (eq. 11).

use crate::Real;
use crate::terminal::TerminalValues;

/// Tracking errors e = x1 - x1d, e' and e'' (eq. 3).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Errors<R> {
    /// e = x1 - x1d.
    pub e: R,
    /// e' = x2 - x1d'.
    pub e1: R,
    /// e'' = x2' - x1d''.
    pub e2: R,
}

/// s = g1 (e - l) + g2 (e' - l'), eq. (4).
#[inline(always)]
pub fn surface<R: Real>(g1: R, g2: R, err: &Errors<R>, l: &TerminalValues<R>) -> R {
    g1 * (err.e - l.l) + g2 * (err.e1 - l.l1)
}

/// s' = g1 (e' - l') + g2 (e'' - l''), eq. (16), with e'' from the acceleration the caller chose.
#[inline(always)]
pub fn surface_rate<R: Real>(g1: R, g2: R, err: &Errors<R>, l: &TerminalValues<R>) -> R {
    g1 * (err.e1 - l.l1) + g2 * (err.e2 - l.l2)
}

/// sigma = kp s + ki int(s) + kd s', eq. (11).
#[inline(always)]
pub fn pid_manifold<R: Real>(kp: R, ki: R, kd: R, s: R, integral_s: R, s_rate: R) -> R {
    kp * s + ki * integral_s + kd * s_rate
}
