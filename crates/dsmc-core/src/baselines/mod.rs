//! Controllers a user would otherwise pick, on the same plant trait and simulation paths as the
//! paper's (issue 5): conventional sliding mode (with sgn or a boundary layer), super-twisting, and a
//! PID with output limits and anti-windup. Each has a default tuning for the paper's pendulum.

mod pid;
mod smc;
mod super_twisting;

pub use pid::{Pid, PidGains};
pub use smc::{Smc, SmcGains};
pub use super_twisting::{SuperTwisting, SuperTwistingGains};

use crate::error::{Error, finite};
use crate::manifold::Errors;
use crate::real::all_finite;
use crate::{Measurement, Model, Output, Real, ReferenceValues};

/// e = x1 - x1d and e' = x2 - x1d' (e'' from the acceleration when one is measured, else 0).
fn errors<R: Real>(m: &Measurement<R>, r: &ReferenceValues<R>) -> Errors<R> {
    Errors { e: m.x1 - r.r, e1: m.x2 - r.r1, e2: m.acceleration.map_or(R::zero(), |a| a - r.r2) }
}

/// Rejects non-finite inputs and a singular input gain, as the paper's controller does.
fn check<R: Real>(
    m: &Measurement<R>,
    r: &ReferenceValues<R>,
    model: &Model<R>,
    min_input_gain: R,
) -> Result<(), Error> {
    finite(m.t, "t")?;
    finite(m.x1, "x1")?;
    finite(m.x2, "x2")?;
    if !all_finite([r.r, r.r1, r.r2, r.r3]) {
        return Err(Error::NonFinite("reference"));
    }
    if !all_finite([model.f, model.b]) {
        return Err(Error::NonFinite("model (f or b)"));
    }
    if model.b.abs() < min_input_gain {
        return Err(Error::SingularInputGain);
    }
    Ok(())
}

/// u clamped to |u| <= limit.
fn clamp<R: Real>(u: R, limit: Option<R>) -> R {
    limit.map_or(u, |l| u.clamp(-l, l))
}

/// The feedback-linearising part b^-1 (x1d'' - f - c e') that makes s' = w + d for s = c e + e'.
fn equivalent<R: Real>(c: R, err: &Errors<R>, r: &ReferenceValues<R>, model: &Model<R>) -> R {
    (r.r2 - model.f - c * err.e1) / model.b
}

/// An [`Output`] for a baseline: its sliding variable in `s` and `sigma`, its gain in `chi_hat`.
fn output<R: Real>(u: R, err: &Errors<R>, s: R, gain: R, saturated: bool, m: &Measurement<R>) -> Output<R> {
    let zero = R::zero();
    Output {
        u,
        u_dot: zero,
        u_dot_equivalent: zero,
        u_dot_reaching: zero,
        u_dot_switching: zero,
        e: err.e,
        e_dot: err.e1,
        acceleration: m.acceleration.unwrap_or(zero),
        terminal: crate::TerminalValues { l: zero, l1: zero, l2: zero, l3: zero },
        s,
        s_dot: zero,
        sigma: s,
        chi_hat: gain,
        chi_hat_dot: zero,
        saturated,
    }
}

/// Checks a value that must be finite and positive, for the baselines' gains.
fn gain<R: Real>(x: R, name: &'static str) -> Result<(), Error> {
    crate::error::positive(x, name).map(|_| ())
}
