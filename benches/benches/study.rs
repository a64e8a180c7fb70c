//! The paper's whole study (Section 4), 10 s of the closed loop: sampled at 1 kHz with an RK4 plant
//! (what `dsmc.simulate` runs by default), and continuous (controller and plant by RK4) at dt = 1e-4.
//! A fresh controller each run; every sample goes through `black_box`, as a recorder would take it.

use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use dsmc_benches::{DT, paper_study};
use dsmc_core::{AccelerationSource, Mode, SimConfig};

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
    group.bench_function("sampled_1kHz_10s", |b| b.iter(|| paper_study(&sampled)));
    group.bench_function("continuous_dt1e-4_10s", |b| b.iter(|| paper_study(&continuous)));
    group.finish();
}

criterion_group!(benches, study);
criterion_main!(benches);
