//! The one implementation of the configuration's bounds: `const` functions over f64, so that
//! [`Config::validate`] (any precision, converted exactly to f64) and the compile-time constructors
//! of [`super::const_api`] check exactly the same thing.
//!
//! Beyond finiteness and sign, every setting has a range: a setting of 1e-320 or 1e200 is finite,
//! but the law divides by kd g2 and by T^5, and products of settings reach u', so such a
//! configuration could never take a step. The ranges keep every step computable in f32:
//! - gains and settings that are strictly positive: [1e-9, 1e9];
//! - the other settings (gamma, kappa, chi, chi^(0), the drift guard, u0): 0 or up to 1e9;
//! - the terminal time T: [1e-6, 1e6] s (T^-5 stays below f32's 3.4e38 with errors up to 1e8);
//! - min_input_gain: (0, 1e9] (so that b u0 stays finite for an admissible b).

use crate::adaptation::DriftGuard;
use crate::error::Error;
use crate::{Adaptation, Config, Gains, Switching};

/// Bounds of a strictly positive gain or setting.
pub(crate) const GAIN_MIN: f64 = 1e-9;
/// Upper bound of every gain and setting.
pub(crate) const GAIN_MAX: f64 = 1e9;
const GAIN_RANGE: &str =
    "[1e-9, 1e9]: outside it some step would overflow (the law divides by kd g2 and by powers of T)";
const SETTING_RANGE: &str =
    "[0, 1e9]: outside it some step would overflow (the law divides by kd g2 and by powers of T)";
const TERMINAL_TIME_RANGE: &str =
    "[1e-6, 1e6] s: outside it some step would overflow (the law divides by kd g2 and by powers of T)";

/// `?` for `const fn`.
macro_rules! check {
    ($e:expr) => {
        if let Err(e) = $e {
            return Err(e);
        }
    };
}

/// Finite.
pub(crate) const fn finite(x: f64, name: &'static str) -> Result<(), Error> {
    if x.is_finite() { Ok(()) } else { Err(Error::NonFinite(name)) }
}

/// A strictly positive gain: finite, > 0, within [1e-9, 1e9].
pub(crate) const fn gain(x: f64, name: &'static str) -> Result<(), Error> {
    check!(finite(x, name));
    if x <= 0.0 {
        Err(Error::NotPositive(name))
    } else if x < GAIN_MIN || x > GAIN_MAX {
        Err(Error::OutOfRange { name, range: GAIN_RANGE })
    } else {
        Ok(())
    }
}

/// A non-negative setting: finite, >= 0, at most 1e9.
pub(crate) const fn setting(x: f64, name: &'static str) -> Result<(), Error> {
    check!(finite(x, name));
    if x < 0.0 {
        Err(Error::Negative(name))
    } else if x > GAIN_MAX {
        Err(Error::OutOfRange { name, range: SETTING_RANGE })
    } else {
        Ok(())
    }
}

/// The bounds documented on the fields of [`Gains`].
pub(crate) const fn gains(g: &Gains<f64>) -> Result<(), Error> {
    check!(gain(g.kp, "kp"));
    check!(gain(g.ki, "ki"));
    check!(gain(g.kd, "kd"));
    check!(gain(g.g1, "g1"));
    check!(gain(g.g2, "g2"));
    check!(setting(g.gamma, "gamma"));
    check!(setting(g.kappa, "kappa"));
    check!(finite(g.eta, "eta"));
    if g.eta > 0.0 && g.eta < 1.0 { Ok(()) } else { Err(Error::ExponentOutOfRange) }
}

/// The bounds documented on the fields of [`DriftGuard`], with chi^(0) <= max.
pub(crate) const fn guard(g: &DriftGuard<f64>, chi_hat0: f64) -> Result<(), Error> {
    check!(setting(g.dead_zone, "dead_zone"));
    check!(setting(g.leakage, "leakage"));
    if let Some(max) = g.max {
        check!(gain(max, "chi_hat_max"));
        if max < chi_hat0 {
            return Err(Error::Negative("chi_hat_max - chi_hat0"));
        }
    }
    Ok(())
}

/// The terminal time T: finite, > 0, in [1e-6, 1e6] s.
pub(crate) const fn terminal_time(t: f64) -> Result<(), Error> {
    check!(finite(t, "terminal_time"));
    if t <= 0.0 {
        return Err(Error::NotPositive("terminal_time"));
    }
    if t < 1e-6 || t > 1e6 {
        return Err(Error::OutOfRange { name: "terminal_time", range: TERMINAL_TIME_RANGE });
    }
    Ok(())
}

/// The bounds documented on the fields of [`Config`].
pub(crate) const fn config(c: &Config<f64>) -> Result<(), Error> {
    check!(gains(&c.gains));
    if let Switching::Saturation { phi } = c.switching {
        check!(gain(phi, "phi"));
    }
    match c.adaptation {
        Adaptation::Fixed { chi } => check!(setting(chi, "chi")),
        Adaptation::Adaptive { psi, chi_hat0, guard: g } => {
            check!(gain(psi, "psi"));
            check!(setting(chi_hat0, "chi_hat0"));
            check!(guard(&g, chi_hat0));
        }
    }
    check!(terminal_time(c.terminal_time));
    check!(finite(c.u0, "u0"));
    if c.u0 < -GAIN_MAX || c.u0 > GAIN_MAX {
        return Err(Error::OutOfRange { name: "u0", range: "[-1e9, 1e9]: outside it b u0 could overflow" });
    }
    if let Some(limit) = c.output_limit {
        check!(gain(limit, "output_limit"));
        if limit < c.u0.abs() {
            return Err(Error::InitialOutputOutsideLimit);
        }
    }
    if let Some(rate) = c.rate_limit {
        check!(gain(rate, "rate_limit"));
    }
    check!(finite(c.min_input_gain, "min_input_gain"));
    if c.min_input_gain <= 0.0 {
        return Err(Error::NotPositive("min_input_gain"));
    }
    // Above 1e9, b u0 (|b| >= min_input_gain, |u0| up to 1e9) could overflow at every step.
    if c.min_input_gain > GAIN_MAX {
        return Err(Error::OutOfRange {
            name: "min_input_gain",
            range: "(0, 1e9]: above it b u0 could overflow on every step",
        });
    }
    Ok(())
}
