//! The controller a Python loop calls once per sample, and what one step returns.

use dsmc_core::{Adaptation, Config, Controller, DriftGuard, Gains, Measurement, Output, State, Switching};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{choice_error, conflict_error, core_error};
use crate::gains::PyGains;
use crate::plant::{model_of, state};
use crate::reference::step_reference;

/// The boundary layer Phi of Section 4.
const PAPER_PHI: f64 = 0.05;
/// The adaptation rate psi of Section 4.
const PAPER_PSI: f64 = 4.5;

/// The adaptive PID dynamic sliding mode controller (Theorem 2; Theorem 1 with a fixed chi).
///
/// Controller(gains=Gains.paper(), *, terminal_time=1.0, switching="saturation", phi=0.05,
/// psi=4.5, chi_hat0=0.0, chi=None, dead_zone=0.0, leakage=0.0, chi_hat_max=None, u0=0.0,
/// output_limit=None, min_input_gain=sqrt(eps)).
///
/// The defaults are the paper's Section 4 with the choices it leaves open: T = 1 s, u(0) = 0,
/// chi^(0) = 0. `switching` is "saturation" (eq. 28, boundary layer phi) or "sign" (eq. 13).
/// Give `chi` for a fixed switching gain (Theorem 1) instead of the adaptive chi^' = psi |sigma|
/// (eq. 22; psi, chi_hat0). chi^ only grows under the paper's law; `dead_zone` (no adaptation
/// while |sigma| <= dead_zone), `leakage` (chi^' -= leakage (chi^ - chi^(0))) and `chi_hat_max`
/// (chi^ <= chi_hat_max) are the literature's remedies, off by default. `output_limit` bounds |u| (with u' held at 0 while it pushes past
/// the bound). A step fails where |b(x, t)| < min_input_gain. Raises DsmcError for an invalid
/// parameter, TypeError for keywords that do not go together.
#[pyclass(name = "Controller", module = "dsmc")]
pub struct PyController {
    pub inner: Controller<f64>,
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (gains=None, *, terminal_time=1.0, switching="saturation", phi=None, psi=None, chi_hat0=None, chi=None, dead_zone=None, leakage=None, chi_hat_max=None, u0=0.0, output_limit=None, min_input_gain=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        gains: Option<PyRef<'_, PyGains>>,
        terminal_time: f64,
        switching: &str,
        phi: Option<f64>,
        psi: Option<f64>,
        chi_hat0: Option<f64>,
        chi: Option<f64>,
        dead_zone: Option<f64>,
        leakage: Option<f64>,
        chi_hat_max: Option<f64>,
        u0: f64,
        output_limit: Option<f64>,
        min_input_gain: Option<f64>,
    ) -> PyResult<Self> {
        let switching = match (switching, phi) {
            ("saturation", phi) => Switching::Saturation { phi: phi.unwrap_or(PAPER_PHI) },
            ("sign", None) => Switching::Sign,
            ("sign", Some(_)) => {
                return Err(conflict_error("phi applies only to switching=\"saturation\""));
            }
            (other, _) => return Err(choice_error("switching", "\"saturation\", \"sign\"", other)),
        };
        let adaptive_keywords = [psi, chi_hat0, dead_zone, leakage, chi_hat_max];
        let adaptation = match chi {
            Some(chi) if adaptive_keywords.iter().all(Option::is_none) => Adaptation::Fixed { chi },
            Some(_) => {
                return Err(conflict_error(
                    "chi (a fixed switching gain) excludes psi, chi_hat0, dead_zone, leakage and \
                     chi_hat_max (adaptation)",
                ));
            }
            None => Adaptation::Adaptive {
                psi: psi.unwrap_or(PAPER_PSI),
                chi_hat0: chi_hat0.unwrap_or(0.0),
                guard: DriftGuard {
                    dead_zone: dead_zone.unwrap_or(0.0),
                    leakage: leakage.unwrap_or(0.0),
                    max: chi_hat_max,
                },
            },
        };
        let config = Config {
            gains: gains.map_or_else(Gains::paper, |g| (*g).into()),
            switching,
            adaptation,
            terminal_time,
            u0,
            output_limit,
            min_input_gain: min_input_gain.unwrap_or_else(Config::default_min_input_gain),
        };
        Ok(Self { inner: Controller::new(config).map_err(core_error)? })
    }

    /// One sample at time t and measured state x = (x1, x2): evaluates the law, integrates u,
    /// int(s) and chi^ over dt (explicit Euler, u clamped to the output limit) and returns every
    /// intermediate, with `u` the control to hold until the next call.
    ///
    /// `reference`: a Sine, a number (set point), a callable t -> (x1d, x1d', x1d'', x1d''') or
    /// those four values at t. `plant`: a Model at (x, t), an InvertedPendulum, or any object
    /// with model(t, x). `acceleration`: the measured x2', or None to use the nominal f + b u.
    /// The first call fixes the terminal function (s = s' = sigma = 0 there). On any error the
    /// controller is left exactly as it was.
    #[pyo3(signature = (t, x, reference, plant, dt, acceleration=None))]
    fn step(
        &mut self,
        t: f64,
        x: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        plant: &Bound<'_, PyAny>,
        dt: f64,
        acceleration: Option<f64>,
    ) -> PyResult<StepOutput> {
        let [x1, x2] = state(x, "x")?;
        let reference = step_reference(reference, t)?;
        let model = model_of(plant, t, [x1, x2])?;
        let m = Measurement { t, x1, x2, acceleration };
        self.inner.step(&m, &reference, &model, dt).map(StepOutput::from).map_err(core_error)
    }

    /// Back to the initial state; the next step fixes a new terminal function.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// An independent copy, state included.
    fn copy(&self) -> Self {
        Self { inner: self.inner }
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

    /// The integral of s in sigma (eq. 11).
    #[getter]
    fn integral_s(&self) -> f64 {
        self.inner.state().integral_s
    }

    /// The switching gain now: chi^ (adaptive) or the fixed chi.
    #[getter]
    fn chi_hat(&self) -> f64 {
        self.inner.state().chi_hat
    }

    /// The time of the first step, where the terminal function starts; None before it.
    #[getter]
    fn t0(&self) -> Option<f64> {
        self.inner.start().map(|s| s.t0)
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

    /// The leakage of the adaptation (0: none), or None for a fixed chi.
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

    fn __repr__(&self) -> String {
        let s = self.inner.state();
        let t0 = self.t0().map_or_else(|| "None".to_owned(), |t0| format!("{t0:?}"));
        format!(
            "Controller(terminal_time={:?}, switching='{}', adaptive={}, u={:?}, integral_s={:?}, chi_hat={:?}, t0={t0})",
            self.terminal_time(),
            self.switching(),
            if self.adaptive() { "True" } else { "False" },
            s.u,
            s.integral_s,
            s.chi_hat,
        )
    }
}

impl PyController {
    /// The drift remedies of an adaptive controller.
    fn guard(&self) -> Option<DriftGuard<f64>> {
        match self.inner.config().adaptation {
            Adaptation::Adaptive { guard, .. } => Some(guard),
            Adaptation::Fixed { .. } => None,
        }
    }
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

impl From<State<f64>> for ControllerState {
    fn from(s: State<f64>) -> Self {
        Self { u: s.u, integral_s: s.integral_s, chi_hat: s.chi_hat }
    }
}

#[pymethods]
impl ControllerState {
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

impl StepOutput {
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
