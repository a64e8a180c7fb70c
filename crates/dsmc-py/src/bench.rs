//! The core's own loop, timed inside the extension, so that `benches/python_speed.py` can set
//! `dsmc.simulate` against it in one process and one run (issue 14's ratio). Not public API.

use std::hint::black_box;
use std::time::Instant;

use dsmc_core::{AccelerationSource, Config, Controller, InvertedPendulum, Mode, SimConfig, Sine, simulate};
use pyo3::prelude::*;

use crate::errors::{choice_error, core_error, value_error};

/// Seconds of each of `repeats` (at most 1,000) runs of the paper's 10 s study as
/// `benches/benches/study.rs` runs it: a fresh `Controller::new(Config::paper(1))`, the paper's
/// pendulum and reference from (0.5, -1), every sample through `black_box`; `mode` "sampled" (one
/// RK4 plant step a sample) or "continuous", at `dt` in [1e-5, 1e-2] s. Each run goes without the
/// GIL (at most a second or so); Ctrl-C is answered between runs.
#[pyfunction]
#[pyo3(signature = (mode, dt, repeats))]
pub fn _core_study_seconds(py: Python<'_>, mode: &str, dt: f64, repeats: usize) -> PyResult<Vec<f64>> {
    let mode = match mode {
        "sampled" => Mode::Sampled { plant_substeps: 1 },
        "continuous" => Mode::Continuous,
        other => return Err(choice_error("mode", "\"sampled\", \"continuous\"", other)),
    };
    if !(1e-5..=1e-2).contains(&dt) || repeats > 1000 {
        return Err(value_error(format!(
            "dt must lie in [1e-5, 1e-2] s and repeats in [0, 1000], not {dt}, {repeats}"
        )));
    }
    let sim = SimConfig::over(10.0, dt, mode, AccelerationSource::Measured).map_err(core_error)?;
    let run = || -> PyResult<f64> {
        let start = Instant::now();
        let mut controller = Controller::new(Config::paper(black_box(1.0))).map_err(core_error)?;
        simulate(
            &mut controller,
            &InvertedPendulum::paper(),
            &Sine::paper(),
            black_box([0.5, -1.0]),
            black_box(&sim),
            |s| {
                black_box(s);
            },
        )
        .map_err(|e| core_error(e.error))?;
        Ok(start.elapsed().as_secs_f64())
    };
    (0..repeats)
        .map(|_| {
            py.check_signals()?;
            py.detach(run)
        })
        .collect()
}
