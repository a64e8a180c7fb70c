//! Many closed loops at once, for studies such as `python -m dsmc robustness`: every controller
//! on every plant, in parallel (rayon, here and never in the core) and without the GIL, each run
//! reduced to its metrics as it goes (nothing is recorded).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use dsmc_core::metrics::{Accumulator, Metrics, MetricsOptions};
use dsmc_core::{InvertedPendulum, Model, Plant, Reference, ReferenceValues, SimConfig, Sine};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::errors::{core_error, internal_error, type_error};
use crate::laws::Law;
use crate::laws::Loop;
use crate::metrics::options;
use crate::noise::PyMeasurementNoise;
use crate::plant::{PyInvertedPendulum, state};
use crate::reference::ReferenceArg;
use crate::simulate::{check_noise, sim_config};

/// How often the calling thread reports progress and looks for Ctrl-C while the runs go on.
const POLL: Duration = Duration::from_millis(50);

/// The true pendulum seen by the controller through another, nominal one: `actual`'s acceleration
/// (its disturbance included) is integrated, `model`'s f, b and partials are what the law uses.
#[derive(Clone, Copy)]
struct Mismatched {
    model: InvertedPendulum<f64>,
    actual: InvertedPendulum<f64>,
}

impl Plant<f64> for Mismatched {
    fn model(&self, t: f64, x1: f64, x2: f64) -> Model<f64> {
        self.model.model(t, x1, x2)
    }

    fn acceleration(&self, t: f64, x1: f64, x2: f64, u: f64) -> f64 {
        self.actual.acceleration(t, x1, x2, u)
    }
}

/// A reference that needs no Python, so that runs can go on without the GIL.
#[derive(Clone, Copy)]
enum Fixed {
    Sine(Sine<f64>),
    Constant(f64),
}

impl Reference<f64> for Fixed {
    fn at(&self, t: f64) -> ReferenceValues<f64> {
        match self {
            Self::Sine(s) => s.at(t),
            Self::Constant(c) => c.at(t),
        }
    }
}

/// What one run leaves: its metrics (or why it stopped) and the final switching gain.
struct Outcome {
    metrics: Result<Metrics<f64>, String>,
    final_chi_hat: f64,
}

/// One closed loop reduced to the metrics of the true error x1 - x1d and the applied u.
#[allow(clippy::too_many_arguments)]
fn one(
    law: Law,
    plant: &Mismatched,
    reference: &Fixed,
    x0: [f64; 2],
    config: &SimConfig<f64>,
    noise: Option<&PyMeasurementNoise>,
    seed: u64,
    options: MetricsOptions<f64>,
) -> Outcome {
    let failed = |message: String| Outcome { metrics: Err(message), final_chi_hat: f64::NAN };
    let mut controller = match Loop::new(law, noise, seed) {
        Ok(c) => c,
        Err(e) => return failed(e.to_string()),
    };
    let mut acc = match Accumulator::new(options) {
        Ok(a) => a,
        Err(e) => return failed(e.to_string()),
    };
    let (mut metric_error, mut final_chi_hat) = (None, f64::NAN);
    let result = dsmc_core::simulate(&mut controller, plant, reference, x0, config, |p| {
        final_chi_hat = p.output.chi_hat;
        if metric_error.is_none()
            && let Err(e) = acc.push(p.t, p.x1 - p.reference.r, p.output.u)
        {
            metric_error = Some(e);
        }
    });
    match (result, metric_error) {
        (Err(e), _) => failed(e.to_string()),
        (Ok(_), Some(e)) => failed(e.to_string()),
        (Ok(_), None) => Outcome { metrics: Ok(acc.finish()), final_chi_hat },
    }
}

/// The metrics of every run of a `sweep`, as arrays of shape (controllers, plants): entry
/// [i, j] is controller i on plant j. A run that stopped (e.g. the pendulum fell to
/// |x1| = pi/2, where b = 0) has NaN metrics, `completed` False and its reason in `errors`.
#[pyclass(name = "Sweep", module = "dsmc", frozen, get_all)]
pub struct Sweep {
    /// Integral of |e| dt, e = x1 - x1d the true tracking error.
    iae: Py<PyArray2<f64>>,
    /// Integral of e^2 dt.
    ise: Py<PyArray2<f64>>,
    /// Integral of t |e| dt.
    itae: Py<PyArray2<f64>>,
    /// RMS of e over t >= after.
    rms_after: Py<PyArray2<f64>>,
    /// max |e| over t >= after.
    max_after: Py<PyArray2<f64>>,
    /// Settling time into |e| <= band, s; NaN where the run ended outside the band.
    settling_time: Py<PyArray2<f64>>,
    /// Integral of u^2 dt.
    control_energy: Py<PyArray2<f64>>,
    /// max |u|.
    max_abs_u: Py<PyArray2<f64>>,
    /// Total variation of u.
    total_variation_u: Py<PyArray2<f64>>,
    /// Energy of u above the cutoff.
    high_frequency_energy_u: Py<PyArray2<f64>>,
    /// The switching gain at the end (chi^ for the paper's controller; the fixed gain of a baseline).
    final_chi_hat: Py<PyArray2<f64>>,
    /// True where the run reached the horizon.
    completed: Py<PyArray2<bool>>,
    /// Why each run stopped, None for those that completed; a list per controller.
    errors: Vec<Vec<Option<String>>>,
}

#[pymethods]
impl Sweep {
    fn __repr__(&self, py: Python<'_>) -> String {
        let shape = numpy::PyUntypedArrayMethods::shape(self.iae.bind(py)).to_vec();
        format!("Sweep({} controllers x {} plants)", shape[0], shape[1])
    }
}

impl Sweep {
    fn new(py: Python<'_>, outcomes: &[Outcome], controllers: usize, plants: usize) -> PyResult<Self> {
        let matrix = |f: &dyn Fn(&Metrics<f64>) -> f64| -> PyResult<Py<PyArray2<f64>>> {
            let v = outcomes.iter().map(|o| o.metrics.as_ref().map_or(f64::NAN, f)).collect();
            Ok(Array2::from_shape_vec((controllers, plants), v)
                .map_err(internal_error)?
                .into_pyarray(py)
                .unbind())
        };
        let chi = outcomes.iter().map(|o| o.final_chi_hat).collect();
        let done = outcomes.iter().map(|o| o.metrics.is_ok()).collect();
        let errors = outcomes
            .chunks(plants.max(1))
            .map(|row| row.iter().map(|o| o.metrics.as_ref().err().cloned()).collect())
            .collect();
        Ok(Self {
            iae: matrix(&|m| m.iae)?,
            ise: matrix(&|m| m.ise)?,
            itae: matrix(&|m| m.itae)?,
            rms_after: matrix(&|m| m.rms_after)?,
            max_after: matrix(&|m| m.max_after)?,
            settling_time: matrix(&|m| m.settling_time.unwrap_or(f64::NAN))?,
            control_energy: matrix(&|m| m.control_energy)?,
            max_abs_u: matrix(&|m| m.max_abs_u)?,
            total_variation_u: matrix(&|m| m.total_variation_u)?,
            high_frequency_energy_u: matrix(&|m| m.high_frequency_energy_u)?,
            final_chi_hat: Array2::from_shape_vec((controllers, plants), chi)
                .map_err(internal_error)?
                .into_pyarray(py)
                .unbind(),
            completed: Array2::from_shape_vec((controllers, plants), done)
                .map_err(internal_error)?
                .into_pyarray(py)
                .unbind(),
            errors: if plants == 0 { vec![Vec::new(); controllers] } else { errors },
        })
    }
}

/// Runs every controller in `controllers` on every pendulum in `plants` from state x0, each run
/// from a copy of the controller as it is (the objects themselves are not changed), and returns
/// the metrics of each run (a Sweep).
///
/// `plants`: InvertedPendulum objects, the true plants (their disturbance included). `model`:
/// the nominal pendulum every controller sees through its model f, b (e.g. the paper's, while
/// the plants' masses differ); None: each plant's own. `reference`: a Sine or a number (no
/// Python callable: the runs go on without the GIL). `horizon`, `dt`, `mode`, `acceleration`,
/// `plant_substeps` as for `simulate`. `noise`: a MeasurementNoise; the runs on plant j draw
/// from seed + j, so on one plant every controller meets the same noise. The metrics are those
/// of `metrics` (options `after`, `band`, `cutoff_hz`) on the true error x1 - x1d and the
/// applied u.
///
/// `threads`: worker threads (None: one per core; 1: the runs one after another, in order, on a
/// single thread). The result does not depend on it: each run is a function of its inputs alone.
/// `progress`: None or a callable progress(done, total), called from the calling thread about
/// every 50 ms while runs complete and once at the end; an exception it raises (or Ctrl-C)
/// stops the sweep and is raised here. Raises DsmcError for invalid settings, TypeError naming
/// the entry for a controller or plant of the wrong type.
#[pyfunction]
#[pyo3(signature = (controllers, plants, reference, x0, *, horizon, dt, model=None, mode="continuous", acceleration="measured", plant_substeps=None, noise=None, after=0.0, band=0.01, cutoff_hz=5.0, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    controllers: &Bound<'_, PyAny>,
    plants: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    x0: &Bound<'_, PyAny>,
    horizon: f64,
    dt: f64,
    model: Option<PyRef<'_, PyInvertedPendulum>>,
    mode: &str,
    acceleration: &str,
    plant_substeps: Option<u32>,
    noise: Option<PyRef<'_, PyMeasurementNoise>>,
    after: f64,
    band: f64,
    cutoff_hz: f64,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Sweep> {
    let laws = items(controllers, "controllers", |item, name| Law::of(item, &name))?;
    let actual = items(plants, "plants", |item, name| {
        item.cast::<PyInvertedPendulum>()
            .map(|p| p.get().inner)
            .map_err(|_| type_error(&name, "an InvertedPendulum", item))
    })?;
    let model = model.map(|m| m.inner);
    let plants: Vec<Mismatched> =
        actual.iter().map(|&actual| Mismatched { model: model.unwrap_or(actual), actual }).collect();
    let reference = match ReferenceArg::new(reference)? {
        ReferenceArg::Sine(s) => Fixed::Sine(s),
        ReferenceArg::Constant(c) => Fixed::Constant(c),
        ReferenceArg::Callable(_) => {
            return Err(type_error("reference", "a Sine or a number (a callable needs the GIL)", reference));
        }
    };
    let x0 = state(x0, "x0")?;
    let config = sim_config(horizon, dt, mode, acceleration, plant_substeps, 0.0)?;
    let noise = noise.as_deref().copied();
    check_noise(&config, noise.as_ref())?;
    let options = options(after, band, cutoff_hz);
    Accumulator::new(options).map_err(core_error)?;
    if threads == Some(0) {
        return Err(core_error(dsmc_core::Error::NotPositive("threads")));
    }
    let pool = match threads {
        Some(1) => None,
        n => Some(
            rayon::ThreadPoolBuilder::new().num_threads(n.unwrap_or(0)).build().map_err(internal_error)?,
        ),
    };

    let tasks: Vec<(usize, usize)> =
        (0..laws.len()).flat_map(|i| (0..plants.len()).map(move |j| (i, j))).collect();
    let total = tasks.len();
    let done = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    let run = |&(i, j): &(usize, usize)| -> Outcome {
        if cancel.load(Ordering::Relaxed) {
            return Outcome { metrics: Err("cancelled".to_owned()), final_chi_hat: f64::NAN };
        }
        let seed = noise.map_or(0, |n| n.seed().wrapping_add(j as u64));
        let out = one(laws[i], &plants[j], &reference, x0, &config, noise.as_ref(), seed, options);
        done.fetch_add(1, Ordering::Relaxed);
        out
    };
    let work = || -> Vec<Outcome> {
        match &pool {
            None => tasks.iter().map(run).collect(),
            Some(pool) => pool.install(|| tasks.par_iter().map(run).collect()),
        }
    };
    let (outcomes, stopped) = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(work);
            let mut stopped: Option<PyErr> = None;
            let mut reported = None;
            loop {
                let finished = worker.is_finished();
                let now = done.load(Ordering::Relaxed);
                if stopped.is_none() {
                    let polled = Python::attach(|py| -> PyResult<()> {
                        py.check_signals()?;
                        match &progress {
                            Some(p) if reported != Some(now) => p.call1(py, (now, total)).map(drop),
                            _ => Ok(()),
                        }
                    });
                    reported = Some(now);
                    if let Err(e) = polled {
                        cancel.store(true, Ordering::Relaxed);
                        stopped = Some(e);
                    }
                }
                if finished {
                    break;
                }
                std::thread::sleep(POLL);
            }
            (worker.join(), stopped)
        })
    });
    if let Some(error) = stopped {
        return Err(error);
    }
    let outcomes = outcomes.map_err(|_| internal_error("a worker thread panicked"))?;
    Sweep::new(py, &outcomes, laws.len(), plants.len())
}

/// Each item of the iterable `obj` converted by `convert(item, "argument[k]")`.
fn items<T>(
    obj: &Bound<'_, PyAny>,
    argument: &str,
    convert: impl Fn(&Bound<'_, PyAny>, String) -> PyResult<T>,
) -> PyResult<Vec<T>> {
    let iter = obj.try_iter().map_err(|_| type_error(argument, "a sequence", obj))?;
    iter.enumerate().map(|(k, item)| convert(&item?, format!("{argument}[{k}]"))).collect()
}
