//! The C port of the paper's sampled study (`benches/c/study.c`, the reference row of
//! docs/benchmarks.md) computes dsmc-core's trajectory to the bit: compiled here as the benchmark
//! compiles it (gcc -O3, no FMA contraction), run, and compared sample by sample with
//! `dsmc_core::simulate` in sampled mode. If the two ever part, the port is no longer the same
//! computation and its instruction count is no longer a fair reference.

use std::path::Path;
use std::process::Command;

use dsmc_benches::{DT, TERMINAL_TIME, X0};
use dsmc_core::{AccelerationSource, Config, Controller, InvertedPendulum, Mode, SimConfig, Sine, simulate};

/// Compiles and runs the port; its samples as the bits of t x1 x2 u u_dot s sigma chi_hat.
fn c_port_samples() -> Vec<[u64; 8]> {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("c/study.c");
    let binary = Path::new(env!("CARGO_TARGET_TMPDIR")).join("c_port_study");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&cc)
        .args(["-O3", "-ffp-contract=off", "-std=c11", "-D_DEFAULT_SOURCE", "-Wall", "-Wextra", "-Werror"])
        .arg(&source)
        .arg("-o")
        .arg(&binary)
        .arg("-lm")
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc}: {e}"));
    assert!(built.success(), "{cc} failed on {}", source.display());
    let run = Command::new(&binary).arg("--print").output().expect("the C port runs");
    assert!(run.status.success(), "the C port failed: {}", String::from_utf8_lossy(&run.stderr));
    String::from_utf8(run.stdout)
        .expect("hex output")
        .lines()
        .map(|line| {
            let words: Vec<u64> =
                line.split(' ').map(|w| u64::from_str_radix(w, 16).expect("16 hex digits")).collect();
            words.try_into().expect("8 values a sample")
        })
        .collect()
}

/// dsmc-core's samples, as the same bits.
fn dsmc_samples() -> Vec<[u64; 8]> {
    let mut controller = Controller::new(Config::paper(TERMINAL_TIME)).unwrap();
    let sim =
        SimConfig::over(10.0, DT, Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured).unwrap();
    let mut out = Vec::new();
    simulate(&mut controller, &InvertedPendulum::paper(), &Sine::paper(), X0, &sim, |s| {
        let o = &s.output;
        out.push([s.t, s.x1, s.x2, o.u, o.u_dot, o.s, o.sigma, o.chi_hat].map(f64::to_bits));
    })
    .unwrap();
    out
}

#[test]
fn c_port_is_dsmcs_trajectory_to_the_bit() {
    let (c, rust) = (c_port_samples(), dsmc_samples());
    assert_eq!(c.len(), 10_001);
    assert_eq!(c.len(), rust.len());
    let names = ["t", "x1", "x2", "u", "u_dot", "s", "sigma", "chi_hat"];
    let mut worst = (0.0f64, 0, "");
    for (k, (a, b)) in c.iter().zip(&rust).enumerate() {
        for (i, name) in names.iter().enumerate() {
            let (x, y) = (f64::from_bits(a[i]), f64::from_bits(b[i]));
            let gap = (x - y).abs() / y.abs().max(1.0);
            if a[i] != b[i] && gap >= worst.0 {
                worst = (gap, k, name);
            }
        }
    }
    let differing = c.iter().zip(&rust).filter(|(a, b)| a != b).count();
    assert_eq!(
        differing, 0,
        "{differing} samples differ; the largest gap {:.3e} (relative to max(|dsmc|, 1)) in {} at sample {}",
        worst.0, worst.2, worst.1
    );
}
