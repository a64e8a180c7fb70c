//! The plant over one sample with u held: RK4 in `substeps` steps, unrolled for the state
//! (x1, x2), each time term of the plant evaluated once per instant.

use crate::Real;
use crate::plant::{Plant, TimeTerms};
use crate::real::lit;

/// The plant under a held u: `substeps` RK4 steps of `h` a sample.
pub(crate) struct Held<'a, R, P> {
    /// The plant.
    pub plant: &'a P,
    /// The control held over the sample.
    pub u: R,
    /// The RK4 step, dt / substeps (as the caller rounds it).
    pub h: R,
    /// RK4 steps a sample, >= 1.
    pub substeps: u32,
}

impl<R: Real, P: Plant<R>> Held<'_, R, P> {
    /// x(t + dt) from x(t) = `x`, given the acceleration `a1` at (t, x) with the held u (RK4's
    /// first stage, which the sampled loop shares with the measurement) and the plant's time terms
    /// `now` at t; with the time terms of the last stage, which the next sample shares if its time
    /// is the same number.
    ///
    /// Step j (from 0) starts at t + j h (t itself for j = 0) and ends at that start + h, as
    /// [`super::rk4`] takes them: stages 2 and 3 share the time terms at the start + h/2, and the
    /// next step's first stage shares the last stage's where the two times are equal. The stages'
    /// state updates and weights are those of [`super::rk4_from_k1`], in the same order, so the
    /// result is theirs to the bit.
    /// Cost: 4 `substeps` - 1 `acceleration_with`, 2 `substeps` `time_terms` (or fewer), about
    /// 20 flops a step.
    #[inline(always)]
    pub(crate) fn advance(&self, x: [R; 2], a1: R, now: &TimeTerms<R>) -> ([R; 2], TimeTerms<R>) {
        let (plant, u, h) = (self.plant, self.u, self.h);
        let (mut x, mut a1, mut start, mut end) = (x, a1, *now, *now);
        for j in 0..self.substeps {
            if j > 0 {
                start = at(plant, now.t + lit::<R>(f64::from(j)) * h, &end);
                a1 = plant.acceleration_with(&start, x[0], x[1], u);
            }
            let mid = plant.time_terms(start.t + h * lit::<R>(0.5));
            end = plant.time_terms(start.t + h);
            x = rk4_held(x, a1, h, |x1, x2, time| plant.acceleration_with(time, x1, x2, u), &mid, &end);
        }
        (x, end)
    }
}

/// The plant's time terms at `t`: `known` if they are at that t, else evaluated.
#[inline(always)]
pub(crate) fn at<R: Real, P: Plant<R>>(plant: &P, t: R, known: &TimeTerms<R>) -> TimeTerms<R> {
    if known.t == t { *known } else { plant.time_terms(t) }
}

/// One RK4 step of x1' = x2, x2' = acceleration(x1, x2) over h from `x` with the first stage's
/// acceleration `a1`: stages 2 and 3 at the time terms `mid`, stage 4 at `end`.
#[inline(always)]
fn rk4_held<R: Real>(
    x: [R; 2],
    a1: R,
    h: R,
    acceleration: impl Fn(R, R, &TimeTerms<R>) -> R,
    mid: &TimeTerms<R>,
    end: &TimeTerms<R>,
) -> [R; 2] {
    let half = h * lit::<R>(0.5);
    let k1 = [x[1], a1];
    let y2 = [x[0] + half * k1[0], x[1] + half * k1[1]];
    let k2 = [y2[1], acceleration(y2[0], y2[1], mid)];
    let y3 = [x[0] + half * k2[0], x[1] + half * k2[1]];
    let k3 = [y3[1], acceleration(y3[0], y3[1], mid)];
    let y4 = [x[0] + h * k3[0], x[1] + h * k3[1]];
    let k4 = [y4[1], acceleration(y4[0], y4[1], end)];
    let (sixth, two) = (h / lit::<R>(6.0), lit::<R>(2.0));
    let slope = |i: usize| (k1[i] + two * (k2[i] + k3[i])) + k4[i];
    [x[0] + sixth * slope(0), x[1] + sixth * slope(1)]
}
