//! The accumulator as it was before it formed its sums in locals (a copy of itself per sample,
//! `Option`s for the previous sample and the filter): the straightforward reference that the
//! accumulator must match to the bit, errors included.

use super::{Accumulator, Metrics, MetricsOptions};
use crate::error::{Error, finite, positive};
use crate::filter::Butterworth2;
use crate::real::lit;

/// The high-pass: (dt it was designed for, b0, a1, a2, x, y).
type Filter = (f64, f64, f64, f64, [f64; 2], [f64; 2]);

#[derive(Clone, Copy, Debug)]
struct Straightforward {
    options: MetricsOptions<f64>,
    previous: Option<(f64, f64, f64)>,
    sums: [f64; 7],
    count_after: u64,
    max_after: f64,
    settled_since: Option<f64>,
    max_abs_u: f64,
    filter: Option<Filter>,
    previous_hp: f64,
}

impl Straightforward {
    fn new(options: MetricsOptions<f64>) -> Self {
        Self {
            options,
            previous: None,
            sums: [0.0; 7],
            count_after: 0,
            max_after: 0.0,
            settled_since: None,
            max_abs_u: 0.0,
            filter: None,
            previous_hp: 0.0,
        }
    }

    fn push(&mut self, t: f64, e: f64, u: f64) -> Result<(), Error> {
        finite(t, "t")?;
        finite(e, "e")?;
        finite(u, "u")?;
        let mut next = *self;
        next.add(t, e, u)?;
        if !next.sums.iter().all(|s| s.is_finite()) {
            return Err(Error::Overflow("the metrics' sums"));
        }
        *self = next;
        Ok(())
    }

    fn add(&mut self, t: f64, e: f64, u: f64) -> Result<(), Error> {
        let half = 0.5;
        // [iae, ise, itae, sum_sq_after, control_energy, total_variation_u, high_frequency_energy_u]
        let s = &mut self.sums;
        if let Some((t0, e0, u0)) = self.previous {
            let dt = t - t0;
            positive(dt, "time step")?;
            let (fdt, b0, a1, a2, x, y) = match self.filter {
                Some(f) => {
                    if (dt - f.0).abs() > 1e-6 * f.0 {
                        return Err(Error::OutOfRange {
                            name: "time step",
                            range: "one constant step (to 1e-6 of it)",
                        });
                    }
                    f
                }
                None => {
                    if self.options.cutoff_hz * dt >= 0.5 {
                        return Err(Error::OutOfRange {
                            name: "cutoff_hz",
                            range: "(0, 1 / (2 dt)): below the Nyquist frequency of the samples",
                        });
                    }
                    let d = Butterworth2::new(self.options.cutoff_hz, dt);
                    (dt, d.high_gain, d.a1, d.a2, [u0, u0], [0.0, 0.0])
                }
            };
            let hp = b0 * (u - lit::<f64>(2.0) * x[0] + x[1]) - a1 * y[0] - a2 * y[1];
            self.filter = Some((fdt, b0, a1, a2, [u, x[0]], [hp, y[0]]));
            s[0] += half * dt * (e0.abs() + e.abs());
            s[1] += half * dt * (e0 * e0 + e * e);
            s[2] += half * dt * (t0 * e0.abs() + t * e.abs());
            s[4] += half * dt * (u0 * u0 + u * u);
            s[5] += (u - u0).abs();
            s[6] += half * dt * (self.previous_hp * self.previous_hp + hp * hp);
            self.previous_hp = hp;
        }
        if t >= self.options.after {
            s[3] += e * e;
            self.count_after = self.count_after.saturating_add(1);
            self.max_after = self.max_after.max(e.abs());
        }
        if e.abs() > self.options.band {
            self.settled_since = None;
        } else if self.settled_since.is_none() {
            self.settled_since = Some(t);
        }
        self.max_abs_u = self.max_abs_u.max(u.abs());
        self.previous = Some((t, e, u));
        Ok(())
    }

    fn finish(&self) -> Metrics<f64> {
        let s = self.sums;
        let rms_after = if self.count_after == 0 { 0.0 } else { (s[3] / self.count_after as f64).sqrt() };
        Metrics {
            iae: s[0],
            ise: s[1],
            itae: s[2],
            rms_after,
            max_after: self.max_after,
            settling_time: self.settled_since,
            control_energy: s[4],
            max_abs_u: self.max_abs_u,
            total_variation_u: s[5],
            high_frequency_energy_u: s[6],
        }
    }
}

/// Every field's bits, `settling_time` as NaN when none.
fn bits(m: &Metrics<f64>) -> [u64; 10] {
    [
        m.iae,
        m.ise,
        m.itae,
        m.rms_after,
        m.max_after,
        m.settling_time.unwrap_or(f64::NAN),
        m.control_energy,
        m.max_abs_u,
        m.total_variation_u,
        m.high_frequency_energy_u,
    ]
    .map(f64::to_bits)
}

/// Pushes every sample to both and compares each push's result and the metrics after it.
fn assert_same(options: MetricsOptions<f64>, samples: &[(f64, f64, f64)]) -> usize {
    let (mut acc, mut reference) = (Accumulator::new(options).unwrap(), Straightforward::new(options));
    let mut failures = 0;
    for (k, &(t, e, u)) in samples.iter().enumerate() {
        let before = format!("{acc:?}");
        let (got, want) = (acc.push(t, e, u), reference.push(t, e, u));
        assert_eq!(got, want, "sample {k}: (t, e, u) = ({t}, {e}, {u})");
        if got.is_err() {
            failures += 1;
            assert_eq!(format!("{acc:?}"), before, "sample {k}: a failed push changed the accumulator");
        }
        assert_eq!(bits(&acc.finish()), bits(&reference.finish()), "sample {k}");
    }
    failures
}

/// A run that settles, leaves the band, settles again, crosses `after` on a sample and off one,
/// with a u that switches (the high-pass and the total variation busy).
#[test]
fn push_is_the_straightforward_accumulation_to_the_bit() {
    let dt = 1e-3;
    let samples: Vec<(f64, f64, f64)> = (0..=3000)
        .map(|k| {
            let t = k as f64 * dt;
            let e = 0.5 * (-3.0 * t).exp() * (7.0 * t).cos() + if (1500..1510).contains(&k) { 0.05 } else { 0.0 };
            let u = (20.0 * t).sin() + if k % 2 == 0 { 0.3 } else { -0.3 };
            (t, e, u)
        })
        .collect();
    for after in [0.0, 1.0, 1.0005, 2.0 + 1e-4, 10.0] {
        let options = MetricsOptions { after, band: 0.01, cutoff_hz: 5.0 };
        assert_eq!(assert_same(options, &samples), 0);
        assert_eq!(assert_same(options, &samples[..1]), 0);
        assert_eq!(assert_same(options, &samples[..2]), 0);
    }
}

/// Bad samples at the first, the second and a later push: each refused as the reference refuses
/// it, the accumulator unchanged, and the run goes on from where it was.
#[test]
fn push_fails_as_the_straightforward_accumulation_does() {
    let options = MetricsOptions::new(0.0);
    let good = |k: u32| (f64::from(k) * 1e-3, 0.1, 1.0);
    let cases: [&[(f64, f64, f64)]; 4] = [
        // Non-finite, then an overflowing e^2 at the first sample.
        &[(0.0, f64::NAN, 1.0), (0.0, 1.0, f64::INFINITY), (0.0, 1e200, 1.0), good(0), good(1), good(2)],
        // The second sample: past Nyquist, then a step back in time, then a good one.
        &[good(0), (0.2, 0.1, 1.0), (-1.0, 0.1, 1.0), good(1), good(2)],
        // Later: a changing step, an overflowing u^2 and e^2, then the run goes on.
        &[good(0), good(1), good(2), (3.5e-3, 0.1, 1.0), good(3), (4e-3, 0.1, 1e300), (4e-3, 1e300, 0.0), good(4)],
        // Sums that overflow only in the total variation: u flipping between +-1e308.
        &[(0.0, 0.0, 1.7e308), (1e-3, 0.0, -1.7e308), (2e-3, 0.0, 1.7e308)],
    ];
    let failures: Vec<usize> = cases.iter().map(|c| assert_same(options, c)).collect();
    assert_eq!(failures, [3, 2, 3, 2]);
}
