//! Every validation error, and that a failed step leaves the controller exactly as it was.

use dsmc_core::{
    AccelerationSource, Adaptation, Config, Controller, DriftGuard, Error, InvertedPendulum, Measurement,
    Mode, Model, Plant, Reference, ReferenceValues, SimConfig, Sine, Switching, simulate,
};

fn rejects(change: impl Fn(&mut Config<f64>), expected: Error) {
    let mut config = Config::paper(1.0);
    change(&mut config);
    assert_eq!(Controller::new(config).unwrap_err(), expected);
}

#[test]
fn construction_rejects_each_invalid_parameter() {
    rejects(|c| c.gains.g2 = 0.0, Error::NotPositive("g2"));
    rejects(|c| c.gains.g1 = -1.0, Error::NotPositive("g1"));
    rejects(|c| c.gains.kd = 0.0, Error::NotPositive("kd"));
    rejects(|c| c.gains.kp = -4.0, Error::NotPositive("kp"));
    rejects(|c| c.gains.ki = f64::NAN, Error::NonFinite("ki"));
    rejects(|c| c.gains.gamma = -3.0, Error::Negative("gamma"));
    rejects(|c| c.gains.kappa = f64::INFINITY, Error::NonFinite("kappa"));
    for eta in [0.0, 1.0, -0.5, 1.5] {
        rejects(|c| c.gains.eta = eta, Error::ExponentOutOfRange);
    }
    rejects(|c| c.gains.eta = f64::NAN, Error::NonFinite("eta"));
    rejects(|c| c.switching = Switching::Saturation { phi: 0.0 }, Error::NotPositive("phi"));
    rejects(|c| c.switching = Switching::Saturation { phi: -0.05 }, Error::NotPositive("phi"));
    rejects(
        |c| c.adaptation = Adaptation::Adaptive { psi: 0.0, chi_hat0: 0.0, guard: DriftGuard::none() },
        Error::NotPositive("psi"),
    );
    rejects(
        |c| c.adaptation = Adaptation::Adaptive { psi: 4.5, chi_hat0: -1.0, guard: DriftGuard::none() },
        Error::Negative("chi_hat0"),
    );
    rejects(|c| c.adaptation = Adaptation::Fixed { chi: -0.1 }, Error::Negative("chi"));
    let guarded = |guard| Adaptation::Adaptive { psi: 4.5, chi_hat0: 1.0, guard };
    let none = DriftGuard::none();
    rejects(|c| c.adaptation = guarded(DriftGuard { dead_zone: -0.1, ..none }), Error::Negative("dead_zone"));
    rejects(
        |c| c.adaptation = guarded(DriftGuard { leakage: f64::NAN, ..none }),
        Error::NonFinite("leakage"),
    );
    rejects(
        |c| c.adaptation = guarded(DriftGuard { max: Some(0.0), ..none }),
        Error::NotPositive("chi_hat_max"),
    );
    rejects(
        |c| c.adaptation = guarded(DriftGuard { max: Some(0.5), ..none }),
        Error::Negative("chi_hat_max - chi_hat0"),
    );
    rejects(|c| c.terminal_time = 0.0, Error::NotPositive("terminal_time"));
    rejects(|c| c.terminal_time = -1.0, Error::NotPositive("terminal_time"));
    rejects(|c| c.u0 = f64::NAN, Error::NonFinite("u0"));
    rejects(|c| c.output_limit = Some(0.0), Error::NotPositive("output_limit"));
    rejects(
        |c| {
            c.u0 = 2.0;
            c.output_limit = Some(1.0)
        },
        Error::InitialOutputOutsideLimit,
    );
    rejects(|c| c.min_input_gain = 0.0, Error::NotPositive("min_input_gain"));
    assert!(Controller::new(Config::paper(1.0)).is_ok());
}

/// A controller that has run a few samples of the paper's loop, and the inputs of its next sample.
fn running() -> (Controller<f64>, Measurement<f64>, dsmc_core::ReferenceValues<f64>, dsmc_core::Model<f64>) {
    let mut c = Controller::new(Config::paper(1.0)).unwrap();
    let plant = InvertedPendulum::paper();
    let (x1, x2) = (0.5, -1.0);
    for k in 0..5 {
        let t = f64::from(k) * 1e-3;
        let m = Measurement { x1, x2, acceleration: Some(plant.acceleration(t, x1, x2, c.state().u)) };
        c.step(&m, &Sine::paper().at(t), &plant.model(t, x1, x2), 1e-3).unwrap();
    }
    let t = 5e-3;
    let m = Measurement { x1, x2, acceleration: Some(0.1) };
    (c, m, Sine::paper().at(t), plant.model(t, x1, x2))
}

#[test]
fn a_failed_step_reports_why_and_changes_nothing() {
    type Case = (&'static str, fn(&mut Measurement<f64>, &mut dsmc_core::Model<f64>, &mut f64), Error);
    let cases: [Case; 6] = [
        ("NaN x1", |m, _, _| m.x1 = f64::NAN, Error::NonFinite("x1")),
        ("inf x2", |m, _, _| m.x2 = f64::INFINITY, Error::NonFinite("x2")),
        ("NaN acceleration", |m, _, _| m.acceleration = Some(f64::NAN), Error::NonFinite("acceleration")),
        ("zero dt", |_, _, dt| *dt = 0.0, Error::NotPositive("dt")),
        ("negative dt", |_, _, dt| *dt = -1e-3, Error::NotPositive("dt")),
        ("singular b", |_, model, _| model.b = 1e-12, Error::SingularInputGain),
    ];
    for (what, spoil, expected) in cases {
        let (mut c, mut m, r, mut model) = running();
        let mut dt = 1e-3;
        let before = c;
        spoil(&mut m, &mut model, &mut dt);
        assert_eq!(c.step(&m, &r, &model, dt).unwrap_err(), expected, "{what}");
        assert_eq!(c, before, "{what}: state changed");
        let (_, good_m, _, good_model) = running();
        assert!(c.step(&good_m, &r, &good_model, 1e-3).is_ok(), "{what}: controller still works");
    }
}

#[test]
fn a_failed_first_step_does_not_fix_the_terminal_function() {
    let mut c = Controller::new(Config::paper(1.0)).unwrap();
    let model = InvertedPendulum::paper().model(0.0, 0.5, -1.0);
    let bad = Measurement { x1: f64::NAN, x2: -1.0, acceleration: None };
    assert!(c.step(&bad, &Sine::paper().at(0.0), &model, 1e-3).is_err());
    assert!(c.fit().is_none());
}

#[test]
fn non_finite_reference_and_model_are_rejected() {
    let (mut c, m, mut r, mut model) = running();
    let before = c;
    r.r3 = f64::NAN;
    assert_eq!(c.step(&m, &r, &model, 1e-3).unwrap_err(), Error::NonFinite("reference"));
    let r = Sine::paper().at(5e-3);
    model.db_dx1 = f64::INFINITY;
    assert!(matches!(c.step(&m, &r, &model, 1e-3).unwrap_err(), Error::NonFinite(_)));
    assert_eq!(c, before);
}

#[test]
fn overflow_is_reported_not_stored() {
    let (mut c, m, r, model) = running();
    let before = c;
    let huge = Measurement { x2: f64::MAX, ..m };
    assert!(matches!(c.step(&huge, &r, &model, 1e-3).unwrap_err(), Error::Overflow(_)));
    assert_eq!(c, before);
}

#[test]
fn the_pendulum_at_right_angles_is_singular_in_simulation() {
    // Starting at x1 = pi/2 the input gain cos(x1) / D vanishes.
    let mut c = Controller::new(Config::paper(1.0)).unwrap();
    let sim = SimConfig::over(1.0, 1e-3, Mode::Continuous, AccelerationSource::Measured).unwrap();
    let err = simulate(
        &mut c,
        &InvertedPendulum::paper(),
        &Sine::paper(),
        [core::f64::consts::FRAC_PI_2, 0.0],
        &sim,
        |_| {},
    )
    .unwrap_err();
    assert_eq!((err.step, err.error), (0, Error::SingularInputGain));
}

#[test]
fn simulation_parameters_are_validated() {
    for (t_final, dt) in [(1.0, 0.0), (1.0, -1e-3), (0.0, 1e-3), (f64::NAN, 1e-3)] {
        assert!(
            SimConfig::over(t_final, dt, Mode::Continuous, AccelerationSource::Nominal).is_err(),
            "{t_final}, {dt}"
        );
    }
    let mut c = Controller::new(Config::paper(1.0)).unwrap();
    let sim =
        SimConfig::over(1.0, 1e-3, Mode::Sampled { plant_substeps: 0 }, AccelerationSource::Nominal).unwrap();
    let err =
        simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |_| {}).unwrap_err();
    assert_eq!(err.error, Error::NotPositive("plant_substeps"));
}

#[test]
fn errors_say_what_and_why() {
    assert_eq!(Error::NotPositive("kd").to_string(), "kd must be > 0");
    assert!(Error::SingularInputGain.to_string().contains("kd g2 b"));
    assert!(Error::ExponentOutOfRange.to_string().contains("(0, 1)"));
}

#[test]
fn output_limit_holds_u_and_stops_adaptation() {
    // 7 N clips the unlimited run's 7.13 N peak: feasible (tracking under it: the next test).
    let mut config = Config::<f64>::paper(1.0);
    config.output_limit = Some(7.0);
    let mut c = Controller::new(config).unwrap();
    let sim = SimConfig::over(10.0, 1e-3, Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured)
        .unwrap();
    let (mut max_u, mut saturated, mut chi_while_saturated) = (0.0f64, 0usize, true);
    let mut last_chi = 0.0;
    simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |p| {
        max_u = max_u.max(p.output.u.abs());
        if p.output.saturated {
            saturated += 1;
            chi_while_saturated &= p.output.chi_hat_dot == 0.0 && p.output.u_dot == 0.0;
        }
        last_chi = p.output.chi_hat;
    })
    .unwrap();
    assert!(max_u <= 7.0, "|u| {max_u} exceeds the limit");
    assert!(saturated > 0, "the limit was reached (unlimited |u| peaks at 7.13 N)");
    assert!(chi_while_saturated, "anti-windup: u' and chi^' held at 0 while saturated");
    assert!(last_chi > 0.0);
}

#[test]
fn a_feasible_output_limit_still_tracks() {
    // Unlimited, |u| peaks at 7.13 N; 7 N clips the peak briefly and the loop must still track.
    let mut config = Config::<f64>::paper(1.0);
    config.output_limit = Some(7.0);
    for mode in [Mode::Continuous, Mode::Sampled { plant_substeps: 1 }] {
        let mut c = Controller::new(config).unwrap();
        let sim = SimConfig::over(10.0, 1e-3, mode, AccelerationSource::Measured).unwrap();
        let (mut saturated, mut e_max) = (0usize, 0.0f64);
        simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |p| {
            saturated += usize::from(p.output.saturated);
            if p.t >= 9.0 {
                e_max = e_max.max(p.output.e.abs());
            }
        })
        .unwrap();
        // The peak is clipped, and a second later the unclipped loop's bound applies again.
        assert!(saturated > 0, "{mode:?}: the limit is reached");
        assert!(e_max < 5e-3, "{mode:?}: max |e| in the last second {e_max}");
    }
}

/// The pendulum, recording the largest |u| the plant is ever driven with.
struct Recording(InvertedPendulum<f64>, core::cell::Cell<f64>);

impl Plant<f64> for Recording {
    fn model(&self, t: f64, x1: f64, x2: f64) -> dsmc_core::Model<f64> {
        self.0.model(t, x1, x2)
    }
    fn acceleration(&self, t: f64, x1: f64, x2: f64, u: f64) -> f64 {
        self.1.set(self.1.get().max(u.abs()));
        self.0.acceleration(t, x1, x2, u)
    }
}

#[test]
fn the_plant_never_sees_u_past_the_limit_in_either_mode() {
    let mut config = Config::<f64>::paper(1.0);
    config.output_limit = Some(2.0);
    for mode in [Mode::Continuous, Mode::Sampled { plant_substeps: 4 }] {
        let plant = Recording(InvertedPendulum::paper(), core::cell::Cell::new(0.0));
        let mut c = Controller::new(config).unwrap();
        let sim = SimConfig::over(1.0, 1e-3, mode, AccelerationSource::Measured).unwrap();
        simulate(&mut c, &plant, &Sine::paper(), [0.5, -1.0], &sim, |_| {}).unwrap();
        assert!(plant.1.get() <= 2.0, "{mode:?}: the plant saw |u| = {}", plant.1.get());
    }
}

#[test]
fn a_failed_simulation_leaves_the_controller_as_it_was() {
    // Starting at x1 = pi/2 fails at once (b = 0); the controller must not keep that start's terminal
    // function, or a second run from [0.5, -1] would begin off the manifold.
    for mode in [Mode::Continuous, Mode::Sampled { plant_substeps: 1 }] {
        let mut c = Controller::new(Config::paper(1.0)).unwrap();
        let fresh = c;
        let sim = SimConfig::over(1.0, 1e-3, mode, AccelerationSource::Measured).unwrap();
        let pendulum = InvertedPendulum::paper();
        assert!(
            simulate(&mut c, &pendulum, &Sine::paper(), [core::f64::consts::FRAC_PI_2, 0.0], &sim, |_| {})
                .is_err()
        );
        assert_eq!(c, fresh, "{mode:?}");
        let mut sigma0 = f64::NAN;
        simulate(&mut c, &pendulum, &Sine::paper(), [0.5, -1.0], &sim, |p| {
            if p.t == 0.0 {
                sigma0 = p.output.sigma;
            }
        })
        .unwrap();
        assert!(sigma0.abs() < 1e-14, "{mode:?}: sigma(0) = {sigma0}");
    }
}

#[test]
fn reset_returns_to_the_initial_state_and_the_next_start_fits_anew_at_its_own_time() {
    let mut c = Controller::<f64>::new(Config::paper(1.0)).unwrap();
    let fresh = c;
    let mut sim =
        SimConfig::over(2.0, 1e-3, Mode::Sampled { plant_substeps: 1 }, AccelerationSource::Measured)
            .unwrap();
    simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |_| {}).unwrap();
    assert_ne!(c, fresh);
    c.reset();
    assert_eq!(c, fresh);
    // From t0 = 3 s: l(t) starts there, so sigma(t0) = 0 and l reaches 0 at t0 + T, T counted by the
    // controller's own clock from dt.
    sim.t0 = 3.0;
    let mut samples = Vec::new();
    simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |p| samples.push(*p))
        .unwrap();
    assert_eq!(c.fit().unwrap().clock.tau(), 1.0, "the clock stops at T");
    assert!(samples[0].output.sigma.abs() < 1e-14 && samples[0].output.terminal.l != 0.0);
    let before = samples.iter().rfind(|p| p.t < 4.0 - 1e-9).unwrap();
    let after = samples.iter().find(|p| p.t >= 4.0 - 1e-9).unwrap();
    assert!(before.output.terminal.l3 != 0.0);
    assert_eq!(after.output.terminal, Default::default());
}

#[test]
fn the_paper_gains_map_to_their_poles_and_back() {
    use dsmc_core::{Gains, Poles, Scales, SigmaPoles};
    let paper = Gains::<f64>::paper();
    let poles = paper.poles();
    // -g1 / g2 = -25 / 3; kd p^2 + kp p + ki = p^2 + 4 p + 2: p = -2 -+ sqrt(2); gamma = 3.
    assert!((poles.error + 25.0 / 3.0).abs() < 1e-14);
    let SigmaPoles::Real(p1, p2) = poles.sigma else { panic!("real poles") };
    assert!((p1 + 2.0 + 2f64.sqrt()).abs() < 1e-14 && (p2 + 2.0 - 2f64.sqrt()).abs() < 1e-14, "{p1} {p2}");
    assert_eq!(poles.reaching, 3.0);
    let back = Gains::design(&poles, &Scales::paper()).unwrap();
    for (a, b) in
        [(back.kp, 4.0), (back.ki, 2.0), (back.kd, 1.0), (back.g1, 5.0), (back.g2, 0.6), (back.gamma, 3.0)]
    {
        assert!((a - b).abs() < 1e-14, "{a} against {b}");
    }
    // A complex pair and its polynomial; unstable poles are refused.
    let pair = Poles { error: -4.0, sigma: SigmaPoles::Complex { re: -3.0, im: 4.0 }, reaching: 2.0 };
    let g = Gains::design(&pair, &Scales::unit()).unwrap();
    assert_eq!((g.kp, g.ki, g.g1), (6.0, 25.0, 4.0));
    assert_eq!(g.poles(), pair);
    let unstable = Poles { error: 1.0, ..pair };
    assert!(Gains::design(&unstable, &Scales::unit()).is_err());
}

/// Each of the step's 15 inputs made NaN, +inf or -inf in turn, from states where products could
/// hide it (u = 0, x2 = 0, zero partials, an output limit holding u, fixed and adaptive gains):
/// every one is named, never passed off as an overflow or let through. The law checks its inputs
/// only when an output is not finite, so this is what shows that each input reaches an output.
#[test]
fn every_non_finite_input_is_named_from_any_state() {
    type Spoil = fn(&mut Measurement<f64>, &mut ReferenceValues<f64>, &mut Model<f64>, f64);
    let spoils: [(&str, Spoil, Error); 15] = [
        ("x1", |m, _, _, v| m.x1 = v, Error::NonFinite("x1")),
        ("x2", |m, _, _, v| m.x2 = v, Error::NonFinite("x2")),
        ("acceleration", |m, _, _, v| m.acceleration = Some(v), Error::NonFinite("acceleration")),
        ("r", |_, r, _, v| r.r = v, Error::NonFinite("reference")),
        ("r1", |_, r, _, v| r.r1 = v, Error::NonFinite("reference")),
        ("r2", |_, r, _, v| r.r2 = v, Error::NonFinite("reference")),
        ("r3", |_, r, _, v| r.r3 = v, Error::NonFinite("reference")),
        ("f", |_, _, p, v| p.f = v, MODEL),
        ("b", |_, _, p, v| p.b = v, MODEL),
        ("df_dx1", |_, _, p, v| p.df_dx1 = v, MODEL),
        ("df_dx2", |_, _, p, v| p.df_dx2 = v, MODEL),
        ("df_dt", |_, _, p, v| p.df_dt = v, MODEL),
        ("db_dx1", |_, _, p, v| p.db_dx1 = v, MODEL),
        ("db_dx2", |_, _, p, v| p.db_dx2 = v, MODEL),
        ("db_dt", |_, _, p, v| p.db_dt = v, MODEL),
    ];
    let zero_model =
        Model { f: 0.0, b: 1.0, df_dx1: 0.0, df_dx2: 0.0, df_dt: 0.0, db_dx1: 0.0, db_dx2: 0.0, db_dt: 0.0 };
    let still = Measurement { x1: 0.0, x2: 0.0, acceleration: None };
    let zero_reference = ReferenceValues { r: 0.0, r1: 0.0, r2: 0.0, r3: 0.0 };
    let limited = Config { output_limit: Some(1.0), u0: 1.0, ..Config::paper(1.0) };
    let fixed = Config { adaptation: Adaptation::Fixed { chi: 0.0 }, ..Config::paper(1.0) };
    let (running_c, running_m, running_r, running_model) = running();
    let starts = [
        ("running", running_c, running_m, running_r, running_model),
        (
            "at rest, u = 0",
            started(Config::paper(1.0), still, zero_reference, zero_model),
            still,
            zero_reference,
            zero_model,
        ),
        (
            "held at the limit",
            started(limited, still, zero_reference, zero_model),
            still,
            zero_reference,
            zero_model,
        ),
        (
            "fixed chi = 0",
            started(fixed, still, zero_reference, zero_model),
            still,
            zero_reference,
            zero_model,
        ),
    ];
    for (state, c, m, r, model) in starts {
        for (input, spoil, expected) in spoils {
            for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let (mut c, mut m, mut r, mut model) = (c, m, r, model);
                let before = c;
                spoil(&mut m, &mut r, &mut model, value);
                assert_eq!(c.step(&m, &r, &model, 1e-3), Err(expected), "{input} = {value}, {state}");
                assert_eq!(c, before, "{input} = {value}, {state}: state changed");
            }
        }
    }
}

const MODEL: Error = Error::NonFinite("model (f, b or a partial derivative)");

/// A controller that has taken one step at (m, r, model), so that its terminal function is fixed.
fn started(
    config: Config<f64>,
    m: Measurement<f64>,
    r: ReferenceValues<f64>,
    model: Model<f64>,
) -> Controller<f64> {
    let mut c = Controller::new(config).unwrap();
    c.step(&m, &r, &model, 1e-3).unwrap();
    c
}

#[test]
fn a_non_finite_initial_state_is_named_x0_not_a_divergence() {
    let sim = SimConfig::over(1.0, 1e-3, Mode::Continuous, AccelerationSource::Measured).unwrap();
    for x0 in [[f64::NAN, 0.0], [0.1, f64::INFINITY]] {
        let mut c = Controller::new(Config::paper(1.0)).unwrap();
        let before = c;
        let err = simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), x0, &sim, |_| {}).unwrap_err();
        assert_eq!((err.step, err.error), (0, Error::NonFinite("x0")));
        assert_eq!(c, before);
    }
}

#[test]
fn the_recommended_guard_checks_its_sizes_by_name() {
    let gains = Config::<f64>::paper(1.0).gains;
    let sized = |d: f64, r: f64, p: f64| DriftGuard::recommended_for(&gains, d, r, p);
    assert_eq!(sized(1.2, 1.6, 4.2).unwrap(), DriftGuard::recommended(gains.lambda_bound(1.2, 1.6), 4.2));
    assert_eq!(sized(-1.0, 1.6, 4.2).unwrap_err(), Error::Negative("d_max"));
    assert_eq!(sized(f64::NAN, 1.6, 4.2).unwrap_err(), Error::NonFinite("d_max"));
    assert_eq!(sized(1.2, -1.0, 4.2).unwrap_err(), Error::Negative("d_rate_max"));
    assert_eq!(sized(1.2, 1.6, 0.0).unwrap_err(), Error::NotPositive("disturbance_period"));
    assert_eq!(sized(0.0, 0.0, 4.2).unwrap_err(), Error::NotPositive("d_max or d_rate_max"));
    assert!(sized(0.0, 1.6, 4.2).is_ok());
}

/// E15 (issue 24): in f32 the documented lower bounds written as float literals (`kp = 1e-9f`,
/// `phi = 1e-9f`, `terminal_time = 1e-6f`, `lipschitz = 1e-9f`) were refused as out of range: the
/// f32 nearest 1e-9 (or 1e-6) lies below it. The range checks now compare in f32 at those edges:
/// the edge literals pass, the next f32 below them does not, and f64 is unchanged.
#[test]
fn f32_lower_bounds_written_as_literals_are_accepted() {
    use dsmc_core::baselines::{Smc, SmcGains};
    use dsmc_core::{Differentiator, Gains, Observer, TerminalFunction};

    type Change = dyn Fn(&mut Config<f32>, f32);
    fn below(x: f32) -> f32 {
        f32::from_bits(x.to_bits() - 1)
    }
    assert!((1e-9f32 as f64) < 1e-9 && (1e-6f32 as f64) < 1e-6, "the premise: both literals lie below");
    let edge = |change: &Change, x: f32| {
        let mut c = Config::<f32>::paper(1.0);
        change(&mut c, x);
        (Controller::new(c).is_ok(), Controller::<f32>::const_new(c).is_ok())
    };
    let gain_fields: [&Change; 7] = [
        &|c, x| c.gains.kp = x,
        &|c, x| c.gains.ki = x,
        &|c, x| c.gains.kd = x,
        &|c, x| c.gains.g1 = x,
        &|c, x| c.gains.g2 = x,
        &|c, x| c.switching = Switching::Saturation { phi: x },
        &|c, x| c.output_limit = Some(x.max(c.u0.abs())),
    ];
    for (k, change) in gain_fields.iter().enumerate() {
        assert_eq!(edge(change, 1e-9f32), (true, true), "field {k} at 1e-9f");
        if k < 6 {
            assert_eq!(edge(change, below(1e-9f32)), (false, false), "field {k} below 1e-9f");
        }
    }
    assert_eq!(edge(&|c, x| c.terminal_time = x, 1e-6f32), (true, true));
    assert_eq!(edge(&|c, x| c.terminal_time = x, below(1e-6f32)), (false, false));
    let fit = TerminalFunction::<f32>::new(0.1, 0.0, 0.0, 1e-6f32);
    assert!(TerminalFunction::from_coefficients(fit.coefficients(), 1e-6f32).is_ok());
    assert!(Differentiator::<f32>::new(2, 1e-9f32).is_ok());
    assert!(Observer::<f32>::new(2, 1e-9f32).is_ok());
    assert!(Differentiator::<f32>::new(2, below(1e-9f32)).is_err());
    let smc = SmcGains { c: 1e-9f32, k: 1e-9f32, switching: Switching::Saturation { phi: 1e-9f32 } };
    assert!(Smc::new(smc, Some(1e-9f32)).is_ok());
    assert!(Gains { kp: 1e-9f32, ..Gains::<f32>::paper() }.validate().is_ok());
    // f64 keeps its exact bounds: the f32 literal's value, widened, is below them.
    let mut c = Config::<f64>::paper(1.0);
    c.gains.kp = 1e-9f32 as f64;
    assert!(Controller::new(c).is_err());
    assert!(Differentiator::<f64>::new(2, 1e-9f32 as f64).is_err());
}
