//! A PID on the tracking error with output limits and conditional-integration anti-windup.

use super::{OneStateLaw, check, clamp, errors, gain, output};
use crate::real::lit;
use crate::{Error, Measurement, Model, Output, Real, ReferenceValues};

/// Gains of the PID u = -(kp e + ki int(e) + kd e').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains<R> {
    /// Proportional gain kp > 0.
    pub kp: R,
    /// Integral gain ki >= 0.
    pub ki: R,
    /// Derivative gain kd >= 0.
    pub kd: R,
}

impl<R: Real> PidGains<R> {
    /// For the paper's pendulum, linearised upright (x2' = a x1 + b0 u, a = 15.78 s^-2, b0 = 1.463 kg^-1):
    /// the closed loop s^3 + b0 kd s^2 + (b0 kp - a) s + b0 ki has a triple pole at -5 rad/s, near the
    /// paper's surface dynamics: kp = (75 + a) / b0 = 62, ki = 125 / b0 = 85.4, kd = 15 / b0 = 10.25.
    pub fn paper_like() -> Self {
        Self { kp: lit(62.0), ki: lit(85.4), kd: lit(10.25) }
    }

    /// Checks kp in [1e-9, 1e9], ki and kd in [0, 1e9].
    pub fn validate(&self) -> Result<(), Error> {
        gain(self.kp, "kp")?;
        crate::config::check_setting(crate::real::to_f64(self.ki), "ki")?;
        crate::config::check_setting(crate::real::to_f64(self.kd), "kd")
    }
}

/// PID with |u| <= output limit; while u is held at the limit the integrator stops if the error
/// would push it further (conditional integration). For plants with b > 0 near the operating point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid<R> {
    gains: PidGains<R>,
    pub(super) output_limit: Option<R>,
    integral: R,
    held: R,
}

impl<R: Real> Pid<R> {
    /// A controller with validated gains; `output_limit` bounds |u| (> 0 when given).
    pub fn new(gains: PidGains<R>, output_limit: Option<R>) -> Result<Self, Error> {
        gains.validate()?;
        if let Some(l) = output_limit {
            gain(l, "output_limit")?;
        }
        Ok(Self { gains, output_limit, integral: R::zero(), held: R::zero() })
    }

    /// The gains.
    pub fn gains(&self) -> &PidGains<R> {
        &self.gains
    }

    /// The law at int(e) = `integral` and one instant, with d int(e)/dt. Cost: about 10 flops.
    fn law(
        &self,
        integral: R,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Output<R>, R), Error> {
        // The PID does not use the model, but the same input checks apply (with b checked loosely).
        check(m, r, model, R::zero())?;
        let g = &self.gains;
        let err = errors(m, r);
        let raw = -(g.kp * err.e + g.ki * integral + g.kd * err.e1);
        let u = clamp(raw, self.output_limit);
        if !u.is_finite() {
            return Err(Error::Overflow("u"));
        }
        let saturated = u != raw;
        // Integrating e moves u by -ki e: hold the integrator when that pushes further past the limit.
        let pushes = (raw > u && err.e < R::zero()) || (raw < u && err.e > R::zero());
        let rate = if saturated && pushes { R::zero() } else { err.e };
        Ok((output(u, &err, err.e, g.ki, saturated, m), rate))
    }
}

impl<R: Real> OneStateLaw<R> for Pid<R> {
    /// v is int(e).
    fn evaluate(
        &self,
        v: R,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
        _: Option<R>,
    ) -> Result<(Output<R>, R), Error> {
        self.law(v, m, r, model)
    }

    fn v(&self) -> R {
        self.integral
    }

    fn held_u(&self) -> R {
        self.held
    }

    fn store(&mut self, v: R, held: R) {
        (self.integral, self.held) = (v, held);
    }
}
