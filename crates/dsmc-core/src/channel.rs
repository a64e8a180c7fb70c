//! The law (13) / (23) for one channel, up to the input matrix: shared by the scalar controller
//! (which divides by b) and the N-channel one (which solves with B).

use crate::manifold::{Errors, pid_manifold, surface, surface_rate};
use crate::real::signed_power;
use crate::{Adaptation, Config, Discretization, Output, Real, TerminalValues};

/// One channel's signals at an instant.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ChannelInputs<R> {
    /// e, e', and e'' from the acceleration the caller chose (measured or nominal).
    pub errors: Errors<R>,
    /// The nominal e'' = (f + B u)_i - x1d''_i (d = 0).
    pub nominal_e2: R,
    /// The nominal e''' without the B u' term: (f' + B' u)_i - x1d'''_i.
    pub nominal_e3: R,
    /// int(s) of this channel.
    pub integral_s: R,
    /// chi (fixed) or chi^ of this channel.
    pub chi_hat: R,
}

/// The channel's surfaces and the three terms of the braces of (13), divided by kd g2, so that
/// u' = -B^-1 (equivalent + reaching + switching).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ChannelTerms<R> {
    pub terminal: TerminalValues<R>,
    pub s: R,
    pub s_dot: R,
    pub sigma: R,
    /// (kp s'_n + ki s + kd s''_n) / (kd g2), with s'_n, s''_n the nominal s', s'' without B u'.
    pub equivalent: R,
    /// (kappa |sigma|^eta sgn(sigma) + gamma sigma) / (kd g2).
    pub reaching: R,
    /// chi sw(sigma) / (kd g2), or chi v / (kd g2) with v the implicit switching value.
    pub switching: R,
}

/// Eq. (4), (11), (16) and the braces of (13) for one channel, as derived in docs/derivation.md:
/// kd [g1 (f + B u - x1d'' - l'') + g2 (f' + B' u - x1d''' - l''')], not the printed x2d' and l''.
///
/// `dt` is the sample period of a sampled step (`None` in continuous time). With it and
/// [`Discretization::Implicit`], sw(sigma) is replaced by the implicit value v of
/// [`crate::Switching::implicit`]: under the law, sigma' = -(kappa |sigma|^eta sgn(sigma) + gamma
/// sigma) - chi sw(sigma) on the model (d = 0), so the implicit Euler step is
/// sigma_next = w - dt chi v with w = sigma - dt (kappa |sigma|^eta sgn(sigma) + gamma sigma) and
/// v in sw(sigma_next): the reaching terms explicit, the set-valued term implicit (Acary and
/// Brogliato 2010).
/// Cost: about 50 flops, one `powf`, one division (two inside the boundary layer, or implicit).
#[inline(always)]
pub(crate) fn channel_terms<R: Real>(
    config: &Config<R>,
    l: TerminalValues<R>,
    c: &ChannelInputs<R>,
    dt: Option<R>,
) -> ChannelTerms<R> {
    let g = &config.gains;
    let s = surface(g.g1, g.g2, &c.errors, &l);
    let s_dot = surface_rate(g.g1, g.g2, &c.errors, &l);
    let sigma = pid_manifold(g.kp, g.ki, g.kd, s, c.integral_s, s_dot);
    let nominal = Errors { e2: c.nominal_e2, ..c.errors };
    let s_dot_nominal = surface_rate(g.g1, g.g2, &nominal, &l);
    let s_ddot_nominal = g.g1 * (c.nominal_e2 - l.l2) + g.g2 * (c.nominal_e3 - l.l3);
    let scale = R::one() / (g.kd * g.g2);
    let reaching = g.kappa * signed_power(sigma, g.eta) + g.gamma * sigma;
    let switched = match (config.discretization, dt) {
        (Discretization::Implicit, Some(dt)) => implicit_switching(config, sigma, reaching, c.chi_hat, dt),
        _ => config.switching.apply(sigma),
    };
    ChannelTerms {
        terminal: l,
        s,
        s_dot,
        sigma,
        equivalent: (g.kp * s_dot_nominal + g.ki * s + g.kd * s_ddot_nominal) * scale,
        reaching: reaching * scale,
        switching: c.chi_hat * switched * scale,
    }
}

/// The implicit switching value of one sample (see [`crate::Switching::implicit`]), out of line:
/// inlined, it lengthens the explicit step, the paper's and the default, on a Cortex-M4F.
#[cold]
#[inline(never)]
fn implicit_switching<R: Real>(config: &Config<R>, sigma: R, reaching: R, chi: R, dt: R) -> R {
    config.switching.implicit(sigma - dt * reaching, dt * chi)
}

/// The channel's [`Output`] from its terms and its part of u' = -B^-1 (...): applies the output
/// limit's anti-windup (u' and chi^' held at 0 while u pushes past the limit), the rate limit (u'
/// clipped to [-r, r], chi^' held at 0 while it is clipped) and adaptation (22); int(s) is held with
/// chi^ through [`Output::saturated`].
#[inline(always)]
pub(crate) fn channel_output<R: Real>(
    config: &Config<R>,
    u: R,
    acceleration: R,
    c: &ChannelInputs<R>,
    t: &ChannelTerms<R>,
    parts: [R; 3],
) -> Output<R> {
    let [u_dot_equivalent, u_dot_reaching, u_dot_switching] = parts;
    let law = u_dot_equivalent + u_dot_reaching + u_dot_switching;
    let held = config
        .output_limit
        .is_some_and(|limit| (u >= limit && law > R::zero()) || (u <= -limit && law < R::zero()));
    // Two comparisons, not `clamp`: that costs about 25 instructions more a step on a Cortex-M4F.
    let (slewed, clipped) = match config.rate_limit {
        Some(rate) if law > rate => (rate, true),
        Some(rate) if law < -rate => (-rate, true),
        _ => (law, false),
    };
    let saturated = held || clipped;
    let chi_hat_dot = match config.adaptation {
        Adaptation::Adaptive { psi, chi_hat0, guard } if !saturated => {
            guard.rate(psi, t.sigma, c.chi_hat, chi_hat0)
        }
        _ => R::zero(),
    };
    Output {
        u,
        u_dot: if held { R::zero() } else { slewed },
        u_dot_equivalent,
        u_dot_reaching,
        u_dot_switching,
        e: c.errors.e,
        e_dot: c.errors.e1,
        acceleration,
        terminal: t.terminal,
        s: t.s,
        s_dot: t.s_dot,
        sigma: t.sigma,
        chi_hat: c.chi_hat,
        chi_hat_dot,
        saturated,
    }
}
