//! The core's own loop, timed inside the extension, so that `benches/python_speed.py` can set
//! `dsmc.simulate` against it in one process and one run (issue 14's ratio). Not public API.

use std::hint::black_box;
use std::time::Instant;

use dsmc_core::{AccelerationSource, Config, Controller, InvertedPendulum, Mode, SimConfig, Sine, simulate};
use pyo3::prelude::*;

use crate::errors::{choice_error, core_error};

/// Seconds of each of `repeats` runs of the paper's 10 s study as `benches/benches/study.rs` runs
/// it: a fresh `Controller::new(Config::paper(1))`, the paper's pendulum and reference from
/// (0.5, -1), every sample through `black_box`; `mode` "sampled" (dt 1e-3, one RK4 plant step a
/// sample) or "continuous" (`dt`). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (mode, dt, repeats))]
pub fn _core_study_seconds(py: Python<'_>, mode: &str, dt: f64, repeats: usize) -> PyResult<Vec<f64>> {
    let mode = match mode {
        "sampled" => Mode::Sampled { plant_substeps: 1 },
        "continuous" => Mode::Continuous,
        other => return Err(choice_error("mode", "\"sampled\", \"continuous\"", other)),
    };
    let sim = SimConfig::over(10.0, dt, mode, AccelerationSource::Measured).map_err(core_error)?;
    py.detach(|| {
        (0..repeats.min(100_000))
            .map(|_| {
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
            })
            .collect()
    })
}
