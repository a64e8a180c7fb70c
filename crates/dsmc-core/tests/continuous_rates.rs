//! `Controller::continuous_rates`, the law an external ODE solver integrates: this test's own RK4
//! of the joint state along it reproduces continuous `simulate`, and bad input is an error that
//! leaves the controller as it was.

use dsmc_core::sim::rk4;
use dsmc_core::{
    AccelerationSource, Config, ControlLaw, Controller, Error, InvertedPendulum, Measurement, Mode, Plant,
    Reference, SimConfig, Sine, State, simulate,
};

const X0: [f64; 2] = [0.5, -1.0];

/// A paper controller fitted at (0, X0) with the measured acceleration, as continuous simulate fits it.
fn fitted(plant: &InvertedPendulum<f64>, reference: &Sine<f64>) -> Controller<f64> {
    let mut c = Controller::new(Config::paper(1.0)).unwrap();
    let a0 = plant.acceleration(0.0, X0[0], X0[1], 0.0);
    let m = Measurement { x1: X0[0], x2: X0[1], acceleration: Some(a0) };
    c.begin(&m, &reference.at(0.0), &plant.model(0.0, X0[0], X0[1])).unwrap();
    c
}

#[test]
fn an_rk4_along_continuous_rates_reproduces_continuous_simulate() {
    let (plant, reference) = (InvertedPendulum::paper(), Sine::paper());
    let c = fitted(&plant, &reference);
    // Within [0, T): the terminal function has no jump to split a step at.
    let (dt, steps) = (1e-3, 800);
    let rhs = |t: f64, z: &[f64; 5]| -> Result<[f64; 5], Error> {
        let states = State { u: z[2], integral_s: z[3], chi_hat: z[4] };
        let a = plant.acceleration(t, z[0], z[1], z[2]);
        let m = Measurement { x1: z[0], x2: z[1], acceleration: Some(a) };
        let (_, r) = c.continuous_rates(&states, t, &m, &reference.at(t), &plant.model(t, z[0], z[1]))?;
        Ok([z[1], a, r[0], r[1], r[2]])
    };
    let mut z = [X0[0], X0[1], 0.0, 0.0, 0.0];
    for k in 0..steps {
        z = rk4(k as f64 * dt, &z, dt, rhs).unwrap();
    }
    let config = SimConfig {
        steps,
        ..SimConfig::over(1.0, dt, Mode::Continuous, AccelerationSource::Measured).unwrap()
    };
    let mut last = None;
    let mut fresh = Controller::new(Config::paper(1.0)).unwrap();
    simulate(&mut fresh, &plant, &reference, X0, &config, |s| last = Some(*s)).unwrap();
    let s = last.unwrap();
    let st = fresh.state();
    let theirs = [s.x1, s.x2, st.u, st.integral_s, st.chi_hat];
    for (mine, theirs) in z.iter().zip(theirs) {
        assert!((mine - theirs).abs() <= 1e-12 * theirs.abs().max(1.0), "{z:?} vs {theirs:?}");
    }
}

#[test]
fn the_states_are_projected_and_the_output_limit_holds_them() {
    let (plant, reference) = (InvertedPendulum::paper(), Sine::paper());
    let m = Measurement { x1: X0[0], x2: X0[1], acceleration: None };
    // Far off the reference at t = 0.3: the law pushes hard.
    let off = Measurement { x1: 1.5, x2: 1.0, acceleration: None };
    let (r, model) = (reference.at(0.3), plant.model(0.3, off.x1, off.x2));
    let started = |limit: Option<f64>| {
        let mut config = Config::paper(1.0);
        config.output_limit = limit;
        let mut c = Controller::new(config).unwrap();
        c.begin(&m, &reference.at(0.0), &plant.model(0.0, X0[0], X0[1])).unwrap();
        c
    };
    let state = |u| State { u, integral_s: 0.1, chi_hat: 1.0 };
    let (free, limited) = (started(None), started(Some(2.0)));
    let mut held = 0;
    for u in [2.0, -2.0] {
        // At the limit, the state is held when the law pushes outwards and free otherwise.
        let (_, free_rates) = free.continuous_rates(&state(u), 0.3, &off, &r, &model).unwrap();
        let (out, rates) = limited.continuous_rates(&state(u), 0.3, &off, &r, &model).unwrap();
        let outward = u * free_rates[0] > 0.0;
        assert_eq!(out.saturated, outward, "{out:?}");
        assert_eq!(rates, if outward { [0.0; 3] } else { free_rates });
        held += usize::from(outward);
        // Past the limit, the state is projected back to it first.
        assert_eq!(limited.continuous_rates(&state(3.0 * u), 0.3, &off, &r, &model).unwrap(), (out, rates));
    }
    assert!(held >= 1, "neither limit was pushed against: the test shows nothing");
}

#[test]
fn bad_input_is_an_error() {
    let (plant, reference) = (InvertedPendulum::paper(), Sine::paper());
    let m = Measurement { x1: X0[0], x2: X0[1], acceleration: None };
    let (r, model) = (reference.at(0.0), plant.model(0.0, X0[0], X0[1]));
    let unfitted = Controller::new(Config::paper(1.0)).unwrap();
    let ok = State { u: 0.0, integral_s: 0.0, chi_hat: 0.0 };
    assert_eq!(unfitted.continuous_rates(&ok, 0.0, &m, &r, &model), Err(Error::NotStarted));
    let c = fitted(&plant, &reference);
    assert_eq!(c.continuous_rates(&ok, -1e-3, &m, &r, &model), Err(Error::Negative("elapsed")));
    assert_eq!(c.continuous_rates(&ok, f64::NAN, &m, &r, &model), Err(Error::NonFinite("elapsed")));
    let nan_u = State { u: f64::NAN, ..ok };
    assert_eq!(c.continuous_rates(&nan_u, 0.0, &m, &r, &model), Err(Error::NonFinite("u")));
    let nan_x = Measurement { x1: f64::INFINITY, ..m };
    assert_eq!(c.continuous_rates(&ok, 0.0, &nan_x, &r, &model), Err(Error::NonFinite("x1")));
}
