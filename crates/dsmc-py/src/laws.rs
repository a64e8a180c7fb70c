//! Every controller `simulate` and `sweep` run, as one type: the paper's and the baselines behind
//! one [`ControlLaw`], optionally fed noisy measurements and estimates from x1, so each plant and
//! reference needs one copy of the simulator rather than one per controller.

use dsmc_core::baselines::{Pid, Smc, SuperTwisting};
use dsmc_core::control_law::States;
use dsmc_core::estimator::Estimated;
use dsmc_core::noise::{NoiseLevels, Noisy};
use dsmc_core::{
    Actuation, ControlLaw, Controller, Error, Estimator, Instant, Measurement, Model, Output, Plant,
    Reference, ReferenceValues, Sample, SimConfig, SimError,
};
use pyo3::prelude::*;

use crate::baselines::{PyPid, PySmc, PySuperTwisting};
use crate::controller::PyController;
use crate::errors::type_error;

/// What the functions accept as a controller, in the words of their errors.
pub const EXPECTED: &str = "a Controller, Smc, SuperTwisting or Pid";

/// One of the controllers of the package, by value (the paper's is the largest: a short-lived
/// value on the stack, never boxed).
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    /// The paper's adaptive PID dynamic sliding mode controller.
    Paper(Controller<f64>),
    /// Conventional sliding mode control, with sgn or a boundary layer.
    Smc(Smc<f64>),
    /// The super-twisting algorithm.
    SuperTwisting(SuperTwisting<f64>),
    /// PID with output limit and anti-windup.
    Pid(Pid<f64>),
}

impl Law {
    /// A copy of the controller `obj` holds, or a DsmcTypeError naming `argument`.
    pub fn of(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<Self> {
        if let Ok(c) = obj.cast::<PyController>() {
            return Ok(Self::Paper(*c.borrow().scalar(argument)?));
        }
        if let Ok(c) = obj.cast::<PySmc>() {
            return Ok(Self::Smc(c.borrow().inner));
        }
        if let Ok(c) = obj.cast::<PySuperTwisting>() {
            return Ok(Self::SuperTwisting(c.borrow().inner));
        }
        if let Ok(c) = obj.cast::<PyPid>() {
            return Ok(Self::Pid(c.borrow().inner));
        }
        Err(type_error(argument, EXPECTED, obj))
    }

    /// A new Python controller of the class of `like` (the object this law was taken from by
    /// [`Law::of`]), holding this law's state: `like` itself is not changed.
    pub fn to_object(self, py: Python<'_>, like: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        Ok(match self {
            Self::Paper(c) => Py::new(py, PyController::from(c))?.into_any(),
            Self::Smc(c) => Py::new(py, like.cast::<PySmc>()?.borrow().with(c))?.into_any(),
            Self::SuperTwisting(c) => {
                Py::new(py, like.cast::<PySuperTwisting>()?.borrow().with(c))?.into_any()
            }
            Self::Pid(c) => Py::new(py, like.cast::<PyPid>()?.borrow().with(c))?.into_any(),
        })
    }

    /// The paper's controller, when this is one whose chi^ only grows (no bound, no leakage): the
    /// likely cause of a diverging long run.
    pub fn unbounded_adaptation(&self) -> Option<f64> {
        match self {
            Self::Paper(c) => match c.config().adaptation {
                dsmc_core::Adaptation::Adaptive { guard, .. }
                    if guard.max.is_none() && guard.leakage == 0.0 =>
                {
                    Some(c.state().chi_hat)
                }
                _ => None,
            },
            _ => None,
        }
    }
}

/// `impl ControlLaw<f64>` for an enum each of whose variants holds a [`ControlLaw`]: every method
/// forwards to the variant's (`breakpoint` too: the continuous simulation splits its steps there).
macro_rules! forward_control_law {
    ($enum:ident { $($variant:ident),+ }) => {
        impl ControlLaw<f64> for $enum {
            fn sense(&mut self, m: &Measurement<f64>) -> Measurement<f64> {
                match self { $(Self::$variant(c) => c.sense(m)),+ }
            }

            fn held(&self) -> f64 {
                match self { $(Self::$variant(c) => c.held()),+ }
            }

            fn step(
                &mut self,
                m: &Measurement<f64>,
                r: &ReferenceValues<f64>,
                model: &Model<f64>,
                dt: f64,
            ) -> Result<Output<f64>, Error> {
                match self { $(Self::$variant(c) => c.step(m, r, model, dt)),+ }
            }

            // The variant's own: the trait's default refuses an actuator's report.
            fn step_actuated(
                &mut self,
                m: &Measurement<f64>,
                r: &ReferenceValues<f64>,
                model: &Model<f64>,
                dt: f64,
                actuation: Actuation<f64>,
            ) -> Result<Output<f64>, Error> {
                match self { $(Self::$variant(c) => c.step_actuated(m, r, model, dt, actuation)),+ }
            }

            fn begin(&mut self, m: &Measurement<f64>, r: &ReferenceValues<f64>, model: &Model<f64>) -> Result<(), Error> {
                match self { $(Self::$variant(c) => c.begin(m, r, model)),+ }
            }

            fn states(&self) -> States<f64> {
                match self { $(Self::$variant(c) => c.states()),+ }
            }

            fn control(
                &self,
                s: &States<f64>,
                m: &Measurement<f64>,
                r: &ReferenceValues<f64>,
                model: &Model<f64>,
            ) -> Result<f64, Error> {
                match self { $(Self::$variant(c) => c.control(s, m, r, model)),+ }
            }

            fn rates(
                &self,
                s: &States<f64>,
                at: Instant<f64>,
                m: &Measurement<f64>,
                r: &ReferenceValues<f64>,
                model: &Model<f64>,
            ) -> Result<(Output<f64>, States<f64>), Error> {
                match self { $(Self::$variant(c) => c.rates(s, at, m, r, model)),+ }
            }

            fn breakpoint(&self, after: f64) -> Option<f64> {
                match self { $(Self::$variant(c) => c.breakpoint(after)),+ }
            }

            fn project(&self, s: States<f64>) -> States<f64> {
                match self { $(Self::$variant(c) => c.project(s)),+ }
            }

            fn finish(&mut self, s: States<f64>, elapsed: f64) {
                match self { $(Self::$variant(c) => c.finish(s, elapsed)),+ }
            }
        }
    };
}

forward_control_law!(Law { Paper, Smc, SuperTwisting, Pid });

/// The sensors a run gives a controller: the true state, seeded noise and an encoder's
/// quantization on it, an estimator of x2 and x2' from x1, or both.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sensors {
    /// Noise levels and the seed of the generator.
    pub noise: Option<(NoiseLevels<f64>, u64)>,
    /// The estimator, and how many samples it runs alone before the controller starts.
    pub estimator: Option<(Estimator<f64>, usize)>,
}

impl Sensors {
    /// The same sensors with the noise generator started at `seed`.
    pub fn seeded(self, seed: u64) -> Self {
        Self { noise: self.noise.map(|(levels, _)| (levels, seed)), ..self }
    }

    /// True when the run needs sampled mode (noise and estimators have no meaning inside RK4).
    pub fn sampled_only(&self) -> bool {
        self.noise.is_some() || self.estimator.is_some()
    }
}

/// A [`Law`] as the loop runs it, behind its [`Sensors`].
#[derive(Clone, Copy, Debug)]
pub enum Loop {
    /// The measurement as the plant gives it.
    Clean(Law),
    /// Noise (and quantization) on the measurement.
    Noisy(Noisy<Law, f64>),
    /// x2 and x2' estimated from x1.
    Estimated(Estimated<Law, f64>),
    /// x1 noisy and quantized, x2 and x2' estimated from it.
    NoisyEstimated(Noisy<Estimated<Law, f64>, f64>),
}

impl Loop {
    /// `law` behind `sensors`.
    pub fn new(law: Law, sensors: &Sensors) -> Result<Self, Error> {
        Ok(match (sensors.noise, sensors.estimator) {
            (None, None) => Self::Clean(law),
            (Some((levels, seed)), None) => Self::Noisy(Noisy::new(law, levels, seed)?),
            (None, Some((estimator, warmup))) => Self::Estimated(Estimated::new(law, estimator, warmup)),
            (Some((levels, seed)), Some((estimator, warmup))) => {
                Self::NoisyEstimated(Noisy::new(Estimated::new(law, estimator, warmup), levels, seed)?)
            }
        })
    }

    /// The controller, in the state the loop left it.
    pub fn law(&self) -> Law {
        match self {
            Self::Clean(law) => *law,
            Self::Noisy(n) => *n.inner(),
            Self::Estimated(e) => *e.inner(),
            Self::NoisyEstimated(n) => *n.inner().inner(),
        }
    }
    /// [`dsmc_core::simulate_while`] of this loop. Each law on clean sensors, the common case, runs
    /// as the core's own loop of that law (its step inlined into it); noisy or estimated sensors
    /// through the enums' dispatch.
    pub fn simulate_while<P: Plant<f64>, F: Reference<f64>>(
        &mut self,
        plant: &P,
        reference: &F,
        x0: [f64; 2],
        config: &SimConfig<f64>,
        record: impl FnMut(&Sample<f64>) -> bool,
    ) -> Result<[f64; 2], SimError<f64>> {
        match self {
            Self::Clean(Law::Paper(c)) => dsmc_core::simulate_while(c, plant, reference, x0, config, record),
            Self::Clean(Law::Smc(c)) => dsmc_core::simulate_while(c, plant, reference, x0, config, record),
            Self::Clean(Law::SuperTwisting(c)) => {
                dsmc_core::simulate_while(c, plant, reference, x0, config, record)
            }
            Self::Clean(Law::Pid(c)) => dsmc_core::simulate_while(c, plant, reference, x0, config, record),
            other => dsmc_core::simulate_while(other, plant, reference, x0, config, record),
        }
    }
}

forward_control_law!(Loop { Clean, Noisy, Estimated, NoisyEstimated });
