//! Performance and chattering metrics of a finished run (the core's `metrics`).

use dsmc_core::metrics::{Accumulator, Metrics, MetricsOptions};
use pyo3::PyTypeInfo;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use std::ops::Range;

use numpy::ndarray::{Axis, Slice};
use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};

use crate::convert::{Arg, number_or, real_vector};
use crate::errors::{core_error, internal_error, value_error};

/// Samples `metrics` reads between two looks for Ctrl-C.
const CHUNK: usize = 1 << 14;

/// One argument of `metrics`: a 1-D float64 `ndarray` read in place, with its length, or any other
/// sequence of numbers, converted (and checked) once.
enum Column<'py> {
    Array(Bound<'py, PyArray1<f64>>, usize),
    Converted(Vec<f64>),
}

impl<'py> Column<'py> {
    fn of(obj: &Bound<'py, PyAny>, argument: &str) -> PyResult<Self> {
        match obj.cast::<PyArray1<f64>>() {
            Ok(array) if Self::in_place(array)? => Ok(Self::Array(array.clone(), array.len())),
            _ => real_vector(obj, argument).map(Self::Converted),
        }
    }

    /// Whether `array` can be read where it is: an `ndarray` itself (a subclass, a masked array
    /// say, goes through the checked conversion), 1-D, float64 in this machine's byte order,
    /// aligned, its stride a whole number of elements (a field of a packed record array is not).
    fn in_place(array: &Bound<'py, PyArray1<f64>>) -> PyResult<bool> {
        let plain = array.get_type().is(PyArray1::<f64>::type_object(array.py()));
        Ok(plain
            && array.ndim() == 1
            && array.dtype().is_equiv_to(&numpy::dtype::<f64>(array.py()))
            && array.strides()[0] % size_of::<f64>() as isize == 0
            && array.getattr("flags")?.getattr("aligned")?.extract::<bool>()?)
    }

    fn len(&self) -> usize {
        match self {
            Self::Array(_, n) => *n,
            Self::Converted(values) => values.len(),
        }
    }

    /// Replaces `values` with the samples `range`. Cost: one copy of them. An array that a signal
    /// handler resized or reshaped since the call began is an error.
    fn read(&self, argument: &str, range: Range<usize>, values: &mut Vec<f64>) -> PyResult<()> {
        values.clear();
        match self {
            Self::Array(array, n) => {
                if !Self::in_place(array)? || array.len() != *n {
                    return Err(value_error(format!("{argument} changed shape while metrics read it")));
                }
                let view = array.try_readonly().map_err(internal_error)?;
                match view.as_slice() {
                    Ok(all) => values.extend_from_slice(&all[range]),
                    Err(_) => values.extend(view.as_array().slice_axis(Axis(0), Slice::from(range)).iter()),
                }
            }
            Self::Converted(all) => values.extend_from_slice(&all[range]),
        }
        Ok(())
    }
}

/// A reader of one metric.
pub type Reader = fn(&Metrics<f64>) -> f64;
/// The names and readers of the metrics a sweep returns, in the order of `dsmc.Metrics`.
pub const FIELDS: [(&str, Reader); 10] = [
    ("iae", |m| m.iae),
    ("ise", |m| m.ise),
    ("itae", |m| m.itae),
    ("rms_after", |m| m.rms_after),
    ("max_after", |m| m.max_after),
    ("settling_time", |m| m.settling_time.unwrap_or(f64::NAN)),
    ("control_energy", |m| m.control_energy),
    ("max_abs_u", |m| m.max_abs_u),
    ("total_variation_u", |m| m.total_variation_u),
    ("high_frequency_energy_u", |m| m.high_frequency_energy_u),
];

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

crate::pickle::pickle_record!(
    PyMetrics,
    [
        iae,
        ise,
        itae,
        rms_after,
        max_after,
        settling_time,
        control_energy,
        max_abs_u,
        total_variation_u,
        high_frequency_energy_u,
    ]
);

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
    /// Pickling (and copy.copy, copy.deepcopy): the ten metrics.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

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

/// The options of the metrics from their keywords (numbers; the core validates them).
pub fn options(after: Arg<'_>, band: Arg<'_>, cutoff_hz: Arg<'_>) -> PyResult<MetricsOptions<f64>> {
    Ok(MetricsOptions {
        after: number_or(after, "after", 0.0)?,
        band: number_or(band, "band", 0.01)?,
        cutoff_hz: number_or(cutoff_hz, "cutoff_hz", 5.0)?,
    })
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
/// DsmcError for different lengths, non-finite samples, a t that does not increase with one
/// constant step, band < 0, a cutoff_hz not in (0, 1 / (2 dt)) or sums that overflow, and
/// DsmcTypeError naming the argument for a wrong type.
#[pyfunction]
#[pyo3(signature = (t, e, u, *, after=None, band=None, cutoff_hz=None))]
pub fn metrics(
    t: &Bound<'_, PyAny>,
    e: &Bound<'_, PyAny>,
    u: &Bound<'_, PyAny>,
    after: Arg<'_>,
    band: Arg<'_>,
    cutoff_hz: Arg<'_>,
) -> PyResult<PyMetrics> {
    let py = t.py();
    // Ctrl-C is looked for between the conversions too (a list of 3e7 numbers takes a second).
    let mut columns = Vec::with_capacity(3);
    for (obj, argument) in [(t, "t"), (e, "e"), (u, "u")] {
        columns.push(Column::of(obj, argument)?);
        py.check_signals()?;
    }
    let options = options(after, band, cutoff_hz)?;
    let n = columns[0].len();
    if columns.iter().any(|c| c.len() != n) {
        return Err(core_error(dsmc_core::Error::LengthMismatch));
    }
    // dsmc_core::metrics::metrics sample by sample, a chunk at a time: NumPy's float64 arrays
    // are read in place, a chunk copied out while no Python runs, and Ctrl-C is answered
    // between chunks (5e7 samples take seconds; a chunk well under a millisecond).
    let mut acc = Accumulator::new(options).map_err(core_error)?;
    let mut chunk = [const { Vec::new() }; 3];
    for start in (0..n).step_by(CHUNK) {
        let end = (start + CHUNK).min(n);
        for ((column, values), argument) in columns.iter().zip(&mut chunk).zip(["t", "e", "u"]) {
            column.read(argument, start..end, values)?;
        }
        for ((&t, &e), &u) in chunk[0].iter().zip(&chunk[1]).zip(&chunk[2]) {
            acc.push(t, e, u).map_err(core_error)?;
        }
        py.check_signals()?;
    }
    Ok(acc.finish().into())
}
