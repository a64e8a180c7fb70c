//! The second-order Butterworth design shared by the metrics' chattering high-pass and the
//! filtered-difference estimator's low-pass.

use crate::Real;
use crate::real::lit;

/// A second-order Butterworth of cutoff f_c for sampling step dt, by the bilinear transform with
/// prewarping (k = tan(pi f_c dt)): the shared denominator 1 + a1 z^-1 + a2 z^-2 and the gains of
/// the low-pass, low_gain (1 + 2 z^-1 + z^-2), and the high-pass, high_gain (1 - 2 z^-1 + z^-2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Butterworth2<R> {
    pub low_gain: R,
    pub high_gain: R,
    pub a1: R,
    pub a2: R,
}

impl<R: Real> Butterworth2<R> {
    /// The design for `cutoff_hz` at step `dt` (the caller checks 0 < cutoff < Nyquist).
    /// Cost: one `tan`, one division, about 10 flops.
    pub(crate) fn new(cutoff_hz: R, dt: R) -> Self {
        // cutoff dt first: below 1/2, so that pi times it cannot overflow (cutoff = 1e308 Hz with
        // dt = 1e-309 s is admissible).
        let k = (R::pi() * (cutoff_hz * dt)).tan();
        let sqrt2 = lit::<R>(2.0).sqrt();
        let norm = R::one() / (R::one() + sqrt2 * k + k * k);
        Self {
            low_gain: k * k * norm,
            high_gain: norm,
            a1: lit::<R>(2.0) * (k * k - R::one()) * norm,
            a2: (R::one() - sqrt2 * k + k * k) * norm,
        }
    }
}
