//! Seeded white measurement noise, the option of `simulate` and `sweep` that feeds the controller
//! a noisy state (the core's `Noisy` wrapper).

use dsmc_core::noise::NoiseLevels;
use pyo3::prelude::*;

use crate::errors::non_negative;

/// Gaussian white noise added to what the controller measures, with a seed.
///
/// MeasurementNoise(*, x1=0.0, x2=0.0, acceleration=0.0, seed=0): standard deviations on x1
/// (rad for the pendulum), x2 (rad/s) and the measured acceleration (rad/s^2, used only with
/// acceleration="measured"); one independent N(0, std^2) draw per signal and sample, from the
/// core's SplitMix64 generator started at `seed`, so the same seed gives the same run. Only the
/// controller sees the noise: the plant, the recorded state `x` and the metrics of `sweep` are
/// the true ones, while the recorded `e` and `e_dot` are the noisy errors the controller used.
/// Needs mode="sampled" (white noise has no meaning inside an RK4 stage). Raises DsmcError for
/// a negative or non-finite standard deviation.
#[pyclass(name = "MeasurementNoise", module = "dsmc", frozen, eq, get_all)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMeasurementNoise {
    /// Standard deviation of the noise on x1, >= 0.
    x1: f64,
    /// Standard deviation of the noise on x2, >= 0.
    x2: f64,
    /// Standard deviation of the noise on the measured acceleration, >= 0.
    acceleration: f64,
    /// Seed of the generator.
    seed: u64,
}

impl PyMeasurementNoise {
    /// The standard deviations, as the core takes them.
    pub fn levels(&self) -> NoiseLevels<f64> {
        NoiseLevels { x1: self.x1, x2: self.x2, acceleration: self.acceleration }
    }

    /// The seed of the generator.
    pub fn seed(&self) -> u64 {
        self.seed
    }
}

#[pymethods]
impl PyMeasurementNoise {
    #[new]
    #[pyo3(signature = (*, x1=0.0, x2=0.0, acceleration=0.0, seed=0))]
    fn new(x1: f64, x2: f64, acceleration: f64, seed: u64) -> PyResult<Self> {
        Ok(Self {
            x1: non_negative(x1, "noise on x1")?,
            x2: non_negative(x2, "noise on x2")?,
            acceleration: non_negative(acceleration, "noise on the acceleration")?,
            seed,
        })
    }

    /// The same levels with another seed.
    fn with_seed(&self, seed: u64) -> Self {
        Self { seed, ..*self }
    }

    fn __repr__(&self) -> String {
        format!(
            "MeasurementNoise(x1={:?}, x2={:?}, acceleration={:?}, seed={})",
            self.x1, self.x2, self.acceleration, self.seed
        )
    }
}
