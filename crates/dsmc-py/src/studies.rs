//! Many closed loops at once, the engine of `dsmc.sweep`: every controller on every plant, the
//! built-in pendulums in parallel (rayon, here and never in the core) without the GIL, plants
//! written in Python one after another under it; each run reduced to its metrics as it goes
//! (nothing is recorded). In sampled mode the pendulum runs share the reference's values and the
//! disturbance's time functions, which the first run records on a tape for the others
//! ([`crate::tape`]). `dsmc.sweep` (Python) wraps it, and splits the work over an Executor.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::time::Duration;

use dsmc_core::metrics::{Accumulator, Metrics, MetricsOptions};
use dsmc_core::{
    AffineAcceleration, InvertedPendulum, Model, Plant, Reference, ReferenceValues, SimConfig, Sine,
    TimeTerms,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::errors::{core_error, type_error, value_error};
use crate::interrupt::Watch;
use crate::laws::{Law, Loop, Sensors};
use crate::metrics::{FIELDS, options};
use crate::plant::{PyInvertedPendulum, PyPlant, state};
use crate::reference::ReferenceArg;
use crate::simulate::{count, run_args};
use crate::tape::{Cursor, Tape};

/// How often the calling thread reports progress and looks for Ctrl-C while the runs go on.
const POLL: Duration = Duration::from_millis(50);
/// The most worker threads a sweep starts.
const MAX_THREADS: u64 = 256;

/// The true pendulum seen by the controller through another, nominal one: `actual`'s acceleration
/// (its disturbance included) is integrated, `model`'s f, b and partials are what the law uses
/// (None: the pendulum is its own model, and gives model and acceleration from one evaluation).
/// `times`: the sweep's tape of `actual`'s disturbance time functions, if its frequencies are the
/// tape's. `sees_true_state`: the controller sees (x1, x2) as they are (no noise, no estimator),
/// so that the simulator uses the model at the true state, which then comes with the acceleration.
#[derive(Clone, Copy)]
struct Mismatched<'a, 't> {
    model: Option<InvertedPendulum<f64>>,
    actual: InvertedPendulum<f64>,
    times: Option<&'a Cursor<'t, [f64; 2]>>,
    sees_true_state: bool,
}

impl Plant<f64> for Mismatched<'_, '_> {
    fn model(&self, t: f64, x1: f64, x2: f64) -> Model<f64> {
        self.model.as_ref().unwrap_or(&self.actual).model(t, x1, x2)
    }

    fn acceleration(&self, t: f64, x1: f64, x2: f64, u: f64) -> f64 {
        self.actual.acceleration(t, x1, x2, u)
    }

    fn affine_acceleration(&self, t: f64, x1: f64, x2: f64) -> Option<AffineAcceleration<f64>> {
        self.actual.affine_acceleration(t, x1, x2)
    }

    fn model_and_acceleration(
        &self,
        t: f64,
        x1: f64,
        x2: f64,
    ) -> (Option<Model<f64>>, Option<AffineAcceleration<f64>>) {
        self.model_and_acceleration_with(&self.time_terms(t), x1, x2)
    }

    // The time terms of `actual`'s disturbance, once per instant as the pendulum shares them
    // (without these three the simulator fell back to `acceleration` at each RK4 stage: four
    // evaluations of cos(pi t) and sin(1.5 t) per sample, 37 % of a robustness sweep's time).
    // The nominal model has no time terms (the pendulum's f and b do not depend on t).

    #[inline(always)]
    fn time_terms(&self, t: f64) -> TimeTerms<f64> {
        let disturbance = &self.actual.disturbance;
        match self.times {
            Some(tape) => disturbance.time_terms_from(t, tape.get(t, || disturbance.time_functions(t))),
            None => self.actual.time_terms(t),
        }
    }

    #[inline(always)]
    fn acceleration_with(&self, time: &TimeTerms<f64>, x1: f64, x2: f64, u: f64) -> f64 {
        self.actual.acceleration_with(time, x1, x2, u)
    }

    #[inline(always)]
    fn model_and_acceleration_with(
        &self,
        time: &TimeTerms<f64>,
        x1: f64,
        x2: f64,
    ) -> (Option<Model<f64>>, Option<AffineAcceleration<f64>>) {
        match &self.model {
            // The nominal model from the true pendulum's sin_cos of x1 (else `model` computes its own).
            Some(nominal) if self.sees_true_state => {
                let (model, affine) = self.actual.nominal_model_and_acceleration_with(nominal, time, x1, x2);
                (Some(model), Some(affine))
            }
            Some(_) => (None, self.actual.model_and_acceleration_with(time, x1, x2).1),
            None => self.actual.model_and_acceleration_with(time, x1, x2),
        }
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

/// A [`Fixed`] reference read from the sweep's tape of its values where it has them.
struct Taped<'a, 't> {
    fixed: Fixed,
    values: &'a Cursor<'t, ReferenceValues<f64>>,
}

impl Reference<f64> for Taped<'_, '_> {
    #[inline(always)]
    fn at(&self, t: f64) -> ReferenceValues<f64> {
        match self.fixed {
            Fixed::Sine(s) => self.values.get(t, || s.at(t)),
            Fixed::Constant(c) => c.at(t),
        }
    }
}

/// What the pendulum runs of a sweep share (sampled mode): the reference's values and the
/// disturbance's time functions at the instants the runs take, recorded by the first run.
struct Tapes {
    reference: Tape<ReferenceValues<f64>>,
    times: Tape<[f64; 2]>,
    /// The bits of the time functions' two frequencies (those of the first run's pendulum).
    frequencies: [u64; 2],
}

/// The bits of a pendulum's disturbance frequencies: runs whose bits are equal share time functions.
fn frequencies(p: &InvertedPendulum<f64>) -> [u64; 2] {
    [p.disturbance.time_freq.to_bits(), p.disturbance.input_freq.to_bits()]
}

/// What one run leaves: its metrics (or why it stopped) and the final switching gain.
struct Outcome {
    metrics: Result<Metrics<f64>, String>,
    final_chi_hat: f64,
}

/// One closed loop reduced to the metrics of the true error x1 - x1d and the applied u; stops
/// early, as "cancelled", when `watch` says so.
#[allow(clippy::too_many_arguments)]
fn one<P: Plant<f64>, F: Reference<f64>>(
    law: Law,
    plant: &P,
    reference: &F,
    x0: [f64; 2],
    config: &SimConfig<f64>,
    sensors: &Sensors,
    options: MetricsOptions<f64>,
    watch: &mut Watch<'_>,
) -> Outcome {
    let failed = |message: String| Outcome { metrics: Err(message), final_chi_hat: f64::NAN };
    let mut controller = match Loop::new(law, sensors) {
        Ok(c) => c,
        Err(e) => return failed(e.to_string()),
    };
    let mut acc = match Accumulator::new(options) {
        Ok(a) => a,
        Err(e) => return failed(e.to_string()),
    };
    let (mut metric_error, mut final_chi_hat) = (None, f64::NAN);
    let result = controller.simulate_while(plant, reference, x0, config, |p| {
        final_chi_hat = p.output.chi_hat;
        if metric_error.is_none()
            && let Err(e) = acc.push(p.t, p.x1 - p.reference.r, p.applied)
        {
            metric_error = Some(e);
        }
        watch.go_on()
    });
    match (result, metric_error) {
        (Err(e), _) if e.error == dsmc_core::Error::Stopped => failed("cancelled".to_owned()),
        (Err(e), _) => failed(crate::simulate::simulation_error(e, &law).to_string()),
        (Ok(_), Some(e)) => failed(e.to_string()),
        (Ok(_), None) => Outcome { metrics: Ok(acc.finish()), final_chi_hat },
    }
}

/// The outcomes as a dict of (controllers, plants) arrays, `completed`, and `errors` per run.
fn results<'py>(
    py: Python<'py>,
    outcomes: &[Outcome],
    controllers: usize,
    plants: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let shape = (controllers, plants);
    let matrix = |values: Vec<f64>| -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(Array2::from_shape_vec(shape, values).map_err(crate::errors::internal_error)?.into_pyarray(py))
    };
    for (name, read) in FIELDS {
        dict.set_item(
            name,
            matrix(outcomes.iter().map(|o| o.metrics.as_ref().map_or(f64::NAN, read)).collect())?,
        )?;
    }
    dict.set_item("final_chi_hat", matrix(outcomes.iter().map(|o| o.final_chi_hat).collect())?)?;
    let done: Vec<bool> = outcomes.iter().map(|o| o.metrics.is_ok()).collect();
    dict.set_item(
        "completed",
        Array2::from_shape_vec(shape, done).map_err(crate::errors::internal_error)?.into_pyarray(py),
    )?;
    let errors: Vec<Vec<Option<String>>> = (0..controllers)
        .map(|i| (0..plants).map(|j| outcomes[i * plants + j].metrics.as_ref().err().cloned()).collect())
        .collect();
    dict.set_item("errors", errors)?;
    Ok(dict)
}

/// A plant of the sweep: a pendulum, run in parallel, or one written in Python, run under the GIL.
enum SweepPlant<'py> {
    Pendulum(InvertedPendulum<f64>),
    Python(Bound<'py, PyAny>),
}

/// The engine of `dsmc.sweep` (see its docstring there): every controller on every plant, and a
/// dict of the metrics as (controllers, plants) arrays with `completed` and `errors`.
/// `seed_offset` is the index of the first plant in the whole sweep, so that a chunk of plants
/// draws the noise it would have drawn in one local run (plant j from seed + j). `progress(done,
/// total)` is called about every 50 ms (and once at the end), whether or not a run finished since;
/// `cancelled()`, an executor's chunk being told to stop, is asked as often: true stops the sweep
/// with a DsmcError, as an exception from `progress` or Ctrl-C stops it with theirs.
#[pyfunction]
#[pyo3(signature = (controllers, plants, reference, x0, *, horizon, dt, model=None, mode=None, acceleration=None, plant_substeps=None, noise=None, estimator=None, warmup=None, after=None, band=None, cutoff_hz=None, threads=None, progress=None, cancelled=None, seed_offset=0, actuator=None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_local<'py>(
    py: Python<'py>,
    controllers: &Bound<'py, PyAny>,
    plants: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    x0: &Bound<'py, PyAny>,
    horizon: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    model: Option<&Bound<'py, PyAny>>,
    mode: Option<&Bound<'py, PyAny>>,
    acceleration: Option<&Bound<'py, PyAny>>,
    plant_substeps: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    estimator: Option<&Bound<'py, PyAny>>,
    warmup: Option<&Bound<'py, PyAny>>,
    after: Option<&Bound<'py, PyAny>>,
    band: Option<&Bound<'py, PyAny>>,
    cutoff_hz: Option<&Bound<'py, PyAny>>,
    threads: Option<&Bound<'py, PyAny>>,
    progress: Option<Py<PyAny>>,
    cancelled: Option<Py<PyAny>>,
    seed_offset: u64,
    actuator: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let laws = items(controllers, "controllers", |item, name| Law::of(item, &name))?;
    let model = match model.filter(|m| !m.is_none()) {
        Some(m) => Some(
            m.cast::<PyInvertedPendulum>()
                .map_err(|_| type_error("model", "an InvertedPendulum", m))?
                .get()
                .inner,
        ),
        None => None,
    };
    let plants = items(plants, "plants", |item, _| {
        Ok(match item.cast::<PyInvertedPendulum>() {
            Ok(p) => SweepPlant::Pendulum(p.get().inner),
            Err(_) => {
                PyPlant::new(item)?;
                SweepPlant::Python(item.clone())
            }
        })
    })?;
    let reference_arg = ReferenceArg::new(reference)?;
    let fixed = match &reference_arg {
        ReferenceArg::Sine(s) => Some(Fixed::Sine(*s)),
        ReferenceArg::Constant(c) => Some(Fixed::Constant(*c)),
        ReferenceArg::Callable(_) => None,
    };
    let x0 = state(x0, "x0")?;
    let args = run_args(horizon, dt, mode, acceleration, plant_substeps, None, noise, estimator, warmup)?;
    let config = SimConfig { actuator: crate::actuator::actuator_arg(actuator)?, ..args.config };
    let sensors = args.sensors;
    let sees_true_state = !sensors.sampled_only();
    let options = options(after, band, cutoff_hz)?;
    check_up_front(x0, &config, &sensors, options)?;
    let threads = count(threads, "threads", 1..=MAX_THREADS)?;

    let tasks: Vec<(usize, usize)> =
        (0..laws.len()).flat_map(|i| (0..plants.len()).map(move |j| (i, j))).collect();
    let seed =
        |j: usize| sensors.noise.map_or(0, |(_, s)| s.wrapping_add(seed_offset).wrapping_add(j as u64));
    let total = tasks.len();
    let done = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    let mut outcomes: Vec<Option<Outcome>> = (0..total).map(|_| None).collect();
    // The look every 50 ms: progress as it stands, then whether the caller's executor cancelled.
    let look = |py: Python<'_>| -> PyResult<()> {
        if let Some(p) = &progress {
            p.call1(py, (done.load(Ordering::Relaxed), total))?;
        }
        match &cancelled {
            Some(c) if c.call0(py)?.is_truthy(py)? => Err(value_error("the sweep was cancelled")),
            _ => Ok(()),
        }
    };

    // Plants written in Python (or a Python reference): one after another, under the GIL, with one
    // watch across the runs, so that short runs too are looked after every 50 ms.
    let mut watch = Watch::signals().for_mode(config.mode).with_hook(&look);
    for (k, &(i, j)) in tasks.iter().enumerate() {
        let python_plant = matches!(plants[j], SweepPlant::Python(_));
        if !python_plant && fixed.is_some() {
            continue;
        }
        let sensors = sensors.seeded(seed(j));
        let outcome = match &plants[j] {
            SweepPlant::Python(p) => {
                let plant = PyPlant::new(p)?;
                let out = match &reference_arg {
                    ReferenceArg::Callable(r) => {
                        one(laws[i], &plant, r, x0, &config, &sensors, options, &mut watch)
                    }
                    ReferenceArg::Sine(r) => {
                        one(laws[i], &plant, r, x0, &config, &sensors, options, &mut watch)
                    }
                    ReferenceArg::Constant(r) => {
                        one(laws[i], &plant, r, x0, &config, &sensors, options, &mut watch)
                    }
                };
                if let Some(error) = plant.trap.take() {
                    return Err(error);
                }
                out
            }
            SweepPlant::Pendulum(actual) => match &reference_arg {
                ReferenceArg::Callable(r) => {
                    let plant = Mismatched { model, actual: *actual, times: None, sees_true_state };
                    one(laws[i], &plant, r, x0, &config, &sensors, options, &mut watch)
                }
                _ => continue,
            },
        };
        if let Some(error) = watch.error.take() {
            return Err(error);
        }
        if let ReferenceArg::Callable(r) = &reference_arg
            && let Some(error) = r.trap.take()
        {
            return Err(error);
        }
        outcomes[k] = Some(outcome);
        done.fetch_add(1, Ordering::Relaxed);
    }

    // The pendulums with a Rust reference: in parallel, without the GIL.
    if let Some(fixed) = fixed {
        let parallel: Vec<(usize, usize, usize, InvertedPendulum<f64>)> = tasks
            .iter()
            .enumerate()
            .filter_map(|(k, &(i, j))| match plants[j] {
                SweepPlant::Pendulum(p) => Some((k, i, j, p)),
                SweepPlant::Python(_) => None,
            })
            .collect();
        let pool = match threads {
            Some(1) => None,
            n => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n.unwrap_or(0) as usize)
                    .build()
                    .map_err(|e| value_error(format!("threads: could not start the worker threads ({e})")))?,
            ),
        };
        // In sampled mode every run asks for the reference and the time functions at the same
        // instants in the same order: the first run records them, the others replay them.
        let sampled = matches!(config.mode, dsmc_core::Mode::Sampled { .. });
        let run = |&(_, i, j, p): &(usize, usize, usize, InvertedPendulum<f64>),
                   reference: &Cursor<'_, ReferenceValues<f64>>,
                   times: &Cursor<'_, [f64; 2]>,
                   shared: [u64; 2]|
         -> Outcome {
            let mut watch = Watch::cancelled_by(&cancel).for_mode(config.mode);
            let sensors = sensors.seeded(seed(j));
            let out = if sampled {
                let times = (frequencies(&p) == shared).then_some(times);
                let plant = Mismatched { model, actual: p, times, sees_true_state };
                let reference = Taped { fixed, values: reference };
                one(laws[i], &plant, &reference, x0, &config, &sensors, options, &mut watch)
            } else {
                let plant = Mismatched { model, actual: p, times: None, sees_true_state };
                one(laws[i], &plant, &fixed, x0, &config, &sensors, options, &mut watch)
            };
            done.fetch_add(1, Ordering::Relaxed);
            out
        };
        let work = || -> Vec<Outcome> {
            let Some((first, rest)) = parallel.split_first() else { return Vec::new() };
            let samples = config.steps + 1;
            let substeps = match config.mode {
                dsmc_core::Mode::Sampled { plant_substeps } => plant_substeps as usize,
                dsmc_core::Mode::Continuous => 0,
            };
            let mut tapes = Tapes {
                reference: Tape::new(if sampled { samples } else { 0 }),
                times: Tape::new(samples.saturating_mul(3 * substeps)),
                frequencies: frequencies(&first.3),
            };
            let recorded = run(
                first,
                &Cursor::Record(RefCell::new(&mut tapes.reference)),
                &Cursor::Record(RefCell::new(&mut tapes.times)),
                tapes.frequencies,
            );
            let tapes = &tapes;
            let replay = |task: &(usize, usize, usize, InvertedPendulum<f64>)| {
                run(task, &Cursor::replay(&tapes.reference), &Cursor::replay(&tapes.times), tapes.frequencies)
            };
            let replayed: Vec<Outcome> = match &pool {
                None => rest.iter().map(replay).collect(),
                Some(pool) => pool.install(|| rest.par_iter().map(replay).collect()),
            };
            std::iter::once(recorded).chain(replayed).collect()
        };
        let (finished, stopped) = py.detach(|| {
            std::thread::scope(|scope| {
                // The worker says it is done on this channel: the wait below ends then, not at the
                // next 50 ms look (a one-run sweep took 50 ms whatever its run's 2 ms).
                let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
                let worker = scope.spawn(move || {
                    let outcomes = work();
                    let _ = done_tx.send(());
                    outcomes
                });
                let mut stopped: Option<PyErr> = None;
                loop {
                    if stopped.is_none() {
                        let polled = Python::attach(|py| py.check_signals().and_then(|()| look(py)));
                        if let Err(e) = polled {
                            cancel.store(true, Ordering::Relaxed);
                            stopped = Some(e);
                        }
                    }
                    // A message, or the sender dropped (the worker ended, a panic included).
                    if done_rx.recv_timeout(POLL) != Err(RecvTimeoutError::Timeout) {
                        break;
                    }
                }
                (worker.join(), stopped)
            })
        });
        if let Some(error) = stopped {
            return Err(error);
        }
        let finished = finished.map_err(|_| crate::errors::internal_error("a worker thread panicked"))?;
        for ((k, ..), outcome) in parallel.iter().zip(finished) {
            outcomes[*k] = Some(outcome);
        }
    }
    if let Some(p) = &progress {
        p.call1(py, (done.load(Ordering::Relaxed), total))?;
    }
    let outcomes: Vec<Outcome> = outcomes
        .into_iter()
        .map(|o| o.unwrap_or(Outcome { metrics: Err("not run".to_owned()), final_chi_hat: f64::NAN }))
        .collect();
    results(py, &outcomes, laws.len(), plants.len())
}

/// What would make every run fail, refused before any (E16: each run failed instead, and tune
/// then reported a misleading calibration error): a non-finite x0, metrics options that the run's
/// samples cannot meet (a cutoff_hz past the Nyquist frequency of dt: two samples dt apart are
/// pushed to a fresh accumulator, so the check is the one every run makes), and a filtered
/// difference designed for another dt.
fn check_up_front(
    x0: [f64; 2],
    config: &SimConfig<f64>,
    sensors: &Sensors,
    options: MetricsOptions<f64>,
) -> PyResult<()> {
    if !x0.iter().all(|v| v.is_finite()) {
        return Err(core_error(dsmc_core::Error::NonFinite("x0")));
    }
    let mut acc = Accumulator::new(options).map_err(core_error)?;
    acc.push(0.0, 0.0, 0.0).and_then(|()| acc.push(config.dt, 0.0, 0.0)).map_err(core_error)?;
    if let Some((dsmc_core::Estimator::FilteredDifference(f), _)) = &sensors.estimator
        && f.dt() != config.dt
    {
        return Err(value_error(format!(
            "estimator: the filtered difference was designed for dt = {}, the runs sample every dt = {}",
            f.dt(),
            config.dt
        )));
    }
    Ok(())
}

/// Each item of the sequence `obj` converted by `convert(item, "argument[k]")`; a list or tuple
/// (any other iterable, which might not end, is refused).
fn items<'py, T>(
    obj: &Bound<'py, PyAny>,
    argument: &str,
    convert: impl Fn(&Bound<'py, PyAny>, String) -> PyResult<T>,
) -> PyResult<Vec<T>> {
    let items: Vec<Bound<'py, PyAny>> = if let Ok(list) = obj.cast::<pyo3::types::PyList>() {
        list.iter().collect()
    } else if let Ok(tuple) = obj.cast::<pyo3::types::PyTuple>() {
        tuple.iter().collect()
    } else {
        return Err(type_error(argument, "a list or tuple", obj));
    };
    items.iter().enumerate().map(|(k, item)| convert(item, format!("{argument}[{k}]"))).collect()
}
