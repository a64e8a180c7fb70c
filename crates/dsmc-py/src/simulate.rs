//! The whole closed loop in Rust, recorded into columns that become NumPy arrays without a copy.

use dsmc_core::metrics::{Accumulator, Metrics, MetricsOptions};
use dsmc_core::{AccelerationSource, InvertedPendulum, Mode, Plant, Reference, Sample, SimConfig, SimError};
use numpy::{IntoPyArray, PyArray1, PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

use crate::controller::{Channels, PyController};
use crate::convert::{integer, number, optional_integer, optional_number};
use crate::errors::{
    choice_error, conflict_error, core_error, internal_error, memory_error, one_channel, type_error,
    value_error,
};
use crate::estimator::PyEstimator;
use crate::interrupt::Watch;
use crate::laws::{Law, Loop, Sensors};
use crate::noise::PyMeasurementNoise;
use crate::plant::{PyInvertedPendulum, PyPlant, state};
use crate::pool::Borrowed;
use crate::reference::ReferenceArg;
use dsmc_core::Estimator;
use dsmc_core::noise::NoiseLevels;

/// The signals a Simulation can hold, their columns per sample, and what each is.
pub const SIGNALS: [(&str, usize); 19] = [
    ("x", 2),
    ("u", 1),
    ("u_applied", 1),
    ("u_dot", 1),
    ("u_dot_equivalent", 1),
    ("u_dot_reaching", 1),
    ("u_dot_switching", 1),
    ("e", 1),
    ("e_dot", 1),
    ("acceleration", 1),
    ("s", 1),
    ("s_dot", 1),
    ("sigma", 1),
    ("chi_hat", 1),
    ("chi_hat_dot", 1),
    ("saturated", 1),
    ("reference", 4),
    ("terminal", 4),
    ("t", 1),
];

/// The recorded signals of a simulation, one entry per sample (`steps + 1` samples), as NumPy
/// arrays handed over from Rust without a copy; a signal not asked for in `record` is None. The
/// shapes below are the scalar controller's; with N channels each signal has a channel axis:
/// x (n, 2, N), u and the others (n, N), reference and terminal (n, N, 4). Also
/// the controller as the run left it (`controller`, a new object: the one passed in is unchanged)
/// and the run's settings (`settings`), which the plots label themselves from.
#[pyclass(name = "Simulation", module = "dsmc", frozen, get_all)]
pub struct Simulation {
    /// Time, s.
    t: Py<PyArray1<f64>>,
    /// Plant state (x1, x2), shape (n, 2).
    x: Option<Py<PyArrayDyn<f64>>>,
    /// The control: u(t) in continuous mode; in sampled mode the value held over [t, t + dt].
    u: Option<Py<PyArrayDyn<f64>>>,
    /// The u the plant was given: `u` through the actuator model (equal to `u` without one).
    u_applied: Option<Py<PyArrayDyn<f64>>>,
    /// u' (the law (13), or 0 while the output limit holds u).
    u_dot: Option<Py<PyArrayDyn<f64>>>,
    /// Part of u' that cancels the nominal dynamics.
    u_dot_equivalent: Option<Py<PyArrayDyn<f64>>>,
    /// Part of u' from the reaching law.
    u_dot_reaching: Option<Py<PyArrayDyn<f64>>>,
    /// Part of u' from the switching term.
    u_dot_switching: Option<Py<PyArrayDyn<f64>>>,
    /// Tracking error e = x1 - x1d, as the controller measured it.
    e: Option<Py<PyArrayDyn<f64>>>,
    /// Tracking error rate e' = x2 - x1d', as the controller measured or estimated it.
    e_dot: Option<Py<PyArrayDyn<f64>>>,
    /// The acceleration x2' the controller used (measured, nominal or estimated).
    acceleration: Option<Py<PyArrayDyn<f64>>>,
    /// Dynamic sliding surface s (eq. 4).
    s: Option<Py<PyArrayDyn<f64>>>,
    /// s' (eq. 16).
    s_dot: Option<Py<PyArrayDyn<f64>>>,
    /// PID sliding manifold sigma (eq. 11).
    sigma: Option<Py<PyArrayDyn<f64>>>,
    /// The switching gain chi^ (or the fixed chi).
    chi_hat: Option<Py<PyArrayDyn<f64>>>,
    /// chi^' = psi |sigma| (eq. 22, less any dead zone, leakage or bound).
    chi_hat_dot: Option<Py<PyArrayDyn<f64>>>,
    /// True where the output limit held u.
    saturated: Option<Py<PyArrayDyn<bool>>>,
    /// The share of the samples after the first second at which the output limit held u (over
    /// every sample, whatever `record_every`); None for a run of a second or less, or of N
    /// channels. Over 5 %, `simulate` warns.
    saturated_share: Option<f64>,
    /// The reference (x1d, x1d', x1d'', x1d'''), shape (n, 4).
    reference: Option<Py<PyArrayDyn<f64>>>,
    /// The terminal function (l, l', l'', l'''), shape (n, 4) (eq. 7).
    terminal: Option<Py<PyArrayDyn<f64>>>,
    /// The controller as the run left it (a new object of the class passed in).
    controller: Py<PyAny>,
    /// The settings of the run: mode, dt, horizon, t0, acceleration, plant_substeps, and the
    /// repr of the plant, the reference, the controller at the start, the noise, the estimator.
    settings: Py<PyDict>,
    /// With `windows=`: the metrics of each window, a dict of arrays (t_start, t_end, iae, ...,
    /// max_after, ..., max_chi_hat); else None.
    windows: Option<Py<PyDict>>,
}

#[pymethods]
impl Simulation {
    /// Pickling (and copy.copy, copy.deepcopy): every field, the arrays as NumPy arrays.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

    /// The number of samples.
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len()
    }

    /// The number of channels N, or None for the scalar controller's run (or when no signal with a
    /// channel axis was recorded).
    #[getter]
    fn channels(&self, py: Python<'_>) -> Option<usize> {
        let u = self.u.as_ref().or(self.e.as_ref()).or(self.sigma.as_ref())?.bind(py);
        (u.ndim() == 2).then(|| u.shape()[1])
    }

    /// The positions x1 = x[:, 0], shape (n,) or (n, N); None when x was not recorded.
    #[getter]
    fn x1<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.x.as_ref().map(|x| x.bind(py).get_item((pyo3::types::PySlice::full(py), 0))).transpose()
    }

    /// The velocities x2 = x[:, 1], shape (n,) or (n, N); None when x was not recorded.
    #[getter]
    fn x2<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.x.as_ref().map(|x| x.bind(py).get_item((pyo3::types::PySlice::full(py), 1))).transpose()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        match self.channels(py) {
            Some(n) => format!("Simulation({} samples, {n} channels)", self.__len__(py)),
            None => format!("Simulation({} samples)", self.__len__(py)),
        }
    }
}

/// Which signals to record.
#[derive(Clone, Copy, Debug)]
pub struct Selection([bool; SIGNALS.len()]);

impl Selection {
    /// Every signal.
    pub fn all() -> Self {
        Self([true; SIGNALS.len()])
    }

    /// `record`: None or "all" for every signal, or an iterable of signal names (t is always kept).
    pub fn of(record: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let Some(record) = record.filter(|r| !r.is_none()) else { return Ok(Self::all()) };
        if let Ok(text) = record.cast::<PyString>() {
            return match text.to_str()? {
                "all" => Ok(Self::all()),
                other => Err(choice_error("record", "\"all\" or a list of signal names", other)),
            };
        }
        let names = record
            .try_iter()
            .map_err(|_| type_error("record", "\"all\" or a list of signal names", record))?;
        let mut chosen = [false; SIGNALS.len()];
        chosen[SIGNALS.len() - 1] = true;
        for (count, name) in names.enumerate() {
            if count > SIGNALS.len() * 2 {
                return Err(value_error("record: too many names"));
            }
            let name = name?;
            let text: String =
                name.extract().map_err(|_| type_error("record", "signal names (strings)", &name))?;
            match SIGNALS.iter().position(|(n, _)| *n == text) {
                Some(i) => chosen[i] = true,
                None => {
                    let known: Vec<&str> = SIGNALS.iter().map(|(n, _)| *n).collect();
                    return Err(choice_error("record", &known.join(", "), &text));
                }
            }
        }
        Ok(Self(chosen))
    }

    fn has(&self, name: &str) -> bool {
        SIGNALS.iter().position(|(n, _)| *n == name).is_some_and(|i| self.0[i])
    }

    /// Bytes per sample of the chosen signals.
    fn bytes_per_sample(&self) -> usize {
        SIGNALS
            .iter()
            .zip(self.0)
            .filter(|(_, on)| *on)
            .map(|((name, n), _)| if *name == "saturated" { 1 } else { 8 * n })
            .sum()
    }
}

/// One recorded signal: the memory of its NumPy array (none for a signal not chosen), written
/// entry by entry at the index the recording is at; an unchosen signal takes nothing.
#[derive(Default)]
pub struct Column<'a, T> {
    data: &'a mut [T],
}

impl<T: Copy> Column<'_, T> {
    /// Writes `values` as entry `index` of `W` values. Cost: a bounds check and `W` stores.
    #[inline(always)]
    fn put<const W: usize>(&mut self, index: usize, values: [T; W]) {
        if let Some(slots) = self.data.get_mut(index * W..(index + 1) * W) {
            slots.copy_from_slice(&values);
        }
    }

    /// Writes `values` from element `start` on.
    #[inline(always)]
    fn put_slice(&mut self, start: usize, values: &[T]) {
        if let Some(slots) = self.data.get_mut(start..start + values.len()) {
            slots.copy_from_slice(values);
        }
    }
}

/// Applies `$apply!(fields)` to the recorded signals of one f64 value or more a sample (all but
/// t and saturated), in SIGNALS order.
macro_rules! each_f64_signal {
    ($apply:ident) => {
        $apply! {
            x,
            u,
            u_applied,
            u_dot,
            u_dot_equivalent,
            u_dot_reaching,
            u_dot_switching,
            e,
            e_dot,
            acceleration,
            s,
            s_dot,
            sigma,
            chi_hat,
            chi_hat_dot,
            reference,
            terminal
        }
    };
}

/// The signals as they are recorded: the memory of one NumPy array each, row-major (sample,
/// channel, component), borrowed from a [`Recording`] for the run.
#[derive(Default)]
pub struct Columns<'a> {
    /// The samples written so far.
    samples: usize,
    t: Column<'a, f64>,
    x: Column<'a, f64>,
    u: Column<'a, f64>,
    u_applied: Column<'a, f64>,
    u_dot: Column<'a, f64>,
    u_dot_equivalent: Column<'a, f64>,
    u_dot_reaching: Column<'a, f64>,
    u_dot_switching: Column<'a, f64>,
    e: Column<'a, f64>,
    e_dot: Column<'a, f64>,
    acceleration: Column<'a, f64>,
    s: Column<'a, f64>,
    s_dot: Column<'a, f64>,
    sigma: Column<'a, f64>,
    chi_hat: Column<'a, f64>,
    chi_hat_dot: Column<'a, f64>,
    saturated: Column<'a, bool>,
    reference: Column<'a, f64>,
    terminal: Column<'a, f64>,
}

/// The memory this machine has available, from /proc/meminfo (None where it cannot be read).
fn available_memory() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The NumPy arrays one run records into, one per chosen signal, from `crate::pool` (memory of
/// earlier runs that no one holds any more) and borrowed for writing while the run goes on.
pub struct Recording<'py> {
    samples: usize,
    /// (signal, its array, the array's write borrow) for each chosen f64 signal.
    f64s: Vec<(&'static str, Borrowed<'py, f64>)>,
    saturated: Option<Borrowed<'py, bool>>,
}

impl<'py> Recording<'py> {
    /// Arrays for `n` samples of the chosen signals of one channel (`channels` None) or N. More
    /// than the machine's available memory, or an allocation refused, is a MemoryError that names
    /// the size and the settings behind it, before anything runs.
    pub fn new(py: Python<'py>, n: usize, chosen: Selection, channels: Option<usize>) -> PyResult<Self> {
        let bytes = n.saturating_mul(chosen.bytes_per_sample()).saturating_mul(channels.unwrap_or(1));
        let refused = |setting: &str| {
            memory_error(
                "recording the simulation",
                bytes,
                &format!(
                    "horizon / dt gives {n} samples{setting}: shorten the horizon, or record fewer signals (record=[...])"
                ),
            )
        };
        if available_memory().is_some_and(|free| bytes > free) {
            return Err(refused(", more than the memory available"));
        }
        let mut recording = Self { samples: n, f64s: Vec::new(), saturated: None };
        for &(name, k) in SIGNALS.iter().filter(|(name, _)| chosen.has(name)) {
            let shape = if name == "t" { vec![n] } else { shape_of(n, channels, k, name != "x") };
            let refused = |e: PyErr| {
                if e.is_instance_of::<pyo3::exceptions::PyMemoryError>(py) { refused("") } else { e }
            };
            if name == "saturated" {
                recording.saturated = Some(crate::pool::borrowed(py, &shape).map_err(refused)?);
            } else {
                recording.f64s.push((name, crate::pool::borrowed(py, &shape).map_err(refused)?));
            }
        }
        Ok(recording)
    }

    /// The arrays' memory, for the run to write.
    pub fn columns(&mut self) -> PyResult<Columns<'_>> {
        let mut columns = Columns::default();
        for (name, (_, guard)) in &mut self.f64s {
            let column = Column { data: guard.as_slice_mut().map_err(internal_error)? };
            macro_rules! put {
                ($($field:ident),+) => {
                    match *name {
                        "t" => columns.t = column,
                        $(stringify!($field) => columns.$field = column,)+
                        _ => {}
                    }
                };
            }
            each_f64_signal!(put);
        }
        if let Some((_, guard)) = &mut self.saturated {
            columns.saturated = Column { data: guard.as_slice_mut().map_err(internal_error)? };
        }
        Ok(columns)
    }
}

impl Columns<'_> {
    /// Whether every sample was written (a run that succeeded): t is always recorded, and each
    /// sample writes every chosen signal.
    pub fn full(&self) -> bool {
        self.samples == self.t.data.len()
    }

    /// Writes one sample, each signal at the same index (one counter for all, not one each: the
    /// run's recording callback 158 instructions a sample for 28 values, 229 with one each).
    #[inline(always)]
    fn push(&mut self, p: &Sample<f64>) {
        let k = self.samples;
        self.t.put(k, [p.t]);
        self.x.put(k, [p.x1, p.x2]);
        self.put_output(k, &p.output, p.applied, &p.reference);
        self.samples += 1;
    }

    /// Writes one sample of N channels: channel c of sample k is entry k N + c.
    pub fn push_channels<const N: usize>(&mut self, p: &dsmc_core::MultiSample<f64, N>) {
        let k = self.samples;
        self.t.put(k, [p.t]);
        self.x.put_slice(2 * N * k, p.x1.as_slice());
        self.x.put_slice(2 * N * k + N, p.x2.as_slice());
        // N-channel runs have no actuator model: the plant gets u.
        for (c, (o, r)) in p.outputs.iter().zip(&p.reference).enumerate() {
            self.put_output(N * k + c, o, o.u, r);
        }
        self.samples += 1;
    }

    /// Writes one channel's output, the u its plant got, and its reference as entry `i`.
    #[inline(always)]
    fn put_output(
        &mut self,
        i: usize,
        o: &dsmc_core::Output<f64>,
        applied: f64,
        r: &dsmc_core::ReferenceValues<f64>,
    ) {
        self.u.put(i, [o.u]);
        self.u_applied.put(i, [applied]);
        self.u_dot.put(i, [o.u_dot]);
        self.u_dot_equivalent.put(i, [o.u_dot_equivalent]);
        self.u_dot_reaching.put(i, [o.u_dot_reaching]);
        self.u_dot_switching.put(i, [o.u_dot_switching]);
        self.e.put(i, [o.e]);
        self.e_dot.put(i, [o.e_dot]);
        self.acceleration.put(i, [o.acceleration]);
        self.s.put(i, [o.s]);
        self.s_dot.put(i, [o.s_dot]);
        self.sigma.put(i, [o.sigma]);
        self.chi_hat.put(i, [o.chi_hat]);
        self.chi_hat_dot.put(i, [o.chi_hat_dot]);
        self.saturated.put(i, [o.saturated]);
        self.reference.put(i, [r.r, r.r1, r.r2, r.r3]);
        let l = &o.terminal;
        self.terminal.put(i, [l.l, l.l1, l.l2, l.l3]);
    }
}

impl Recording<'_> {
    /// The Simulation of these arrays, each of shape (n,) or (n, k) for one channel, (n, N) or
    /// (n, N, k) for N (the state x (n, 2, N), as x0 is (2, N)). `full`: whether the run wrote
    /// every element ([`Columns::full`]); a recording that is not is an internal error, since
    /// its arrays would show an earlier run's values.
    pub fn into_simulation(
        self,
        py: Python<'_>,
        full: bool,
        controller: Py<PyAny>,
        settings: Py<PyDict>,
        windows: Option<Py<PyDict>>,
        saturated_share: Option<f64>,
    ) -> PyResult<Simulation> {
        if !full {
            return Err(internal_error(format!("the run did not record all {} samples", self.samples)));
        }
        // The write borrows end here; the arrays go to the Simulation.
        let mut arrays: Vec<(&str, Py<PyArrayDyn<f64>>)> =
            self.f64s.into_iter().map(|(name, (array, _))| (name, array.unbind())).collect();
        let mut take =
            |name: &str| arrays.iter().position(|(n, _)| *n == name).map(|k| arrays.swap_remove(k).1);
        let t = take("t").ok_or_else(|| internal_error("t was not recorded"))?;
        let t = t.into_bound(py).cast_into::<PyArray1<f64>>()?.unbind();
        let saturated = self.saturated.map(|(array, _)| array.unbind());
        macro_rules! simulation {
            ($($field:ident),+) => {
                Simulation {
                    t,
                    $($field: take(stringify!($field)),)+
                    saturated,
                    saturated_share,
                    controller,
                    settings,
                    windows,
                }
            };
        }
        Ok(each_f64_signal!(simulation))
    }
}

/// The shape of a signal with `k` components (1, 2 for x, 4 for the reference) over `n` samples of
/// one channel (`channels` None) or N: the channel axis before the components, or after them
/// (`channel_first` false: x, as x0 is (2, N)).
fn shape_of(n: usize, channels: Option<usize>, k: usize, channel_first: bool) -> Vec<usize> {
    match (channels, k) {
        (None, 1) => vec![n],
        (None, k) => vec![n, k],
        (Some(c), 1) => vec![n, c],
        (Some(c), k) if channel_first => vec![n, c, k],
        (Some(c), k) => vec![n, k, c],
    }
}

impl Simulation {
    /// Every recorded signal has the shape of its run (a pickle restored must, too).
    fn check_shapes(&self, py: Python<'_>) -> PyResult<()> {
        let (n, channels) = (self.t.bind(py).len(), self.channels(py));
        let one = [
            ("u", &self.u),
            ("u_applied", &self.u_applied),
            ("u_dot", &self.u_dot),
            ("u_dot_equivalent", &self.u_dot_equivalent),
            ("u_dot_reaching", &self.u_dot_reaching),
            ("u_dot_switching", &self.u_dot_switching),
            ("e", &self.e),
            ("e_dot", &self.e_dot),
            ("acceleration", &self.acceleration),
            ("s", &self.s),
            ("s_dot", &self.s_dot),
            ("sigma", &self.sigma),
            ("chi_hat", &self.chi_hat),
            ("chi_hat_dot", &self.chi_hat_dot),
        ];
        let check = |name: &str, got: Option<&[usize]>, k: usize, first: bool| -> PyResult<()> {
            let want = shape_of(n, channels, k, first);
            match got {
                Some(got) if got != want.as_slice() => {
                    Err(value_error(format!("{name} has shape {got:?}, not {want:?}")))
                }
                _ => Ok(()),
            }
        };
        for (name, a) in one {
            check(name, a.as_ref().map(|a| a.bind(py).shape()), 1, true)?;
        }
        check("saturated", self.saturated.as_ref().map(|a| a.bind(py).shape()), 1, true)?;
        check("x", self.x.as_ref().map(|a| a.bind(py).shape()), 2, false)?;
        check("reference", self.reference.as_ref().map(|a| a.bind(py).shape()), 4, true)?;
        check("terminal", self.terminal.as_ref().map(|a| a.bind(py).shape()), 4, true)
    }
}

/// The keywords of `simulate` (and `sweep`) that set up the run, parsed and checked.
pub struct RunArgs {
    /// The core's settings.
    pub config: SimConfig<f64>,
    /// Noise, quantization and the estimator.
    pub sensors: Sensors,
}

/// The largest number of RK4 steps of the plant per sample: past it a sample would not answer
/// Ctrl-C in time, and no plant needs it.
pub const MAX_PLANT_SUBSTEPS: u64 = 100_000;

/// The simulation settings as the core takes them, from the keywords of `simulate` and `sweep`.
#[allow(clippy::too_many_arguments)]
pub fn run_args(
    horizon: &Bound<'_, PyAny>,
    dt: &Bound<'_, PyAny>,
    mode: Option<&Bound<'_, PyAny>>,
    acceleration: Option<&Bound<'_, PyAny>>,
    plant_substeps: Option<&Bound<'_, PyAny>>,
    t0: Option<&Bound<'_, PyAny>>,
    noise: Option<&Bound<'_, PyAny>>,
    estimator: Option<&Bound<'_, PyAny>>,
    warmup: Option<&Bound<'_, PyAny>>,
) -> PyResult<RunArgs> {
    let text = |v: Option<&Bound<'_, PyAny>>, name: &str| -> PyResult<Option<String>> {
        v.filter(|v| !v.is_none())
            .map(|v| v.extract::<String>().map_err(|_| type_error(name, "a string", v)))
            .transpose()
    };
    let substeps = optional_integer(plant_substeps, "plant_substeps", 1..=MAX_PLANT_SUBSTEPS)?;
    let mode = match (text(mode, "mode")?.as_deref().unwrap_or("continuous"), substeps) {
        ("continuous", None) => Mode::Continuous,
        ("continuous", Some(_)) => {
            return Err(conflict_error("plant_substeps applies only to mode=\"sampled\""));
        }
        ("sampled", substeps) => Mode::Sampled { plant_substeps: substeps.unwrap_or(1) as u32 },
        (other, _) => return Err(choice_error("mode", "\"continuous\", \"sampled\"", other)),
    };
    let estimator = estimator.filter(|e| !e.is_none()).map(|e| estimator_arg(e, "estimator")).transpose()?;
    let source = match (text(acceleration, "acceleration")?.as_deref(), estimator) {
        (Some(_), Some(_)) => {
            return Err(conflict_error(
                "acceleration goes with a measured state; with an estimator x2' is estimated",
            ));
        }
        (None | Some("measured"), _) => AccelerationSource::Measured,
        (Some("nominal"), None) => AccelerationSource::Nominal,
        (Some(other), None) => return Err(choice_error("acceleration", "\"measured\", \"nominal\"", other)),
    };
    let (horizon, dt) = (number(horizon, "horizon")?, number(dt, "dt")?);
    let mut config = SimConfig::over(horizon, dt, mode, source).map_err(|e| core_error(rename_horizon(e)))?;
    config.t0 = crate::errors::finite(optional_number(t0, "t0")?.unwrap_or(0.0), "t0")?;
    // The plant and the reference are evaluated at t0 + k dt: that must still resolve dt.
    let end = config.t0 + horizon;
    if end.abs().max(config.t0.abs()) * f64::EPSILON > 1e-6 * dt {
        return Err(value_error(format!(
            "t0 = {:e} s with horizon {horizon:e} s cannot resolve dt = {dt:e} s in floating point (the time of the \
             plant and reference would repeat): start the run nearer t = 0",
            config.t0
        )));
    }
    let noise = noise.filter(|n| !n.is_none()).map(|n| noise_arg(n, "noise")).transpose()?;
    let warmup = match (optional_number(warmup, "warmup")?, estimator) {
        (Some(_), None) => return Err(conflict_error("warmup applies to an estimator")),
        (Some(w), Some(_)) if !(w.is_finite() && (0.0..=horizon).contains(&w)) => {
            return Err(value_error(format!("warmup must lie in [0, horizon], not {w}")));
        }
        (w, _) => (w.unwrap_or(0.05) / dt).round() as usize,
    };
    let sensors = Sensors { noise, estimator: estimator.map(|e| (e, warmup)) };
    if sensors.sampled_only() && matches!(config.mode, Mode::Continuous) {
        return Err(core_error(dsmc_core::Error::NeedsSampledMode));
    }
    Ok(RunArgs { config, sensors })
}

/// What `estimator=` may be, in messages.
pub const ESTIMATOR: &str = "a dsmc.Estimator (Differentiator, Observer or FilteredDifference)";

/// The estimator `obj`, or a DsmcError naming `argument`.
pub fn estimator_arg(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<Estimator<f64>> {
    Ok(obj.cast::<PyEstimator>().map_err(|_| type_error(argument, ESTIMATOR, obj))?.borrow().inner)
}

/// The noise levels and seed of the MeasurementNoise `obj`, or a DsmcError naming `argument`.
pub fn noise_arg(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<(NoiseLevels<f64>, u64)> {
    let n = obj.cast::<PyMeasurementNoise>().map_err(|_| type_error(argument, "a MeasurementNoise", obj))?;
    Ok((n.get().levels(), n.get().seed()))
}

/// The core's "t_final" is `horizon` here.
fn rename_horizon(error: dsmc_core::Error) -> dsmc_core::Error {
    use dsmc_core::Error;
    match error {
        Error::NotPositive("t_final") => Error::NotPositive("horizon"),
        Error::NonFinite("t_final") => Error::NonFinite("horizon"),
        Error::NonFinite("t_final / dt") => Error::NonFinite("horizon / dt"),
        Error::Overflow("t_final / dt") => {
            Error::OutOfRange { name: "horizon / dt", range: "below 1e15 samples" }
        }
        other => other,
    }
}

/// The error of a simulation that stopped: the core's, with the likely cause when the loop
/// diverged under the paper's unbounded adaptation.
///
/// The exception carries where the run stopped: `step`, `t` (s) and `reason` (the core's message
/// alone), and `diverged` (True when the loop itself diverged, not a bad input).
pub fn simulation_error(error: SimError<f64>, law: &Law) -> PyErr {
    let message = error.to_string();
    let diverged = matches!(error.error, dsmc_core::Error::Diverged(_));
    let err = match (diverged, law.unbounded_adaptation()) {
        (true, Some(chi_hat0)) => value_error(format!(
            "{message}. The controller uses the paper's adaptation (22), under which chi^ never decreases (it started \
             this run at {chi_hat0:.3}): over long runs it grows until the loop chatters and diverges. Bound it: \
             Controller() (adaptation=\"recommended\"), or chi_hat_max= and leakage="
        )),
        _ => value_error(message),
    };
    Python::attach(|py| {
        let value = err.value(py);
        let _ = value.setattr("step", error.step);
        let _ = value.setattr("t", error.t);
        let _ = value.setattr("reason", error.error.to_string());
        let _ = value.setattr("diverged", diverged);
    });
    err
}

/// What `simulate` accepts as the plant.
enum PlantArg<'py> {
    /// The built-in pendulum: evaluated in Rust, no Python involved.
    Pendulum(InvertedPendulum<f64>),
    /// A plant written in Python.
    Python(PyPlant<'py>),
}

/// The metrics of consecutive windows of a run, on the true error x1 - x1d and the applied u,
/// accumulated as it goes (a day's run reduced to one row per hour, say).
/// One closed window: its index, its metrics, its largest chi^.
type Window = (usize, Metrics<f64>, f64);

struct Windows {
    length: f64,
    t0: f64,
    /// An empty accumulator with the run's options, copied for each window.
    empty: Accumulator<f64>,
    current: Option<(usize, Accumulator<f64>, f64)>,
    done: Vec<Window>,
    error: Option<dsmc_core::Error>,
}

impl Windows {
    fn new(length: f64, t0: f64, options: MetricsOptions<f64>) -> PyResult<Self> {
        let empty = Accumulator::new(options).map_err(core_error)?;
        Ok(Self { length, t0, empty, current: None, done: Vec::new(), error: None })
    }

    #[inline]
    fn push(&mut self, p: &Sample<f64>) {
        // Window k holds (t0 + k L, t0 + (k + 1) L], the first also t0: a run of whole windows
        // ends with a whole one, not with a window of its last sample alone.
        let index = (((p.t - self.t0) / self.length).ceil() as usize).saturating_sub(1);
        if self.current.as_ref().is_some_and(|(i, ..)| *i != index) {
            self.close();
        }
        let empty = self.empty;
        let (_, acc, chi) = self.current.get_or_insert((index, empty, f64::NEG_INFINITY));
        *chi = chi.max(p.output.chi_hat);
        if let Err(e) = acc.push(p.t, p.x1 - p.reference.r, p.applied)
            && self.error.is_none()
        {
            self.error = Some(e);
        }
    }

    fn close(&mut self) {
        if let Some((i, acc, chi)) = self.current.take() {
            self.done.push((i, acc.finish(), chi));
        }
    }

    /// The windows as a dict of arrays: t_start, t_end, each metric, max_chi_hat.
    fn into_dict<'py>(mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.close();
        if let Some(e) = self.error {
            return Err(core_error(e));
        }
        let d = PyDict::new(py);
        let column =
            |f: &dyn Fn(&Window) -> f64| self.done.iter().map(f).collect::<Vec<f64>>().into_pyarray(py);
        d.set_item("t_start", column(&|w| self.t0 + w.0 as f64 * self.length))?;
        d.set_item("t_end", column(&|w| self.t0 + (w.0 + 1) as f64 * self.length))?;
        for (name, read) in crate::metrics::FIELDS {
            d.set_item(name, column(&|w| read(&w.1)))?;
        }
        d.set_item("max_chi_hat", column(&|w| w.2))?;
        Ok(d)
    }
}

/// Every k-th of a stream of samples, the first included, by a countdown: `record_every` and the
/// trail without an integer division per sample.
#[derive(Clone, Copy)]
struct EveryKth {
    k: usize,
    left: usize,
}

impl EveryKth {
    fn new(k: usize) -> Self {
        Self { k: k.max(1), left: 0 }
    }

    /// Whether this sample is one of them. Cost: a comparison and a store.
    #[inline(always)]
    fn next(&mut self) -> bool {
        let now = self.left == 0;
        self.left = if now { self.k - 1 } else { self.left - 1 };
        now
    }
}

/// What `run` records: columns of every `every`-th sample, and the windows' metrics.
struct Recorder<'a> {
    columns: Columns<'a>,
    saturation: crate::saturation::Share,
    /// (t, x1, x2, x1d, x1d') at every `trail_every`-th sample, for `check_along_run`.
    trail: Vec<[f64; 5]>,
    trail_every: EveryKth,
    /// The samples recorded in `columns`: every `record_every`-th.
    every: EveryKth,
    windows: Option<Windows>,
}

/// One run of the core's simulator on a copy of the controller: the copy (advanced on success),
/// the recording, and the watch that says why it stopped.
fn run<'a, P: Plant<f64>, F: Reference<f64>>(
    mut controller: Loop,
    plant: &P,
    reference: &F,
    x0: [f64; 2],
    config: &SimConfig<f64>,
    mut recorder: Recorder<'a>,
    stop: impl Fn() -> bool,
) -> (Result<Law, SimError<f64>>, Recorder<'a>, Option<PyErr>) {
    let mut watch = Watch::signals().for_mode(config.mode);
    let result = controller.simulate_while(plant, reference, x0, config, |p| {
        if recorder.every.next() {
            recorder.columns.push(p);
        }
        recorder.saturation.push(p.t, p.output.saturated);
        if recorder.trail_every.next() {
            recorder.trail.push([p.t, p.x1, p.x2, p.reference.r, p.reference.r1]);
        }
        if let Some(w) = &mut recorder.windows {
            w.push(p);
        }
        watch.go_on() && !stop()
    });
    (result.map(|_| controller.law()), recorder, watch.error)
}

/// Runs the closed loop of `controller` on `plant` from state `x0`, tracking `reference`, from
/// t0 over `horizon` seconds in steps of `dt`, and returns every signal as NumPy arrays with the
/// final controller (`sim.controller`; the controller passed in is not changed, so the same call
/// twice gives the same result, and a run is continued explicitly with sim.controller).
///
/// `controller`: a Controller or one of the baselines (Smc, SuperTwisting, Pid); the run starts
/// from its present state. `plant`: an InvertedPendulum (the loop then runs without the GIL) or a
/// Python object with model(t, x) -> Model and acceleration(t, x, u) -> float (its partials are
/// checked against finite differences at x0 before the run and, after the first run with that
/// plant object, at 24 states along the run and beside the reference, warning of a mismatch,
/// unless check_model=False; `dsmc.modeling.check_along_run`). When u sits at the output limit in
/// more than 5 % of the samples after the first second, a UserWarning says so (`saturated_share`).
/// `reference`: a Sine, a number or a callable t -> (x1d, x1d', x1d'', x1d'''). `mode`:
/// "continuous" (controller and plant integrated together by RK4, the paper's setting) or
/// "sampled" (Controller.step every dt, the plant by `plant_substeps` RK4 steps per sample, u
/// held). `acceleration`: "measured" (the plant's true x2', the default) or "nominal" (f + b u).
/// `noise`: a MeasurementNoise (sampled mode), seeded noise and an encoder's quantization on what
/// the controller measures. `estimator`: a Differentiator, Observer or FilteredDifference (sampled
/// mode): the controller then measures x1 only (through the noise) and takes x2 and x2' from the
/// estimator, which runs alone for the first `warmup` seconds (default 0.05) while u holds. The
/// recorded `x` is the true state; `e` and `e_dot` are the errors the controller used. `record`:
/// "all" (default) or the names of the signals to keep (t always); `record_every`: keep every
/// k-th sample only (a long run). `windows`: a length L in s; `sim.windows` then holds the
/// metrics of `metrics` (on the true error x1 - x1d and the u the plant got, options `after`, `band`, `cutoff_hz`)
/// of each window (t0 + k L, t0 + (k + 1) L], over every sample, and the largest chi^ in each.
/// `actuator`: an Actuator between the controller's u and the plant (sampled mode): a delay,
/// quantization, slew limit, lag and limit, what the plant got recorded as `u_applied`.
///
/// N channels (a Controller with `channels`): `plant` a TwoLinkArm or a DecoupledPendulums (the
/// loop then runs without the GIL when the references are built in too), or a Python object with
/// model(t, x) -> Model and acceleration(t, x, u) -> N numbers (x a (2, N) array, u an (N,)
/// array); `x0` of shape (2, N); `reference` per channel as a sequence of N, or one for every
/// channel; the signals get a channel axis. `noise` and `estimator` likewise: one for every
/// channel (one MeasurementNoise gives channel i its own generator, seeded seed + i) or a
/// sequence of N, channel i measuring through entry i (and, with estimators, the model evaluated
/// at the estimated state). windows and actuator support one channel only (a DsmcError saying so).
///
/// Errors, each leaving every object as it was: DsmcError for invalid settings or a run that
/// failed (the step and time it stopped at, and a divergence named as such), the exception a
/// Python plant or reference raised, KeyboardInterrupt on Ctrl-C (checked every 50 ms),
/// MemoryError when the recording would not fit in memory.
#[pyfunction]
#[pyo3(signature = (controller, plant, reference, x0, *, horizon, dt, mode=None, acceleration=None, plant_substeps=None, t0=None, noise=None, estimator=None, warmup=None, record=None, record_every=None, windows=None, after=None, band=None, cutoff_hz=None, check_model=true, actuator=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    controller: &Bound<'_, PyAny>,
    plant: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    x0: &Bound<'_, PyAny>,
    horizon: &Bound<'_, PyAny>,
    dt: &Bound<'_, PyAny>,
    mode: Option<&Bound<'_, PyAny>>,
    acceleration: Option<&Bound<'_, PyAny>>,
    plant_substeps: Option<&Bound<'_, PyAny>>,
    t0: Option<&Bound<'_, PyAny>>,
    noise: Option<&Bound<'_, PyAny>>,
    estimator: Option<&Bound<'_, PyAny>>,
    warmup: Option<&Bound<'_, PyAny>>,
    record: Option<&Bound<'_, PyAny>>,
    record_every: Option<&Bound<'_, PyAny>>,
    windows: Option<&Bound<'_, PyAny>>,
    after: Option<&Bound<'_, PyAny>>,
    band: Option<&Bound<'_, PyAny>>,
    cutoff_hz: Option<&Bound<'_, PyAny>>,
    check_model: bool,
    actuator: Option<&Bound<'_, PyAny>>,
) -> PyResult<Simulation> {
    let every =
        optional_integer(record_every, "record_every", 1..=u64::from(u32::MAX))?.unwrap_or(1) as usize;
    if let Ok(c) = controller.cast::<PyController>()
        && let Channels::Multi(m) = &c.borrow().inner
    {
        let one_only = [("windows", windows), ("actuator", actuator)];
        if let Some((name, _)) = one_only.iter().find(|(_, v)| v.is_some_and(|v| !v.is_none())) {
            return Err(one_channel(&format!("simulate's {name}="), m.channels()));
        }
        let sensors = crate::multi::simulate::SensorArgs::of(noise, estimator, m.channels())?;
        let (noise0, estimator0) = (sensors.first.0.as_ref(), sensors.first.1.as_ref());
        let args = run_args(horizon, dt, mode, acceleration, plant_substeps, t0, noise0, estimator0, warmup)?;
        let sensors = sensors.warming_up(args.sensors.estimator.map_or(0, |(_, warmup)| warmup));
        let mut recording =
            Recording::new(py, args.config.steps / every + 1, Selection::of(record)?, Some(m.channels()))?;
        let settings = settings(py, &args.config, plant, reference, controller, noise, estimator)?;
        let (finished, columns) = crate::multi::simulate::simulate(
            py,
            m,
            plant,
            reference,
            x0,
            &args.config,
            sensors,
            recording.columns()?,
            every,
        )?;
        let full = columns.full();
        let controller = Py::new(py, PyController::from(Channels::Multi(Box::new(finished))))?.into_any();
        return recording.into_simulation(py, full, controller, settings.unbind(), None, None);
    }
    let law = Law::of(controller, "controller")?;
    let x0 = state(x0, "x0")?;
    let args = run_args(horizon, dt, mode, acceleration, plant_substeps, t0, noise, estimator, warmup)?;
    let config = SimConfig { actuator: crate::actuator::actuator_arg(actuator)?, ..args.config };
    let start = Loop::new(law, &args.sensors).map_err(core_error)?;
    let samples = config.steps / every + 1;
    let mut recording = Recording::new(py, samples, Selection::of(record)?, None)?;
    let columns = recording.columns()?;
    let options = crate::metrics::options(after, band, cutoff_hz)?;
    let windows = match optional_number(windows, "windows")? {
        Some(length) if !(length.is_finite() && length >= config.dt) => {
            return Err(value_error(format!("windows must be a length of at least dt, not {length}")));
        }
        Some(length) => Some(Windows::new(length, config.t0, options)?),
        None => None,
    };
    // States along the run for the check of a Python plant's partials (RUN_POINTS of modeling.py).
    let trail_every = (config.steps / 16).max(1);
    let trail = Vec::with_capacity(config.steps / trail_every + 2);
    let (trail_every, every) = (EveryKth::new(trail_every), EveryKth::new(every));
    let recorder = Recorder { columns, saturation: Default::default(), trail, trail_every, every, windows };
    let settings = settings(py, &config, plant, reference, controller, noise, estimator)?;

    let plant_arg = match plant.cast::<PyInvertedPendulum>() {
        Ok(pendulum) => PlantArg::Pendulum(pendulum.get().inner),
        Err(_) => {
            let python = PyPlant::new(plant)?;
            if check_model {
                crate::plant::check_once(plant, config.t0, x0)?;
            }
            PlantArg::Python(python)
        }
    };
    let reference_arg = ReferenceArg::new(reference)?;
    let sprung = |plant: &PlantArg<'_>, reference: &ReferenceArg<'_>| {
        matches!(plant, PlantArg::Python(p) if p.trap.sprung())
            || matches!(reference, ReferenceArg::Callable(r) if r.trap.sprung())
    };
    let (result, recorder, interrupted) = match (&plant_arg, &reference_arg) {
        (PlantArg::Pendulum(p), ReferenceArg::Sine(r)) => {
            py.detach(|| run(start, p, r, x0, &config, recorder, || false))
        }
        (PlantArg::Pendulum(p), ReferenceArg::Constant(r)) => {
            py.detach(|| run(start, p, r, x0, &config, recorder, || false))
        }
        (PlantArg::Pendulum(p), ReferenceArg::Callable(r)) => {
            run(start, p, r, x0, &config, recorder, || r.trap.sprung())
        }
        (PlantArg::Python(p), ReferenceArg::Sine(r)) => {
            run(start, p, r, x0, &config, recorder, || p.trap.sprung())
        }
        (PlantArg::Python(p), ReferenceArg::Constant(r)) => {
            run(start, p, r, x0, &config, recorder, || p.trap.sprung())
        }
        (PlantArg::Python(p), ReferenceArg::Callable(r)) => {
            run(start, p, r, x0, &config, recorder, || sprung(&plant_arg, &reference_arg))
        }
    };
    if let Some(error) = interrupted {
        return Err(error);
    }
    // A Python callback that raised made the run stop: raise its exception.
    if let PlantArg::Python(p) = &plant_arg
        && let Some(error) = p.trap.take()
    {
        return Err(error);
    }
    if let ReferenceArg::Callable(r) = &reference_arg
        && let Some(error) = r.trap.take()
    {
        return Err(error);
    }
    if check_model && matches!(plant_arg, PlantArg::Python(_)) {
        let trail: Vec<Vec<f64>> = recorder.trail.iter().map(|row| row.to_vec()).collect();
        py.import("dsmc.modeling")?.call_method1("check_along_run", (plant, trail))?;
    }
    let finished = result.map_err(|e| simulation_error(e, &law))?;
    let controller = finished.to_object(py, controller)?;
    let mut saturation = recorder.saturation;
    let limit = controller.bind(py).getattr("output_limit")?.extract::<Option<f64>>()?;
    saturation.warn(py, limit, 0.0)?;
    let windows = recorder.windows.map(|w| w.into_dict(py)).transpose()?.map(Bound::unbind);
    let full = recorder.columns.full();
    recording.into_simulation(py, full, controller, settings.unbind(), windows, saturation.share())
}

/// A `MultiSimulation` as pickled before N-channel runs became Simulations: its x1 and x2, each
/// (n, N), stacked into x (n, 2, N); no windows, no saturated share, and u_applied is u (those
/// runs had no actuator model).
pub fn restore_multi_simulation<'py>(
    py: Python<'py>,
    state: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let state = state.cast::<PyDict>()?.copy()?;
    let (x1, x2) = (state.as_any().get_item("x1")?, state.as_any().get_item("x2")?);
    let axis = PyDict::new(py);
    axis.set_item("axis", 1)?;
    let x = py.import("numpy")?.call_method("stack", ((x1, x2),), Some(&axis))?;
    state.set_item("x", x)?;
    state.del_item("x1")?;
    state.del_item("x2")?;
    state.set_item("windows", py.None())?;
    state.set_item("saturated_share", py.None())?;
    state.set_item("u_applied", state.as_any().get_item("u")?)?;
    <Simulation as crate::pickle::Pickle>::restore(py, state.as_any())
}

/// The run's settings as a dict, for the record and the plots' labels.
pub fn settings<'py>(
    py: Python<'py>,
    config: &SimConfig<f64>,
    plant: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    noise: Option<&Bound<'py, PyAny>>,
    estimator: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (mode, substeps) = match config.mode {
        Mode::Continuous => ("continuous", None),
        Mode::Sampled { plant_substeps } => ("sampled", Some(plant_substeps)),
    };
    d.set_item("mode", mode)?;
    d.set_item("plant_substeps", substeps)?;
    d.set_item("dt", config.dt)?;
    d.set_item("horizon", config.steps as f64 * config.dt)?;
    d.set_item("t0", config.t0)?;
    let source = match (config.acceleration, estimator.is_some_and(|e| !e.is_none())) {
        (_, true) => "estimated",
        (AccelerationSource::Measured, false) => "measured",
        (AccelerationSource::Nominal, false) => "nominal",
    };
    d.set_item("acceleration", source)?;
    let repr = |o: &Bound<'py, PyAny>| o.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    d.set_item("plant", repr(plant))?;
    d.set_item("reference", repr(reference))?;
    d.set_item("controller", repr(controller))?;
    d.set_item("noise", noise.filter(|n| !n.is_none()).map(repr))?;
    d.set_item("estimator", estimator.filter(|e| !e.is_none()).map(repr))?;
    let actuator = crate::actuator::PyActuator { inner: config.actuator };
    d.set_item("actuator", (!config.actuator.is_ideal()).then(|| actuator.describe()))?;
    Ok(d)
}

/// Reads a Python int argument in a range (for `sweep`'s threads and the like).
pub fn count(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    range: std::ops::RangeInclusive<u64>,
) -> PyResult<Option<u64>> {
    match obj.filter(|o| !o.is_none()) {
        Some(o) => integer(o, name, range).map(Some),
        None => Ok(None),
    }
}

/// The pickle of a Simulation: every recorded signal (one list, `each_f64_signal!`), t, the
/// saturation and what the run kept, by name.
macro_rules! pickle_simulation {
    ($($signal:ident),*) => {
        crate::pickle::pickle_record!(
            Simulation,
            checked by check_shapes,
            [t, $($signal,)* saturated, saturated_share, controller, settings, windows]
        );
    };
}
each_f64_signal!(pickle_simulation);
