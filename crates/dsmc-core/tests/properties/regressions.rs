//! The defects this suite found, each as the case that showed it (every one failed before its fix).

use dsmc_core::metrics::{MetricsOptions, metrics};
use dsmc_core::nalgebra::SMatrix;
use dsmc_core::{
    AccelerationSource, Clock, Config, Controller, FilteredDifference, Fit, InvertedPendulum, Mode,
    MultiConfig, MultiController, SimConfig, Sine, SineOscillator, TerminalFunction, TwoLinkArm, multi,
    simulate,
};

/// min_input_gain had no upper bound: with |b| >= 1e300 and u0 = 1e9, b u0 overflows at every
/// step, a configuration that can never step. Now it lies in (0, 1e9].
#[test]
fn min_input_gain_is_bounded() {
    let config = Config { u0: 1e9, min_input_gain: 1e300, ..Config::paper(1.0) };
    assert!(Controller::new(config).is_err());
    let f32_config = Config { u0: 1e9, min_input_gain: 1e30f32, ..Config::paper(1.0) };
    assert!(Controller::new(f32_config).is_err());
    assert!(Controller::new(Config { min_input_gain: 1e9, ..Config::<f64>::paper(1.0) }).is_ok());
}

/// A restored clock with a carry larger than tau ran backwards: tau = 1, carry = 1e3 gave tau < 0
/// after one step. And a restored clock past T stayed past it.
#[test]
fn restored_clocks_stay_in_zero_to_t() {
    assert!(Clock::<f64>::from_parts(1.0, 1e3).is_err());
    assert!(Clock::<f64>::from_parts(1.0, -1.5).is_err());
    assert!(Clock::<f64>::from_parts(1.0, 1e-17).is_ok());
    let config = Config::paper(1.0);
    let terminal = TerminalFunction::new(0.1, 0.0, 0.0, 1.0);
    let past = Fit { terminal, clock: Clock::from_parts(2.0, 0.0).unwrap() };
    assert!(Controller::from_parts(config, Controller::new(config).unwrap().state(), Some(past)).is_err());
    let at = Fit { terminal, clock: Clock::from_parts(1.0, 0.0).unwrap() };
    assert!(Controller::from_parts(config, Controller::new(config).unwrap().state(), Some(at)).is_ok());
}

/// t0 = 1e17 s with dt = 1 ms: every sample had the same t (the plant and reference evaluated at
/// one time). Now the run is refused before it starts, in both simulators.
#[test]
fn simulations_refuse_times_that_cannot_resolve_dt() {
    let mut sim =
        SimConfig::over(0.1, 1e-3, Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured)
            .unwrap();
    sim.t0 = 1e17;
    let mut c = Controller::new(Config::paper(1.0)).unwrap();
    let mut times = Vec::new();
    let run =
        simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |s| times.push(s.t));
    assert!(run.is_err() && times.is_empty(), "{run:?}, {} samples", times.len());
    let mut m = MultiController::new(MultiConfig::shared(Config::paper(1.0))).unwrap();
    let x0 = SMatrix::<f64, 2, 2>::zeros();
    let run =
        multi::simulate(&mut m, &TwoLinkArm::standard(), &[Sine::paper(), Sine::paper()], x0, &sim, |_| {});
    assert!(run.is_err());
    // f32 at 1 ms resolves 520 s; a 10 s run from t0 = 100 s is fine.
    let mut sim32 =
        SimConfig::over(10.0f32, 1e-3, Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured)
            .unwrap();
    sim32.t0 = 100.0;
    let mut c32 = Controller::new(Config::<f32>::paper(1.0)).unwrap();
    assert!(
        simulate(&mut c32, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim32, |_| {}).is_ok()
    );
}

/// SineOscillator::advance(1e300) never returned: it subtracted 2 pi until the phase fell below
/// 2 pi, and 1e300 - 2 pi rounds to 1e300. Run in a thread with a deadline so that a hang fails.
#[test]
fn huge_oscillator_steps_end() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut phases = Vec::new();
        for dt in [1e300, 1e12, -1e15, 3.0e38, f64::INFINITY] {
            let mut o = SineOscillator::new(Sine::paper());
            o.advance(dt);
            phases.push(o.phase());
        }
        let mut o32 = SineOscillator::<f32>::new(Sine::paper());
        o32.advance(1e30);
        phases.push(f64::from(o32.phase()));
        tx.send(phases).unwrap();
    });
    let phases = rx.recv_timeout(std::time::Duration::from_secs(20)).expect("advance returned");
    let two_pi = std::f64::consts::TAU;
    assert!(phases[..4].iter().chain(&phases[5..]).all(|p| (0.0..two_pi + 1e-6).contains(p)), "{phases:?}");
    assert!(phases[4].is_nan(), "a non-finite step gives a NaN phase");
    // A step of a few turns keeps the compensated path's accuracy: 3 turns and a bit.
    let mut o = SineOscillator::new(Sine::paper());
    o.advance(3.0 * two_pi + 0.25);
    assert!((o.phase() - 0.25).abs() < 1e-12, "{}", o.phase());
}

/// The long run (62,500 cases) found the oscillator's phase outside [0, 2 pi): the reduction
/// compared only its high part, so after a wrap the phase hi + lo ended 9e-5 past 2 pi. The
/// shrunk case, with omega = 15.6 rad/s.
#[test]
fn oscillator_phases_stay_in_one_turn() {
    let sine = Sine { amplitude: 0.0, omega: 15.617726630299577, phase: 6.606443799811281, offset: 0.0 };
    let steps = [
        0.0002677534796053908,
        0.00013646244092270322,
        0.08717018226484556,
        0.0073150228123806775,
        0.001,
        0.004040984823922621,
        0.05454706406841548,
        0.06412087974876776,
        0.001,
        0.0011010700173034902,
        0.001,
        4.396993301629827e-5,
        1.8998086880315347e-5,
        0.0021957089541667137,
        4.654939950072844e-5,
        4.9936007597804395e-5,
        0.0002582366198801334,
        8.523316801633618,
        0.009495769223951548,
        0.04079031957177276,
        0.04865157452196211,
        3.6889128824230884e-5,
        0.071630306868581,
        0.013997913225373543,
        6.630694257277996e-5,
        0.003929600726327269,
        5.089736840117259,
        -7.60967935787443,
    ];
    let mut o = SineOscillator::new(sine);
    let mut exact = sine.phase;
    for dt in steps {
        o.advance(dt);
        exact += sine.omega * dt;
        let p = o.phase();
        assert!((0.0..std::f64::consts::TAU).contains(&p), "phase {p} after {dt}");
        // The same angle as the plain sum, to the plain sum's own rounding.
        let reduced = exact.rem_euclid(std::f64::consts::TAU);
        let gap = (p - reduced).abs().min(std::f64::consts::TAU - (p - reduced).abs());
        assert!(gap < 1e-12, "phase {p} vs {reduced}");
    }
}

/// The Butterworth design multiplied pi by the cutoff first: cutoff 1.7e308 Hz with dt = 1e-309 s
/// (cutoff dt = 0.17, admissible) overflowed to a NaN filter that refused every sample.
#[test]
fn filters_at_the_end_of_the_range_work() {
    let mut f = FilteredDifference::<f64>::new(1.7e308, 1e-309).unwrap();
    assert!(f.update(0.5, 1e-309).is_ok() && f.update(0.5, 1e-309).is_ok());
    let t = [0.0, 1e-309, 2e-309, 3e-309];
    let m = metrics(
        &t,
        &[0.0; 4],
        &[1.0, 0.0, 1.0, 0.0],
        MetricsOptions { cutoff_hz: 1.7e308, ..MetricsOptions::new(0.0) },
    );
    assert!(m.is_ok(), "{m:?}");
}
