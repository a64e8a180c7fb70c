//! The paper's closed loop (Section 4): invariants it proves, tracking within a bound derived from the
//! disturbance, and agreement with independent integrations and with f32.

mod common;

use common::{SAMPLED, f, paper_run};
use dsmc_core::{AccelerationSource::*, Config, Gains, InvertedPendulum, Mode, Sample};

const T: f64 = 1.0;

fn paper(t: f64) -> Config<f64> {
    Config::paper(t)
}

#[test]
fn s_and_sigma_start_at_zero() {
    for mode in [Mode::Continuous, SAMPLED] {
        for source in [Measured, Nominal] {
            let run = paper_run(paper(T), 0.01, 1e-3, mode, source);
            let o = &run[0].output;
            // Remark 2: s(0) = s'(0) = sigma(0) = 0; here up to the rounding of e0 - l(0) (|e| < 2).
            assert!(
                o.s.abs() < 1e-15 && o.s_dot.abs() < 1e-14 && o.sigma.abs() < 1e-14,
                "{mode:?} {source:?}: {o:?}"
            );
        }
    }
}

/// The largest |u(t + dt) - u(t)| of a run.
fn max_jump(run: &[Sample<f64>]) -> f64 {
    run.windows(2).map(|w| (w[1].output.u - w[0].output.u).abs()).fold(0.0, f64::max)
}

#[test]
fn u_is_continuous_even_with_the_sign_function() {
    // u is the integral of a bounded u': its steps shrink in proportion to dt. Sign switching inside
    // u itself would instead give jumps of the size of chi^ that do not shrink.
    let mut config = paper(T);
    config.switching = dsmc_core::Switching::Sign;
    for mode in [Mode::Continuous, SAMPLED] {
        let coarse = max_jump(&paper_run(config, 10.0, 1e-3, mode, Measured));
        let fine = max_jump(&paper_run(config, 10.0, 1e-4, mode, Measured));
        assert!(fine < 0.2 * coarse, "{mode:?}: max |du| {coarse} at dt 1e-3, {fine} at dt 1e-4");
        assert!(coarse < 0.1, "{mode:?}: max |du| {coarse} N per ms");
    }
}

#[test]
fn chi_hat_never_decreases() {
    for mode in [Mode::Continuous, SAMPLED] {
        let run = paper_run(paper(T), 10.0, 1e-3, mode, Measured);
        assert!(run.windows(2).all(|w| w[1].output.chi_hat >= w[0].output.chi_hat));
        assert!(run.last().unwrap().output.chi_hat > 0.5, "chi^ adapts");
    }
}

/// L1 norm of the impulse response of p / (kd p^2 + kp p + ki), the map sigma -> s of eq. (11)
/// (zero initial conditions, since s(0) = int(s)(0) = sigma(0) = 0). Real roots -a, -b.
/// Computed from the impulse response: kd w'' + kp w' + ki w = delta, h = w', by a fine RK4 of its own.
fn l1_sigma_to_s(g: &Gains<f64>) -> f64 {
    let h = 1e-4;
    let rhs = |w: [f64; 2]| [w[1], -(g.kp * w[1] + g.ki * w[0]) / g.kd];
    let (mut w, mut norm) = ([0.0, 1.0 / g.kd], 0.0);
    for _ in 0..(60.0 / h) as usize {
        let k1 = rhs(w);
        let k2 = rhs([w[0] + 0.5 * h * k1[0], w[1] + 0.5 * h * k1[1]]);
        let k3 = rhs([w[0] + 0.5 * h * k2[0], w[1] + 0.5 * h * k2[1]]);
        let k4 = rhs([w[0] + h * k3[0], w[1] + h * k3[1]]);
        let next = [0, 1].map(|i| w[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
        norm += 0.5 * h * (w[1].abs() + next[1].abs());
        w = next;
    }
    norm
}

#[test]
fn l1_norm_of_sigma_to_s_matches_its_closed_form() {
    // Paper gains: real roots a, b; h(t) = (b e^-bt - a e^-at) / (kd (b - a)) changes sign once, at t*.
    let g = Gains::<f64>::paper();
    let disc = (g.kp * g.kp - 4.0 * g.kd * g.ki).sqrt();
    let (a, b) = ((g.kp - disc) / (2.0 * g.kd), (g.kp + disc) / (2.0 * g.kd));
    let t_star = (b / a).ln() / (b - a);
    let closed = 2.0 * ((-a * t_star).exp() - (-b * t_star).exp()) / (g.kd * (b - a));
    assert!((l1_sigma_to_s(&g) - closed).abs() < 1e-6, "{} vs {closed}", l1_sigma_to_s(&g));
}

/// The largest sigma allowed by the reaching law: outside gamma |sigma| + kappa |sigma|^eta = max|Lambda|,
/// sigma sigma' < 0 (the chi^ term only helps), and sigma(0) = 0.
fn sigma_bound(g: &Gains<f64>, lambda_max: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, lambda_max / g.gamma);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g.gamma * mid + g.kappa * mid.powf(g.eta) < lambda_max { lo = mid } else { hi = mid }
    }
    hi
}

/// max |Lambda| along a run: Lambda = (kp g2 + kd g1) d + kd g2 d' (eq. 14), with d from the plant's
/// disturbance at the recorded states and d' by central differences.
fn lambda_max(run: &[Sample<f64>], g: &Gains<f64>, mode: Mode) -> f64 {
    let disturbance = InvertedPendulum::<f64>::paper().disturbance;
    // The u the plant saw at sample k: the state in continuous mode; in sampled mode the output of
    // the previous sample (sample k's own output is u(t_k + dt), held from t_k on), u(0) = 0 at k = 0.
    let seen = |k: usize| match mode {
        Mode::Continuous => run[k].output.u,
        Mode::Sampled { .. } => k.checked_sub(1).map_or(0.0, |j| run[j].output.u),
    };
    let d: Vec<f64> = run.iter().enumerate().map(|(k, p)| disturbance.eval(p.t, p.x1, seen(k))).collect();
    (1..run.len() - 1)
        .map(|k| {
            let d_dot = (d[k + 1] - d[k - 1]) / (run[k + 1].t - run[k - 1].t);
            ((g.kp * g.g2 + g.kd * g.g1) * d[k] + g.kd * g.g2 * d_dot).abs()
        })
        .fold(0.0, f64::max)
}

/// After T the terminal function is zero and e = h2 * h1 * sigma with zero initial conditions, so
/// |e| <= ||h2||_1 ||h1||_1 sup|sigma|, with ||h2||_1 = 1 / g1 for s = g1 e + g2 e'.
/// The sigma bound rests on sigma' = Lambda - reaching - switching, exact in continuous time; the
/// sampled controller (explicit Euler, u held) perturbs it by O(dt), and the test checks that the
/// same bound still holds there at dt = 1 ms rather than assuming it.
#[test]
fn tracks_within_the_bound_derived_from_the_disturbance() {
    let config = paper(T);
    let g = config.gains;
    for mode in [Mode::Continuous, SAMPLED] {
        let run = paper_run(config, 10.0, 1e-3, mode, Measured);
        let sigma_max = sigma_bound(&g, lambda_max(&run, &g, mode));
        let observed_sigma = run.iter().map(|p| p.output.sigma.abs()).fold(0.0, f64::max);
        assert!(observed_sigma <= sigma_max, "{mode:?}: |sigma| {observed_sigma} > bound {sigma_max}");
        let e_bound = l1_sigma_to_s(&g) / g.g1 * sigma_max;
        let e_max = run.iter().filter(|p| p.t >= T + 1.0).map(|p| p.output.e.abs()).fold(0.0, f64::max);
        eprintln!(
            "{mode:?}: max|e| after T+1 = {e_max:.5} rad, bound {e_bound:.5}, sup|sigma| {observed_sigma:.4} <= {sigma_max:.4}"
        );
        assert!(e_max <= e_bound, "{mode:?}: max |e| {e_max} above the derived bound {e_bound}");
        assert!(e_bound < 0.05, "the bound itself is tracking-grade: {e_bound}");
    }
}

/// max |x1| difference at the times common to a run at dt and one at dt / n, for t in `window`.
fn max_x1_difference_in(
    a: &[Sample<f64>],
    b: &[Sample<f64>],
    n: usize,
    window: core::ops::Range<f64>,
) -> f64 {
    a.iter()
        .zip(b.iter().step_by(n))
        .filter(|(p, _)| window.contains(&p.t))
        .map(|(p, q)| (p.x1 - q.x1).abs())
        .fold(0.0, f64::max)
}

fn max_x1_difference(a: &[Sample<f64>], b: &[Sample<f64>], n: usize) -> f64 {
    max_x1_difference_in(a, b, n, 0.0..f64::INFINITY)
}

#[test]
fn continuous_mode_converges_under_step_refinement() {
    let config = paper(T);
    let runs: Vec<_> = [1e-3, 5e-4, 2.5e-4]
        .iter()
        .map(|&dt| paper_run(config, 10.0, dt, Mode::Continuous, Measured))
        .collect();
    let before = |a: usize, b: usize| max_x1_difference_in(&runs[a], &runs[b], 2, 0.0..T);
    let (b1, b2) = (before(0, 1), before(1, 2));
    let d1 = max_x1_difference(&runs[0], &runs[1], 2);
    let d2 = max_x1_difference(&runs[1], &runs[2], 2);
    eprintln!(
        "RK4 before T: {b1:.3e}, {b2:.3e} (ratio {:.1}); whole run: {d1:.3e}, {d2:.3e} (ratio {:.2})",
        b1 / b2,
        d1 / d2
    );
    // Before T the right-hand side is smooth but for the saturation kink and |sigma|^eta at 0, so the
    // error falls faster than second order. The quintic's l''' jumps at T (Assumption 1 only asks
    // for l, l', l'' to vanish), and the step that meets T makes a local error O(dt): the whole run
    // converges at first order, the error halving with dt.
    // |sigma|^eta is not Lipschitz at 0: each zero crossing costs O(dt^(1 + eta)), ratio 2^1.6 = 3.0.
    assert!(b1 / b2 > 2.5 && b1 < 1e-6, "before T: {b1} then {b2}");
    assert!(d1 / d2 > 1.8 && d1 < 1e-4, "whole run: {d1} then {d2}");
}

#[test]
fn sampled_mode_converges_to_continuous_mode() {
    // The sampled controller integrates by explicit Euler and holds u: an O(dt) perturbation.
    let config = paper(T);
    let cont = paper_run(config, 10.0, 1e-4, Mode::Continuous, Measured);
    let coarse = max_x1_difference(&paper_run(config, 10.0, 1e-3, SAMPLED, Measured), &cont, 10);
    let fine = max_x1_difference(&paper_run(config, 10.0, 1e-4, SAMPLED, Measured), &cont, 1);
    eprintln!("sampled vs continuous: {coarse:.3e} at dt 1e-3, {fine:.3e} at dt 1e-4");
    assert!(fine < 0.2 * coarse && coarse < 1e-3, "coarse {coarse}, fine {fine}");
}

#[test]
fn f32_agrees_with_f64() {
    let run64 = paper_run(paper(T), 10.0, 1e-3, SAMPLED, Measured);
    let run32 = paper_run(Config::<f32>::paper(T as f32), 10.0, 1e-3, SAMPLED, Measured);
    let dx = run64.iter().zip(&run32).map(|(a, b)| (a.x1 - f(b.x1)).abs()).fold(0.0, f64::max);
    let du = run64.iter().zip(&run32).map(|(a, b)| (a.output.u - f(b.output.u)).abs()).fold(0.0, f64::max);
    eprintln!("f32 vs f64: max |dx1| {dx:.3e} rad, max |du| {du:.3e} N");
    // The loop contracts (sigma -> 0 exponentially), so per-step rounding (eps_f32 ~ 6e-8 relative on
    // terms up to ~1e2 in u', ~1e-5 in u per step times dt) does not accumulate past a few hundred
    // steps' worth: ~1e-4 N in u and, through the plant's gain, ~1e-5 rad in x1.
    assert!(dx < 1e-4 && du < 1e-3, "dx {dx}, du {du}");
}

#[test]
fn kd_and_g2_other_than_one_still_track() {
    // Gains other than the paper's still track within the derived bound (a missing kd in the law's
    // factor is caught by tests/law.rs, not here: the bound follows the run).
    let mut config = Config::<f64>::paper(2.0);
    config.gains.kd = 2.0;
    config.gains.g2 = 1.2;
    let run = paper_run(config, 10.0, 1e-3, Mode::Continuous, Measured);
    assert!(run[0].output.sigma.abs() < 1e-14);
    let g = config.gains;
    let e_bound = l1_sigma_to_s(&g) / g.g1 * sigma_bound(&g, lambda_max(&run, &g, Mode::Continuous));
    let e_max = run.iter().filter(|p| p.t >= 3.0).map(|p| p.output.e.abs()).fold(0.0, f64::max);
    eprintln!("kd 2, g2 1.2: max|e| {e_max:.5}, bound {e_bound:.5}");
    assert!(e_max <= e_bound);
}
