//! Performance and chattering metrics of a finished run (the core's `metrics`).

use dsmc_core::metrics::{Metrics, MetricsOptions};
use numpy::{AllowTypeChange, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{core_error, shape_error_nd, type_error};

/// The metrics of one run; integrals by the trapezoidal rule over the samples.
#[pyclass(name = "Metrics", module = "dsmc", frozen, eq, get_all)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMetrics {
    /// Integral of |e| dt.
    iae: f64,
    /// Integral of e^2 dt.
    ise: f64,
    /// Integral of t |e| dt.
    itae: f64,
    /// RMS of e over the samples with t >= after.
    rms_after: f64,
    /// max |e| over the samples with t >= after.
    max_after: f64,
    /// The first sample time from which |e| <= band to the end; None if the run ends outside.
    settling_time: Option<f64>,
    /// Control energy, the integral of u^2 dt.
    control_energy: f64,
    /// max |u|.
    max_abs_u: f64,
    /// Total variation of u, the sum of |u[k+1] - u[k]|: chattering makes it large.
    total_variation_u: f64,
    /// Integral of u_hp^2 dt, u_hp being u through a 2nd-order Butterworth high-pass at cutoff_hz:
    /// the energy of u above the cutoff, where chattering lives.
    high_frequency_energy_u: f64,
}

impl From<Metrics<f64>> for PyMetrics {
    fn from(m: Metrics<f64>) -> Self {
        Self {
            iae: m.iae,
            ise: m.ise,
            itae: m.itae,
            rms_after: m.rms_after,
            max_after: m.max_after,
            settling_time: m.settling_time,
            control_energy: m.control_energy,
            max_abs_u: m.max_abs_u,
            total_variation_u: m.total_variation_u,
            high_frequency_energy_u: m.high_frequency_energy_u,
        }
    }
}

impl PyMetrics {
    /// The fields that are always numbers, in declaration order.
    fn numbers(&self) -> [(&'static str, f64); 9] {
        [
            ("iae", self.iae),
            ("ise", self.ise),
            ("itae", self.itae),
            ("rms_after", self.rms_after),
            ("max_after", self.max_after),
            ("control_energy", self.control_energy),
            ("max_abs_u", self.max_abs_u),
            ("total_variation_u", self.total_variation_u),
            ("high_frequency_energy_u", self.high_frequency_energy_u),
        ]
    }
}

#[pymethods]
impl PyMetrics {
    /// The metrics as a dict {name: value} (settling_time None when unsettled), e.g. for JSON.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, value) in self.numbers() {
            dict.set_item(name, value)?;
        }
        dict.set_item("settling_time", self.settling_time)?;
        Ok(dict)
    }

    fn __repr__(&self) -> String {
        let mut fields: Vec<String> =
            self.numbers().iter().map(|(name, value)| format!("{name}={value:?}")).collect();
        let settling = self.settling_time.map_or_else(|| "None".to_owned(), |t| format!("{t:?}"));
        fields.insert(5, format!("settling_time={settling}"));
        format!("Metrics({})", fields.join(", "))
    }
}

/// The options of the metrics, validated by the core when they are used.
pub fn options(after: f64, band: f64, cutoff_hz: f64) -> MetricsOptions<f64> {
    MetricsOptions { after, band, cutoff_hz }
}

/// `obj` as a 1-D array of floats (any sequence of numbers, or an array), or an error naming it.
fn samples(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<Vec<f64>> {
    if let Ok(shape) = obj.getattr("shape")
        && let Ok(shape) = shape.extract::<Vec<usize>>()
        && shape.len() != 1
    {
        return Err(shape_error_nd(argument, "one entry per sample", &shape));
    }
    let array = obj
        .extract::<PyArrayLike1<'_, f64, AllowTypeChange>>()
        .map_err(|_| type_error(argument, "a 1-D array or sequence of numbers", obj))?;
    Ok(array.as_array().to_vec())
}

/// The metrics of a finished run from its samples t (s, increasing with a constant step), the
/// tracking error e and the control u, all 1-D of one length.
///
/// `after` (s): RMS and max |e| count the samples with t >= after (e.g. T + 1 s for the paper's
/// study, once the transient is over). `band`: the settling time is the first sample from
/// which |e| <= band to the end. `cutoff_hz`: the high-pass that isolates chattering in u; the
/// default 5 Hz is ten times the paper's fastest signal (the disturbance's cos(pi t), 0.5 Hz)
/// and far below the 500 Hz of sign switching at 1 kHz. Integrals by the trapezoidal rule.
///
/// For a Simulation: metrics(sim.t, sim.x[:, 0] - sim.reference[:, 0], sim.u, ...) uses the
/// true error (sim.e is the one the controller measured, which differs under noise). Raises
/// DsmcError for different lengths, non-finite samples, a t that does not increase, band < 0
/// or cutoff_hz <= 0; TypeError or ValueError naming the argument for a wrong type or shape.
#[pyfunction]
#[pyo3(signature = (t, e, u, *, after=0.0, band=0.01, cutoff_hz=5.0))]
pub fn metrics(
    t: &Bound<'_, PyAny>,
    e: &Bound<'_, PyAny>,
    u: &Bound<'_, PyAny>,
    after: f64,
    band: f64,
    cutoff_hz: f64,
) -> PyResult<PyMetrics> {
    let (t, e, u) = (samples(t, "t")?, samples(e, "e")?, samples(u, "u")?);
    let options = options(after, band, cutoff_hz);
    dsmc_core::metrics::metrics(&t, &e, &u, options).map(PyMetrics::from).map_err(core_error)
}
