//! Every controller `simulate` and `sweep` run, as one type: the paper's and the baselines behind
//! one [`ControlLaw`], optionally fed noisy measurements, so each plant and reference needs one
//! copy of the simulator rather than one per controller.

use dsmc_core::baselines::{Pid, Smc, SuperTwisting};
use dsmc_core::control_law::States;
use dsmc_core::noise::Noisy;
use dsmc_core::{ControlLaw, Controller, Error, Measurement, Model, Output, ReferenceValues};
use pyo3::prelude::*;

use crate::baselines::{PyPid, PySmc, PySuperTwisting};
use crate::controller::PyController;
use crate::errors::type_error;
use crate::noise::PyMeasurementNoise;

/// What the functions accept as a controller, in the words of their errors.
pub const EXPECTED: &str = "a Controller, Smc, SuperTwisting or Pid";

/// One of the controllers of the package, by value.
#[derive(Clone, Copy, Debug)]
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
    /// A copy of the controller `obj` holds, or a TypeError naming `argument`.
    pub fn of(obj: &Bound<'_, PyAny>, argument: &str) -> PyResult<Self> {
        if let Ok(c) = obj.cast::<PyController>() {
            return Ok(Self::Paper(c.borrow().inner));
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

    /// Writes this state back into `obj`, the object it was taken from by [`Law::of`].
    pub fn store(self, obj: &Bound<'_, PyAny>) {
        match self {
            Self::Paper(c) => {
                if let Ok(o) = obj.cast::<PyController>() {
                    o.borrow_mut().inner = c;
                }
            }
            Self::Smc(c) => {
                if let Ok(o) = obj.cast::<PySmc>() {
                    o.borrow_mut().inner = c;
                }
            }
            Self::SuperTwisting(c) => {
                if let Ok(o) = obj.cast::<PySuperTwisting>() {
                    o.borrow_mut().inner = c;
                }
            }
            Self::Pid(c) => {
                if let Ok(o) = obj.cast::<PyPid>() {
                    o.borrow_mut().inner = c;
                }
            }
        }
    }
}

/// `impl ControlLaw<f64>` for an enum each of whose variants holds a [`ControlLaw`]: every method
/// forwards to the variant's.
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
                m: &Measurement<f64>,
                r: &ReferenceValues<f64>,
                model: &Model<f64>,
            ) -> Result<(Output<f64>, States<f64>), Error> {
                match self { $(Self::$variant(c) => c.rates(s, m, r, model)),+ }
            }

            fn project(&self, s: States<f64>) -> States<f64> {
                match self { $(Self::$variant(c) => c.project(s)),+ }
            }

            fn set_states(&mut self, s: States<f64>) {
                match self { $(Self::$variant(c) => c.set_states(s)),+ }
            }
        }
    };
}

forward_control_law!(Law { Paper, Smc, SuperTwisting, Pid });

/// A [`Law`] as the loop runs it: on the true measurement, or on one with seeded noise added.
#[derive(Clone, Copy, Debug)]
pub enum Loop {
    /// The measurement as the plant gives it.
    Clean(Law),
    /// Gaussian noise added to the measurement (sampled mode only).
    Noisy(Noisy<Law, f64>),
}

impl Loop {
    /// `law`, with the noise levels of `noise` and the generator seeded with `seed` when given.
    pub fn new(law: Law, noise: Option<&PyMeasurementNoise>, seed: u64) -> Result<Self, Error> {
        match noise {
            None => Ok(Self::Clean(law)),
            Some(n) => Noisy::new(law, n.levels(), seed).map(Self::Noisy),
        }
    }

    /// The controller, in the state the loop left it.
    pub fn law(&self) -> Law {
        match self {
            Self::Clean(law) => *law,
            Self::Noisy(n) => *n.inner(),
        }
    }
}

forward_control_law!(Loop { Clean, Noisy });
