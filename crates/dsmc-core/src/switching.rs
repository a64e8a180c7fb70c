//! The switching function of the chi term: sgn (eq. 13) or the boundary-layer saturation (eq. 28),
//! and how a sampled controller discretizes it.

use crate::Real;
use crate::real::sgn;

/// Which function multiplies chi (or chi^) in the law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching<R> {
    /// sgn(sigma), eq. (13) and (23); sgn(0) = 0.
    Sign,
    /// sat(sigma) = sgn(sigma) for |sigma| > phi, sigma / phi inside, eq. (28). Requires phi > 0.
    Saturation {
        /// Boundary-layer thickness Phi > 0.
        phi: R,
    },
}

impl<R> Switching<R> {
    /// The same function with `phi` mapped by `f` (another precision).
    pub fn map<S>(self, f: impl Fn(R) -> S) -> Switching<S> {
        match self {
            Switching::Sign => Switching::Sign,
            Switching::Saturation { phi } => Switching::Saturation { phi: f(phi) },
        }
    }
}

/// How a sampled controller evaluates a switching term sw(s) (its continuous-time law is the same
/// either way).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Discretization {
    /// sw at the sample's s (explicit Euler): with sgn, the term flips at every sample on the
    /// sliding set, with an amplitude set by the gain (numerical chattering). The paper's form.
    #[default]
    Explicit,
    /// sw at the next sample's s, predicted on the model (implicit Euler, Acary and Brogliato,
    /// Systems & Control Letters 59, 2010): the set-valued term is solved per sample by
    /// [`Switching::implicit`], so on the sliding set it takes the value in [-1, 1] that lands on s = 0,
    /// and its size no longer depends on the gain or the sample time.
    Implicit,
}

impl<R: Real> Switching<R> {
    /// The implicit switching value: the v in sw(z) (sgn's set-valued Sgn(0) = [-1, 1]) that solves
    /// z = w - h v, the implicit Euler step of s' = -(gain) sw(s) with w = s + dt (the other terms of
    /// s') and h = dt gain >= 0. For sgn: v = sgn(w) where |w| > h, else v = w / h (z = 0, the
    /// sliding set reached within the sample). For the boundary layer: v = sgn(w) where
    /// |w| > phi + h, else v = w / (phi + h) (z = w phi / (phi + h) inside the layer). Always
    /// |v| <= 1. Cost: a comparison, at most one division.
    #[inline(always)]
    pub fn implicit(&self, w: R, h: R) -> R {
        let width = match *self {
            Switching::Sign => h,
            Switching::Saturation { phi } => phi + h,
        };
        if w.abs() > width {
            sgn(w)
        } else if width > R::zero() {
            w / width
        } else {
            R::zero()
        }
    }

    /// The switching function at `sigma`. Cost: a comparison, at most one division.
    #[inline(always)]
    pub fn apply(&self, sigma: R) -> R {
        match *self {
            Switching::Sign => sgn(sigma),
            Switching::Saturation { phi } => {
                if sigma.abs() > phi {
                    sgn(sigma)
                } else {
                    sigma / phi
                }
            }
        }
    }
}
