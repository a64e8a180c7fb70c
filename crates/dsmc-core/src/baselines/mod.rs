//! Controllers a user would otherwise pick, on the same plant trait and simulation paths as the
//! paper's (issue 5): conventional sliding mode (with sgn or a boundary layer), super-twisting, and a
//! PID with output limits and anti-windup. Each has a default tuning for the paper's pendulum.

mod pid;
mod smc;
mod super_twisting;

pub use pid::{Pid, PidGains};
pub use smc::{Smc, SmcGains};
pub use super_twisting::{SuperTwisting, SuperTwistingGains, implicit_super_twisting};

/// A law whose u is a function of at most one integrated state v and the measurement, evaluated
/// together with v': the shape of every baseline here. [`one_state_control_law!`] turns it into a
/// [`ControlLaw`] (explicit Euler on v per sample, RK4 in continuous mode).
trait OneStateLaw<R: Real>: Clone {
    /// The outputs (u among them) and v' at state `v`, for a sample of period `dt` (`None`: in
    /// continuous time), which an implicit discretization solves for.
    fn evaluate(
        &self,
        v: R,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: Option<R>,
    ) -> Result<(Output<R>, R), Error>;
    /// The state v now.
    fn v(&self) -> R;
    /// The u held since the last step.
    fn held_u(&self) -> R;
    /// Stores v and the u to hold.
    fn store(&mut self, v: R, held: R);
}

/// `impl ControlLaw for $law<R>` from its [`OneStateLaw`] (a blanket impl would overlap the others).
macro_rules! one_state_control_law {
    ($law:ident) => {
        impl<R: Real> $law<R> {
            /// The integrated state v (0 for a law without one) and the control held, to save the
            /// controller and restore it with [`Self::with_parts`].
            pub fn parts(&self) -> (R, R) {
                (self.v(), self.held_u())
            }

            /// This controller with state `v` and held control `held`, as [`Self::parts`] saved
            /// them. Errors: a non-finite value, `held` past the output limit, or a nonzero v for a
            /// law without a state. Cost: a few comparisons.
            pub fn with_parts(mut self, v: R, held: R) -> Result<Self, Error> {
                finite(v, "v")?;
                finite(held, "held control")?;
                if self.output_limit.is_some_and(|limit| held.abs() > limit) {
                    return Err(Error::InitialOutputOutsideLimit);
                }
                self.store(v, held);
                if self.v() != v {
                    return Err(Error::OutOfRange { name: "v", range: "0 for a law without a state" });
                }
                Ok(self)
            }
        }

        impl<R: Real> ControlLaw<R> for $law<R> {
            fn held(&self) -> R {
                self.held_u()
            }

            /// Inlined into the simulator's sampled loop on a host, as the paper's controller's
            /// step is ([`crate::Controller`]'s `step_actuated`): called, it handed the 20-field
            /// `Output` back through memory. Bare metal keeps the compiler's choice.
            #[cfg_attr(not(target_os = "none"), inline(always))]
            fn step(
                &mut self,
                m: &Measurement<R>,
                r: &ReferenceValues<R>,
                model: &Model<R>,
                dt: R,
            ) -> Result<Output<R>, Error> {
                positive(dt, "dt")?;
                let (out, v_dot) = self.evaluate(self.v(), m, r, model, Some(dt))?;
                check_overflow(&out)?;
                let v = self.v() + dt * v_dot;
                if !v.is_finite() {
                    return Err(Error::Overflow("controller state"));
                }
                self.store(v, out.u);
                Ok(out)
            }

            fn begin(
                &mut self,
                _: &Measurement<R>,
                _: &ReferenceValues<R>,
                _: &Model<R>,
            ) -> Result<(), Error> {
                Ok(())
            }

            fn states(&self) -> States<R> {
                [self.v(), R::zero(), R::zero()]
            }

            fn control(
                &self,
                s: &States<R>,
                m: &Measurement<R>,
                r: &ReferenceValues<R>,
                model: &Model<R>,
            ) -> Result<R, Error> {
                self.evaluate(s[0], m, r, model, None).map(|(out, _)| out.u)
            }

            fn rates(
                &self,
                s: &States<R>,
                _: Instant<R>,
                m: &Measurement<R>,
                r: &ReferenceValues<R>,
                model: &Model<R>,
            ) -> Result<(Output<R>, States<R>), Error> {
                let (out, v_dot) = self.evaluate(s[0], m, r, model, None)?;
                check_overflow(&out)?;
                Ok((out, [v_dot, R::zero(), R::zero()]))
            }

            fn finish(&mut self, s: States<R>, _elapsed: R) {
                self.store(s[0], self.held_u());
            }
        }
    };
}

one_state_control_law!(Smc);
one_state_control_law!(SuperTwisting);
one_state_control_law!(Pid);

use crate::control_law::{ControlLaw, Instant, States};
use crate::error::{Error, finite, positive};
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
    finite(m.x1, "x1")?;
    finite(m.x2, "x2")?;
    if let Some(a) = m.acceleration {
        finite(a, "acceleration")?;
    }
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
    let idle = Output::idle(u, err.e, err.e1, m.acceleration.unwrap_or(R::zero()));
    Output { s, sigma: s, chi_hat: gain, saturated, ..idle }
}

/// Rejects an [`output`] that overflowed from finite inputs, as [`crate::law::check_output`] does
/// (the same error), from the only fields of it that can: e, e' and s (= sigma). u is checked where
/// it is formed, the acceleration is the checked measurement's, the rest are zeros and a gain.
/// Cost: three finite checks, where the full check's 16 were most of them on constant zeros.
fn check_overflow<R: Real>(out: &Output<R>) -> Result<(), Error> {
    if all_finite([out.e, out.e_dot, out.s]) { Ok(()) } else { Err(Error::Overflow("the law's outputs")) }
}

/// Checks a baseline's gain: finite, > 0 and within the range every setting has (see
/// [`crate::Config::validate`]).
fn gain<R: Real>(x: R, name: &'static str) -> Result<(), Error> {
    crate::config::check_gain(crate::real::to_checked_f64(x), name)
}
