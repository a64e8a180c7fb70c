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
mod interrupt;
mod laws;
mod metrics;
mod multi;
mod noise;
mod pickle;
mod plant;
mod reference;
mod saturation;
mod schedule;
mod simulate;
mod studies;

/// The compiled core of the dsmc package (import from `dsmc`, not from here).
#[pyo3::pymodule]
mod _dsmc {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::actuator::PyActuator;
    #[pymodule_export]
    use crate::baselines::{PyPid, PySmc, PySuperTwisting};
    #[pymodule_export]
    use crate::bench::_core_study_seconds;
    #[pymodule_export]
    use crate::controller::{ControllerState, PyController, StepOutput};
    #[pymodule_export]
    use crate::design::_design;
    #[pymodule_export]
    use crate::estimator::PyEstimator;
    #[pymodule_export]
    use crate::gains::PyGains;
    #[pymodule_export]
    use crate::metrics::{PyMetrics, metrics};
    #[pymodule_export]
    use crate::multi::arm::{PyArmDisturbance, PyTwoLinkArm};
    #[pymodule_export]
    use crate::multi::controller::{MultiStepOutput, PyMultiController};
    #[pymodule_export]
    use crate::multi::model::PyMultiModel;
    #[pymodule_export]
    use crate::multi::pendulums::PyDecoupledPendulums;
    #[pymodule_export]
    use crate::multi::simulate::{MultiSimulation, simulate_multi};
    #[pymodule_export]
    use crate::noise::PyMeasurementNoise;
    #[pymodule_export]
    use crate::pickle::_restore;
    #[pymodule_export]
    use crate::plant::{PyDisturbance, PyInvertedPendulum, PyModel};
    #[pymodule_export]
    use crate::reference::PySine;
    #[pymodule_export]
    use crate::schedule::PySchedule;
    #[pymodule_export]
    use crate::simulate::{Simulation, simulate};
    #[pymodule_export]
    use crate::studies::sweep_local;

    /// The package version, from Cargo.
    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
