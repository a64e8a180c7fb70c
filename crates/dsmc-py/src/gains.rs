//! The gains of the surface, the manifold and the reaching law.

use dsmc_core::Gains;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::core_error;

/// Gains of the sliding surface (eq. 4), the PID manifold (eq. 11) and the reaching law (eq. 13).
///
/// Gains(*, kp=4, ki=2, kd=1, g1=5, g2=0.6, gamma=3, kappa=15, eta=0.6): every keyword defaults
/// to the paper's Section 4 value. Raises DsmcError unless kp, ki, kd, g1, g2 > 0,
/// gamma, kappa >= 0 and 0 < eta < 1.
#[pyclass(name = "Gains", module = "dsmc", frozen, eq, get_all)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyGains {
    /// Proportional gain kp > 0 of sigma (eq. 11).
    kp: f64,
    /// Integral gain ki > 0 of sigma (eq. 11).
    ki: f64,
    /// Derivative gain kd > 0 of sigma (eq. 11); the law divides by kd g2 b.
    kd: f64,
    /// Weight g1 > 0 of the error in s (eq. 4).
    g1: f64,
    /// Weight g2 > 0 of the error rate in s (eq. 4); the law divides by kd g2 b.
    g2: f64,
    /// Linear reaching gain gamma >= 0 (eq. 13).
    gamma: f64,
    /// Finite-time reaching gain kappa >= 0 (eq. 13).
    kappa: f64,
    /// Exponent 0 < eta < 1 of the finite-time reaching term (eq. 13, 21).
    eta: f64,
}

impl From<Gains<f64>> for PyGains {
    fn from(g: Gains<f64>) -> Self {
        Self { kp: g.kp, ki: g.ki, kd: g.kd, g1: g.g1, g2: g.g2, gamma: g.gamma, kappa: g.kappa, eta: g.eta }
    }
}

impl From<PyGains> for Gains<f64> {
    fn from(g: PyGains) -> Self {
        Self { kp: g.kp, ki: g.ki, kd: g.kd, g1: g.g1, g2: g.g2, gamma: g.gamma, kappa: g.kappa, eta: g.eta }
    }
}

#[pymethods]
impl PyGains {
    #[new]
    #[pyo3(signature = (*, kp=4.0, ki=2.0, kd=1.0, g1=5.0, g2=0.6, gamma=3.0, kappa=15.0, eta=0.6))]
    #[allow(clippy::too_many_arguments)]
    fn new(kp: f64, ki: f64, kd: f64, g1: f64, g2: f64, gamma: f64, kappa: f64, eta: f64) -> PyResult<Self> {
        let gains = Self { kp, ki, kd, g1, g2, gamma, kappa, eta };
        Gains::from(gains).validate().map_err(core_error)?;
        Ok(gains)
    }

    /// The paper's Section 4: kp 4, ki 2, kd 1, g1 5, g2 0.6, gamma 3, kappa 15, eta 3/5.
    #[staticmethod]
    fn paper() -> Self {
        Gains::paper().into()
    }

    /// The gains as a dict {name: value} (e.g. for JSON).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, value) in self.items() {
            dict.set_item(name, value)?;
        }
        Ok(dict)
    }

    fn __repr__(&self) -> String {
        let fields: Vec<String> =
            self.items().iter().map(|(name, value)| format!("{name}={value:?}")).collect();
        format!("Gains({})", fields.join(", "))
    }
}

impl PyGains {
    fn items(&self) -> [(&'static str, f64); 8] {
        [
            ("kp", self.kp),
            ("ki", self.ki),
            ("kd", self.kd),
            ("g1", self.g1),
            ("g2", self.g2),
            ("gamma", self.gamma),
            ("kappa", self.kappa),
            ("eta", self.eta),
        ]
    }
}
