//! Conventional sliding mode control: s = c e + e', u = u_eq - b^-1 k sw(s).

use super::{OneStateLaw, check, clamp, equivalent, errors, gain, output};
use crate::real::lit;
use crate::{Discretization, Error, Measurement, Model, Output, Real, ReferenceValues, Switching};

/// Gains of conventional SMC.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcGains<R> {
    /// Slope c > 0 of s = c e + e'.
    pub c: R,
    /// Switching gain k > 0: s' = -k sw(s) + d, so k > |d| keeps s at 0.
    pub k: R,
    /// sgn(s), or sat(s / phi) for the boundary-layer variant.
    pub switching: Switching<R>,
}

impl<R: Real> SmcGains<R> {
    /// For the paper's pendulum: c = g1 / g2 = 5 / 0.6 (the paper's error dynamics on s = 0) and
    /// k = 2 > max |d| ~ 0.3 + 0.2 + 0.1 max|u| for |u| up to 10 N.
    pub fn paper_like(switching: Switching<R>) -> Self {
        Self { c: lit(5.0 / 0.6), k: lit(2.0), switching }
    }

    /// Checks c > 0, k > 0 and phi > 0.
    pub fn validate(&self) -> Result<(), Error> {
        gain(self.c, "c")?;
        gain(self.k, "k")?;
        if let Switching::Saturation { phi } = self.switching {
            gain(phi, "phi")?;
        }
        Ok(())
    }
}

/// Conventional (first-order) sliding mode control: u = b^-1 (x1d'' - f - c e' - k sw(s)).
/// The control itself switches: with sgn, explicitly discretized, it chatters at the sampling rate;
/// [`Discretization::Implicit`] solves the switching term per sample instead (Acary and Brogliato,
/// Systems & Control Letters 59, 2010): on the model s' = -k sw(s), the implicit Euler step
/// s_next = s - dt k v with v in sw(s_next), solved by [`Switching::implicit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Smc<R> {
    gains: SmcGains<R>,
    pub(super) output_limit: Option<R>,
    min_input_gain: R,
    discretization: Discretization,
    held: R,
}

impl<R: Real> Smc<R> {
    /// A controller with validated gains; `output_limit` bounds |u| (> 0 when given).
    pub fn new(gains: SmcGains<R>, output_limit: Option<R>) -> Result<Self, Error> {
        gains.validate()?;
        if let Some(l) = output_limit {
            gain(l, "output_limit")?;
        }
        let min_input_gain = crate::Config::<R>::default_min_input_gain();
        Ok(Self {
            gains,
            output_limit,
            min_input_gain,
            discretization: Discretization::Explicit,
            held: R::zero(),
        })
    }

    /// This controller with the switching term discretized as `discretization` (explicit by
    /// default; the continuous-time law is the same either way). Cost: a copy of the controller
    /// (every [`Discretization`] is valid: nothing to check).
    pub fn with_discretization(self, discretization: Discretization) -> Self {
        Self { discretization, ..self }
    }

    /// How a step evaluates the switching term.
    pub fn discretization(&self) -> Discretization {
        self.discretization
    }

    /// The gains.
    pub fn gains(&self) -> &SmcGains<R> {
        &self.gains
    }

    /// The law at one instant, for a sample of period `dt` (`None`: continuous time). Cost: about
    /// 15 flops, one division (two implicit). Inlined into the step on a host (see the step's note
    /// in `baselines`).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn law(
        &self,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
        dt: Option<R>,
    ) -> Result<Output<R>, Error> {
        check(m, r, model, self.min_input_gain)?;
        let err = errors(m, r);
        let (g, s) = (&self.gains, self.gains.c * err.e + err.e1);
        let switched = match (self.discretization, dt) {
            (Discretization::Implicit, Some(dt)) => g.switching.implicit(s, dt * g.k),
            _ => g.switching.apply(s),
        };
        let raw = equivalent(g.c, &err, r, model) - g.k * switched / model.b;
        let u = clamp(raw, self.output_limit);
        if !u.is_finite() {
            return Err(Error::Overflow("u"));
        }
        Ok(output(u, &err, s, self.gains.k, u != raw, m))
    }
}

impl<R: Real> OneStateLaw<R> for Smc<R> {
    /// No state: v stays 0. Inlined on a host, as `law` is.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn evaluate(
        &self,
        _: R,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
        dt: Option<R>,
    ) -> Result<(Output<R>, R), Error> {
        Ok((self.law(m, r, model, dt)?, R::zero()))
    }

    fn v(&self) -> R {
        R::zero()
    }

    fn held_u(&self) -> R {
        self.held
    }

    fn store(&mut self, _: R, held: R) {
        self.held = held;
    }
}
