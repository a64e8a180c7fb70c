//! The N-channel controller a Python loop calls once per sample, and what one step returns.

use dsmc_core::multi::MultiFit;
use dsmc_core::{Config, Controller, MultiConfig, MultiController, MultiMeasurement, Output};
use numpy::{IntoPyArray, PyArray1};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use super::convert::{length, state, vector};
use super::plant::model_of;
use super::reference::step_references;
use super::{any_of_n, each, for_channels, supported};
use crate::controller::{ControllerState, PyController, StepOutput};
use crate::errors::{
    DsmcTypeError, conflict_error, core_error, in_channel, internal_error, type_error, unsupported_channels,
    value_error,
};
use crate::gains::PyGains;
use crate::pickle::{ClockState, ConfigState, Pickle, TerminalState};

any_of_n!(
    /// A [`MultiController`] of any supported N.
    AnyController(MultiController)
);

/// The keywords of `Controller` that `MultiController` takes per channel (besides `gains`).
const KEYWORDS: [&str; 12] = [
    "terminal_time",
    "switching",
    "phi",
    "psi",
    "chi_hat0",
    "chi",
    "dead_zone",
    "leakage",
    "chi_hat_max",
    "u0",
    "output_limit",
    "min_input_gain",
];

/// True when `value` gives one value per channel: a list, a tuple or a NumPy array with ndim >= 1
/// (a string or a Gains is one value for every channel).
fn is_per_channel(value: &Bound<'_, PyAny>) -> bool {
    value.cast::<PyList>().is_ok()
        || value.cast::<PyTuple>().is_ok()
        || value.getattr("ndim").and_then(|d| d.extract::<usize>()).is_ok_and(|d| d >= 1)
}

/// The adaptive PID dynamic sliding mode controller for N coupled channels,
/// x'' = f(x) + B(x) u + d with x, u in R^N (N = 1, 2 or 3): per channel the terminal function,
/// s, sigma, int(s) and an adaptive gain chi^_i; the law u' = -(Kd G2 B)^-1 {...} is solved by LU
/// with B (no explicit inverse). The per-channel math is the scalar Controller's; N = 1 is the
/// scalar controller exactly.
///
/// MultiController(gains=None, *, channels=None, terminal_time=None, switching=None, phi=None,
/// psi=None, chi_hat0=None, chi=None, dead_zone=None, leakage=None, chi_hat_max=None, u0=None,
/// output_limit=None, min_input_gain=None).
///
/// Every argument is Controller's, with the same meaning and defaults (None: Controller's
/// default), given either once for every channel (a number, a string, a Gains) or per channel
/// as a list, tuple or 1-D array with one entry per channel (an entry may be None). N is the
/// length of the per-channel arguments; give `channels=N` when every argument is shared.
/// B(x) must keep every LU pivot >= the largest min_input_gain and within 1 / sqrt(eps) of
/// each other. Raises DsmcError for an invalid value (naming the channel when the arguments
/// are per channel), TypeError for arguments that do not go together, ValueError for per-channel
/// lengths that disagree.
#[pyclass(name = "MultiController", module = "dsmc")]
pub struct PyMultiController {
    pub inner: AnyController,
}

/// `channels` as given: None, or an integer (not a bool or a float); a negative or huge one is
/// a `DsmcError` saying which counts are supported.
fn channels_argument(channels: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(c) = channels.filter(|c| !c.is_none()) else { return Ok(None) };
    match crate::convert::integer(c, "channels", 0..=u64::from(u32::MAX)) {
        Ok(n) => Ok(Some(usize::try_from(n).map_err(internal_error)?)),
        Err(error) if error.is_instance_of::<DsmcTypeError>(c.py()) => Err(error),
        Err(_) => {
            let got = c.repr().map_or_else(|_| "?".to_owned(), |r| r.to_string());
            Err(value_error(format!("channels: {got} channels; dsmc supports {} channels", super::CHANNELS)))
        }
    }
}

/// The channel count given by `channels` and the lengths of the per-channel arguments.
fn channel_count(
    channels: Option<&Bound<'_, PyAny>>,
    given: &[(&str, &Bound<'_, PyAny>)],
) -> PyResult<usize> {
    let mut count: Option<(usize, String)> = channels_argument(channels)?.map(|n| (n, "channels".to_owned()));
    for (name, value) in given {
        if !is_per_channel(value) {
            continue;
        }
        let n = length(value, name, "values, one per channel")?;
        match &count {
            Some((m, first)) if *m != n => {
                let what =
                    if first == "channels" { format!("channels = {m}") } else { format!("{first} has {m}") };
                return Err(value_error(format!(
                    "{name} has {n} entries (one per channel) but {what}: every per-channel argument needs \
                     one entry per channel"
                )));
            }
            Some(_) => {}
            None => count = Some((n, (*name).to_owned())),
        }
    }
    match count {
        Some((n, _)) if supported(n) => Ok(n),
        Some((n, name)) => Err(unsupported_channels(&name, n)),
        None => Err(conflict_error(
            "the number of channels is unknown: give channels=N, or gains or a setting as a sequence \
             with one entry per channel",
        )),
    }
}

/// Each channel's Config, parsed by `Controller`'s own constructor from that channel's values.
fn channel_configs(
    py: Python<'_>,
    n: usize,
    gains: Option<&Bound<'_, PyAny>>,
    given: &[(&str, &Bound<'_, PyAny>)],
) -> PyResult<Vec<Config<f64>>> {
    let per_channel = gains.is_some_and(is_per_channel) || given.iter().any(|(_, v)| is_per_channel(v));
    let entry = |value: &Bound<'_, PyAny>, i: usize| -> PyResult<Py<PyAny>> {
        if is_per_channel(value) { Ok(value.get_item(i)?.unbind()) } else { Ok(value.clone().unbind()) }
    };
    let controller = py.get_type::<PyController>();
    (0..n)
        .map(|i| {
            let kwargs = PyDict::new(py);
            for (name, value) in given {
                kwargs.set_item(name, entry(value, i)?)?;
            }
            let gains_i = gains.map(|g| entry(g, i)).transpose()?;
            if let Some(g) = &gains_i
                && !g.is_none(py)
                && g.bind(py).cast::<PyGains>().is_err()
            {
                let argument =
                    if gains.is_some_and(is_per_channel) { format!("gains[{i}]") } else { "gains".into() };
                return Err(type_error(&argument, "a Gains", g.bind(py)));
            }
            let made = controller.call((gains_i,), Some(&kwargs)).and_then(|c| {
                let c = c.cast_into::<PyController>()?;
                let config = *c.borrow().inner.config();
                Ok(config)
            });
            made.map_err(|error| if per_channel { in_channel(py, error, i) } else { error })
        })
        .collect()
}

#[pymethods]
impl PyMultiController {
    /// Pickling (and copy.copy, copy.deepcopy): each channel's configuration and state and the
    /// fit, checked on restore by the core's `MultiController::from_parts`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

    /// True for the same channels in the same state.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Self>().is_ok_and(|o| o.borrow().inner == self.inner)
    }

    #[new]
    #[pyo3(signature = (gains=None, *, channels=None, terminal_time=None, switching=None, phi=None, psi=None, chi_hat0=None, chi=None, dead_zone=None, leakage=None, chi_hat_max=None, u0=None, output_limit=None, min_input_gain=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        gains: Option<&Bound<'_, PyAny>>,
        channels: Option<&Bound<'_, PyAny>>,
        terminal_time: Option<&Bound<'_, PyAny>>,
        switching: Option<&Bound<'_, PyAny>>,
        phi: Option<&Bound<'_, PyAny>>,
        psi: Option<&Bound<'_, PyAny>>,
        chi_hat0: Option<&Bound<'_, PyAny>>,
        chi: Option<&Bound<'_, PyAny>>,
        dead_zone: Option<&Bound<'_, PyAny>>,
        leakage: Option<&Bound<'_, PyAny>>,
        chi_hat_max: Option<&Bound<'_, PyAny>>,
        u0: Option<&Bound<'_, PyAny>>,
        output_limit: Option<&Bound<'_, PyAny>>,
        min_input_gain: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let values = [
            terminal_time,
            switching,
            phi,
            psi,
            chi_hat0,
            chi,
            dead_zone,
            leakage,
            chi_hat_max,
            u0,
            output_limit,
            min_input_gain,
        ];
        let given: Vec<(&str, &Bound<'_, PyAny>)> =
            KEYWORDS.iter().zip(values).filter_map(|(name, value)| value.map(|v| (*name, v))).collect();
        let mut counted = given.clone();
        if let Some(gains) = gains {
            counted.insert(0, ("gains", gains));
        }
        let n = channel_count(channels, &counted)?;
        let configs = channel_configs(py, n, gains, &given)?;
        let inner = for_channels!(n, N => {
            let channels: [Config<f64>; N] = configs.try_into().map_err(|_| internal_error("one Config per channel"))?;
            AnyController::from(MultiController::new(MultiConfig { channels }).map_err(core_error)?)
        }, else return Err(unsupported_channels("channels", n)));
        Ok(Self { inner })
    }

    /// One sample at time t and measured state x = (x1, x2) (shape (2, N): positions, then
    /// velocities): evaluates the law for every channel with one LU solve with B, integrates u,
    /// int(s) and chi^ over dt (explicit Euler, u clamped to each output limit) and returns every
    /// intermediate, with `u` the controls to hold until the next call.
    ///
    /// `reference`: per channel a Sine, a number (set point), a callable t -> (x1d, x1d', x1d'',
    /// x1d''') or those four values at t, as a sequence of N (e.g. an (N, 4) array); or one
    /// Sine, number or callable for every channel. `plant`: a MultiModel at (x, t), a TwoLinkArm,
    /// a DecoupledPendulums, or any object with model(t, x) returning a MultiModel.
    /// `acceleration`: the measured x2' (N numbers), or None to use the nominal f + B u. The
    /// first call fixes each channel's terminal function. On any error the controller is left
    /// exactly as it was.
    #[pyo3(signature = (t, x, reference, plant, dt, acceleration=None))]
    fn step(
        &mut self,
        t: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        plant: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<MultiStepOutput> {
        // t is checked before the references and the model are evaluated at it.
        let t = crate::errors::finite(crate::convert::number(t, "t")?, "t")?;
        let dt = crate::convert::number(dt, "dt")?;
        each!(&mut self.inner, AnyController, c => step(c, t, x, reference, plant, dt, acceleration))
    }

    /// Back to the initial state; the next step fixes new terminal functions.
    fn reset(&mut self) {
        each!(&mut self.inner, AnyController, c => c.reset())
    }

    /// An independent copy, state included.
    fn copy(&self) -> Self {
        Self { inner: self.inner }
    }

    /// A scalar Controller with channel i's settings, in its initial state: its properties give
    /// that channel's gains, terminal_time, phi, psi, ... (the state is this controller's
    /// `state[i]`).
    fn channel(&self, i: isize) -> PyResult<PyController> {
        let config = self.configs()[index(i, self.channels())?];
        Ok(PyController::from(Controller::new(config).map_err(internal_error)?))
    }

    /// The number of channels N.
    #[getter]
    fn channels(&self) -> usize {
        each!(&self.inner, AnyController, c => c.states().len())
    }

    /// Each channel's integrated states (u, int(s), chi^).
    #[getter]
    fn state(&self) -> Vec<ControllerState> {
        each!(&self.inner, AnyController, c => c.states().iter().map(|&s| s.into()).collect())
    }

    /// The controls u held now, shape (N,) (u0 before the first step).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.u)
    }

    /// The integrals of s in each sigma (eq. 11), shape (N,).
    #[getter]
    fn integral_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.integral_s)
    }

    /// The switching gains now: chi^ (adaptive) or the fixed chi, shape (N,).
    #[getter]
    fn chi_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.chi_hat)
    }

    /// The time since the terminal functions were fitted (held at the largest T once they have
    /// ended), counted from the steps' dt; None until the next step fits them.
    #[getter]
    fn elapsed(&self) -> Option<f64> {
        each!(&self.inner, AnyController, c => c.fit().map(|f| f.clock.tau()))
    }

    /// A bumpless change of references: the next step fits new terminal functions to every
    /// channel, as Controller.retarget.
    fn retarget(&mut self) {
        each!(&mut self.inner, AnyController, c => c.retarget())
    }

    /// A bumpless start from the actuators' present outputs u (N numbers), as
    /// Controller.start_from. Raises DsmcError (nothing changes) for a non-finite u or one past
    /// its channel's output limit.
    fn start_from(&mut self, u: &Bound<'_, PyAny>) -> PyResult<()> {
        each!(&mut self.inner, AnyController, c => start_from(c, u))
    }

    /// Each channel's gains.
    #[getter]
    fn gains(&self) -> Vec<PyGains> {
        self.configs().iter().map(|c| c.gains.into()).collect()
    }

    /// Each channel's terminal time T, s (eq. 7).
    #[getter]
    fn terminal_time(&self) -> Vec<f64> {
        self.configs().iter().map(|c| c.terminal_time).collect()
    }

    /// The threshold on B's LU pivots: the largest of the channels' min_input_gain.
    #[getter]
    fn min_input_gain(&self) -> f64 {
        self.configs().iter().fold(0.0, |acc, c| acc.max(c.min_input_gain))
    }

    fn __repr__(&self) -> String {
        let elapsed = self.elapsed().map_or_else(|| "None".to_owned(), |e| format!("{e:?}"));
        let states = self.state_values();
        let list = |f: fn(&dsmc_core::State<f64>) -> f64| -> Vec<f64> { states.iter().map(f).collect() };
        format!(
            "MultiController(channels={}, u={:?}, integral_s={:?}, chi_hat={:?}, elapsed={elapsed})",
            self.channels(),
            list(|s| s.u),
            list(|s| s.integral_s),
            list(|s| s.chi_hat),
        )
    }
}

/// Each channel's configuration, each channel's (u, int(s), chi^), and the fit: each channel's
/// terminal function and the clock.
type Saved = (Vec<ConfigState>, Vec<(f64, f64, f64)>, Option<(Vec<TerminalState>, ClockState)>);

impl Pickle for PyMultiController {
    fn state<'py>(object: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let c = object.borrow();
        let configs: Vec<ConfigState> = c.configs().iter().map(crate::pickle::config_state).collect();
        let states: Vec<(f64, f64, f64)> =
            c.state_values().iter().map(|s| (s.u, s.integral_s, s.chi_hat)).collect();
        let fit = each!(&c.inner, AnyController, m => m.fit().map(|f| {
            (f.terminal.iter().map(|l| l.coefficients()).collect::<Vec<_>>(), f.clock.parts())
        }));
        let saved: Saved = (configs, states, fit);
        saved.into_bound_py_any(object.py())
    }

    fn restore<'py>(py: Python<'py>, state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (configs, states, fit): Saved = state.extract()?;
        let n = configs.len();
        if states.len() != n || fit.as_ref().is_some_and(|(terminal, _)| terminal.len() != n) {
            return Err(value_error("one configuration, state and terminal function per channel"));
        }
        let configs = configs.into_iter().map(crate::pickle::config_from).collect::<PyResult<Vec<_>>>()?;
        let inner = for_channels!(n, N => {
            let channels: [Config<f64>; N] = core::array::from_fn(|i| configs[i]);
            let states: [dsmc_core::State<f64>; N] = core::array::from_fn(|i| {
                let (u, integral_s, chi_hat) = states[i];
                dsmc_core::State { u, integral_s, chi_hat }
            });
            let fit = match fit {
                Some((terminal, clock)) => {
                    let mut functions = Vec::with_capacity(N);
                    for (c, config) in terminal.into_iter().zip(&channels) {
                        functions.push(crate::pickle::terminal_from(c, config.terminal_time)?);
                    }
                    let terminal = functions.try_into().map_err(|_| internal_error("one terminal function per channel"))?;
                    Some(MultiFit { terminal, clock: crate::pickle::clock_from(clock)? })
                }
                None => None,
            };
            AnyController::from(MultiController::from_parts(MultiConfig { channels }, states, fit).map_err(core_error)?)
        }, else return Err(unsupported_channels("channels", n)));
        crate::pickle::object(py, Self { inner })
    }
}

impl PyMultiController {
    /// Each channel's Config.
    fn configs(&self) -> Vec<Config<f64>> {
        each!(&self.inner, AnyController, c => c.config().channels.to_vec())
    }

    /// Each channel's state.
    fn state_values(&self) -> Vec<dsmc_core::State<f64>> {
        each!(&self.inner, AnyController, c => c.states().to_vec())
    }

    /// One state variable of every channel as an (N,) array.
    fn column<'py>(
        &self,
        py: Python<'py>,
        f: fn(&dsmc_core::State<f64>) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        self.state_values().iter().map(f).collect::<Vec<f64>>().into_pyarray(py)
    }
}

/// `i` as an index into `n` items (negative from the end), or an IndexError.
fn index(i: isize, n: usize) -> PyResult<usize> {
    let k = if i < 0 { i + n as isize } else { i };
    if (0..n as isize).contains(&k) {
        Ok(k as usize)
    } else {
        Err(PyIndexError::new_err(format!("channel index {i} out of range for {n} channels")))
    }
}

/// A bumpless start from `u` (see [`PyMultiController::start_from`]).
fn start_from<const N: usize>(c: &mut MultiController<f64, N>, u: &Bound<'_, PyAny>) -> PyResult<()> {
    let u = vector::<N>(u, "u")?;
    c.start_from(core::array::from_fn(|i| u[i])).map_err(core_error)
}

/// One step of an N-channel controller (see [`PyMultiController::step`]).
fn step<const N: usize>(
    c: &mut MultiController<f64, N>,
    t: f64,
    x: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    plant: &Bound<'_, PyAny>,
    dt: f64,
    acceleration: Option<&Bound<'_, PyAny>>,
) -> PyResult<MultiStepOutput> {
    let (x1, x2) = state::<N>(x, "x")?;
    let reference = step_references::<N>(reference, t)?;
    let model = model_of::<N>(plant, t, &x1, &x2)?;
    let acceleration =
        acceleration.filter(|a| !a.is_none()).map(|a| vector::<N>(a, "acceleration")).transpose()?;
    let m = MultiMeasurement { x1, x2, acceleration };
    let outputs = c.step(&m, &reference, &model, dt).map_err(crate::errors::multi_core_error)?;
    Ok(MultiStepOutput { outputs: outputs.to_vec() })
}

/// Everything one step of the N-channel controller computed, per channel: each field is an (N,)
/// array (the scalar StepOutput's fields, channel i at index i); `output[i]` is channel i's
/// StepOutput.
#[pyclass(name = "MultiStepOutput", module = "dsmc", frozen)]
pub struct MultiStepOutput {
    outputs: Vec<Output<f64>>,
}

impl Pickle for MultiStepOutput {
    /// Each channel's StepOutput.
    fn state<'py>(object: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let channels: Vec<StepOutput> = object.get().outputs.iter().map(|&o| o.into()).collect();
        channels.into_bound_py_any(object.py())
    }

    fn restore<'py>(py: Python<'py>, state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let channels: Vec<Bound<'py, StepOutput>> = state.extract()?;
        if !supported(channels.len()) {
            return Err(unsupported_channels("channels", channels.len()));
        }
        crate::pickle::object(py, Self { outputs: channels.iter().map(|o| o.get().output()).collect() })
    }
}

impl MultiStepOutput {
    fn column<'py>(&self, py: Python<'py>, f: fn(&Output<f64>) -> f64) -> Bound<'py, PyArray1<f64>> {
        self.outputs.iter().map(f).collect::<Vec<f64>>().into_pyarray(py)
    }
}

/// A numeric field of [`Output`]: its name and how to read it.
type Field = (&'static str, fn(&Output<f64>) -> f64);

/// The numeric fields, in StepOutput's order.
const FIELDS: [Field; 17] = [
    ("u", |o| o.u),
    ("u_dot", |o| o.u_dot),
    ("u_dot_equivalent", |o| o.u_dot_equivalent),
    ("u_dot_reaching", |o| o.u_dot_reaching),
    ("u_dot_switching", |o| o.u_dot_switching),
    ("e", |o| o.e),
    ("e_dot", |o| o.e_dot),
    ("acceleration", |o| o.acceleration),
    ("l", |o| o.terminal.l),
    ("l_dot", |o| o.terminal.l1),
    ("l_ddot", |o| o.terminal.l2),
    ("l_dddot", |o| o.terminal.l3),
    ("s", |o| o.s),
    ("s_dot", |o| o.s_dot),
    ("sigma", |o| o.sigma),
    ("chi_hat", |o| o.chi_hat),
    ("chi_hat_dot", |o| o.chi_hat_dot),
];

#[pymethods]
impl MultiStepOutput {
    /// Pickling (and copy.copy, copy.deepcopy): each channel's outputs as StepOutput's.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

    /// The controls to hold until the next step: u(t + dt), each clamped to its output limit.
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[0].1)
    }

    /// u' as integrated: the law, or 0 where the output limit holds u.
    #[getter]
    fn u_dot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[1].1)
    }

    /// Part of u' that cancels the nominal dynamics: -B^-1 w_eq.
    #[getter]
    fn u_dot_equivalent<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[2].1)
    }

    /// Part of u' from the reaching laws.
    #[getter]
    fn u_dot_reaching<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[3].1)
    }

    /// Part of u' from the switching terms.
    #[getter]
    fn u_dot_switching<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[4].1)
    }

    /// Tracking errors e = x1 - x1d.
    #[getter]
    fn e<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[5].1)
    }

    /// Tracking error rates e' = x2 - x1d'.
    #[getter]
    fn e_dot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[6].1)
    }

    /// The accelerations x2' used: measured, or the nominal f + B u.
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[7].1)
    }

    /// The terminal functions l_i(t) (eq. 7).
    #[getter]
    fn l<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[8].1)
    }

    /// l_i'(t).
    #[getter]
    fn l_dot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[9].1)
    }

    /// l_i''(t).
    #[getter]
    fn l_ddot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[10].1)
    }

    /// l_i'''(t).
    #[getter]
    fn l_dddot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[11].1)
    }

    /// Dynamic sliding surfaces s_i (eq. 4).
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[12].1)
    }

    /// Their derivatives s_i' (eq. 16).
    #[getter]
    fn s_dot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[13].1)
    }

    /// PID sliding manifolds sigma_i (eq. 11).
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[14].1)
    }

    /// The switching gains used (chi or chi^), before this step's update.
    #[getter]
    fn chi_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[15].1)
    }

    /// chi^_i' = psi_i |sigma_i| (eq. 22, less any dead zone, leakage or bound).
    #[getter]
    fn chi_hat_dot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, FIELDS[16].1)
    }

    /// True where the output limit holds u.
    #[getter]
    fn saturated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.outputs.iter().map(|o| o.saturated).collect::<Vec<bool>>().into_pyarray(py)
    }

    /// The fields as a dict {name: (N,) array}.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, f) in FIELDS {
            dict.set_item(name, self.column(py, f))?;
        }
        dict.set_item("saturated", self.saturated(py))?;
        Ok(dict)
    }

    fn __len__(&self) -> usize {
        self.outputs.len()
    }

    /// Channel i's outputs as a StepOutput.
    fn __getitem__(&self, i: isize) -> PyResult<StepOutput> {
        Ok(self.outputs[index(i, self.outputs.len())?].into())
    }

    fn __repr__(&self) -> String {
        let u: Vec<f64> = self.outputs.iter().map(|o| o.u).collect();
        let e: Vec<f64> = self.outputs.iter().map(|o| o.e).collect();
        let sigma: Vec<f64> = self.outputs.iter().map(|o| o.sigma).collect();
        format!("MultiStepOutput(u={u:?}, e={e:?}, sigma={sigma:?}, ...)")
    }
}
