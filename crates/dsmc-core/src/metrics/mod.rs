//! Performance and chattering metrics of a finished run, accumulated sample by sample (no allocation):
//! IAE, ISE, ITAE, RMS and max |e| after a settling time, settling time, control energy, max |u|,
//! total variation of u and the energy of u above a cutoff frequency.

use crate::Real;
use crate::error::{Error, finite, non_negative, positive};
use crate::filter::Butterworth2;
use crate::real::lit;

/// What the metrics measure from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsOptions<R> {
    /// RMS and max |e| count samples with t >= `after` (s); e.g. T + 1 for the paper's study.
    pub after: R,
    /// Settling: |e| stays <= `band` from the settling time on (rad, or the output's unit).
    pub band: R,
    /// Cutoff of the second-order Butterworth high-pass that isolates chattering in u, Hz.
    pub cutoff_hz: R,
}

impl<R: Real> MetricsOptions<R> {
    /// After `after` s, a band of 0.01 and a 5 Hz cutoff: ten times above the paper's fastest
    /// signal (the disturbance's cos(pi t), 0.5 Hz), far below the 500 Hz of sign switching at 1 kHz.
    pub fn new(after: R) -> Self {
        Self { after, band: lit(0.01), cutoff_hz: lit(5.0) }
    }
}

/// The metrics of one run; integrals by the trapezoidal rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics<R> {
    /// Integral of |e| dt.
    pub iae: R,
    /// Integral of e^2 dt.
    pub ise: R,
    /// Integral of t |e| dt.
    pub itae: R,
    /// RMS of e over t >= `after` (sample mean).
    pub rms_after: R,
    /// max |e| over t >= `after`.
    pub max_after: R,
    /// First time from which |e| <= band until the end; `None` if the run ends outside the band.
    pub settling_time: Option<R>,
    /// Integral of u^2 dt.
    pub control_energy: R,
    /// max |u|.
    pub max_abs_u: R,
    /// Sum of |u_k+1 - u_k|: chattering shows as a large total variation.
    pub total_variation_u: R,
    /// Integral of u_hp^2 dt, u_hp the high-passed u: the energy of u above the cutoff.
    pub high_frequency_energy_u: R,
}

/// Accumulates [`Metrics`] one sample at a time: call [`Accumulator::push`] for each (t, e, u) in
/// increasing t with a constant step, then [`Accumulator::finish`]. Cost: about 40 flops per sample.
#[derive(Clone, Copy, Debug)]
pub struct Accumulator<R> {
    options: MetricsOptions<R>,
    /// Samples pushed so far (saturating): the first and second take their own path.
    samples: u64,
    /// The last sample's (t, e, u), once there is one.
    previous: (R, R, R),
    iae: R,
    ise: R,
    itae: R,
    sum_sq_after: R,
    count_after: u64,
    max_after: R,
    settled_since: Option<R>,
    control_energy: R,
    max_abs_u: R,
    total_variation_u: R,
    /// Designed at the second sample, for the step between the first two (at rest before).
    filter: HighPass<R>,
    high_frequency_energy_u: R,
    previous_hp: R,
}

/// y[n] = b0 (x[n] - 2 x[n-1] + x[n-2]) - a1 y[n-1] - a2 y[n-2], bilinear with prewarping.
#[derive(Clone, Copy, Debug)]
struct HighPass<R> {
    /// The sampling step it was designed for.
    dt: R,
    b0: R,
    a1: R,
    a2: R,
    x: [R; 2],
    y: [R; 2],
}

impl<R: Real> HighPass<R> {
    /// A filter at rest for the constant input `x0`.
    fn new(cutoff_hz: R, dt: R, x0: R) -> Self {
        let design = Butterworth2::new(cutoff_hz, dt);
        Self {
            dt,
            b0: design.high_gain,
            a1: design.a1,
            a2: design.a2,
            x: [x0, x0],
            y: [R::zero(), R::zero()],
        }
    }

    /// The filter of no step yet, all zero: a placeholder until the second sample designs one.
    fn unset() -> Self {
        let zero = R::zero();
        Self { dt: zero, b0: zero, a1: zero, a2: zero, x: [zero; 2], y: [zero; 2] }
    }

    /// The output for the input `x`, and the filter after it. Cost: 7 flops.
    #[inline(always)]
    fn push(&self, x: R) -> (R, Self) {
        let two = lit::<R>(2.0);
        let y = self.b0 * (x - two * self.x[0] + self.x[1]) - self.a1 * self.y[0] - self.a2 * self.y[1];
        (y, Self { x: [x, self.x[0]], y: [y, self.y[0]], ..*self })
    }
}

impl<R: Real> Accumulator<R> {
    /// An empty accumulator; checks band >= 0 and a positive cutoff.
    pub fn new(options: MetricsOptions<R>) -> Result<Self, Error> {
        finite(options.after, "after")?;
        non_negative(options.band, "band")?;
        positive(options.cutoff_hz, "cutoff_hz")?;
        let zero = R::zero();
        Ok(Self {
            options,
            samples: 0,
            previous: (zero, zero, zero),
            iae: zero,
            ise: zero,
            itae: zero,
            sum_sq_after: zero,
            count_after: 0,
            max_after: zero,
            settled_since: None,
            control_energy: zero,
            max_abs_u: zero,
            total_variation_u: zero,
            filter: HighPass::unset(),
            high_frequency_energy_u: zero,
            previous_hp: zero,
        })
    }

    /// Adds the sample (t, e, u); t must increase with a constant step (to 1e-6 of it), and the
    /// cutoff must lie below the Nyquist frequency 1 / (2 dt). Non-finite values, a step that
    /// changes, or sums that would overflow are errors and leave the accumulator unchanged.
    /// Cost: about 40 flops and one finite check of the new sums; the new sums are formed in
    /// locals and stored only once they are checked.
    #[inline]
    pub fn push(&mut self, t: R, e: R, u: R) -> Result<(), Error> {
        if !crate::real::all_finite([t, e, u]) {
            finite(t, "t")?;
            finite(e, "e")?;
            finite(u, "u")?;
        }
        match self.samples {
            0 => self.push_first(t, e, u),
            1 => self.push_second(t, e, u),
            _ => {
                let dt = self.step_to(t)?;
                if (dt - self.filter.dt).abs() > lit::<R>(1e-6) * self.filter.dt {
                    return Err(Error::OutOfRange {
                        name: "time step",
                        range: "one constant step (to 1e-6 of it)",
                    });
                }
                self.push_pair(t, e, u, dt, self.filter)
            }
        }
    }

    /// The first sample: no step yet, only the sums over samples.
    #[cold]
    fn push_first(&mut self, t: R, e: R, u: R) -> Result<(), Error> {
        let sum_sq_after = self.sum_sq_after_with(t, e);
        if !sum_sq_after.is_finite() {
            return Err(Error::Overflow("the metrics' sums"));
        }
        self.commit_sample(t, e, u, sum_sq_after);
        Ok(())
    }

    /// The second sample: its step designs the high-pass filter, at rest at the first u.
    #[cold]
    fn push_second(&mut self, t: R, e: R, u: R) -> Result<(), Error> {
        let dt = self.step_to(t)?;
        if self.options.cutoff_hz * dt >= lit(0.5) {
            return Err(Error::OutOfRange {
                name: "cutoff_hz",
                range: "(0, 1 / (2 dt)): below the Nyquist frequency of the samples",
            });
        }
        self.push_pair(t, e, u, dt, HighPass::new(self.options.cutoff_hz, dt, self.previous.2))
    }

    /// The step from the previous sample to t, > 0.
    #[inline(always)]
    fn step_to(&self, t: R) -> Result<R, Error> {
        positive(t - self.previous.0, "time step")
    }

    /// The sum of e^2 over t >= after with this sample (unchecked).
    #[inline(always)]
    fn sum_sq_after_with(&self, t: R, e: R) -> R {
        if t >= self.options.after { self.sum_sq_after + e * e } else { self.sum_sq_after }
    }

    /// The trapezoids between the previous sample and (t, e, u), `dt` apart, through `filter`.
    #[inline(always)]
    fn push_pair(&mut self, t: R, e: R, u: R, dt: R, filter: HighPass<R>) -> Result<(), Error> {
        let half = lit::<R>(0.5);
        let (t0, e0, u0) = self.previous;
        let (hp, filter) = filter.push(u);
        let iae = self.iae + half * dt * (e0.abs() + e.abs());
        let ise = self.ise + half * dt * (e0 * e0 + e * e);
        let itae = self.itae + half * dt * (t0 * e0.abs() + t * e.abs());
        let control_energy = self.control_energy + half * dt * (u0 * u0 + u * u);
        let total_variation_u = self.total_variation_u + (u - u0).abs();
        let high = self.high_frequency_energy_u + half * dt * (self.previous_hp * self.previous_hp + hp * hp);
        let sum_sq_after = self.sum_sq_after_with(t, e);
        let sums = [iae, ise, itae, sum_sq_after, control_energy, total_variation_u, high];
        if !crate::real::all_finite(sums) {
            return Err(Error::Overflow("the metrics' sums"));
        }
        (self.iae, self.ise, self.itae, self.control_energy) = (iae, ise, itae, control_energy);
        (self.total_variation_u, self.high_frequency_energy_u) = (total_variation_u, high);
        (self.filter, self.previous_hp) = (filter, hp);
        self.commit_sample(t, e, u, sum_sq_after);
        Ok(())
    }

    /// What every sample adds once its sums are checked: the counts, maxima and settling.
    #[inline(always)]
    fn commit_sample(&mut self, t: R, e: R, u: R, sum_sq_after: R) {
        if t >= self.options.after {
            self.count_after = self.count_after.saturating_add(1);
            self.max_after = larger(self.max_after, e.abs());
        }
        self.sum_sq_after = sum_sq_after;
        if e.abs() > self.options.band {
            self.settled_since = None;
        } else if self.settled_since.is_none() {
            self.settled_since = Some(t);
        }
        self.max_abs_u = larger(self.max_abs_u, u.abs());
        self.previous = (t, e, u);
        self.samples = self.samples.saturating_add(1);
    }

    /// The metrics of the samples pushed so far.
    pub fn finish(&self) -> Metrics<R> {
        let rms_after = if self.count_after == 0 {
            R::zero()
        } else {
            (self.sum_sq_after / lit::<R>(self.count_after as f64)).sqrt()
        };
        Metrics {
            iae: self.iae,
            ise: self.ise,
            itae: self.itae,
            rms_after,
            max_after: self.max_after,
            settling_time: self.settled_since,
            control_energy: self.control_energy,
            max_abs_u: self.max_abs_u,
            total_variation_u: self.total_variation_u,
            high_frequency_energy_u: self.high_frequency_energy_u,
        }
    }
}

/// max(a, b) of two finite values >= +0 (the maxima start at 0 and take |x| of finite x): what
/// `a.max(b)` gives there, without its NaN handling. Cost: one comparison.
#[inline(always)]
fn larger<R: Real>(a: R, b: R) -> R {
    if b > a { b } else { a }
}

/// The metrics of a run given as slices of equal length (t increasing with a constant step).
pub fn metrics<R: Real>(t: &[R], e: &[R], u: &[R], options: MetricsOptions<R>) -> Result<Metrics<R>, Error> {
    if t.len() != e.len() || t.len() != u.len() {
        return Err(Error::LengthMismatch);
    }
    let mut acc = Accumulator::new(options)?;
    for ((&t, &e), &u) in t.iter().zip(e).zip(u) {
        acc.push(t, e, u)?;
    }
    Ok(acc.finish())
}

#[cfg(test)]
mod reference;
