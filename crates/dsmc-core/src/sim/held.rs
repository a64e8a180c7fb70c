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
    /// x(t_next) from x(t) = `x`, given the acceleration `a1` at (t, x) with the held u (RK4's
    /// first stage, which the sampled loop shares with the measurement) and the plant's time terms
    /// `now` at t; with the time terms at `t_next`, which the next sample shares.
    ///
    /// Step j (from 0) starts at t + j h. Its stages 2 and 3 share the time terms at its start +
    /// h/2; its stage 4 and the next step's first stage share those at t + (j + 1) h, which for the
    /// last step is `t_next` itself (the next sample's time, rounded once). The stages' state
    /// updates and the weights are those of [`super::rk4_from_k1`], in the same order.
    /// Cost: 4 `substeps` - 1 `acceleration_with`, 2 `substeps` `time_terms`, about 20 flops a step.
    #[inline(always)]
    pub(crate) fn advance(&self, x: [R; 2], a1: R, now: &TimeTerms<R>, t_next: R) -> ([R; 2], TimeTerms<R>) {
        let (plant, u, h) = (self.plant, self.u, self.h);
        let (mut x, mut a1, mut start) = (x, a1, *now);
        for j in 1..=self.substeps {
            let mid = plant.time_terms(start.t + h * lit::<R>(0.5));
            let end_time = if j == self.substeps { t_next } else { now.t + lit::<R>(f64::from(j)) * h };
            let end = plant.time_terms(end_time);
            x = rk4_held(x, a1, h, |x1, x2, time| plant.acceleration_with(time, x1, x2, u), &mid, &end);
            if j < self.substeps {
                a1 = plant.acceleration_with(&end, x[0], x[1], u);
            }
            start = end;
        }
        (x, start)
    }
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
