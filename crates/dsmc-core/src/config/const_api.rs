//! Compile-time construction for f32 and f64, so that a validated controller can live in a
//! `static` (generic code cannot be `const`: the float traits are not):
//!
//! ```
//! use dsmc_core::{Config, Controller};
//!
//! const CONTROLLER: Controller<f32> = match Controller::<f32>::const_new(Config::<f32>::paper_const(1.0)) {
//!     Ok(c) => c,
//!     Err(_) => panic!("invalid controller configuration"), // a compile-time error, never a panic
//! };
//! // In firmware: static STATE: Mutex<RefCell<Controller<f32>>> = Mutex::new(RefCell::new(CONTROLLER));
//! assert_eq!(Controller::new(Config::paper(1.0)), Ok(CONTROLLER));
//! ```
//!
//! Validation is [`super::validation`]'s, the one implementation the generic [`Config::validate`]
//! runs too, on the same values converted exactly to f64.

use super::validation;
use crate::adaptation::DriftGuard;
use crate::error::Error;
use crate::{Adaptation, Config, Controller, Discretization, Gains, State, Switching};

macro_rules! const_api {
    ($r:ident, $sqrt_eps:expr) => {
        impl Gains<$r> {
            /// [`Gains::paper`] as a constant.
            pub const PAPER: Self =
                Self { kp: 4.0, ki: 2.0, kd: 1.0, g1: 5.0, g2: 0.6, gamma: 3.0, kappa: 15.0, eta: 0.6 };

            const fn widened(self) -> Gains<f64> {
                Gains {
                    kp: self.kp as f64,
                    ki: self.ki as f64,
                    kd: self.kd as f64,
                    g1: self.g1 as f64,
                    g2: self.g2 as f64,
                    gamma: self.gamma as f64,
                    kappa: self.kappa as f64,
                    eta: self.eta as f64,
                }
            }
        }

        impl Config<$r> {
            /// [`Config::default_min_input_gain`] as a constant: sqrt(machine epsilon).
            pub const DEFAULT_MIN_INPUT_GAIN: $r = $sqrt_eps;

            /// [`Config::paper`], usable in a `const` or `static`.
            pub const fn paper_const(terminal_time: $r) -> Self {
                Self {
                    gains: Gains::<$r>::PAPER,
                    switching: Switching::Saturation { phi: 0.05 },
                    adaptation: Adaptation::Adaptive {
                        psi: 4.5,
                        chi_hat0: 0.0,
                        guard: DriftGuard { dead_zone: 0.0, leakage: 0.0, max: None },
                    },
                    terminal_time,
                    u0: 0.0,
                    output_limit: None,
                    rate_limit: None,
                    discretization: Discretization::Explicit,
                    min_input_gain: Self::DEFAULT_MIN_INPUT_GAIN,
                }
            }

            /// [`Config::recommended`], usable in a `const` or `static`.
            pub const fn recommended_const(terminal_time: $r) -> Self {
                let g = Gains::<$r>::PAPER;
                let lambda = (g.kp * g.g2 + g.kd * g.g1) * 1.2 + g.kd * g.g2 * 1.6;
                let period = core::$r::consts::TAU / 1.5;
                let guard =
                    DriftGuard { dead_zone: 0.0, leakage: 1.0 / (5.0 * period), max: Some(2.0 * lambda) };
                let paper = Self::paper_const(terminal_time);
                Self { adaptation: Adaptation::Adaptive { psi: 4.5, chi_hat0: 0.0, guard }, ..paper }
            }

            /// [`Config::validate`] in a `const` context.
            pub const fn const_validate(&self) -> Result<(), Error> {
                validation::config(&self.widened())
            }

            const fn widened(self) -> Config<f64> {
                Config {
                    gains: self.gains.widened(),
                    switching: match self.switching {
                        Switching::Sign => Switching::Sign,
                        Switching::Saturation { phi } => Switching::Saturation { phi: phi as f64 },
                    },
                    adaptation: match self.adaptation {
                        Adaptation::Fixed { chi } => Adaptation::Fixed { chi: chi as f64 },
                        Adaptation::Adaptive { psi, chi_hat0, guard } => Adaptation::Adaptive {
                            psi: psi as f64,
                            chi_hat0: chi_hat0 as f64,
                            guard: DriftGuard {
                                dead_zone: guard.dead_zone as f64,
                                leakage: guard.leakage as f64,
                                max: match guard.max {
                                    Some(max) => Some(max as f64),
                                    None => None,
                                },
                            },
                        },
                    },
                    terminal_time: self.terminal_time as f64,
                    u0: self.u0 as f64,
                    output_limit: match self.output_limit {
                        Some(limit) => Some(limit as f64),
                        None => None,
                    },
                    rate_limit: match self.rate_limit {
                        Some(rate) => Some(rate as f64),
                        None => None,
                    },
                    discretization: self.discretization,
                    min_input_gain: self.min_input_gain as f64,
                }
            }
        }

        impl Controller<$r> {
            /// [`Controller::new`] in a `const` context: the same validation, the same initial state.
            pub const fn const_new(config: Config<$r>) -> Result<Self, Error> {
                if let Err(e) = config.const_validate() {
                    return Err(e);
                }
                let chi_hat = match config.adaptation {
                    Adaptation::Fixed { chi } => chi,
                    Adaptation::Adaptive { chi_hat0, .. } => chi_hat0,
                };
                Ok(Self { config, state: State { u: config.u0, integral_s: 0.0, chi_hat }, fit: None })
            }
        }
    };
}

const_api!(f32, 3.452_669_8e-4);
const_api!(f64, 1.490_116_119_384_765_6e-8);
