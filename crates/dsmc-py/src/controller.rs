//! The controller a Python loop calls once per sample, and what one step returns.

use dsmc_core::{
    Actuation, Adaptation, Config, ControlLaw, Controller, Discretization, DriftGuard, Measurement, Model,
    Output, ReferenceValues, State, Switching,
};
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::config_args::{ConfigArgs, KEYWORDS, defaults};
use crate::convert::{number, numbers, optional_number};
use crate::errors::{conflict_error, core_error};
use crate::estimator::PyEstimator;
use crate::gains::PyGains;
use crate::pickle::{ClockState, ConfigState, Pickle, TerminalState};
use crate::plant::{model_of, state};
use crate::reference::step_reference;

/// The adaptive PID dynamic sliding mode controller (Theorem 2; Theorem 1 with a fixed chi).
///
/// Controller(gains=Gains.paper(), *, terminal_time=1.0, adaptation="recommended",
/// switching="saturation", phi=0.05, psi=4.5, chi_hat0=0.0, chi=None, dead_zone=None,
/// leakage=None, chi_hat_max=None, d_max=1.2, d_rate_max=1.6, disturbance_period=2 pi / 1.5,
/// u0=0.0, output_limit=None, min_input_gain=sqrt(eps), rate_limit=None, discretization="explicit").
///
/// Gains, boundary layer and psi default to the paper's Section 4; T = 1 s, u(0) = 0 and
/// chi^(0) = 0 are dsmc's choices where the paper is silent. The adaptation:
/// - "recommended" (the default): the paper's chi^' = psi |sigma| (eq. 22), projected onto
///   chi^ <= 2 Lambda_max and leaking back with rho = 1 / (5 disturbance_period), so that it can be
///   left running for days. Lambda_max = (kp g2 + kd g1) d_max + kd g2 d_rate_max bounds what chi
///   must dominate (eq. 14): give d_max >= |d| and d_rate_max >= |d'| for your plant (the
///   defaults are the paper's pendulum: 1.2 and 1.6, a bound of 19.7).
/// - "paper": eq. (22) exactly, as the paper's figures use it. chi^ never decreases: sampled at
///   1 kHz the paper's own loop diverges after about 3 h without noise and after 1 h with an
///   encoder and noise (`python -m dsmc soak`). Use it to reproduce the paper, not on a plant.
/// - "fixed": a known switching gain `chi` (Theorem 1); giving chi implies it.
///
/// `dead_zone` (no adaptation while |sigma| <= dead_zone), `leakage` and `chi_hat_max` set the
/// remedies one by one. `switching` is "saturation" (eq. 28, boundary layer phi) or "sign" (eq.
/// 13). `output_limit` bounds |u| (u' held at 0 while it pushes past it); `rate_limit` bounds
/// |u'| (u' clipped inside the integration, so |u(t + dt) - u(t)| <= rate_limit dt; int(s) and chi^
/// held while it clips). `discretization`: "explicit" (the paper's) or "implicit", the switching
/// term solved per sample on the model (Acary and Brogliato 2010): with switching="sign" it then
/// lands sigma on 0 instead of flipping every sample. A step fails where
/// |b(x, t)| < min_input_gain. Raises DsmcError for an invalid value (every gain must lie in
/// [1e-9, 1e9], T in [1e-6, 1e6] s, min_input_gain in (0, 1e9]), DsmcTypeError for keywords that
/// do not go together.
#[pyclass(name = "Controller", module = "dsmc")]
#[derive(Clone)]
pub struct PyController {
    pub inner: Controller<f64>,
    /// The share of the steps the output limit held u, for the warning (`saturation.rs`).
    pub saturation: crate::saturation::Share,
}

impl From<Controller<f64>> for PyController {
    fn from(inner: Controller<f64>) -> Self {
        Self { inner, saturation: Default::default() }
    }
}

/// The keywords of the constructor and `reconfigure` as [`ConfigArgs`], rejecting unknown ones.
fn config_args<'a, 'py>(
    gains: Option<&'a Bound<'py, PyAny>>,
    items: &'a [(String, Bound<'py, PyAny>)],
) -> PyResult<ConfigArgs<'a, 'py>> {
    let mut args = ConfigArgs { gains, ..ConfigArgs::default() };
    for (name, value) in items {
        match KEYWORDS.iter().position(|k| k == name) {
            Some(i) => args.values[i] = Some(value),
            None => {
                return Err(conflict_error(&format!(
                    "unexpected keyword {name:?}; the settings are gains, {}",
                    KEYWORDS.join(", ")
                )));
            }
        }
    }
    Ok(args)
}

/// The keyword arguments as (name, value) pairs.
fn settings_of<'py>(settings: Option<&Bound<'py, PyDict>>) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
    settings.map_or(Ok(Vec::new()), |d| d.iter().map(|(k, v)| Ok((k.extract::<String>()?, v))).collect())
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (gains=None, **settings))]
    fn new(gains: Option<&Bound<'_, PyAny>>, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let items = settings_of(settings)?;
        let config = config_args(gains, &items)?.config(&defaults(), true)?;
        Ok(Controller::new(config).map_err(core_error)?.into())
    }

    /// The paper's controller exactly (Section 4, its adaptation (22) unbounded) with terminal
    /// time T: what `python -m dsmc paper` runs. Its chi^ drifts without end over long runs.
    #[staticmethod]
    #[pyo3(signature = (terminal_time=None))]
    fn paper(terminal_time: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let t = optional_number(terminal_time, "terminal_time")?.unwrap_or(1.0);
        Ok(Controller::new(Config::paper(t)).map_err(core_error)?.into())
    }

    /// One sample: evaluates the law, integrates u, int(s) and chi^ over dt (explicit Euler, u
    /// clamped to the output limit) and returns every intermediate, with `u` the control to hold
    /// until the next call.
    ///
    /// `x`: the measured state (x1, x2); with an `estimator`, the measured position x1 alone (a
    /// number), x2 and x2' then coming from the estimator, which this call steps too (the model
    /// is evaluated at (x1, estimator.velocity)). `t` is the caller's clock, used only to
    /// evaluate the reference and the model: the controller counts its own time from dt.
    /// `reference`: a Sine, a number (set point), a callable t -> (x1d, x1d', x1d'', x1d''') or
    /// those four values at t. `plant`: a Model at (x, t), an InvertedPendulum, or any object
    /// with model(t, x), whose partials are checked against finite differences the first time a
    /// step uses it (a UserWarning naming a partial that is off) unless check_model=False.
    /// `acceleration`: the measured x2', or None to use the nominal f + b u. The first call, and the first after retarget, reconfigure or start_from, fits the
    /// terminal function (s = s' = sigma = 0 there). On any error neither the controller nor the
    /// estimator changes. Once the steps span two seconds, a UserWarning says (once per controller,
    /// until reset) when the output limit held u in more than 5 % of the steps after the first.
    ///
    /// `applied`: what the actuator actually held over the interval that just ended, when it
    /// differs from this controller's u (a downstream limiter, a safety override, a manual mode):
    /// the controller continues from it and holds int(s) and chi^ while it falls short of its own
    /// u in the direction the law pushes (conditional integration), so that nothing winds up.
    /// `saturated=True`, the cheap form: the actuator held u at a limit the controller is not
    /// told of (u', int(s) and chi^ held while the law pushes |u| further).
    #[pyo3(signature = (t, x, reference, plant, dt, acceleration=None, *, estimator=None, check_model=true, applied=None, saturated=false))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        plant: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
        acceleration: Option<&Bound<'_, PyAny>>,
        estimator: Option<PyRefMut<'_, PyEstimator>>,
        check_model: bool,
        applied: Option<&Bound<'_, PyAny>>,
        saturated: bool,
    ) -> PyResult<StepOutput> {
        let actuation = match (optional_number(applied, "applied")?, saturated) {
            (Some(_), true) => return Err(conflict_error("give applied or saturated, not both")),
            (Some(u), false) => Actuation::Applied(u),
            (None, true) => Actuation::Saturated,
            (None, false) => Actuation::Commanded,
        };
        if estimator.is_some() && actuation != Actuation::Commanded {
            return Err(conflict_error(
                "applied and saturated go with a measured state, not with an estimator",
            ));
        }
        // t is checked before the reference and the model are evaluated at it, so that a NaN t is
        // named as such (and not accepted when both are given as values).
        let (t, dt) = (crate::errors::finite(number(t, "t")?, "t")?, number(dt, "dt")?);
        let reference = step_reference(reference, t)?;
        match estimator {
            Some(mut estimator) => {
                if acceleration.is_some_and(|a| !a.is_none()) {
                    return Err(conflict_error(
                        "acceleration goes with a measured state, not with an estimator (which estimates it)",
                    ));
                }
                let x1 = number(x, "x (the position x1, with an estimator)")?;
                let model = model_of(plant, t, [x1, estimator.inner.velocity()], check_model)?;
                let out = self.inner.step_estimated(&mut estimator.inner, x1, &reference, &model, dt);
                self.counted(py, t, out.map_err(core_error)?)
            }
            None => {
                let [x1, x2] = state(x, "x")?;
                let model = model_of(plant, t, [x1, x2], check_model)?;
                let m = Measurement { x1, x2, acceleration: optional_number(acceleration, "acceleration")? };
                let out =
                    self.inner.step_actuated(&m, &reference, &model, dt, actuation).map_err(core_error)?;
                self.counted(py, t, out)
            }
        }
    }

    /// Fits the terminal function to the errors at this measurement now, as the first step
    /// would, without stepping (int(s) restarts at 0; a no-op once fitted): the start of
    /// continuous-time use through `rates`. Arguments as `step`; `acceleration` None fits to the
    /// nominal x2' = f + b u. Raises DsmcError for bad input (nothing changes).
    #[pyo3(signature = (t, x, reference, plant, acceleration=None, *, check_model=true))]
    fn begin(
        &mut self,
        t: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        plant: &Bound<'_, PyAny>,
        acceleration: Option<&Bound<'_, PyAny>>,
        check_model: bool,
    ) -> PyResult<()> {
        let (m, r, model) = measured(t, x, reference, plant, acceleration, check_model)?;
        ControlLaw::begin(&mut self.inner, &m, &r, &model).map_err(core_error)
    }

    /// The continuous-time law for an ODE solver: ((u', s, chi^'), outputs), the rates of the
    /// states (u, int(s), chi^) = `states` and the law's outputs, `elapsed` seconds after the
    /// controller's present state (its terminal function at elapsed + the time since its fit).
    /// `t`, `x`, `reference`, `plant`, `acceleration` as in `step` (t only evaluates the reference
    /// and the model). `states` are first projected (u clamped to the output limit, chi^ onto its
    /// bound); while u pushes past the limit all three rates are 0 (anti-windup). The outputs' u
    /// is the projected u, the control applied at this instant. The controller does not change;
    /// fit it first (`begin` or a step). Raises DsmcError for bad input or an unfitted controller.
    #[pyo3(signature = (t, x, reference, plant, states, elapsed, acceleration=None, *, check_model=true))]
    #[allow(clippy::too_many_arguments)]
    fn rates(
        &self,
        t: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        plant: &Bound<'_, PyAny>,
        states: &Bound<'_, PyAny>,
        elapsed: &Bound<'_, PyAny>,
        acceleration: Option<&Bound<'_, PyAny>>,
        check_model: bool,
    ) -> PyResult<((f64, f64, f64), StepOutput)> {
        let (m, r, model) = measured(t, x, reference, plant, acceleration, check_model)?;
        let [u, integral_s, chi_hat] = numbers::<3>(states, "states", "3 entries (u, int(s), chi^)")?;
        let states = State { u, integral_s, chi_hat };
        let (out, [du, ds, dchi]) = self
            .inner
            .continuous_rates(&states, number(elapsed, "elapsed")?, &m, &r, &model)
            .map_err(core_error)?;
        Ok(((du, ds, dchi), out.into()))
    }

    /// Back to the initial state (u = u0, chi^ = chi^(0)); the next step fits a new terminal
    /// function. Under load this drops u to u0: start_from keeps the actuator where it is.
    fn reset(&mut self) {
        self.inner.reset();
        self.saturation = Default::default();
    }

    /// A bumpless change of reference or set point: the next step fits a new terminal function
    /// to the errors it measures (the paper's Assumption 1 applied at the change), so that s and
    /// sigma restart at 0 and u goes on continuously. Call it at the sample where the reference
    /// jumps.
    fn retarget(&mut self) {
        self.inner.retarget();
    }

    /// A bumpless start from the actuator's present output u: the initial state with u in place
    /// of u0, and the next step fits the terminal function. Raises DsmcError for a non-finite u
    /// or one past the output limit (nothing changes).
    fn start_from(&mut self, u: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.start_from(number(u, "u")?).map_err(core_error)
    }

    /// A bumpless change of gains or settings while running: the keywords of the constructor,
    /// each replacing the present value (what is not given is kept). u and chi^ go on (u clamped
    /// to a new output limit, chi^ projected onto a new bound) and the next step fits a new
    /// terminal function, as retarget does. Raises as the constructor; nothing changes then.
    #[pyo3(signature = (gains=None, **settings))]
    fn reconfigure(
        &mut self,
        gains: Option<&Bound<'_, PyAny>>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        let items = settings_of(settings)?;
        let config = config_args(gains, &items)?.config(self.inner.config(), false)?;
        self.inner.set_config(config).map_err(core_error)
    }

    /// A continuous change of gains while running, as a gain schedule makes it every sample
    /// (`set_gains(schedule.gains_at(p))`): u, int(s), chi^ and the terminal function go on, so
    /// gains that move continuously keep s and sigma continuous, and u never jumps. To restart s
    /// and sigma at 0 instead, use reconfigure. Raises DsmcError for invalid gains (nothing changes).
    fn set_gains(&mut self, gains: &Bound<'_, PyAny>) -> PyResult<()> {
        let gains =
            *gains.cast::<PyGains>().map_err(|_| crate::errors::type_error("gains", "a Gains", gains))?.get();
        self.inner.set_gains(gains.into()).map_err(core_error)
    }

    /// An independent copy, state included.
    fn copy(&self) -> Self {
        self.clone()
    }

    /// Pickling (and copy.copy, copy.deepcopy): the state as plain data, checked on restore.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Self>().is_ok_and(|o| o.borrow().inner == self.inner)
    }

    /// The integrated states (u, int(s), chi^).
    #[getter]
    fn state(&self) -> ControllerState {
        self.inner.state().into()
    }

    /// The control u held now (u(0) before the first step).
    #[getter]
    fn u(&self) -> f64 {
        self.inner.state().u
    }

    /// The integral of s in sigma (eq. 11), since the last fit.
    #[getter]
    fn integral_s(&self) -> f64 {
        self.inner.state().integral_s
    }

    /// The switching gain now: chi^ (adaptive) or the fixed chi.
    #[getter]
    fn chi_hat(&self) -> f64 {
        self.inner.state().chi_hat
    }

    /// The time since the terminal function was fitted (held at T once it has ended), counted
    /// from the steps' dt; None until the next step fits it.
    #[getter]
    fn elapsed(&self) -> Option<f64> {
        self.inner.fit().map(|f| f.clock.tau())
    }

    /// The gains.
    #[getter]
    fn gains(&self) -> PyGains {
        self.inner.config().gains.into()
    }

    /// The terminal time T, s (eq. 7).
    #[getter]
    fn terminal_time(&self) -> f64 {
        self.inner.config().terminal_time
    }

    /// "saturation" (eq. 28) or "sign" (eq. 13).
    #[getter]
    fn switching(&self) -> &'static str {
        match self.inner.config().switching {
            Switching::Saturation { .. } => "saturation",
            Switching::Sign => "sign",
        }
    }

    /// The boundary-layer thickness Phi, or None for sign switching.
    #[getter]
    fn phi(&self) -> Option<f64> {
        match self.inner.config().switching {
            Switching::Saturation { phi } => Some(phi),
            Switching::Sign => None,
        }
    }

    /// True for the adaptive chi^ (eq. 22), False for a fixed chi.
    #[getter]
    fn adaptive(&self) -> bool {
        matches!(self.inner.config().adaptation, Adaptation::Adaptive { .. })
    }

    /// The adaptation rate psi, or None for a fixed chi.
    #[getter]
    fn psi(&self) -> Option<f64> {
        match self.inner.config().adaptation {
            Adaptation::Adaptive { psi, .. } => Some(psi),
            Adaptation::Fixed { .. } => None,
        }
    }

    /// The initial estimate chi^(0), or None for a fixed chi.
    #[getter]
    fn chi_hat0(&self) -> Option<f64> {
        match self.inner.config().adaptation {
            Adaptation::Adaptive { chi_hat0, .. } => Some(chi_hat0),
            Adaptation::Fixed { .. } => None,
        }
    }

    /// The fixed switching gain chi, or None when adaptive.
    #[getter]
    fn chi(&self) -> Option<f64> {
        match self.inner.config().adaptation {
            Adaptation::Fixed { chi } => Some(chi),
            Adaptation::Adaptive { .. } => None,
        }
    }

    /// The dead zone of the adaptation (0: none), or None for a fixed chi.
    #[getter]
    fn dead_zone(&self) -> Option<f64> {
        self.guard().map(|g| g.dead_zone)
    }

    /// The leakage rho of the adaptation, 1/s (0: none), or None for a fixed chi.
    #[getter]
    fn leakage(&self) -> Option<f64> {
        self.guard().map(|g| g.leakage)
    }

    /// The upper bound on chi^, or None (no bound, or a fixed chi).
    #[getter]
    fn chi_hat_max(&self) -> Option<f64> {
        self.guard().and_then(|g| g.max)
    }

    /// u(0), the control before the first step.
    #[getter]
    fn u0(&self) -> f64 {
        self.inner.config().u0
    }

    /// The bound u_max on |u|, or None.
    #[getter]
    fn output_limit(&self) -> Option<f64> {
        self.inner.config().output_limit
    }

    /// A step fails where |b(x, t)| < min_input_gain.
    #[getter]
    fn min_input_gain(&self) -> f64 {
        self.inner.config().min_input_gain
    }

    /// The bound r on |u'|, or None.
    #[getter]
    fn rate_limit(&self) -> Option<f64> {
        self.inner.config().rate_limit
    }

    /// "explicit" (the paper's) or "implicit": how a step evaluates the switching term.
    #[getter]
    fn discretization(&self) -> &'static str {
        match self.inner.config().discretization {
            Discretization::Explicit => "explicit",
            Discretization::Implicit => "implicit",
        }
    }

    fn __repr__(&self) -> String {
        let s = self.inner.state();
        let show = |v: Option<f64>| v.map_or_else(|| "None".to_owned(), |v| format!("{v:?}"));
        format!(
            "Controller(terminal_time={:?}, switching='{}', adaptive={}, chi_hat_max={}, leakage={}, u={:?}, integral_s={:?}, chi_hat={:?}, elapsed={})",
            self.terminal_time(),
            self.switching(),
            if self.adaptive() { "True" } else { "False" },
            show(self.chi_hat_max()),
            show(self.leakage()),
            s.u,
            s.integral_s,
            s.chi_hat,
            show(self.elapsed()),
        )
    }
}

impl Pickle for PyController {
    /// (configuration, (u, int(s), chi^), fit or None), restored by `Controller::from_parts`.
    fn state<'py>(object: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let c = object.borrow().inner;
        let s = c.state();
        let fit = c.fit().map(|f| crate::pickle::fit_state(&f));
        (crate::pickle::config_state(c.config()), (s.u, s.integral_s, s.chi_hat), fit)
            .into_bound_py_any(object.py())
    }

    fn restore<'py>(py: Python<'py>, state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        type Saved = (ConfigState, (f64, f64, f64), Option<(TerminalState, ClockState)>);
        let (config, (u, integral_s, chi_hat), fit): Saved = state.extract()?;
        let config = crate::pickle::config_from(config)?;
        let fit = fit.map(|f| crate::pickle::fit_from(f, config.terminal_time)).transpose()?;
        let inner =
            Controller::from_parts(config, State { u, integral_s, chi_hat }, fit).map_err(core_error)?;
        crate::pickle::object(py, Self::from(inner))
    }
}

impl PyController {
    /// A step's output, counted for the saturation warning (once the steps span two seconds).
    fn counted(&mut self, py: Python<'_>, t: f64, out: Output<f64>) -> PyResult<StepOutput> {
        self.saturation.push(t, out.saturated);
        self.saturation.warn(py, self.inner.config().output_limit, crate::saturation::SETTLE_SECONDS)?;
        Ok(StepOutput::from(out))
    }

    /// The drift remedies of an adaptive controller.
    fn guard(&self) -> Option<DriftGuard<f64>> {
        match self.inner.config().adaptation {
            Adaptation::Adaptive { guard, .. } => Some(guard),
            Adaptation::Fixed { .. } => None,
        }
    }
}

/// The measurement, the reference and the model at (t, x), as `step` reads them without an estimator.
fn measured(
    t: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    plant: &Bound<'_, PyAny>,
    acceleration: Option<&Bound<'_, PyAny>>,
    check_model: bool,
) -> PyResult<(Measurement<f64>, ReferenceValues<f64>, Model<f64>)> {
    let t = crate::errors::finite(number(t, "t")?, "t")?;
    let reference = step_reference(reference, t)?;
    let [x1, x2] = state(x, "x")?;
    let model = model_of(plant, t, [x1, x2], check_model)?;
    let m = Measurement { x1, x2, acceleration: optional_number(acceleration, "acceleration")? };
    Ok((m, reference, model))
}

/// The controller's integrated states.
#[pyclass(name = "ControllerState", module = "dsmc", frozen, eq, get_all)]
#[derive(Clone, Copy, PartialEq)]
pub struct ControllerState {
    /// The control u, the integral of u'.
    u: f64,
    /// The integral of s in sigma (eq. 11).
    integral_s: f64,
    /// The switching gain chi^ (eq. 22), or the fixed chi.
    chi_hat: f64,
}

crate::pickle::pickle_record!(ControllerState, [u, integral_s, chi_hat]);

impl From<State<f64>> for ControllerState {
    fn from(s: State<f64>) -> Self {
        Self { u: s.u, integral_s: s.integral_s, chi_hat: s.chi_hat }
    }
}

#[pymethods]
impl ControllerState {
    /// Pickling (and copy.copy, copy.deepcopy): the state as plain data, checked on restore.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

    fn __repr__(&self) -> String {
        format!(
            "ControllerState(u={:?}, integral_s={:?}, chi_hat={:?})",
            self.u, self.integral_s, self.chi_hat
        )
    }
}

/// Everything one controller step computed: u and the intermediates a user plots or debugs.
#[pyclass(name = "StepOutput", module = "dsmc", frozen, get_all)]
#[derive(Clone, Copy)]
pub struct StepOutput {
    /// The control to hold until the next step: u(t + dt), clamped to the output limit.
    u: f64,
    /// u' as integrated: the law (13), or 0 while the output limit holds u.
    u_dot: f64,
    /// Part of u' that cancels the nominal dynamics: -(kd g2 b)^-1 (kp s'_n + ki s + kd s''_n).
    u_dot_equivalent: f64,
    /// Part of u' from the reaching law: -(kd g2 b)^-1 (kappa |sigma|^eta sgn(sigma) + gamma sigma).
    u_dot_reaching: f64,
    /// Part of u' from the switching term: -(kd g2 b)^-1 chi sw(sigma).
    u_dot_switching: f64,
    /// Tracking error e = x1 - x1d.
    e: f64,
    /// Tracking error rate e' = x2 - x1d'.
    e_dot: f64,
    /// The acceleration x2' used: measured, or the nominal f + b u.
    acceleration: f64,
    /// The terminal function l(t) (eq. 7).
    l: f64,
    /// l'(t).
    l_dot: f64,
    /// l''(t).
    l_ddot: f64,
    /// l'''(t).
    l_dddot: f64,
    /// Dynamic sliding surface s (eq. 4).
    s: f64,
    /// Its derivative s' (eq. 16).
    s_dot: f64,
    /// PID sliding manifold sigma (eq. 11).
    sigma: f64,
    /// The switching gain used: chi (fixed) or chi^ (adaptive), before this step's update.
    chi_hat: f64,
    /// chi^' = psi |sigma| (eq. 22, less any dead zone, leakage or bound); 0 for a fixed chi or
    /// while the output limit holds u.
    chi_hat_dot: f64,
    /// True while the output limit holds u (anti-windup active).
    saturated: bool,
}

impl From<Output<f64>> for StepOutput {
    fn from(o: Output<f64>) -> Self {
        Self {
            u: o.u,
            u_dot: o.u_dot,
            u_dot_equivalent: o.u_dot_equivalent,
            u_dot_reaching: o.u_dot_reaching,
            u_dot_switching: o.u_dot_switching,
            e: o.e,
            e_dot: o.e_dot,
            acceleration: o.acceleration,
            l: o.terminal.l,
            l_dot: o.terminal.l1,
            l_ddot: o.terminal.l2,
            l_dddot: o.terminal.l3,
            s: o.s,
            s_dot: o.s_dot,
            sigma: o.sigma,
            chi_hat: o.chi_hat,
            chi_hat_dot: o.chi_hat_dot,
            saturated: o.saturated,
        }
    }
}

#[pymethods]
impl StepOutput {
    /// Pickling (and copy.copy, copy.deepcopy): the state as plain data, checked on restore.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(slf)
    }

    /// The fields as a dict {name: value}.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, value) in self.numbers() {
            dict.set_item(name, value)?;
        }
        dict.set_item("saturated", self.saturated)?;
        Ok(dict)
    }

    fn __repr__(&self) -> String {
        let fields: Vec<String> =
            self.numbers().iter().map(|(name, value)| format!("{name}={value:?}")).collect();
        let saturated = if self.saturated { "True" } else { "False" };
        format!("StepOutput({}, saturated={saturated})", fields.join(", "))
    }
}

crate::pickle::pickle_record!(
    StepOutput,
    [
        u,
        u_dot,
        u_dot_equivalent,
        u_dot_reaching,
        u_dot_switching,
        e,
        e_dot,
        acceleration,
        l,
        l_dot,
        l_ddot,
        l_dddot,
        s,
        s_dot,
        sigma,
        chi_hat,
        chi_hat_dot,
        saturated,
    ]
);

impl StepOutput {
    /// The core's output these fields hold.
    pub fn output(&self) -> Output<f64> {
        Output {
            u: self.u,
            u_dot: self.u_dot,
            u_dot_equivalent: self.u_dot_equivalent,
            u_dot_reaching: self.u_dot_reaching,
            u_dot_switching: self.u_dot_switching,
            e: self.e,
            e_dot: self.e_dot,
            acceleration: self.acceleration,
            terminal: dsmc_core::TerminalValues {
                l: self.l,
                l1: self.l_dot,
                l2: self.l_ddot,
                l3: self.l_dddot,
            },
            s: self.s,
            s_dot: self.s_dot,
            sigma: self.sigma,
            chi_hat: self.chi_hat,
            chi_hat_dot: self.chi_hat_dot,
            saturated: self.saturated,
        }
    }

    fn numbers(&self) -> [(&'static str, f64); 17] {
        [
            ("u", self.u),
            ("u_dot", self.u_dot),
            ("u_dot_equivalent", self.u_dot_equivalent),
            ("u_dot_reaching", self.u_dot_reaching),
            ("u_dot_switching", self.u_dot_switching),
            ("e", self.e),
            ("e_dot", self.e_dot),
            ("acceleration", self.acceleration),
            ("l", self.l),
            ("l_dot", self.l_dot),
            ("l_ddot", self.l_ddot),
            ("l_dddot", self.l_dddot),
            ("s", self.s),
            ("s_dot", self.s_dot),
            ("sigma", self.sigma),
            ("chi_hat", self.chi_hat),
            ("chi_hat_dot", self.chi_hat_dot),
        ]
    }
}
