//! The N-channel controller on the two-link arm (issue 6): it tracks a smooth joint trajectory under
//! the arm's disturbance torque, within a bound derived from the boundary layer once chi^ has adapted.

mod common;

use common::sigma_to_error_l1;
use dsmc_core::multi::simulate;
use dsmc_core::{
    AccelerationSource, Adaptation, Config, DriftGuard, Mode, MultiConfig, MultiController, MultiPlant,
    MultiSample, SimConfig, Sine, Switching, TwoLinkArm,
};
use nalgebra::SMatrix;

/// Shoulder 0.5 sin(t) about horizontal, elbow 0.4 + 0.3 sin(1.5 t); the arm starts 0.2 rad off.
fn reference() -> [Sine<f64>; 2] {
    [
        Sine { amplitude: 0.5, omega: 1.0, phase: 0.0, offset: 0.0 },
        Sine { amplitude: 0.3, omega: 1.5, phase: 0.0, offset: 0.4 },
    ]
}

/// The paper's gains with psi = 50: the arm's disturbance reaches the joints through M^-1, so its
/// Lambda is about ten times the pendulum's, and psi = 4.5 takes most of the run to adapt.
fn arm_config() -> Config<f64> {
    let mut config = Config::paper(1.0);
    config.adaptation = Adaptation::Adaptive { psi: 50.0, chi_hat0: 0.0, guard: DriftGuard::none() };
    config
}

fn run(mode: Mode, source: AccelerationSource) -> Vec<MultiSample<f64, 2>> {
    let mut c = MultiController::new(MultiConfig::shared(arm_config())).unwrap();
    let sim = SimConfig::over(15.0, 1e-3, mode, source).unwrap();
    let mut out = Vec::new();
    let x0 = SMatrix::<f64, 2, 2>::new(0.2, 0.0, 0.6, 0.0);
    simulate(&mut c, &TwoLinkArm::standard(), &reference(), x0, &sim, |s| out.push(*s)).unwrap();
    out
}

/// |Lambda_i(t)| = |(kp g2 + kd g1) d_i + kd g2 d_i'| (eq. 14) along the run, with d = x2' - (f + B u)
/// from the true acceleration and the model at each sample (exact in continuous mode, where u is the
/// state the plant sees) and d' by central differences; the ends repeat their neighbours.
fn lambda(run: &[MultiSample<f64, 2>], i: usize, g: &dsmc_core::Gains<f64>) -> Vec<f64> {
    let arm = TwoLinkArm::standard();
    let d: Vec<f64> = run
        .iter()
        .map(|p| {
            let model = arm.model(p.t, &p.x1, &p.x2);
            let u = nalgebra::Vector2::new(p.outputs[0].u, p.outputs[1].u);
            p.outputs[i].acceleration - (model.f + model.b * u)[i]
        })
        .collect();
    let mut out: Vec<f64> = (1..run.len() - 1)
        .map(|k| {
            let d_dot = (d[k + 1] - d[k - 1]) / (run[k + 1].t - run[k - 1].t);
            ((g.kp * g.g2 + g.kd * g.g1) * d[k] + g.kd * g.g2 * d_dot).abs()
        })
        .collect();
    out.insert(0, out[0]);
    out.push(out[out.len() - 1]);
    out
}

#[test]
fn the_arm_tracks_within_the_boundary_layer_bound() {
    let config = arm_config();
    let (g, phi) = (
        config.gains,
        match config.switching {
            Switching::Saturation { phi } => phi,
            Switching::Sign => unreachable!("the paper's configuration saturates"),
        },
    );
    let r = run(Mode::Continuous, AccelerationSource::Measured);
    assert!(r[0].outputs.iter().all(|o| o.sigma.abs() < 1e-12), "sigma(0) = 0 on both joints");
    for i in 0..2 {
        // Once chi^_i >= max|Lambda_i| (at t_a), |sigma_i| > phi shrinks: reaching law and chi^ beat
        // Lambda; the layer |sigma_i| <= phi is then invariant, reached within
        // |sigma(t_a)|^(1 - eta) / (kappa (1 - eta)) by the kappa term alone.
        // chi^ never decreases, so from the first t with chi^(t) >= max over [t, end] of |Lambda| on,
        // chi^ dominates Lambda.
        let mut ahead = lambda(&r, i, &g);
        for k in (0..ahead.len() - 1).rev() {
            ahead[k] = ahead[k].max(ahead[k + 1]);
        }
        let k_a = (0..r.len()).find(|&k| r[k].outputs[i].chi_hat >= ahead[k]).expect("chi^ adapts");
        let (t_a, lambda) = (r[k_a].t, ahead[k_a]);
        let sigma_at = r.iter().find(|p| p.t >= t_a).unwrap().outputs[i].sigma.abs();
        let t_layer = t_a + sigma_at.powf(1.0 - g.eta) / (g.kappa * (1.0 - g.eta));
        let sigma_before =
            r.iter().filter(|p| p.t <= t_layer).map(|p| p.outputs[i].sigma.abs()).fold(0.0, f64::max);
        // After the layer is reached: |e| <= ||h||_1 phi + sup_before |sigma| * (tail of |h| past t - t_layer),
        // h the impulse response sigma -> e (e(0) = l(0) and T has passed).
        let settle = 3.0;
        let (l1, tail) = sigma_to_error_l1(&g, settle);
        let bound = l1 * phi + sigma_before * tail;
        let e_max =
            r.iter().filter(|p| p.t >= t_layer + settle).map(|p| p.outputs[i].e.abs()).fold(0.0, f64::max);
        eprintln!(
            "joint {i}: max|Lambda| {lambda:.2}, chi^ >= it from {t_a:.2} s, layer from {t_layer:.2} s; max|e| after {:.2} s {e_max:.2e} <= {bound:.2e}",
            t_layer + settle
        );
        assert!(t_layer + settle < 12.0, "joint {i} adapts in time to be checked");
        assert!(e_max <= bound, "joint {i}: |e| {e_max} > {bound}");
        // The same bound holds sampled at 1 kHz, up to the O(dt) difference between the modes.
        let sampled = run(Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured);
        let e_sampled = sampled
            .iter()
            .filter(|p| p.t >= t_layer + settle)
            .map(|p| p.outputs[i].e.abs())
            .fold(0.0, f64::max);
        assert!(e_sampled <= bound, "joint {i} sampled: |e| {e_sampled} > {bound}");
        // For the record (no bound is derived for it): the nominal acceleration source.
        let nominal = run(Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Nominal);
        let e_nominal = nominal
            .iter()
            .filter(|p| p.t >= t_layer + settle)
            .map(|p| p.outputs[i].e.abs())
            .fold(0.0, f64::max);
        eprintln!("joint {i}: sampled max|e| {e_sampled:.2e}; with the nominal acceleration {e_nominal:.2e}");
    }
}
