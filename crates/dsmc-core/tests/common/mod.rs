//! Helpers shared by the integration tests.
#![allow(dead_code)]

use dsmc_core::{
    AccelerationSource, Config, Controller, InvertedPendulum, Mode, Real, Sample, SimConfig, Sine, simulate,
};

/// The paper's closed loop (Section 4) from x(0) = [0.5, -1], recording every sample.
pub fn paper_run<R: Real>(
    config: Config<R>,
    t_final: f64,
    dt: f64,
    mode: Mode,
    source: AccelerationSource,
) -> Vec<Sample<R>> {
    run(config, &InvertedPendulum::paper(), t_final, dt, mode, source)
}

/// A closed loop on `plant` tracking the paper's reference.
pub fn run<R: Real>(
    config: Config<R>,
    plant: &InvertedPendulum<R>,
    t_final: f64,
    dt: f64,
    mode: Mode,
    source: AccelerationSource,
) -> Vec<Sample<R>> {
    let mut controller = Controller::new(config).expect("valid config");
    let sim =
        SimConfig::over(nalgebra::convert(t_final), nalgebra::convert(dt), mode, source).expect("valid sim");
    let mut samples = Vec::with_capacity(sim.steps + 1);
    let x0 = [nalgebra::convert(0.5), nalgebra::convert(-1.0)];
    simulate(&mut controller, plant, &Sine::paper(), x0, &sim, |s| samples.push(*s))
        .expect("simulation runs");
    samples
}

pub const SAMPLED: Mode = Mode::Sampled { plant_substeps: 1 };

/// f64 of any Real.
pub fn f<R: Real>(x: R) -> f64 {
    nalgebra::try_convert(x).expect("finite")
}
