//! Runs the paper's sampled study (10 s at 1 kHz, `dsmc_benches::paper_study`) RUNS times, for
//! instruction counts: `benches/count-instructions.sh` runs it under callgrind with RUNS and with
//! 0 and divides the difference by the samples.

fn main() {
    let runs: usize = match std::env::args().nth(1).map(|a| a.parse()) {
        None => 1,
        Some(Ok(n)) => n,
        Some(Err(e)) => {
            eprintln!("study-runs: RUNS must be a whole number ({e})");
            std::process::exit(2);
        }
    };
    let sim = dsmc_core::SimConfig::over(
        10.0,
        dsmc_benches::DT,
        dsmc_core::Mode::Sampled { plant_substeps: 1 },
        dsmc_core::AccelerationSource::Measured,
    )
    .expect("the study's configuration is valid");
    for _ in 0..runs {
        std::hint::black_box(dsmc_benches::paper_study(&sim));
    }
}
