//! The N-channel closed loop in Rust, recorded into columns that become (n, N) NumPy arrays
//! without a copy.

use dsmc_core::multi::simulate;
use dsmc_core::nalgebra::SMatrix;
use dsmc_core::{
    AccelerationSource, Mode, MultiController, MultiPlant, MultiReference, MultiSample, SimConfig, SimError,
};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;

use super::arm::PyTwoLinkArm;
use super::controller::{AnyController, PyMultiController};
use super::pendulums::{Pendulums, PyDecoupledPendulums};
use super::plant::PyMultiPlant;
use super::reference::References;
use super::{convert::state, each};
use crate::errors::{
    channels_error, choice_error, conflict_error, core_error, finite, internal_error, simulation_error,
};

/// The recorded signals of an N-channel simulation, one row per sample (`steps + 1` samples) and
/// one column per channel, as NumPy arrays handed over from Rust without a copy.
#[pyclass(name = "MultiSimulation", module = "dsmc", frozen, get_all)]
pub struct MultiSimulation {
    /// Time, s, shape (n,).
    t: Py<PyArray1<f64>>,
    /// Positions x1, shape (n, N).
    x1: Py<PyArray2<f64>>,
    /// Velocities x2, shape (n, N).
    x2: Py<PyArray2<f64>>,
    /// The controls: u(t) in continuous mode; in sampled mode the values held over [t, t + dt].
    u: Py<PyArray2<f64>>,
    /// u' (the law, or 0 where the output limit holds u).
    u_dot: Py<PyArray2<f64>>,
    /// Part of u' that cancels the nominal dynamics.
    u_dot_equivalent: Py<PyArray2<f64>>,
    /// Part of u' from the reaching laws.
    u_dot_reaching: Py<PyArray2<f64>>,
    /// Part of u' from the switching terms.
    u_dot_switching: Py<PyArray2<f64>>,
    /// Tracking errors e = x1 - x1d.
    e: Py<PyArray2<f64>>,
    /// Tracking error rates e' = x2 - x1d'.
    e_dot: Py<PyArray2<f64>>,
    /// The accelerations x2' the controller used (measured or nominal).
    acceleration: Py<PyArray2<f64>>,
    /// Dynamic sliding surfaces s (eq. 4).
    s: Py<PyArray2<f64>>,
    /// s' (eq. 16).
    s_dot: Py<PyArray2<f64>>,
    /// PID sliding manifolds sigma (eq. 11).
    sigma: Py<PyArray2<f64>>,
    /// The switching gains chi^ (or the fixed chi).
    chi_hat: Py<PyArray2<f64>>,
    /// chi^' = psi |sigma| (eq. 22, less any dead zone, leakage or bound).
    chi_hat_dot: Py<PyArray2<f64>>,
    /// True where the output limit held u, shape (n, N).
    saturated: Py<PyArray2<bool>>,
    /// The references (x1d, x1d', x1d'', x1d'''), shape (n, N, 4).
    reference: Py<PyArray3<f64>>,
    /// The terminal functions (l, l', l'', l'''), shape (n, N, 4) (eq. 7).
    terminal: Py<PyArray3<f64>>,
}

#[pymethods]
impl MultiSimulation {
    /// The number of channels N.
    #[getter]
    fn channels(&self, py: Python<'_>) -> usize {
        self.x1.bind(py).shape()[1]
    }

    /// The number of samples.
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!("MultiSimulation({} samples, {} channels)", self.__len__(py), self.channels(py))
    }
}

/// The signals as they are recorded, row-major (sample, channel[, component]).
#[derive(Default)]
struct Columns {
    channels: usize,
    t: Vec<f64>,
    x1: Vec<f64>,
    x2: Vec<f64>,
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
    fn with_capacity(samples: usize, channels: usize) -> Self {
        let m = samples * channels;
        let v = || Vec::with_capacity(m);
        Self {
            channels,
            t: Vec::with_capacity(samples),
            x1: v(),
            x2: v(),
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
            saturated: Vec::with_capacity(m),
            reference: Vec::with_capacity(4 * m),
            terminal: Vec::with_capacity(4 * m),
        }
    }

    fn push<const N: usize>(&mut self, p: &MultiSample<f64, N>) {
        self.t.push(p.t);
        self.x1.extend(p.x1.iter());
        self.x2.extend(p.x2.iter());
        for (o, r) in p.outputs.iter().zip(&p.reference) {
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
            self.reference.extend([r.r, r.r1, r.r2, r.r3]);
            let l = &o.terminal;
            self.terminal.extend([l.l, l.l1, l.l2, l.l3]);
        }
    }

    fn into_simulation(self, py: Python<'_>) -> PyResult<MultiSimulation> {
        let (n, c) = (self.t.len(), self.channels);
        let two = |v: Vec<f64>| -> PyResult<Py<PyArray2<f64>>> {
            Ok(Array2::from_shape_vec((n, c), v).map_err(internal_error)?.into_pyarray(py).unbind())
        };
        let three = |v: Vec<f64>| -> PyResult<Py<PyArray3<f64>>> {
            Ok(Array3::from_shape_vec((n, c, 4), v).map_err(internal_error)?.into_pyarray(py).unbind())
        };
        Ok(MultiSimulation {
            x1: two(self.x1)?,
            x2: two(self.x2)?,
            u: two(self.u)?,
            u_dot: two(self.u_dot)?,
            u_dot_equivalent: two(self.u_dot_equivalent)?,
            u_dot_reaching: two(self.u_dot_reaching)?,
            u_dot_switching: two(self.u_dot_switching)?,
            e: two(self.e)?,
            e_dot: two(self.e_dot)?,
            acceleration: two(self.acceleration)?,
            s: two(self.s)?,
            s_dot: two(self.s_dot)?,
            sigma: two(self.sigma)?,
            chi_hat: two(self.chi_hat)?,
            chi_hat_dot: two(self.chi_hat_dot)?,
            saturated: Array2::from_shape_vec((n, c), self.saturated)
                .map_err(internal_error)?
                .into_pyarray(py)
                .unbind(),
            reference: three(self.reference)?,
            terminal: three(self.terminal)?,
            t: self.t.into_pyarray(py).unbind(),
        })
    }
}

/// One run of the core's simulator on a copy of the controller: the copy (advanced on success)
/// and the recorded columns.
fn run<P: MultiPlant<f64, N>, F: MultiReference<f64, N>, const N: usize>(
    mut controller: MultiController<f64, N>,
    plant: &P,
    reference: &F,
    x0: SMatrix<f64, N, 2>,
    config: &SimConfig<f64>,
) -> (Result<MultiController<f64, N>, SimError<f64>>, Columns) {
    let mut columns = Columns::with_capacity(config.steps + 1, N);
    let result = simulate(&mut controller, plant, reference, x0, config, |p| columns.push(p));
    (result.map(|_| controller), columns)
}

/// What the run needs besides the plant.
struct Run<'a, 'py, const N: usize> {
    controller: MultiController<f64, N>,
    reference: &'a References<'py, N>,
    x0: SMatrix<f64, N, 2>,
    config: &'a SimConfig<f64>,
}

impl<const N: usize> Run<'_, '_, N> {
    /// On a built-in plant: without the GIL when the references are built in too.
    fn builtin<P: MultiPlant<f64, N> + Sync>(
        self,
        py: Python<'_>,
        plant: &P,
    ) -> (Result<MultiController<f64, N>, SimError<f64>>, Columns) {
        let Self { controller, reference, x0, config } = self;
        match reference.builtin() {
            Some(builtin) => py.detach(|| run(controller, plant, &builtin, x0, config)),
            None => run(controller, plant, reference, x0, config),
        }
    }

    /// On a plant written in Python.
    fn python(self, plant: &PyMultiPlant<'_>) -> (Result<MultiController<f64, N>, SimError<f64>>, Columns) {
        run(self.controller, plant, self.reference, self.x0, self.config)
    }
}

/// The simulation of an N-channel controller on `builtin` (a plant evaluated in Rust) or, when
/// None, on the Python plant `plant`; the controller's new state is stored on success only.
fn simulate_n<P: MultiPlant<f64, N> + Sync, const N: usize>(
    py: Python<'_>,
    controller: &mut MultiController<f64, N>,
    builtin: Option<&P>,
    plant: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    x0: &Bound<'_, PyAny>,
    config: &SimConfig<f64>,
) -> PyResult<Columns> {
    let (x1, x2) = state::<N>(x0, "x0")?;
    let x0 = SMatrix::<f64, N, 2>::from_columns(&[x1, x2]);
    let reference = References::<N>::new(reference)?;
    let job = Run { controller: *controller, reference: &reference, x0, config };
    let mut python_plant = None;
    let (result, columns) = match builtin {
        Some(p) => job.builtin(py, p),
        None => job.python(python_plant.insert(PyMultiPlant::new(plant)?)),
    };
    // A Python callback that raised made the core stop on the NaN it returned: raise its
    // exception rather than the core's report of the NaN.
    if let Some(error) = python_plant.as_ref().and_then(|p| p.trap.take()) {
        return Err(error);
    }
    if let Some(error) = reference.take_error() {
        return Err(error);
    }
    *controller = result.map_err(simulation_error)?;
    Ok(columns)
}

/// Runs the closed loop of the N-channel `controller` on `plant` from x0 = (x1(t0), x2(t0))
/// (shape (2, N)), tracking `reference`, from t0 over `horizon` seconds in steps of `dt`, and
/// returns every signal as (n, N) NumPy arrays.
///
/// `plant`: a TwoLinkArm or a DecoupledPendulums (the loop then runs without the GIL when the
/// references are built in too), or a Python object with model(t, x) -> MultiModel and
/// acceleration(t, x, u) -> N numbers (x a (2, N) array, u an (N,) array). `reference`: per
/// channel a Sine, a number or a callable t -> (x1d, x1d', x1d'', x1d'''), as a sequence of N;
/// or one of them for every channel. `mode`, `acceleration`, `plant_substeps` and `t0` are
/// simulate's.
///
/// The controller continues from its state and holds the final state afterwards. On an error
/// (DsmcError, or the exception a Python plant or reference raised) it is left exactly as it was.
#[pyfunction]
#[pyo3(signature = (controller, plant, reference, x0, *, horizon, dt, mode="continuous", acceleration="measured", plant_substeps=None, t0=0.0))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_multi(
    py: Python<'_>,
    controller: &Bound<'_, PyMultiController>,
    plant: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    x0: &Bound<'_, PyAny>,
    horizon: f64,
    dt: f64,
    mode: &str,
    acceleration: &str,
    plant_substeps: Option<u32>,
    t0: f64,
) -> PyResult<MultiSimulation> {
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
        other => return Err(choice_error("acceleration", "\"measured\", \"nominal\"", other)),
    };
    let mut config = SimConfig::over(horizon, dt, mode, source).map_err(core_error)?;
    config.t0 = finite(t0, "t0")?;
    let mut inner: AnyController = controller.borrow().inner;
    let columns = if let Ok(arm) = plant.cast::<PyTwoLinkArm>() {
        let arm = arm.get().inner;
        match &mut inner {
            AnyController::Two(c) => simulate_n(py, c, Some(&arm), plant, reference, x0, &config)?,
            other => return Err(channels_error("plant (a TwoLinkArm)", channel_count(other), 2)),
        }
    } else if let Ok(pendulums) = plant.cast::<PyDecoupledPendulums>() {
        let pendulums = pendulums.get();
        each!(&mut inner, AnyController, c => {
            let p = pendulums.plant("plant")?;
            simulate_n(py, c, Some(&p), plant, reference, x0, &config)?
        })
    } else {
        each!(&mut inner, AnyController, c => simulate_n(py, c, None::<&Pendulums<_>>, plant, reference, x0, &config)?)
    };
    controller.borrow_mut().inner = inner;
    columns.into_simulation(py)
}

/// The number of channels of a controller.
fn channel_count(c: &AnyController) -> usize {
    each!(c, AnyController, c => c.states().len())
}
