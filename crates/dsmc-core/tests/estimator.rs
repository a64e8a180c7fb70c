//! The estimators of position-only control against what cannot share their bugs: exact derivatives
//! of polynomials and sines, the accuracy orders Livne and Levant prove for sampled, noisy signals,
//! f32 against f64, and the closed loop on estimates against the closed loop on the true state.

mod common;

use dsmc_core::estimator::Estimated;
use dsmc_core::estimator::hdd::nonrecursive_gains;
use dsmc_core::noise::{NoiseLevels, Noisy, SplitMix64};
use dsmc_core::{
    AccelerationSource, Config, Controller, Differentiator, Error, Estimator, FilteredDifference,
    InvertedPendulum, Mode, Model, Observer, Plant, Reference, Sample, SimConfig, Sine, simulate,
};

/// The largest |z_i - f^(i)| over t in [from, to] of a differentiator of order n and constant L fed
/// f(t_j) + noise_j every tau.
fn worst_errors(
    n: usize,
    lipschitz: f64,
    tau: f64,
    (from, to): (f64, f64),
    f: impl Fn(f64) -> [f64; 6],
    mut noise: impl FnMut() -> f64,
) -> [f64; 6] {
    let mut d = Differentiator::new(n, lipschitz).unwrap();
    let mut worst = [0.0; 6];
    let steps = (to / tau).round() as usize;
    for j in 0..=steps {
        let t = j as f64 * tau;
        let exact = f(t);
        if t >= from {
            for i in 0..=n {
                worst[i] = f64::max(worst[i], (d.derivative(i) - exact[i]).abs());
            }
        }
        d.update(exact[0] + noise(), tau).unwrap();
    }
    worst
}

fn sine(t: f64) -> [f64; 6] {
    let (s, c) = t.sin_cos();
    [s, c, -s, -c, s, c]
}

#[test]
fn gains_are_levants_nonrecursive_table() {
    let expected: [&[f64]; 5] = [
        &[1.1, 1.5],
        &[1.1, 2.12, 2.0],
        &[1.1, 3.06, 4.16, 3.0],
        &[1.1, 4.57, 9.30, 10.03, 5.0],
        &[1.1, 6.75, 20.26, 32.24, 23.72, 7.0],
    ];
    for (n, row) in (1..=5).zip(expected) {
        let g = nonrecursive_gains(n);
        for (i, &value) in row.iter().enumerate() {
            assert!((g[i] - value).abs() < 0.006, "n = {n}: lambda~_{i} = {} against {value}", g[i]);
        }
    }
}

/// On a polynomial of degree n the Taylor terms of the HDD are exact: once the error reaches 0 it
/// f = 1 - t + t^2 / 2 + t^3 / 3 - t^4 / 4 truncated to degree n, and its derivatives.
fn polynomial(n: usize) -> impl Fn(f64) -> [f64; 6] {
    move |t| {
        let c = [1.0, -1.0, 0.5, 1.0 / 3.0, -0.25];
        core::array::from_fn(|i| {
            (i..=n)
                .map(|k| c[k] * (0..i).map(|m| (k - m) as f64).product::<f64>() * t.powi((k - i) as i32))
                .sum()
        })
    }
}

/// On a polynomial of degree n, f^(n+1) = 0 <= L for any L: from rest (z = (f(0), 0, ...)) the HDD
/// converges in finite time into its discretization band and stays there: the error after 5 s is
/// a small fraction of the initial one and as large over 20 s as over 10 s, nothing drifts. (The
/// band's size mu_i L tau^(n + 1 - i) has a constant the theorem does not give; its order in tau is
/// checked on a sine, `sampling_error_falls_at_the_proven_order`.) Up to degree 3: the quartic
/// reaches 4e4 by 20 s, where f64's rounding is noise of 4e-12 that widens the band by itself.
#[test]
fn a_polynomial_of_degree_n_converges_and_stays_in_its_band() {
    for n in 1..=3 {
        let p = polynomial(n);
        let (tau, l) = (1e-3_f64, 10.0);
        let ten = worst_errors(n, l, tau, (5.0, 10.0), &p, || 0.0);
        let twenty = worst_errors(n, l, tau, (5.0, 20.0), &p, || 0.0);
        for i in 0..=n {
            if i > 0 {
                assert!(ten[i] < 0.1 * p(0.0)[i].abs(), "n = {n}, z_{i}: {:e} has not converged", ten[i]);
            }
            let rounding = 1e-14 * p(20.0)[i].abs();
            assert!(
                twenty[i] <= 1.5 * ten[i] + rounding,
                "n = {n}, z_{i}: {} over 20 s, {} over 10 s",
                twenty[i],
                ten[i]
            );
        }
    }
}

/// The discretization is homogeneous, as Livne and Levant require: the signal slowed down by 2
/// (f(t / 2) sampled every 2 tau, L / 2^(n + 1)) gives z_i / 2^i, to rounding. Every power of tau
/// and of L in the gains and Taylor terms has to be right for this to hold.
#[test]
fn the_discretization_is_homogeneous() {
    for n in 1..=5 {
        let (tau, l) = (1e-3, 3.0);
        let mut d = Differentiator::new(n, l).unwrap();
        let mut slow = Differentiator::new(n, l / 2f64.powi(n as i32 + 1)).unwrap();
        for j in 0..5000 {
            let f = (j as f64 * tau).sin() + 0.1 * (3.0 * j as f64 * tau).cos();
            d.update(f, tau).unwrap();
            slow.update(f, 2.0 * tau).unwrap();
            for i in 0..=n {
                let (a, b) = (d.derivative(i), slow.derivative(i) * 2f64.powi(i as i32));
                assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs()), "n = {n}, step {j}, z_{i}: {a} against {b}");
            }
        }
    }
}

/// Noise-free samples of sin t: after convergence the error of z_i scales as tau^(n + 1 - i), the
/// HDD's (plain Euler would give tau^1 for every i once n >= 2).
#[test]
fn sampling_error_falls_at_the_proven_order() {
    for n in 1..=3 {
        let at = |tau: f64| worst_errors(n, 2.0, tau, (20.0, 40.0), sine, || 0.0);
        let (coarse, fine) = (at(0.01), at(0.005));
        for i in 0..=n {
            let order = (coarse[i] / fine[i]).log2();
            let expected = (n + 1 - i) as f64;
            assert!((order - expected).abs() < 0.6, "n = {n}, z_{i}: order {order:.2}, expected {expected}");
        }
    }
}

/// Bounded noise eps: the error of z_i grows as eps^((n + 1 - i) / (n + 1)) (rho = (eps / L)^(1 / (n + 1)),
/// error L rho^(n + 1 - i)): 64 times the noise makes z_1 of order 2 16 times worse and z_2 4 times.
#[test]
fn noise_error_grows_at_the_proven_order() {
    let n = 2;
    let mut rng = SplitMix64::new(3);
    let mut at = |eps: f64| {
        let uniform = |rng: &mut SplitMix64| (rng.next_u64() >> 11) as f64 / 9_007_199_254_740_992.0;
        worst_errors(n, 2.0, 1e-4, (20.0, 40.0), sine, || eps * (2.0 * uniform(&mut rng) - 1.0))
    };
    let (small, large) = (at(1e-7), at(64e-7));
    for i in 1..=n {
        let exponent = (large[i] / small[i]).ln() / 64.0_f64.ln();
        let expected = (n + 1 - i) as f64 / (n + 1) as f64;
        assert!(
            (exponent - expected).abs() < 0.15,
            "z_{i}: eps exponent {exponent:.3}, expected {expected:.3}"
        );
    }
    // Quantization is bounded noise eps = q / 2: z_2 within a small multiple of L rho, rho = (eps / L)^(1/3).
    let q = 1e-5;
    let quantize = |t: f64| {
        let mut v = sine(t);
        v[0] = (v[0] / q).round() * q;
        v
    };
    let quantized = worst_errors(n, 2.0, 1e-4, (20.0, 40.0), quantize, || 0.0);
    let l_rho = 2.0 * (q / 2.0 / 2.0_f64).powf(1.0 / 3.0);
    assert!(quantized[2] < 5.0 * l_rho, "z_2 under quantization {}, L rho = {l_rho}", quantized[2]);
}

/// f32 against f64: the f32 differentiator strays from the f64 one as the f64 one strays under
/// noise of f32's rounding size (uniform, 2^-24): rounding acts as such noise, nothing more.
#[test]
fn f32_agrees_with_f64() {
    let run = |noise: &mut dyn FnMut() -> f64, single: bool| {
        let mut d64 = Differentiator::<f64>::new(2, 2.0).unwrap();
        let mut d32 = Differentiator::<f32>::new(2, 2.0).unwrap();
        let mut out = Vec::new();
        for j in 0..20_000 {
            let f = (j as f64 * 1e-3).sin();
            if single {
                d32.update(f as f32, 1e-3).unwrap();
                out.push([0, 1, 2].map(|i| f64::from(d32.derivative(i))));
            } else {
                d64.update(f + noise(), 1e-3).unwrap();
                out.push([0, 1, 2].map(|i| d64.derivative(i)));
            }
        }
        out
    };
    let mut rng = SplitMix64::new(5);
    let mut rounding_noise =
        || f64::from(f32::EPSILON) * ((rng.next_u64() >> 11) as f64 / 9_007_199_254_740_992.0 - 0.5);
    let clean = run(&mut || 0.0, false);
    let noisy = run(&mut rounding_noise, false);
    let single = run(&mut || 0.0, true);
    let deviation = |a: &[[f64; 3]], i: usize| {
        a.iter().zip(&clean).skip(10_000).map(|(p, q)| (p[i] - q[i]).abs()).fold(0.0, f64::max)
    };
    for i in 0..3 {
        let (f32_deviation, noise_deviation) = (deviation(&single, i), deviation(&noisy, i));
        eprintln!("z_{i}: f32 {f32_deviation:.2e}, f64 under rounding-sized noise {noise_deviation:.2e}");
        assert!(f32_deviation < 3.0 * noise_deviation, "z_{i}: {f32_deviation} against {noise_deviation}");
    }
}

#[test]
fn bad_input_is_an_error_and_changes_nothing() {
    let order = Error::OutOfRange {
        name: "order",
        range: "1 ..= 7 with the filtering order (from 2 for the observer)",
    };
    assert_eq!(Differentiator::<f64>::new(0, 1.0).unwrap_err(), order);
    assert_eq!(Differentiator::<f64>::new(8, 1.0).unwrap_err(), order);
    assert_eq!(Differentiator::<f64>::filtering(5, 3, 1.0).unwrap_err(), order);
    assert!(Observer::<f64>::new(1, 1.0).is_err());
    assert_eq!(Differentiator::<f64>::new(2, 0.0).unwrap_err(), Error::NotPositive("lipschitz"));
    assert_eq!(Differentiator::<f64>::new(2, f64::NAN).unwrap_err(), Error::NonFinite("lipschitz"));
    assert!(FilteredDifference::<f64>::new(600.0, 1e-3).is_err(), "above Nyquist");
    let mut d = Differentiator::new(2, 5.0).unwrap();
    d.update(0.3, 1e-3).unwrap();
    let before = d;
    assert_eq!(d.update(f64::NAN, 1e-3), Err(Error::NonFinite("x1")));
    assert_eq!(d.update(0.3, -1e-3), Err(Error::NotPositive("dt")));
    assert_eq!(d.start_at(&[0.0, f64::INFINITY]), Err(Error::NonFinite("initial estimate")));
    assert_eq!(d, before);
}

/// E1 (issue 24): orders near `usize::MAX` (a tampered pickle, a C caller's `0xFFFFFFFF` on a 32-bit
/// target) are errors: before, order + filtering wrapped into range (order 255 or 0 stored, a
/// velocity stuck at 0) or, in a debug build, panicked with "attempt to add with overflow".
#[test]
fn orders_that_overflow_are_errors_not_wraps() {
    let order = Error::OutOfRange {
        name: "order",
        range: "1 ..= 7 with the filtering order (from 2 for the observer)",
    };
    let huge = [usize::MAX, usize::MAX - 1, usize::MAX - 6, u32::MAX as usize, 1 << 63];
    for &big in &huge {
        for (n, nf) in [(big, 1), (1, big), (big, big), (big, 0), (2, big)] {
            assert_eq!(Differentiator::<f64>::filtering(n, nf, 1.0).unwrap_err(), order, "{n}, {nf}");
            assert_eq!(Differentiator::<f32>::filtering(n, nf, 1.0).unwrap_err(), order, "{n}, {nf}");
            assert_eq!(Observer::<f64>::filtering(n, nf, 1.0).unwrap_err(), order, "{n}, {nf}");
            assert_eq!(Observer::<f32>::filtering(n, nf, 1.0).unwrap_err(), order, "{n}, {nf}");
        }
    }
    // Every sum that wraps to 0 ..= 7 (the old check's blind spot) for each filtering order.
    for nf in 0..=7usize {
        for total in 0..=7usize {
            let n = total.wrapping_sub(nf);
            if n > 7 {
                assert_eq!(Differentiator::<f64>::filtering(n, nf, 1.0).unwrap_err(), order, "{n}, {nf}");
            }
        }
    }
}

/// The observer on a plant whose disturbance the test knows: x1'' = f + b u + d with f = -4 x1,
/// b = 2, d = 0.5 sin 2t + 0.3 (|d'| <= 1, L = 2). x2^ and d^ converge, their errors shrinking with
/// tau as the HDD's bounds say (tau^2 for x2, tau for d).
#[test]
fn the_observer_estimates_velocity_and_disturbance() {
    let run = |tau: f64| {
        let mut o = Observer::new(2, 2.0).unwrap();
        let (mut x, mut worst): ([f64; 2], _) = ([0.2, 0.0], [0.0_f64; 2]);
        let d = |t: f64| 0.5 * (2.0 * t).sin() + 0.3;
        for j in 0..(30.0 / tau) as usize {
            let t = j as f64 * tau;
            let u = (0.7 * t).sin();
            if t > 10.0 {
                worst[0] = f64::max(worst[0], (o.velocity() - x[1]).abs());
                worst[1] = f64::max(worst[1], (o.disturbance() - d(t)).abs());
            }
            let model = Model { f: -4.0 * x[0], b: 2.0, ..Model::default() };
            o.update(x[0], tau, &model, u).unwrap();
            x = dsmc_core::sim::rk4(t, &x, tau, |t, x| Ok::<_, Error>([x[1], -4.0 * x[0] + 2.0 * u + d(t)]))
                .unwrap();
        }
        worst
    };
    let (coarse, fine) = (run(0.01), run(0.005));
    eprintln!(
        "observer: |x2^ - x2| {:.2e} -> {:.2e}, |d^ - d| {:.2e} -> {:.2e}",
        coarse[0], fine[0], coarse[1], fine[1]
    );
    assert!(fine[1] < 0.1 && coarse[1] / fine[1] > 1.6, "d^: {coarse:?} {fine:?}");
    assert!(fine[0] < 1e-3 && coarse[0] / fine[0] > 2.5, "x2^: {coarse:?} {fine:?}");
}

/// The filtered difference is exact on a ramp once its filters settle: a consistent linear
/// estimator, the baseline the others are compared with.
#[test]
fn the_filtered_difference_follows_a_ramp() {
    let mut f = FilteredDifference::new(20.0, 1e-3).unwrap();
    for j in 0..2000 {
        f.update(0.3 * j as f64 * 1e-3 + 1.0, 1e-3).unwrap();
    }
    let (v, a) = f.estimates();
    assert!((v - 0.3).abs() < 1e-9 && a.abs() < 1e-6, "v {v}, a {a}");
}

/// The paper's closed loop on x1 alone, through the differentiator and through the observer (no
/// noise), against the same loop on the true state and acceleration: after the warm-up the
/// tracking error stays within a small multiple of the full-state one.
#[test]
fn the_loop_on_estimates_tracks_like_the_loop_on_the_true_state() {
    let sim = SimConfig::over(10.0, 1e-3, Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured)
        .unwrap();
    let plant = InvertedPendulum::paper();
    let max_after_2 = |samples: &[Sample<f64>]| {
        samples.iter().filter(|p| p.t >= 2.0).map(|p| (p.x1 - p.reference.r).abs()).fold(0.0, f64::max)
    };
    let run = |c: &mut dyn FnMut(&mut Vec<Sample<f64>>)| {
        let mut samples = Vec::new();
        c(&mut samples);
        max_after_2(&samples)
    };
    let controller = Controller::new(Config::paper(1.0)).unwrap();
    let differentiator = Estimator::Differentiator(Differentiator::new(2, 1000.0).unwrap());
    let observer = Estimator::Observer(Observer::new(2, 5.0).unwrap());
    let truth = run(&mut |s| {
        simulate(&mut controller.clone(), &plant, &Sine::paper(), [0.5, -1.0], &sim, |p| s.push(*p)).unwrap();
    });
    let on = |estimator: Estimator<f64>| {
        let mut c = Estimated::new(controller, estimator, 50);
        let mut samples = Vec::new();
        simulate(&mut c, &plant, &Sine::paper(), [0.5, -1.0], &sim, |p| samples.push(*p)).unwrap();
        max_after_2(&samples)
    };
    let (d, o) = (on(differentiator), on(observer));
    eprintln!("max |e| after 2 s: true state {truth:.2e}, differentiator {d:.2e}, observer {o:.2e}");
    assert!(d < 3.0 * truth && o < 3.0 * truth, "true {truth}, differentiator {d}, observer {o}");
    // Composed with noise and an encoder: noise first, then the estimator, as the sensors would.
    let levels =
        NoiseLevels { x1: 1e-3, x2: 0.0, acceleration: 0.0, quantization: std::f64::consts::TAU / 4096.0 };
    let mut noisy = Noisy::new(Estimated::new(controller, observer, 50), levels, 1).unwrap();
    let mut worst = 0.0_f64;
    simulate(&mut noisy, &plant, &Sine::paper(), [0.5, -1.0], &sim, |p| {
        if p.t >= 2.0 {
            worst = worst.max((p.x1 - p.reference.r).abs());
        }
    })
    .unwrap();
    assert!(worst < 2e-2, "through noise and the encoder: {worst}");
}

/// `Controller::step_estimated` is the step of `Estimated` without the simulator: the same outputs.
#[test]
fn step_estimated_is_one_sample_of_the_simulated_loop() {
    let plant = InvertedPendulum::paper();
    let reference = Sine::paper();
    let mut controller = Controller::new(Config::paper(1.0)).unwrap();
    let mut estimator = Estimator::Observer(Observer::new(2, 5.0).unwrap());
    let mut wrapped = Estimated::new(controller, estimator, 0);
    let sim = SimConfig::over(1.0, 1e-3, Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured)
        .unwrap();
    let mut recorded = Vec::new();
    simulate(&mut wrapped, &plant, &reference, [0.5, -1.0], &sim, |p| recorded.push(*p)).unwrap();
    for p in &recorded {
        let model = plant.model(p.t, p.x1, estimator.velocity());
        let out = controller.step_estimated(&mut estimator, p.x1, &reference.at(p.t), &model, 1e-3).unwrap();
        assert_eq!(out, p.output, "t = {}", p.t);
    }
}
