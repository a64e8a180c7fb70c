//! The inverted pendulum of eq. (29) (the cart-pole of Barto, Sutton and Anderson) with the
//! disturbance of Section 4.

use super::{AffineAcceleration, Model, Plant, TimeTerms};
use crate::Real;
use crate::error::{Error, bounded, non_negative, positive};
use crate::real::lit;

/// d(x, t) = state cos(x1) + time cos(time_freq t) + input sin(input_freq t) u (Section 4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance<R> {
    /// Amplitude of the cos(x1) term (paper: 0.3).
    pub state_amp: R,
    /// Amplitude of the time-varying term (paper: 0.2).
    pub time_amp: R,
    /// Angular frequency of the time-varying term, rad/s (paper: pi).
    pub time_freq: R,
    /// Amplitude of the input-gain uncertainty (paper: 0.1).
    pub input_amp: R,
    /// Angular frequency of the input-gain uncertainty, rad/s (paper: 1.5).
    pub input_freq: R,
}

impl<R: Real> Disturbance<R> {
    /// The paper's d = 0.3 cos(x1) + 0.2 cos(pi t) + 0.1 sin(1.5 t) u.
    pub fn paper() -> Self {
        Self {
            state_amp: lit(0.3),
            time_amp: lit(0.2),
            time_freq: R::pi(),
            input_amp: lit(0.1),
            input_freq: lit(1.5),
        }
    }

    /// No disturbance.
    pub fn none() -> Self {
        Self {
            state_amp: R::zero(),
            time_amp: R::zero(),
            time_freq: R::zero(),
            input_amp: R::zero(),
            input_freq: R::zero(),
        }
    }

    /// Checks that every parameter is finite with |value| <= 1e9. Cost: O(1).
    pub fn validate(&self) -> Result<(), Error> {
        let Self { state_amp, time_amp, time_freq, input_amp, input_freq } = *self;
        let named = [
            (state_amp, "state_amp"),
            (time_amp, "time_amp"),
            (time_freq, "time_freq"),
            (input_amp, "input_amp"),
            (input_freq, "input_freq"),
        ];
        named.into_iter().try_for_each(|(v, name)| bounded(v, name).map(drop))
    }

    /// d(x1, t, u). Cost: three transcendental calls.
    #[inline]
    pub fn eval(&self, t: R, x1: R, u: R) -> R {
        let (d0, d1) = self.affine_with_cos(&self.time_terms(t), x1.fast_cos());
        d0 + d1 * u
    }

    /// The terms of d that depend on t alone: time cos(time_freq t) and input sin(input_freq t).
    /// Cost: two transcendental calls.
    #[inline(always)]
    fn time_terms(&self, t: R) -> TimeTerms<R> {
        self.time_terms_from(t, self.time_functions(t))
    }

    /// cos(time_freq t) and sin(input_freq t): what the time terms scale, the same for every
    /// disturbance of these two frequencies (a sweep over pendulums shares them). Cost: one cos,
    /// one sin.
    #[inline(always)]
    pub fn time_functions(&self, t: R) -> [R; 2] {
        [(self.time_freq * t).fast_cos(), (self.input_freq * t).fast_sin()]
    }

    /// The plant's time terms at t from [`Disturbance::time_functions`] at t: to the bit those of
    /// `time_terms(t)` (the pendulum's [`Plant::time_terms`]). Cost: two multiplications.
    #[inline(always)]
    pub fn time_terms_from(&self, t: R, [cos_time, sin_input]: [R; 2]) -> TimeTerms<R> {
        TimeTerms { t, values: [self.time_amp * cos_time, self.input_amp * sin_input] }
    }

    /// d as d0 + d1 u given its time terms and cos(x1): d0 = state cos(x1) + time cos(time_freq t),
    /// d1 = input sin(input_freq t). Cost: two flops.
    #[inline(always)]
    fn affine_with_cos(&self, time: &TimeTerms<R>, cos_x1: R) -> (R, R) {
        let [time_term, input_gain] = time.values;
        (self.state_amp * cos_x1 + time_term, input_gain)
    }
}

/// The inverted pendulum of eq. (29): x1 the angle from upright (rad), x2 its rate, u the force (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvertedPendulum<R> {
    /// Cart mass m_c, kg (paper: 1).
    pub cart_mass: R,
    /// Pole mass m_p, kg (paper: 0.1).
    pub pole_mass: R,
    /// Pole half-length l_p, m (paper: 0.5).
    pub half_length: R,
    /// Gravity g, m/s^2 (paper: 9.8).
    pub gravity: R,
    /// The disturbance added to the true acceleration (not to the model).
    pub disturbance: Disturbance<R>,
}

impl<R: Real> InvertedPendulum<R> {
    /// The paper's pendulum and disturbance (Section 4).
    pub fn paper() -> Self {
        Self {
            cart_mass: lit(1.0),
            pole_mass: lit(0.1),
            half_length: lit(0.5),
            gravity: lit(9.8),
            disturbance: Disturbance::paper(),
        }
    }

    /// Checks cart_mass > 0, pole_mass >= 0, half_length > 0, each finite with |value| <= 1e9 as
    /// gravity, and the disturbance ([`Disturbance::validate`]). Cost: O(1).
    pub fn validate(&self) -> Result<(), Error> {
        positive(bounded(self.cart_mass, "cart_mass")?, "cart_mass")?;
        non_negative(bounded(self.pole_mass, "pole_mass")?, "pole_mass")?;
        positive(bounded(self.half_length, "half_length")?, "half_length")?;
        bounded(self.gravity, "gravity")?;
        self.disturbance.validate()
    }
}

impl<R: Real> InvertedPendulum<R> {
    /// f, b of eq. (29) and their analytic partials (df/dt = db/dt = db/dx2 = 0), given sin x1 and
    /// cos x1. Cost: one division, about 30 flops.
    #[inline(always)]
    fn model_at(&self, sin: R, cos: R, x2: R) -> Model<R> {
        let total = self.cart_mass + self.pole_mass;
        let ml = self.pole_mass * self.half_length;
        // D = l_p (4/3 (m_c + m_p) - m_p cos^2 x1), D' = dD/dx1 = 2 m_p l_p sin x1 cos x1.
        let denom = self.half_length * (lit::<R>(4.0 / 3.0) * total - self.pole_mass * cos * cos);
        let ddenom = lit::<R>(2.0) * ml * sin * cos;
        let inv = R::one() / denom;
        // f = N / D with N = g (m_c + m_p) sin x1 - m_p l_p x2^2 sin x1 cos x1.
        let numer = self.gravity * total * sin - ml * x2 * x2 * sin * cos;
        let dnumer = self.gravity * total * cos - ml * x2 * x2 * (cos * cos - sin * sin);
        let f = numer * inv;
        let b = cos * inv;
        Model {
            f,
            b,
            df_dx1: (dnumer - f * ddenom) * inv,
            df_dx2: -lit::<R>(2.0) * ml * x2 * sin * cos * inv,
            df_dt: R::zero(),
            db_dx1: (-sin - b * ddenom) * inv,
            db_dx2: R::zero(),
            db_dt: R::zero(),
        }
    }

    /// `nominal`'s model and this pendulum's true acceleration at (x1, x2), from one sin_cos of
    /// x1: to the bit `nominal.model(t, x1, x2)` and `self.model_and_acceleration_with(time, x1,
    /// x2).1`, for a controller whose model is another pendulum. Cost: one sin_cos, two
    /// divisions, about 65 flops.
    #[inline(always)]
    pub fn nominal_model_and_acceleration_with(
        &self,
        nominal: &Self,
        time: &TimeTerms<R>,
        x1: R,
        x2: R,
    ) -> (Model<R>, AffineAcceleration<R>) {
        let (sin, cos) = x1.fast_sin_cos();
        let model = self.model_at(sin, cos, x2);
        (nominal.model_at(sin, cos, x2), self.affine_at(time, &model, cos))
    }

    /// The true acceleration's parts given the model, cos x1 and the disturbance's time terms.
    /// Cost: two flops.
    #[inline(always)]
    fn affine_at(&self, time: &TimeTerms<R>, model: &Model<R>, cos: R) -> AffineAcceleration<R> {
        let (d0, d1) = self.disturbance.affine_with_cos(time, cos);
        AffineAcceleration { f: model.f, b: model.b, d0, d1 }
    }
}

impl<R: Real> Plant<R> for InvertedPendulum<R> {
    /// f, b of eq. (29) and their analytic partials (df/dt = db/dt = db/dx2 = 0).
    /// Cost: one sin_cos, one division, about 30 flops.
    #[inline]
    fn model(&self, _t: R, x1: R, x2: R) -> Model<R> {
        let (sin, cos) = x1.fast_sin_cos();
        self.model_at(sin, cos, x2)
    }

    /// f + b u + d(x, t, u), sharing one sin_cos of x1 between f, b and d.
    /// Cost: one sin_cos, two more transcendental calls, one division.
    #[inline]
    fn acceleration(&self, t: R, x1: R, x2: R, u: R) -> R {
        self.acceleration_with(&self.time_terms(t), x1, x2, u)
    }

    /// Cost: as `acceleration`.
    #[inline]
    fn affine_acceleration(&self, t: R, x1: R, x2: R) -> Option<AffineAcceleration<R>> {
        self.model_and_acceleration(t, x1, x2).1
    }

    /// Both from one sin_cos of x1. Cost: one sin_cos, two more transcendental calls, one division.
    #[inline]
    fn model_and_acceleration(
        &self,
        t: R,
        x1: R,
        x2: R,
    ) -> (Option<Model<R>>, Option<AffineAcceleration<R>>) {
        self.model_and_acceleration_with(&self.time_terms(t), x1, x2)
    }

    /// The disturbance's cos(pi t) and sin(1.5 t) terms. Cost: one cos, one sin.
    #[inline(always)]
    fn time_terms(&self, t: R) -> TimeTerms<R> {
        self.disturbance.time_terms(t)
    }

    /// The simulator's hot path (four calls per RK4 step, the partials it does not use dropped
    /// once inlined). Cost: one sin_cos, one division, about 20 flops.
    #[inline(always)]
    fn acceleration_with(&self, time: &TimeTerms<R>, x1: R, x2: R, u: R) -> R {
        let (sin, cos) = x1.fast_sin_cos();
        self.affine_at(time, &self.model_at(sin, cos, x2), cos).at(u)
    }

    /// Cost: one sin_cos, one division, about 35 flops.
    #[inline(always)]
    fn model_and_acceleration_with(
        &self,
        time: &TimeTerms<R>,
        x1: R,
        x2: R,
    ) -> (Option<Model<R>>, Option<AffineAcceleration<R>>) {
        let (sin, cos) = x1.fast_sin_cos();
        let model = self.model_at(sin, cos, x2);
        (Some(model), Some(self.affine_at(time, &model, cos)))
    }
}
