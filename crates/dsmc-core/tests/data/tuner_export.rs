// The controller dsmc's tuner plotted (plant paper, sampled every 0.001 s for 10.0 s, the state x1, x2, acceleration measured).
use dsmc_core::{Adaptation, Config, Discretization, DriftGuard, Gains, Switching};

/// The tuned configuration: `dsmc_core::Controller::new(tuned_config())` validates it.
pub fn tuned_config() -> Config<f64> {
    Config {
        gains: Gains { kp: 4.0, ki: 2.0, kd: 1.0, g1: 5.0, g2: 0.6, gamma: 3.0, kappa: 15.0, eta: 0.6 },
        switching: Switching::Sign,
        adaptation: Adaptation::Adaptive {
            psi: 4.5,
            chi_hat0: 0.0,
            guard: DriftGuard { dead_zone: 0.0, leakage: 0.05, max: Some(20.0) },
        },
        terminal_time: 1.0,
        u0: 0.0,
        output_limit: Some(5.0),
        rate_limit: None,
        discretization: Discretization::Explicit,
        min_input_gain: 1.4901161193847656e-08,
    }
}
