//! `dsmc._dsmc`: the Python binding of dsmc-core. Thin by design: conversions and validation of
//! shapes here, every piece of control theory in the core, errors translated in `errors.rs`.

mod actuator;
mod baselines;
mod bench;
mod config_args;
mod controller;
mod convert;
mod design;
mod errors;
mod estimator;
mod gains;
mod getters;
mod interrupt;
mod laws;
mod metrics;
mod model;
mod multi;
mod noise;
mod output;
mod pickle;
mod plant;
mod pool;
mod reference;
mod saturation;
mod schedule;
mod simulate;
mod studies;
mod tape;

use pyo3::PyClass;
use pyo3::prelude::*;

use crate::pickle::{Pickle, Restore, restored};

/// Rebuilds a pickled dsmc object from its class name and state (what `__reduce__` gives). The
/// N-channel classes folded into the scalar ones (MultiController, MultiStepOutput,
/// MultiSimulation) keep their names here, so that their old pickles still load.
#[pyfunction]
pub fn _restore(py: Python<'_>, name: &str, state: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    use crate::baselines::{PyPid, PySmc, PySuperTwisting};
    use crate::controller::{ControllerState, PyController};
    use crate::multi::{arm, pendulums};
    use crate::output::StepOutput;
    use crate::simulate::Simulation;
    use crate::{estimator, gains, metrics, model, noise, plant, reference};
    macro_rules! classes {
        ($($class:ty),* $(,)?) => {
            [$((<$class as PyClass>::NAME, <$class as Pickle>::restore as Restore)),*]
        };
    }
    let classes = classes!(
        PyController,
        ControllerState,
        StepOutput,
        PySmc,
        PySuperTwisting,
        PyPid,
        estimator::PyEstimator,
        gains::PyGains,
        metrics::PyMetrics,
        noise::PyMeasurementNoise,
        crate::actuator::PyActuator,
        model::PyModel,
        plant::PyDisturbance,
        plant::PyInvertedPendulum,
        reference::PySine,
        Simulation,
        arm::PyArmDisturbance,
        arm::PyTwoLinkArm,
        model::PyMultiModel,
        pendulums::PyDecoupledPendulums,
    );
    let folded: [(&str, Restore); 3] = [
        ("MultiController", <PyController as Pickle>::restore),
        ("MultiStepOutput", <StepOutput as Pickle>::restore),
        ("MultiSimulation", crate::simulate::restore_multi_simulation),
    ];
    match classes.iter().chain(&folded).find(|(class, _)| *class == name) {
        Some((class, restore)) => restored(py, class, *restore, state),
        None => Err(errors::value_error(format!("cannot unpickle a {name:?}: not a dsmc class"))),
    }
}

/// The compiled core of the dsmc package (import from `dsmc`, not from here).
#[pyo3::pymodule]
mod _dsmc {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::_restore;
    #[pymodule_export]
    use crate::actuator::PyActuator;
    #[pymodule_export]
    use crate::baselines::{PyPid, PySmc, PySuperTwisting};
    #[pymodule_export]
    use crate::bench::_core_study_seconds;
    #[pymodule_export]
    use crate::controller::{ControllerState, PyController};
    #[pymodule_export]
    use crate::design::{_design, _design_channels};
    #[pymodule_export]
    use crate::estimator::PyEstimator;
    #[pymodule_export]
    use crate::gains::PyGains;
    #[pymodule_export]
    use crate::metrics::{PyMetrics, metrics};
    #[pymodule_export]
    use crate::model::{PyModel, PyMultiModel};
    #[pymodule_export]
    use crate::multi::arm::{PyArmDisturbance, PyTwoLinkArm};
    #[pymodule_export]
    use crate::multi::pendulums::PyDecoupledPendulums;
    #[pymodule_export]
    use crate::noise::PyMeasurementNoise;
    #[pymodule_export]
    use crate::output::StepOutput;
    #[pymodule_export]
    use crate::plant::{PyDisturbance, PyInvertedPendulum};
    #[pymodule_export]
    use crate::reference::PySine;
    #[pymodule_export]
    use crate::schedule::PySchedule;
    #[pymodule_export]
    use crate::simulate::{Simulation, simulate};
    #[pymodule_export]
    use crate::studies::sweep_local;

    /// The package version, from Cargo, and the keywords of `Controller` besides `gains` (for the
    /// studies' options).
    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("_CONTROLLER_KEYWORDS", pyo3::types::PyTuple::new(m.py(), crate::config_args::KEYWORDS)?)
    }
}
