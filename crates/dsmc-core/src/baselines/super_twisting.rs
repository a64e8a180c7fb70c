//! The super-twisting algorithm (Levant's second-order sliding mode) on s = c e + e'.

use super::{OneStateLaw, check, clamp, equivalent, errors, gain, output};
use crate::real::{lit, sgn, signed_power};
use crate::{Discretization, Error, Measurement, Model, Output, Real, ReferenceValues};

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
///
/// [`Discretization::Implicit`] is the implicit super-twisting of Brogliato, Polyakov and Efimov
/// ("The implicit discretization of the super-twisting sliding-mode control algorithm", IEEE TAC
/// 65(8), 2020): on the model s' = w, the next s and v solve
/// s_next = s + dt (v_next - lambda |s_next|^(1/2) sgn(s_next)), v_next = v - dt alpha xi with
/// xi in Sgn(s_next), in closed form by [`implicit_super_twisting`]; the control applies the w
/// that reaches s_next, so s lands on 0 within a sample near the sliding set instead of chattering.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuperTwisting<R> {
    gains: SuperTwistingGains<R>,
    pub(super) output_limit: Option<R>,
    min_input_gain: R,
    discretization: Discretization,
    v: R,
    held: R,
}

/// The implicit super-twisting step (Brogliato, Polyakov and Efimov 2020) from s and v over `dt`:
/// (s_next, xi) with z = s_next solving z + dt lambda |z|^(1/2) sgn(z) + dt^2 alpha xi = q,
/// q = s + dt v, xi in Sgn(z) ([-1, 1] at z = 0). Where |q| <= dt^2 alpha: z = 0,
/// xi = q / (dt^2 alpha); else xi = sgn(q) and |z|^(1/2) is the positive root of
/// r^2 + dt lambda r - (|q| - dt^2 alpha) = 0. Cost: about 12 flops, one sqrt, one division.
pub fn implicit_super_twisting<R: Real>(s: R, v: R, lambda: R, alpha: R, dt: R) -> (R, R) {
    let q = s + dt * v;
    let width = dt * dt * alpha;
    if q.abs() <= width {
        let xi = if width > R::zero() { q / width } else { R::zero() };
        return (R::zero(), xi);
    }
    let (b, c) = (dt * lambda, q.abs() - width);
    // The positive root, written without cancellation: 2c / (b + sqrt(b^2 + 4c)).
    let root = lit::<R>(2.0) * c / (b + (b * b + lit::<R>(4.0) * c).sqrt());
    (sgn(q) * root * root, sgn(q))
}

impl<R: Real> SuperTwisting<R> {
    /// A controller with validated gains, v(0) = 0; `output_limit` bounds |u| (> 0 when given).
    pub fn new(gains: SuperTwistingGains<R>, output_limit: Option<R>) -> Result<Self, Error> {
        gains.validate()?;
        if let Some(l) = output_limit {
            gain(l, "output_limit")?;
        }
        let min_input_gain = crate::Config::<R>::default_min_input_gain();
        let discretization = Discretization::Explicit;
        Ok(Self { gains, output_limit, min_input_gain, discretization, v: R::zero(), held: R::zero() })
    }

    /// This controller with its discontinuous term discretized as `discretization` (explicit by
    /// default; the continuous-time law is the same either way). Cost: a copy of the controller
    /// (every [`Discretization`] is valid: nothing to check).
    pub fn with_discretization(self, discretization: Discretization) -> Self {
        Self { discretization, ..self }
    }

    /// How a step evaluates the discontinuous term.
    pub fn discretization(&self) -> Discretization {
        self.discretization
    }

    /// The gains.
    pub fn gains(&self) -> &SuperTwistingGains<R> {
        &self.gains
    }

    /// The integral term v.
    pub fn v(&self) -> R {
        self.v
    }

    /// The law at v and one instant, with v', for a sample of period `dt` (`None`: continuous
    /// time). Cost: about 20 flops, one sqrt, one division (30 flops, two sqrt, three divisions implicit).
    /// Inlined into the step on a host (see the step's note in `baselines`).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn law(
        &self,
        v: R,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
        dt: Option<R>,
    ) -> Result<(Output<R>, R), Error> {
        check(m, r, model, self.min_input_gain)?;
        let g = &self.gains;
        let err = errors(m, r);
        let s = g.c * err.e + err.e1;
        // w and the switching value xi of v' = -alpha xi: sgn(s) explicitly; implicitly, the w that
        // takes s to the solved s_next over the sample.
        let (w, xi) = match (self.discretization, dt) {
            (Discretization::Implicit, Some(dt)) => {
                let (next, xi) = implicit_super_twisting(s, v, g.lambda, g.alpha, dt);
                ((next - s) / dt, xi)
            }
            _ => (-g.lambda * signed_power(s, lit(0.5)) + v, sgn(s)),
        };
        let raw = equivalent(g.c, &err, r, model) + w / model.b;
        let u = clamp(raw, self.output_limit);
        if !u.is_finite() {
            return Err(Error::Overflow("u"));
        }
        // Anti-windup: v stops while u is clamped and v' would push u further past the limit.
        let v_dot = -g.alpha * xi;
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
        dt: Option<R>,
    ) -> Result<(Output<R>, R), Error> {
        self.law(v, m, r, model, dt)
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
