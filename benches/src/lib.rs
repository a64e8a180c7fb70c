//! Fixtures for the criterion benches of dsmc-core: the paper's closed loop (Section 4) run once at
//! 1 kHz, every sample kept with the controller as it was before its step, so a bench can replay real
//! states instead of a constant input the optimiser could fold.
//!
//! `cargo bench -p dsmc-benches` runs the benches; `cargo test -p dsmc-benches --benches` runs each
//! once (what CI does so they cannot rot).

use dsmc_core::{
    Config, Controller, InvertedPendulum, Measurement, Model, Plant, Real, Reference, ReferenceValues, Sine,
    sim::rk4,
};

/// The paper's sampling period, s.
pub const DT: f64 = 1e-3;
/// The terminal time T, s: l(t) is active before, zero after.
pub const TERMINAL_TIME: f64 = 1.0;
/// The paper's initial state x(0) = [0.5, -1].
pub const X0: [f64; 2] = [0.5, -1.0];

/// One control sample of the loop: what [`Controller::step`] was called with, and the controller
/// it was called on.
#[derive(Clone, Copy, Debug)]
pub struct Recorded<R> {
    /// The controller before this sample's step.
    pub controller: Controller<R>,
    /// The time of this sample, s.
    pub t: R,
    /// The measurement at this sample (measured acceleration, as on an accelerometer).
    pub measurement: Measurement<R>,
    /// The reference x1d and its derivatives at t.
    pub reference: ReferenceValues<R>,
    /// The pendulum's nominal model at (x, t).
    pub model: Model<R>,
    /// The plant state (x1, x2) at t.
    pub x: [R; 2],
    /// The control held over the sample before this one (what the plant saw up to t).
    pub u: R,
}

/// `x` as an `R`.
pub fn real<R: Real>(x: f64) -> R {
    nalgebra::convert(x)
}

/// The paper's loop as a firmware would run it, `steps` samples at 1 kHz: reference, measurement and
/// model at t, one [`Controller::step`], then one RK4 step of the plant with u held. This is the
/// computation of `dsmc_core::simulate` in sampled mode with one plant substep (a test checks it).
pub fn record<R: Real>(steps: usize) -> Vec<Recorded<R>> {
    let plant = InvertedPendulum::<R>::paper();
    let reference = Sine::<R>::paper();
    let dt = real::<R>(DT);
    let mut controller =
        Controller::new(Config::paper(real(TERMINAL_TIME))).expect("the paper's config is valid");
    let mut x = X0.map(real::<R>);
    let mut out = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = real::<R>(k as f64) * dt;
        let u = controller.state().u;
        let measurement =
            Measurement { x1: x[0], x2: x[1], acceleration: Some(plant.acceleration(t, x[0], x[1], u)) };
        let sample = Recorded {
            t,
            controller,
            measurement,
            reference: reference.at(t),
            model: plant.model(t, x[0], x[1]),
            x,
            u,
        };
        out.push(sample);
        let held = controller
            .step(&sample.measurement, &sample.reference, &sample.model, dt)
            .expect("the paper's loop runs")
            .u;
        x = rk4(t, &x, dt, |t, x| Ok::<_, dsmc_core::Error>([x[1], plant.acceleration(t, x[0], x[1], held)]))
            .expect("finite plant");
    }
    out
}

/// `n` consecutive samples of a recording from `from` seconds on, as a control loop meets them
/// (consecutive samples keep sigma's sign and the boundary-layer branch as predictable as a real
/// loop does; samples spread over seconds would make them a coin toss).
pub fn window<R: Copy>(run: &[Recorded<R>], from: f64, n: usize) -> Vec<Recorded<R>> {
    let first = (from / DT).round() as usize;
    assert!(n > 0 && first + n <= run.len(), "window past the recording");
    run[first..first + n].to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;
    use dsmc_core::{AccelerationSource, Mode, SimConfig, simulate};

    #[test]
    fn recording_is_the_simulators_sampled_loop() {
        let run = record::<f64>(2000);
        let mut controller = Controller::new(Config::paper(TERMINAL_TIME)).unwrap();
        let sim = SimConfig {
            t0: 0.0,
            dt: DT,
            steps: run.len() - 1,
            mode: Mode::Sampled { plant_substeps: 1 },
            acceleration: AccelerationSource::Measured,
            divergence_bound: 1e6,
            actuator: dsmc_core::Actuator::ideal(),
        };
        let mut k = 0;
        simulate(&mut controller, &InvertedPendulum::paper(), &Sine::paper(), X0, &sim, |s| {
            assert_eq!([s.x1, s.x2], run[k].x, "plant state at step {k}");
            assert_eq!(s.reference, run[k].reference);
            k += 1;
        })
        .unwrap();
        assert_eq!(k, run.len());
    }

    #[test]
    fn windows_lie_on_either_side_of_t() {
        let run = record::<f32>(2000);
        let before = window(&run, 0.1, 256);
        let after = window(&run, 1.5, 256);
        assert_eq!((before.len(), after.len()), (256, 256));
        assert!(before.iter().all(|s| s.t < 1.0));
        assert!(after.iter().all(|s| s.t > 1.0));
    }
}
