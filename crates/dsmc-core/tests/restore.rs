//! Saved and restored state (across a reboot or a process boundary): a controller or estimator
//! rebuilt from its parts steps on bit for bit like the one saved, and a tampered state is an error.

mod common;

use common::synthetic;
use dsmc_core::baselines::{Pid, PidGains, Smc, SmcGains, SuperTwisting, SuperTwistingGains};
use dsmc_core::{
    Adaptation, Clock, Config, Controller, Differentiator, Error, Estimator, FilteredDifference, Fit,
    Measurement, MultiConfig, MultiController, MultiMeasurement, MultiModel, Observer, ReferenceValues,
    State, TerminalFunction,
};
use dsmc_core::{ControlLaw, Switching};
use nalgebra::{SMatrix, SVector};

const DT: f64 = 1e-3;

/// A measured state that is no closed loop's but visits every part of the law: x1 = 0.5 cos(3 t).
fn measured(k: usize) -> Measurement<f64> {
    let t = k as f64 * DT;
    Measurement { x1: 0.5 * (3.0 * t).cos(), x2: -1.5 * (3.0 * t).sin(), acceleration: None }
}

fn reference(k: usize) -> ReferenceValues<f64> {
    let t = k as f64 * DT;
    ReferenceValues { r: 0.1 * t.sin(), r1: 0.1 * t.cos(), r2: -0.1 * t.sin(), r3: -0.1 * t.cos() }
}

/// `steps` steps from sample `from`, every output's u as bits.
fn run(c: &mut Controller<f64>, from: usize, steps: usize) -> Vec<u64> {
    (from..from + steps)
        .map(|k| {
            let m = measured(k);
            let model = synthetic(k as f64 * DT, m.x1, m.x2);
            c.step(&m, &reference(k), &model, DT).map(|o| o.u.to_bits()).unwrap()
        })
        .collect()
}

#[test]
fn a_controller_restored_mid_run_steps_on_bit_for_bit() {
    // 500 steps: inside the terminal time (1 s), so that the fit's clock is saved mid-way.
    for config in [Config::recommended(1.0), Config::paper(0.3)] {
        let mut original = Controller::new(config).unwrap();
        run(&mut original, 0, 500);
        let fit = original.fit().unwrap();
        let mut restored = Controller::from_parts(*original.config(), original.state(), Some(fit)).unwrap();
        assert_eq!(restored, original);
        assert_eq!(run(&mut restored, 500, 1000), run(&mut original, 500, 1000));
    }
}

#[test]
fn a_fit_rebuilt_from_its_coefficients_and_clock_is_the_same() {
    let mut c = Controller::new(Config::recommended(1.0)).unwrap();
    run(&mut c, 0, 321);
    let fit = c.fit().unwrap();
    let (tau, carry) = fit.clock.parts();
    let terminal = TerminalFunction::from_coefficients(fit.terminal.coefficients(), 1.0).unwrap();
    let rebuilt = Fit { terminal, clock: Clock::from_parts(tau, carry).unwrap() };
    assert_eq!(rebuilt, fit);
}

#[test]
fn a_tampered_controller_state_is_an_error() {
    let config = Config { output_limit: Some(5.0), ..Config::recommended(1.0) };
    let mut c = Controller::new(config).unwrap();
    run(&mut c, 0, 100);
    let (state, fit) = (c.state(), c.fit().unwrap());
    let restore = |state: State<f64>, fit: Fit<f64>| Controller::from_parts(config, state, Some(fit));
    assert!(restore(state, fit).is_ok());
    assert_eq!(restore(State { u: 5.5, ..state }, fit), Err(Error::InitialOutputOutsideLimit));
    assert!(restore(State { integral_s: f64::NAN, ..state }, fit).is_err());
    assert!(restore(State { chi_hat: -1.0, ..state }, fit).is_err());
    // Above the drift guard's bound (2 Lambda = 19.7 for this configuration).
    assert!(restore(State { chi_hat: 25.0, ..state }, fit).is_err());
    let other_t = Fit { terminal: TerminalFunction::new(0.1, 0.0, 0.0, 2.0), ..fit };
    assert!(restore(state, other_t).is_err());
    let past_t = Fit { clock: Clock::from_parts(1.5, 0.0).unwrap(), ..fit };
    assert!(restore(state, past_t).is_err());
    let fixed = Config { adaptation: Adaptation::Fixed { chi: 3.0 }, ..config };
    assert!(Controller::from_parts(fixed, State { chi_hat: 3.0, ..state }, None).is_ok());
    assert!(Controller::from_parts(fixed, State { chi_hat: 2.0, ..state }, None).is_err());
    let invalid = Config { terminal_time: -1.0, ..config };
    assert!(Controller::from_parts(invalid, state, None).is_err());
}

/// Two coupled channels with a constant B (off-diagonal 0.3): enough to run the N-channel law.
fn multi_model(k: usize) -> MultiModel<f64, 2> {
    let zero = SMatrix::<f64, 2, 2>::zeros();
    MultiModel {
        f: SVector::from([0.2 * (k as f64 * DT).sin(), -0.1]),
        b: SMatrix::<f64, 2, 2>::new(1.5, 0.3, 0.3, 2.0),
        df_dx1: zero,
        df_dx2: zero,
        df_dt: SVector::zeros(),
        db_dx1: [zero; 2],
        db_dx2: [zero; 2],
        db_dt: zero,
    }
}

fn run_multi(c: &mut MultiController<f64, 2>, from: usize, steps: usize) -> Vec<[u64; 2]> {
    (from..from + steps)
        .map(|k| {
            let m = measured(k);
            let mm = MultiMeasurement {
                x1: SVector::from([m.x1, -m.x1]),
                x2: SVector::from([m.x2, -m.x2]),
                acceleration: None,
            };
            let out = c.step(&mm, &[reference(k); 2], &multi_model(k), DT).unwrap();
            [out[0].u.to_bits(), out[1].u.to_bits()]
        })
        .collect()
}

#[test]
fn a_multi_controller_restored_mid_run_steps_on_bit_for_bit() {
    let config = MultiConfig { channels: [Config::recommended(1.0), Config::paper(0.5)] };
    let mut original = MultiController::new(config).unwrap();
    run_multi(&mut original, 0, 400);
    let mut restored = MultiController::from_parts(config, original.states(), original.fit()).unwrap();
    assert_eq!(restored, original);
    assert_eq!(run_multi(&mut restored, 400, 1000), run_multi(&mut original, 400, 1000));
}

#[test]
fn a_tampered_multi_controller_state_is_an_error() {
    let config = MultiConfig { channels: [Config::recommended(1.0), Config::paper(0.5)] };
    let mut c = MultiController::new(config).unwrap();
    run_multi(&mut c, 0, 300);
    let (states, fit) = (c.states(), c.fit().unwrap());
    assert!(MultiController::from_parts(config, states, Some(fit)).is_ok());
    let mut bad = states;
    bad[1].u = f64::INFINITY;
    assert!(MultiController::from_parts(config, bad, Some(fit)).is_err());
    // The channels' terminal functions swapped: each has the other's T.
    let swapped = dsmc_core::multi::MultiFit { terminal: [fit.terminal[1], fit.terminal[0]], ..fit };
    assert!(MultiController::from_parts(config, states, Some(swapped)).is_err());
    // The clock stops at the largest T (1 s) and may not be past it.
    let late = dsmc_core::multi::MultiFit { clock: Clock::from_parts(0.9, 0.0).unwrap(), ..fit };
    assert!(MultiController::from_parts(config, states, Some(late)).is_ok());
    let past = dsmc_core::multi::MultiFit { clock: Clock::from_parts(1.1, 0.0).unwrap(), ..fit };
    assert!(MultiController::from_parts(config, states, Some(past)).is_err());
}

fn estimators() -> [Estimator<f64>; 4] {
    [
        Estimator::Differentiator(Differentiator::new(2, 50.0).unwrap()),
        Estimator::Differentiator(Differentiator::filtering(2, 2, 50.0).unwrap()),
        Estimator::Observer(Observer::new(3, 10.0).unwrap()),
        Estimator::FilteredDifference(FilteredDifference::new(40.0, DT).unwrap()),
    ]
}

fn feed(e: &mut Estimator<f64>, from: usize, samples: usize) -> Vec<(u64, u64)> {
    (from..from + samples)
        .map(|k| {
            let m = measured(k);
            let model = synthetic(k as f64 * DT, m.x1, m.x2);
            e.update(m.x1, DT, &model, 0.3).unwrap();
            let seen = e.measurement(m.x1, &model, 0.3);
            (seen.x2.to_bits(), seen.acceleration.unwrap_or(0.0).to_bits())
        })
        .collect()
}

#[test]
fn an_estimator_restored_from_its_memory_estimates_on_bit_for_bit() {
    for fresh in estimators() {
        assert_eq!(fresh.memory(), None);
        let mut original = fresh;
        feed(&mut original, 0, 300);
        let mut restored = fresh.with_memory(original.memory()).unwrap();
        assert_eq!(restored, original);
        assert_eq!(feed(&mut restored, 300, 500), feed(&mut original, 300, 500));
        assert_eq!(original.with_memory(None).unwrap(), fresh);
    }
}

#[test]
fn a_tampered_estimator_memory_is_an_error() {
    for fresh in estimators() {
        let mut e = fresh;
        feed(&mut e, 0, 50);
        let mut memory = e.memory().unwrap();
        memory[0] = f64::NAN;
        assert!(fresh.with_memory(Some(memory)).is_err());
        // The last entry is past every estimator here (orders 3, 4, 3 and the filtered difference's 7).
        let mut memory = e.memory().unwrap();
        memory[7] = 1.0;
        assert!(fresh.with_memory(Some(memory)).is_err());
    }
}

/// `steps` steps of a baseline from sample `from`, every u as bits.
fn run_law<L: ControlLaw<f64>>(law: &mut L, from: usize, steps: usize) -> Vec<u64> {
    (from..from + steps)
        .map(|k| {
            let m = measured(k);
            let model = synthetic(k as f64 * DT, m.x1, m.x2);
            law.step(&m, &reference(k), &model, DT).map(|o| o.u.to_bits()).unwrap()
        })
        .collect()
}

#[test]
fn a_baseline_restored_from_its_parts_steps_on_bit_for_bit() {
    let limit = Some(3.0);
    let mut pid = Pid::new(PidGains::paper_like(), limit).unwrap();
    let mut st = SuperTwisting::new(SuperTwistingGains::paper_like(), limit).unwrap();
    let mut smc = Smc::new(SmcGains::paper_like(Switching::Saturation { phi: 0.05 }), limit).unwrap();
    let fresh = (pid, st, smc);
    run_law(&mut pid, 0, 300);
    run_law(&mut st, 0, 300);
    run_law(&mut smc, 0, 300);
    let (v, held) = pid.parts();
    let mut restored = fresh.0.with_parts(v, held).unwrap();
    assert_eq!(run_law(&mut restored, 300, 500), run_law(&mut pid, 300, 500));
    let (v, held) = st.parts();
    let mut restored = fresh.1.with_parts(v, held).unwrap();
    assert_eq!(run_law(&mut restored, 300, 500), run_law(&mut st, 300, 500));
    let (v, held) = smc.parts();
    let mut restored = fresh.2.with_parts(v, held).unwrap();
    assert_eq!(run_law(&mut restored, 300, 500), run_law(&mut smc, 300, 500));
}

#[test]
fn a_tampered_baseline_state_is_an_error() {
    let pid = Pid::new(PidGains::paper_like(), Some(3.0)).unwrap();
    assert!(pid.with_parts(0.1, 2.9).is_ok());
    assert_eq!(pid.with_parts(0.1, 3.1), Err(Error::InitialOutputOutsideLimit));
    assert!(pid.with_parts(f64::NAN, 0.0).is_err());
    // Conventional SMC has no integrated state: only v = 0 is one of its states.
    let smc = Smc::new(SmcGains::paper_like(Switching::Sign), None).unwrap();
    assert!(smc.with_parts(0.0, 1.0).is_ok());
    assert!(smc.with_parts(0.5, 1.0).is_err());
}
