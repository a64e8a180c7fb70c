//! The paper's whole study (Section 4), 10 s of the closed loop: sampled at 1 kHz with an RK4 plant
//! (what `dsmc.simulate` runs by default), and continuous (controller and plant by RK4) at dt = 1e-4.
//! A fresh controller each run; every sample goes through `black_box`, as a recorder would take it.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use dsmc_benches::{DT, TERMINAL_TIME, X0};
use dsmc_core::{AccelerationSource, Config, Controller, InvertedPendulum, Mode, SimConfig, Sine, simulate};

fn run(sim: &SimConfig<f64>) -> [f64; 2] {
    let mut controller = Controller::new(Config::paper(black_box(TERMINAL_TIME))).unwrap();
    simulate(
        &mut controller,
        &InvertedPendulum::paper(),
        &Sine::paper(),
        black_box(X0),
        black_box(sim),
        |s| {
            black_box(s);
        },
    )
    .unwrap()
}

fn study(c: &mut Criterion) {
    let sampled =
        SimConfig::over(10.0, DT, Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured).unwrap();
    let continuous = SimConfig::over(10.0, 1e-4, Mode::Continuous, AccelerationSource::Measured).unwrap();
    let mut group = c.benchmark_group("study");
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    group.bench_function("sampled_1kHz_10s", |b| b.iter(|| run(&sampled)));
    group.bench_function("continuous_dt1e-4_10s", |b| b.iter(|| run(&continuous)));
    group.finish();
}

criterion_group!(benches, study);
criterion_main!(benches);
