//! The N-channel closed loop in Rust, recorded into columns that become (n, N) NumPy arrays
//! without a copy.

use dsmc_core::multi::simulate_while;
use dsmc_core::nalgebra::SMatrix;
use dsmc_core::{MultiController, MultiPlant, MultiReference, MultiSample, SimConfig, SimError};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::arm::PyTwoLinkArm;
use super::controller::{AnyController, PyMultiController};
use super::pendulums::{Pendulums, PyDecoupledPendulums};
use super::plant::PyMultiPlant;
use super::reference::References;
use super::{convert::state, each};
use crate::errors::{channels_error, internal_error, memory_error, value_error};
use crate::interrupt::Watch;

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
    /// The controller as the run left it (a new MultiController; the one passed in is unchanged).
    controller: Py<PyMultiController>,
    /// The settings of the run (mode, dt, horizon, t0, acceleration, plant_substeps, and the
    /// repr of the plant, the reference and the controller at the start).
    settings: Py<pyo3::types::PyDict>,
}

#[pymethods]
impl MultiSimulation {
    /// Pickling (and copy.copy, copy.deepcopy): every field, the arrays as NumPy arrays.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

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
    /// Room for `samples` samples of `channels` channels, or the MemoryError naming the size.
    fn with_capacity(samples: usize, channels: usize) -> PyResult<Self> {
        let m = samples.saturating_mul(channels);
        let bytes = m.saturating_mul(8 * 24 + 1).saturating_add(samples.saturating_mul(8));
        let refuse = || {
            memory_error(
                "recording the N-channel simulation",
                bytes,
                &format!("horizon / dt gives {samples} samples of {channels} channels: shorten the horizon"),
            )
        };
        let mut c = Self { channels, ..Self::default() };
        let room = |v: &mut Vec<f64>, n: usize| v.try_reserve_exact(n).map_err(|_| refuse());
        room(&mut c.t, samples)?;
        for v in [
            &mut c.x1,
            &mut c.x2,
            &mut c.u,
            &mut c.u_dot,
            &mut c.u_dot_equivalent,
            &mut c.u_dot_reaching,
            &mut c.u_dot_switching,
            &mut c.e,
            &mut c.e_dot,
            &mut c.acceleration,
            &mut c.s,
            &mut c.s_dot,
            &mut c.sigma,
            &mut c.chi_hat,
            &mut c.chi_hat_dot,
        ] {
            room(v, m)?;
        }
        room(&mut c.reference, m.saturating_mul(4))?;
        room(&mut c.terminal, m.saturating_mul(4))?;
        c.saturated.try_reserve_exact(m).map_err(|_| refuse())?;
        Ok(c)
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

    fn into_simulation(
        self,
        py: Python<'_>,
        controller: Py<PyMultiController>,
        settings: Py<pyo3::types::PyDict>,
    ) -> PyResult<MultiSimulation> {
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
            controller,
            settings,
        })
    }
}

/// What one run leaves: the controller (advanced on success), the columns, and the exception
/// (Ctrl-C) that stopped it.
type Ran<const N: usize> = (Result<MultiController<f64, N>, SimError<f64>>, Columns, Option<PyErr>);

/// One run of the core's simulator on a copy of the controller, into `columns`.
fn run<P: MultiPlant<f64, N>, F: MultiReference<f64, N>, const N: usize>(
    mut controller: MultiController<f64, N>,
    plant: &P,
    reference: &F,
    x0: SMatrix<f64, N, 2>,
    config: &SimConfig<f64>,
    mut columns: Columns,
) -> Ran<N> {
    let mut watch = Watch::signals().for_mode(config.mode);
    let result = simulate_while(&mut controller, plant, reference, x0, config, |p| {
        columns.push(p);
        watch.go_on()
    });
    (result.map(|_| controller), columns, watch.error)
}

/// The simulation of an N-channel controller on `builtin` (a plant evaluated in Rust, without the
/// GIL when the references are built in too) or, when None, on the Python plant `plant`: the
/// controller as the run left it, and the columns. `controller` is not changed.
fn simulate_n<P: MultiPlant<f64, N> + Sync, const N: usize>(
    py: Python<'_>,
    controller: &MultiController<f64, N>,
    builtin: Option<&P>,
    plant: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    x0: &Bound<'_, PyAny>,
    config: &SimConfig<f64>,
) -> PyResult<(MultiController<f64, N>, Columns)> {
    let (x1, x2) = state::<N>(x0, "x0")?;
    let x0 = SMatrix::<f64, N, 2>::from_columns(&[x1, x2]);
    let reference = References::<N>::new(reference)?;
    let columns = Columns::with_capacity(config.steps.saturating_add(1), N)?;
    let start = *controller;
    let mut python_plant = None;
    let (result, columns, interrupted) = match (builtin, reference.builtin()) {
        (Some(p), Some(fixed)) => py.detach(|| run(start, p, &fixed, x0, config, columns)),
        (Some(p), None) => run(start, p, &reference, x0, config, columns),
        (None, _) => {
            run(start, python_plant.insert(PyMultiPlant::new(plant)?), &reference, x0, config, columns)
        }
    };
    if let Some(error) = interrupted {
        return Err(error);
    }
    // A Python callback that raised made the core stop on the NaN it returned: raise its
    // exception rather than the core's report of the NaN.
    if let Some(error) = python_plant.as_ref().and_then(|p| p.trap.take()) {
        return Err(error);
    }
    if let Some(error) = reference.take_error() {
        return Err(error);
    }
    let finished = result.map_err(|e| value_error(crate::errors::multi_message(e.to_string())))?;
    Ok((finished, columns))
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
#[pyo3(signature = (controller, plant, reference, x0, *, horizon, dt, mode=None, acceleration=None, plant_substeps=None, t0=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_multi(
    py: Python<'_>,
    controller: &Bound<'_, PyMultiController>,
    plant: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    x0: &Bound<'_, PyAny>,
    horizon: &Bound<'_, PyAny>,
    dt: &Bound<'_, PyAny>,
    mode: Option<&Bound<'_, PyAny>>,
    acceleration: Option<&Bound<'_, PyAny>>,
    plant_substeps: Option<&Bound<'_, PyAny>>,
    t0: Option<&Bound<'_, PyAny>>,
) -> PyResult<MultiSimulation> {
    let config =
        crate::simulate::run_args(horizon, dt, mode, acceleration, plant_substeps, t0, None, None, None)?
            .config;
    let settings = crate::simulate::settings(py, &config, plant, reference, controller.as_any(), None, None)?;
    let inner: AnyController = controller.borrow().inner;
    let (finished, columns): (AnyController, Columns) = if let Ok(arm) = plant.cast::<PyTwoLinkArm>() {
        let arm = arm.get().inner;
        match &inner {
            AnyController::Two(c) => {
                let (c, columns) = simulate_n(py, c, Some(&arm), plant, reference, x0, &config)?;
                (c.into(), columns)
            }
            other => return Err(channels_error("plant (a TwoLinkArm)", channel_count(other), 2)),
        }
    } else if let Ok(pendulums) = plant.cast::<PyDecoupledPendulums>() {
        let pendulums = pendulums.get();
        each!(&inner, AnyController, c => {
            let p = pendulums.plant("plant")?;
            let (c, columns) = simulate_n(py, c, Some(&p), plant, reference, x0, &config)?;
            (c.into(), columns)
        })
    } else {
        each!(&inner, AnyController, c => {
            let (c, columns) = simulate_n(py, c, None::<&Pendulums<_>>, plant, reference, x0, &config)?;
            (c.into(), columns)
        })
    };
    let controller = Py::new(py, PyMultiController { inner: finished })?;
    columns.into_simulation(py, controller, settings.unbind())
}

/// The number of channels of a controller.
fn channel_count(c: &AnyController) -> usize {
    each!(c, AnyController, c => c.states().len())
}

crate::pickle::pickle_record!(
    MultiSimulation,
    [
        t,
        x1,
        x2,
        u,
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
        saturated,
        reference,
        terminal,
        controller,
        settings,
    ]
);
