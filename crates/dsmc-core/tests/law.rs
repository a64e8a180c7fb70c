//! The law's defining property, sigma' = -kappa |sigma|^eta sgn(sigma) - gamma sigma - chi sat(sigma)
//! with d = 0 (eq. 18 with 13), checked away from sigma = 0 on plants where every partial derivative
//! acts, by integrating the closed loop with this test's own RK4 and differentiating sigma.

mod common;

use dsmc_core::law::evaluate;
use dsmc_core::plant::ArmDisturbance;
use dsmc_core::sim::rk4;
use dsmc_core::{
    Adaptation, Config, Measurement, MultiConfig, MultiMeasurement, MultiPlant, Reference, Sine, State,
    Switching, TerminalFunction, TwoLinkArm,
};
use nalgebra::{SMatrix, SVector};

/// kd = 2, g2 = 1.2 (so a missing kd or g2 shows), fixed chi = 0.5, Phi = 0.05.
fn config() -> Config<f64> {
    let mut config = Config::<f64>::paper(2.0);
    config.gains.kd = 2.0;
    config.gains.g2 = 1.2;
    config.adaptation = Adaptation::Fixed { chi: 0.5 };
    config.switching = Switching::Saturation { phi: 0.05 };
    config
}

/// The reaching law's sigma' at sigma.
fn reaching(config: &Config<f64>, sigma: f64) -> f64 {
    let g = config.gains;
    let sat = if sigma.abs() > 0.05 { sigma.signum() } else { sigma / 0.05 };
    -g.kappa * sigma.abs().powf(g.eta) * sigma.signum() - g.gamma * sigma - 0.5 * sat
}

/// max |sigma'_fd - reaching(sigma)| / max(1, |reaching|) over a recorded sigma(t), skipping where
/// central differences are unreliable: |sigma| < 1e-2 (|sigma|^eta is not smooth at 0) and the
/// saturation's kink at |sigma| = Phi.
fn worst_relative_deviation(config: &Config<f64>, sigma: &[f64], h: f64) -> f64 {
    (1..sigma.len() - 1)
        .filter(|&k| sigma[k].abs() >= 1e-2 && (sigma[k].abs() - 0.05).abs() >= 2e-3)
        .map(|k| {
            let rate = (sigma[k + 1] - sigma[k - 1]) / (2.0 * h);
            let law = reaching(config, sigma[k]);
            (rate - law).abs() / law.abs().max(1.0)
        })
        .fold(0.0, f64::max)
}

#[test]
fn scalar_law_gives_the_reaching_law_from_sigma_far_from_zero() {
    // A terminal function fixed from other initial errors than the state's puts sigma(0) far from 0;
    // the d-free plant with x2' = f + b u is integrated here with its own states (x1, x2, u, int s).
    let config = config();
    let terminal = TerminalFunction::new(0.3, -0.4, 1.1, 2.0);
    let reference = Sine { amplitude: 0.5, omega: 1.3, phase: 0.2, offset: 0.0 };
    let out_at = |t: f64, z: &[f64; 4]| {
        let model = common::synthetic(t, z[0], z[1]);
        let m = Measurement { x1: z[0], x2: z[1], acceleration: Some(model.f + model.b * z[2]) };
        let state = State { u: z[2], integral_s: z[3], chi_hat: 0.5 };
        evaluate(&config, terminal.eval(t), &state, &m, &reference.at(t), &model, None).unwrap()
    };
    let h = 1e-4;
    let (mut z, mut sigma) = ([0.1, 0.2, 0.3, 0.2], Vec::new());
    for k in 0..15_000 {
        let t = k as f64 * h;
        sigma.push(out_at(t, &z).sigma);
        z = rk4(t, &z, h, |t, z| {
            let (o, m) = (out_at(t, z), common::synthetic(t, z[0], z[1]));
            Ok::<_, ()>([z[1], m.f + m.b * z[2], o.u_dot, o.s])
        })
        .unwrap();
    }
    assert!(sigma.iter().any(|s| s.abs() > 0.3), "sigma starts far from 0");
    // Central differences at h = 1e-4 err by h^2 / 6 |sigma'''| ~ 1e-8 |sigma'''| where sigma is smooth;
    // a slip in any term of the law (a factor, x1d''' or l''', a partial) deviates by order 1.
    let worst = worst_relative_deviation(&config, &sigma, h);
    assert!(worst < 1e-5, "sigma' deviates from the reaching law by {worst:.2e} (relative)");
}

#[test]
fn coupled_law_gives_the_reaching_law_on_each_joint_of_the_arm() {
    // The two-link arm without disturbance: B = M^-1 coupled and state-dependent (dB/dq2 != 0).
    let mut arm = TwoLinkArm::standard();
    arm.disturbance = ArmDisturbance::none();
    let config = MultiConfig::shared(self::config());
    let terminal = [TerminalFunction::new(0.3, -0.4, 1.1, 2.0), TerminalFunction::new(-0.2, 0.5, -0.8, 2.0)];
    let reference = [
        Sine { amplitude: 0.5, omega: 1.0, phase: 0.0, offset: 0.0 },
        Sine { amplitude: 0.3, omega: 1.5, phase: 0.0, offset: 0.4 },
    ];
    // Joint state: columns q, q', u, int s.
    let out_at = |t: f64, z: &SMatrix<f64, 2, 4>| {
        let (q, qd, u) = (z.column(0).into_owned(), z.column(1).into_owned(), z.column(2).into_owned());
        let model = arm.model(t, &q, &qd);
        let m = MultiMeasurement { x1: q, x2: qd, acceleration: Some(arm.acceleration(t, &q, &qd, &u)) };
        let states = [0, 1].map(|i| State { u: z[(i, 2)], integral_s: z[(i, 3)], chi_hat: 0.5 });
        let r = [reference[0].at(t), reference[1].at(t)];
        dsmc_core::multi::evaluate(&config, &terminal.map(|l| l.eval(t)), &states, &m, &r, &model, None)
            .unwrap()
    };
    let h = 1e-4;
    let mut z = SMatrix::<f64, 2, 4>::from_columns(&[
        SVector::from([0.2, 0.6]),
        SVector::from([0.0, 0.0]),
        SVector::from([20.0, 5.0]),
        SVector::from([0.0, 0.0]),
    ]);
    let mut sigma = [Vec::new(), Vec::new()];
    for k in 0..15_000 {
        let t = k as f64 * h;
        let out = out_at(t, &z);
        sigma[0].push(out[0].sigma);
        sigma[1].push(out[1].sigma);
        z = rk4(t, &z, h, |t, z: &SMatrix<f64, 2, 4>| {
            let out = out_at(t, z);
            let (q, qd, u) = (z.column(0).into_owned(), z.column(1).into_owned(), z.column(2).into_owned());
            let rate = |f: fn(&dsmc_core::Output<f64>) -> f64| SVector::from([f(&out[0]), f(&out[1])]);
            Ok::<_, ()>(SMatrix::from_columns(&[
                qd,
                arm.acceleration(t, &q, &qd, &u),
                rate(|o| o.u_dot),
                rate(|o| o.s),
            ]))
        })
        .unwrap();
    }
    for (i, sigma) in sigma.iter().enumerate() {
        assert!(sigma.iter().any(|s| s.abs() > 0.3), "joint {i}: sigma starts far from 0");
        let worst = worst_relative_deviation(&self::config(), sigma, h);
        assert!(worst < 1e-5, "joint {i}: sigma' deviates from the reaching law by {worst:.2e} (relative)");
    }
}
