//! What a careful engineer writes without a sliding-mode differentiator: backward differences of
//! the samples, each smoothed by a second-order Butterworth low-pass. The baseline the robust
//! differentiators are compared with.

use crate::Real;
use crate::error::{Error, finite, positive};
use crate::filter::Butterworth2;
use crate::real::lit;

/// A second-order Butterworth low-pass by the bilinear transform with prewarping, designed for a
/// fixed sampling period. Direct form II transposed.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LowPass<R> {
    b0: R,
    a1: R,
    a2: R,
    /// The two delays; `None` until the first input sets them to rest at it.
    w: Option<[R; 2]>,
}

impl<R: Real> LowPass<R> {
    fn new(cutoff_hz: R, dt: R) -> Self {
        let design = Butterworth2::new(cutoff_hz, dt);
        Self { b0: design.low_gain, a1: design.a1, a2: design.a2, w: None }
    }

    /// The output for input `x`; the first input starts the filter at rest there.
    fn push(&mut self, x: R) -> R {
        let two = lit::<R>(2.0);
        // At rest at x (y = x, unit gain at DC): the fixed point of the delays.
        let [w1, w2] = self.w.unwrap_or_else(|| {
            let w2 = self.b0 * x - self.a2 * x;
            [two * self.b0 * x - self.a1 * x + w2, w2]
        });
        let y = self.b0 * x + w1;
        self.w = Some([two * self.b0 * x - self.a1 * y + w2, self.b0 * x - self.a2 * y]);
        y
    }
}

/// x2 and x2' from backward differences of the sampled x1, each low-passed (2nd-order Butterworth at
/// `cutoff_hz`): x2 = LP((x1_k - x1_(k-1)) / dt), x2' = LP((x2_k - x2_(k-1)) / dt). Linear, cheap,
/// delayed by the filters' group delay, and with noise amplified by the differences.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilteredDifference<R> {
    cutoff_hz: R,
    dt: R,
    velocity_filter: LowPass<R>,
    acceleration_filter: LowPass<R>,
    /// The last sample and the estimates; `None` before the first sample.
    last: Option<(R, R, R)>,
}

impl<R: Real> FilteredDifference<R> {
    /// Filters at `cutoff_hz` (> 0, below the Nyquist frequency 1 / (2 dt)) for samples every `dt`.
    pub fn new(cutoff_hz: R, dt: R) -> Result<Self, Error> {
        positive(dt, "dt")?;
        positive(cutoff_hz, "cutoff_hz")?;
        if cutoff_hz * dt >= lit(0.5) {
            return Err(Error::OutOfRange {
                name: "cutoff_hz",
                range: "(0, 1 / (2 dt)): below the Nyquist frequency",
            });
        }
        let filter = LowPass::new(cutoff_hz, dt);
        Ok(Self { cutoff_hz, dt, velocity_filter: filter, acceleration_filter: filter, last: None })
    }

    /// The cutoff, Hz.
    pub fn cutoff_hz(&self) -> R {
        self.cutoff_hz
    }

    /// The sampling period the filters were designed for, s.
    pub fn dt(&self) -> R {
        self.dt
    }

    /// The estimates x2, x2' now (0 before two samples).
    pub fn estimates(&self) -> (R, R) {
        self.last.map_or((R::zero(), R::zero()), |(_, v, a)| (v, a))
    }

    /// The last sample, x2, x2' and the two filters' delays, `None` before the first sample.
    pub(crate) fn memory(&self) -> Option<[R; 7]> {
        let ((x, v, a), [v1, v2], [a1, a2]) =
            (self.last?, self.velocity_filter.w?, self.acceleration_filter.w?);
        Some([x, v, a, v1, v2, a1, a2])
    }

    /// Sets the values saved by [`FilteredDifference::memory`]. Errors, changing nothing: a
    /// non-finite value.
    pub(crate) fn set_memory(&mut self, memory: Option<[R; 7]>) -> Result<(), Error> {
        match memory {
            None => self.reset(),
            Some(m) => {
                if !m.iter().all(|v| v.is_finite()) {
                    return Err(Error::NonFinite("estimator state"));
                }
                let [x, v, a, v1, v2, a1, a2] = m;
                self.last = Some((x, v, a));
                self.velocity_filter.w = Some([v1, v2]);
                self.acceleration_filter.w = Some([a1, a2]);
            }
        }
        Ok(())
    }

    /// Forgets every sample.
    pub fn reset(&mut self) {
        self.last = None;
        self.velocity_filter.w = None;
        self.acceleration_filter.w = None;
    }

    /// Takes the sample `x1`. The filters are designed for one `dt`: another is an error. Cost: two
    /// biquads, two divisions.
    pub fn update(&mut self, x1: R, dt: R) -> Result<(), Error> {
        finite(x1, "x1")?;
        positive(dt, "dt")?;
        if dt != self.dt {
            return Err(Error::OutOfRange {
                name: "dt",
                range: "the dt the filtered difference was designed for",
            });
        }
        let mut next = *self;
        let (previous, v_previous) = self.last.map_or((x1, R::zero()), |(x, v, _)| (x, v));
        let v = next.velocity_filter.push((x1 - previous) / dt);
        let a = next.acceleration_filter.push((v - v_previous) / dt);
        next.last = Some((x1, v, a));
        if v.is_finite() && a.is_finite() {
            *self = next;
            Ok(())
        } else {
            Err(Error::Overflow("estimator state"))
        }
    }
}
