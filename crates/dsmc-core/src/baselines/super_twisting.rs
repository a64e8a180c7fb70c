//! The super-twisting algorithm (Levant's second-order sliding mode) on s = c e + e'.

use super::{OneStateLaw, check, clamp, equivalent, errors, gain, output};
use crate::real::{lit, sgn, signed_power};
use crate::{Error, Measurement, Model, Output, Real, ReferenceValues};

/// Gains of the super-twisting algorithm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuperTwistingGains<R> {
    /// Slope c > 0 of s = c e + e'.
    pub c: R,
    /// lambda > 0 of the term -lambda |s|^(1/2) sgn(s).
    pub lambda: R,
    /// alpha > 0 of v' = -alpha sgn(s); needs alpha > L with |d'| <= L.
    pub alpha: R,
}

impl<R: Real> SuperTwistingGains<R> {
    /// For the paper's pendulum: c = g1 / g2 as the paper's surface; with |d'| <= L ~ 3 (0.3 |x2| +
    /// 0.2 pi + 0.15 |u| + 0.1 |u'| along the paper's run) Levant's rule gives lambda = 1.5 sqrt(L) = 2.6
    /// and alpha = 1.1 L = 3.3.
    pub fn paper_like() -> Self {
        Self { c: lit(5.0 / 0.6), lambda: lit(2.6), alpha: lit(3.3) }
    }

    /// Checks c, lambda, alpha > 0.
    pub fn validate(&self) -> Result<(), Error> {
        gain(self.c, "c")?;
        gain(self.lambda, "lambda")?;
        gain(self.alpha, "alpha")
    }
}

/// Super-twisting control: u = b^-1 (x1d'' - f - c e' - lambda |s|^(1/2) sgn(s) + v), v' = -alpha sgn(s).
/// u is continuous; the discontinuity sits in v'. With an output limit, v stops while it would push u
/// further past the limit (anti-windup).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuperTwisting<R> {
    gains: SuperTwistingGains<R>,
    pub(super) output_limit: Option<R>,
    min_input_gain: R,
    v: R,
    held: R,
}

impl<R: Real> SuperTwisting<R> {
    /// A controller with validated gains, v(0) = 0; `output_limit` bounds |u| (> 0 when given).
    pub fn new(gains: SuperTwistingGains<R>, output_limit: Option<R>) -> Result<Self, Error> {
        gains.validate()?;
        if let Some(l) = output_limit {
            gain(l, "output_limit")?;
        }
        let min_input_gain = crate::Config::<R>::default_min_input_gain();
        Ok(Self { gains, output_limit, min_input_gain, v: R::zero(), held: R::zero() })
    }

    /// The gains.
    pub fn gains(&self) -> &SuperTwistingGains<R> {
        &self.gains
    }

    /// The integral term v.
    pub fn v(&self) -> R {
        self.v
    }

    /// The law at v and one instant, with v'. Cost: about 20 flops, one sqrt, one division.
    fn law(
        &self,
        v: R,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Output<R>, R), Error> {
        check(m, r, model, self.min_input_gain)?;
        let g = &self.gains;
        let err = errors(m, r);
        let s = g.c * err.e + err.e1;
        let w = -g.lambda * signed_power(s, lit(0.5)) + v;
        let raw = equivalent(g.c, &err, r, model) + w / model.b;
        let u = clamp(raw, self.output_limit);
        if !u.is_finite() {
            return Err(Error::Overflow("u"));
        }
        // Anti-windup: v stops while u is clamped and v' would push u further past the limit.
        let v_dot = -g.alpha * sgn(s);
        let push = v_dot / model.b;
        let winds_up = (raw > u && push > R::zero()) || (raw < u && push < R::zero());
        Ok((output(u, &err, s, g.alpha, u != raw, m), if winds_up { R::zero() } else { v_dot }))
    }
}

impl<R: Real> OneStateLaw<R> for SuperTwisting<R> {
    fn evaluate(
        &self,
        v: R,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Output<R>, R), Error> {
        self.law(v, m, r, model)
    }

    fn v(&self) -> R {
        self.v
    }

    fn held_u(&self) -> R {
        self.held
    }

    fn store(&mut self, v: R, held: R) {
        (self.v, self.held) = (v, held);
    }
}
