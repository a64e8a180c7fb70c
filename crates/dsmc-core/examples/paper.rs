//! Reproduces the paper's Section 4 study and prints CSV `t,x1,x2,u,s,sigma,chi_hat`.
//!
//! cargo run --release -p dsmc-core --example paper -- --terminal-time 1 --t-final 10 --dt 1e-3
//!   [--mode continuous|sampled] [--acceleration measured|nominal] [--plant-substeps N]

use std::io::{BufWriter, Write};
use std::process::ExitCode;

use dsmc_core::{AccelerationSource, Config, Controller, InvertedPendulum, Mode, SimConfig, Sine, simulate};

struct Args {
    terminal_time: f64,
    t_final: f64,
    dt: f64,
    mode: String,
    acceleration: String,
    plant_substeps: u32,
}

fn parse() -> Result<Args, String> {
    let mut args = Args {
        terminal_time: 1.0,
        t_final: 10.0,
        dt: 1e-3,
        mode: "continuous".into(),
        acceleration: "measured".into(),
        plant_substeps: 1,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let number = || value.parse::<f64>().map_err(|e| format!("{flag} {value}: {e}"));
        match flag.as_str() {
            "--terminal-time" => args.terminal_time = number()?,
            "--t-final" => args.t_final = number()?,
            "--dt" => args.dt = number()?,
            "--mode" => args.mode = value,
            "--acceleration" => args.acceleration = value,
            "--plant-substeps" => args.plant_substeps = value.parse().map_err(|e| format!("{flag}: {e}"))?,
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    Ok(args)
}

fn run() -> Result<(), String> {
    let args = parse()?;
    let mode = match args.mode.as_str() {
        "continuous" => Mode::Continuous,
        "sampled" => Mode::Sampled { plant_substeps: args.plant_substeps },
        other => return Err(format!("--mode {other}: expected continuous or sampled")),
    };
    let acceleration = match args.acceleration.as_str() {
        "measured" => AccelerationSource::Measured,
        "nominal" => AccelerationSource::Nominal,
        other => {
            return Err(format!("--acceleration {other}: expected measured or nominal"));
        }
    };
    let mut controller = Controller::new(Config::paper(args.terminal_time)).map_err(|e| e.to_string())?;
    let sim = SimConfig::over(args.t_final, args.dt, mode, acceleration).map_err(|e| e.to_string())?;
    let mut out = BufWriter::new(std::io::stdout().lock());
    let mut io = Ok(());
    writeln!(out, "t,x1,x2,u,s,sigma,chi_hat").map_err(|e| e.to_string())?;
    simulate(&mut controller, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |p| {
        if io.is_ok() {
            let o = &p.output;
            io = writeln!(out, "{},{},{},{},{},{},{}", p.t, p.x1, p.x2, o.u, o.s, o.sigma, o.chi_hat);
        }
    })
    .map_err(|e| e.to_string())?;
    io.and_then(|()| out.flush()).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("paper: {message}");
            ExitCode::FAILURE
        }
    }
}
