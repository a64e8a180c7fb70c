//! The whole closed loop in Rust, recorded into columns that become NumPy arrays without a copy.

use dsmc_core::{AccelerationSource, InvertedPendulum, Mode, Plant, Reference, Sample, SimConfig, SimError};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::errors::{choice_error, conflict_error, core_error, finite, internal_error, simulation_error};
use crate::laws::{Law, Loop};
use crate::noise::PyMeasurementNoise;
use crate::plant::{PyInvertedPendulum, PyPlant, state};
use crate::reference::ReferenceArg;

/// The recorded signals of a simulation, one entry per sample (`steps + 1` samples), as NumPy
/// arrays handed over from Rust without a copy.
#[pyclass(name = "Simulation", module = "dsmc", frozen, get_all)]
pub struct Simulation {
    /// Time, s.
    t: Py<PyArray1<f64>>,
    /// Plant state (x1, x2), shape (n, 2).
    x: Py<PyArray2<f64>>,
    /// The control: u(t) in continuous mode; in sampled mode the value held over [t, t + dt].
    u: Py<PyArray1<f64>>,
    /// u' (the law (13), or 0 while the output limit holds u).
    u_dot: Py<PyArray1<f64>>,
    /// Part of u' that cancels the nominal dynamics.
    u_dot_equivalent: Py<PyArray1<f64>>,
    /// Part of u' from the reaching law.
    u_dot_reaching: Py<PyArray1<f64>>,
    /// Part of u' from the switching term.
    u_dot_switching: Py<PyArray1<f64>>,
    /// Tracking error e = x1 - x1d.
    e: Py<PyArray1<f64>>,
    /// Tracking error rate e' = x2 - x1d'.
    e_dot: Py<PyArray1<f64>>,
    /// The acceleration x2' the controller used (measured or nominal).
    acceleration: Py<PyArray1<f64>>,
    /// Dynamic sliding surface s (eq. 4).
    s: Py<PyArray1<f64>>,
    /// s' (eq. 16).
    s_dot: Py<PyArray1<f64>>,
    /// PID sliding manifold sigma (eq. 11).
    sigma: Py<PyArray1<f64>>,
    /// The switching gain chi^ (or the fixed chi).
    chi_hat: Py<PyArray1<f64>>,
    /// chi^' = psi |sigma| (eq. 22, less any dead zone, leakage or bound).
    chi_hat_dot: Py<PyArray1<f64>>,
    /// True where the output limit held u.
    saturated: Py<PyArray1<bool>>,
    /// The reference (x1d, x1d', x1d'', x1d'''), shape (n, 4).
    reference: Py<PyArray2<f64>>,
    /// The terminal function (l, l', l'', l'''), shape (n, 4) (eq. 7).
    terminal: Py<PyArray2<f64>>,
}

#[pymethods]
impl Simulation {
    /// The number of samples.
    fn __len__(&self, py: Python<'_>) -> usize {
        numpy::PyUntypedArrayMethods::len(self.t.bind(py))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!("Simulation({} samples)", self.__len__(py))
    }
}

/// The signals as they are recorded, one `Vec` per array.
#[derive(Default)]
struct Columns {
    t: Vec<f64>,
    x: Vec<f64>,
    u: Vec<f64>,
    u_dot: Vec<f64>,
    u_dot_equivalent: Vec<f64>,
    u_dot_reaching: Vec<f64>,
    u_dot_switching: Vec<f64>,
    e: Vec<f64>,
    e_dot: Vec<f64>,
    acceleration: Vec<f64>,
    s: Vec<f64>,
    s_dot: Vec<f64>,
    sigma: Vec<f64>,
    chi_hat: Vec<f64>,
    chi_hat_dot: Vec<f64>,
    saturated: Vec<bool>,
    reference: Vec<f64>,
    terminal: Vec<f64>,
}

impl Columns {
    fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            t: v(),
            x: Vec::with_capacity(2 * n),
            u: v(),
            u_dot: v(),
            u_dot_equivalent: v(),
            u_dot_reaching: v(),
            u_dot_switching: v(),
            e: v(),
            e_dot: v(),
            acceleration: v(),
            s: v(),
            s_dot: v(),
            sigma: v(),
            chi_hat: v(),
            chi_hat_dot: v(),
            saturated: Vec::with_capacity(n),
            reference: Vec::with_capacity(4 * n),
            terminal: Vec::with_capacity(4 * n),
        }
    }

    fn push(&mut self, p: &Sample<f64>) {
        let o = &p.output;
        self.t.push(p.t);
        self.x.extend([p.x1, p.x2]);
        self.u.push(o.u);
        self.u_dot.push(o.u_dot);
        self.u_dot_equivalent.push(o.u_dot_equivalent);
        self.u_dot_reaching.push(o.u_dot_reaching);
        self.u_dot_switching.push(o.u_dot_switching);
        self.e.push(o.e);
        self.e_dot.push(o.e_dot);
        self.acceleration.push(o.acceleration);
        self.s.push(o.s);
        self.s_dot.push(o.s_dot);
        self.sigma.push(o.sigma);
        self.chi_hat.push(o.chi_hat);
        self.chi_hat_dot.push(o.chi_hat_dot);
        self.saturated.push(o.saturated);
        let r = &p.reference;
        self.reference.extend([r.r, r.r1, r.r2, r.r3]);
        let l = &o.terminal;
        self.terminal.extend([l.l, l.l1, l.l2, l.l3]);
    }

    fn into_simulation(self, py: Python<'_>) -> PyResult<Simulation> {
        let n = self.t.len();
        let one = |v: Vec<f64>| v.into_pyarray(py).unbind();
        let matrix = |v: Vec<f64>, columns: usize| -> PyResult<Py<PyArray2<f64>>> {
            let array = Array2::from_shape_vec((n, columns), v).map_err(internal_error)?;
            Ok(array.into_pyarray(py).unbind())
        };
        Ok(Simulation {
            x: matrix(self.x, 2)?,
            reference: matrix(self.reference, 4)?,
            terminal: matrix(self.terminal, 4)?,
            t: one(self.t),
            u: one(self.u),
            u_dot: one(self.u_dot),
            u_dot_equivalent: one(self.u_dot_equivalent),
            u_dot_reaching: one(self.u_dot_reaching),
            u_dot_switching: one(self.u_dot_switching),
            e: one(self.e),
            e_dot: one(self.e_dot),
            acceleration: one(self.acceleration),
            s: one(self.s),
            s_dot: one(self.s_dot),
            sigma: one(self.sigma),
            chi_hat: one(self.chi_hat),
            chi_hat_dot: one(self.chi_hat_dot),
            saturated: self.saturated.into_pyarray(py).unbind(),
        })
    }
}

/// One run of the core's simulator on a copy of the controller: the copy (advanced on success)
/// and the recorded columns.
fn run<P: Plant<f64>, F: Reference<f64>>(
    mut controller: Loop,
    plant: &P,
    reference: &F,
    x0: [f64; 2],
    config: &SimConfig<f64>,
) -> (Result<Law, SimError<f64>>, Columns) {
    let mut columns = Columns::with_capacity(config.steps + 1);
    let result = dsmc_core::simulate(&mut controller, plant, reference, x0, config, |p| columns.push(p));
    (result.map(|_| controller.law()), columns)
}

/// The simulation settings as the core takes them, from the keywords of `simulate` and `sweep`.
pub fn sim_config(
    horizon: f64,
    dt: f64,
    mode: &str,
    acceleration: &str,
    plant_substeps: Option<u32>,
    t0: f64,
) -> PyResult<SimConfig<f64>> {
    let mode = match (mode, plant_substeps) {
        ("continuous", None) => Mode::Continuous,
        ("continuous", Some(_)) => {
            return Err(conflict_error("plant_substeps applies only to mode=\"sampled\""));
        }
        ("sampled", substeps) => Mode::Sampled { plant_substeps: substeps.unwrap_or(1) },
        (other, _) => return Err(choice_error("mode", "\"continuous\", \"sampled\"", other)),
    };
    let source = match acceleration {
        "measured" => AccelerationSource::Measured,
        "nominal" => AccelerationSource::Nominal,
        other => {
            return Err(choice_error("acceleration", "\"measured\", \"nominal\"", other));
        }
    };
    let mut config = SimConfig::over(horizon, dt, mode, source).map_err(core_error)?;
    config.t0 = finite(t0, "t0")?;
    Ok(config)
}

/// Rejects measurement noise in continuous mode, before anything runs.
pub fn check_noise(config: &SimConfig<f64>, noise: Option<&PyMeasurementNoise>) -> PyResult<()> {
    match (config.mode, noise) {
        (Mode::Continuous, Some(_)) => Err(core_error(dsmc_core::Error::NeedsSampledMode)),
        _ => Ok(()),
    }
}

/// What `simulate` accepts as the plant.
enum PlantArg<'py> {
    /// The built-in pendulum: evaluated in Rust, no Python involved.
    Pendulum(InvertedPendulum<f64>),
    /// A plant written in Python.
    Python(PyPlant<'py>),
}

/// Runs the closed loop of `controller` on `plant` from state `x0`, tracking `reference`, from
/// t0 over `horizon` seconds in steps of `dt`, and returns every signal as NumPy arrays.
///
/// `controller`: a Controller or one of the baselines (Smc, SuperTwisting, Pid).
/// `plant`: an InvertedPendulum (the loop then runs without the GIL) or a Python object with
/// model(t, x) -> Model and acceleration(t, x, u) -> float. `reference`: a Sine, a number or a
/// callable t -> (x1d, x1d', x1d'', x1d'''). `mode`: "continuous" (controller and plant
/// integrated together by RK4, the paper's setting) or "sampled" (Controller.step every dt, the
/// plant by `plant_substeps` RK4 steps per sample, u held). `acceleration`: "measured" (the
/// plant's true x2', disturbance included) or "nominal" (f + b u). `noise`: a MeasurementNoise
/// (sampled mode only), seeded Gaussian noise on what the controller measures; the recorded
/// `x` stays the true state, `e` and `e_dot` are the noisy errors the controller used.
///
/// The controller continues from its state (a fresh one starts its terminal function at t0) and
/// holds the final state afterwards. On an error (DsmcError, or the exception a Python plant
/// or reference raised) it is left exactly as it was.
#[pyfunction]
#[pyo3(signature = (controller, plant, reference, x0, *, horizon, dt, mode="continuous", acceleration="measured", plant_substeps=None, t0=0.0, noise=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    controller: &Bound<'_, PyAny>,
    plant: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    x0: &Bound<'_, PyAny>,
    horizon: f64,
    dt: f64,
    mode: &str,
    acceleration: &str,
    plant_substeps: Option<u32>,
    t0: f64,
    noise: Option<PyRef<'_, PyMeasurementNoise>>,
) -> PyResult<Simulation> {
    let law = Law::of(controller, "controller")?;
    let x0 = state(x0, "x0")?;
    let config = sim_config(horizon, dt, mode, acceleration, plant_substeps, t0)?;
    let noise = noise.as_deref();
    check_noise(&config, noise)?;
    let start = Loop::new(law, noise, noise.map_or(0, |n| n.seed())).map_err(core_error)?;

    let plant = match plant.cast::<PyInvertedPendulum>() {
        Ok(pendulum) => PlantArg::Pendulum(pendulum.get().inner),
        Err(_) => PlantArg::Python(PyPlant::new(plant)?),
    };
    let reference = ReferenceArg::new(reference)?;
    let (result, columns) = match (&plant, &reference) {
        (PlantArg::Pendulum(p), ReferenceArg::Sine(r)) => py.detach(|| run(start, p, r, x0, &config)),
        (PlantArg::Pendulum(p), ReferenceArg::Constant(r)) => py.detach(|| run(start, p, r, x0, &config)),
        (PlantArg::Pendulum(p), ReferenceArg::Callable(r)) => run(start, p, r, x0, &config),
        (PlantArg::Python(p), ReferenceArg::Sine(r)) => run(start, p, r, x0, &config),
        (PlantArg::Python(p), ReferenceArg::Constant(r)) => run(start, p, r, x0, &config),
        (PlantArg::Python(p), ReferenceArg::Callable(r)) => run(start, p, r, x0, &config),
    };
    // A Python callback that raised made the core stop on the NaN it returned: raise its
    // exception rather than the core's report of the NaN.
    if let PlantArg::Python(p) = &plant
        && let Some(error) = p.trap.take()
    {
        return Err(error);
    }
    if let ReferenceArg::Callable(r) = &reference
        && let Some(error) = r.trap.take()
    {
        return Err(error);
    }
    result.map_err(simulation_error)?.store(controller);
    columns.into_simulation(py)
}
