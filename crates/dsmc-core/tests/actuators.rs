//! Actuators as they are (issue 22): the slew limit, the applied u fed back, implicit switching, and
//! the actuator model of the sampled simulation, each against what cannot share its bugs: a law
//! written out by hand on a frozen plant, the defining inclusion of an implicit step, an independent
//! integrator of the lag.

use dsmc_core::baselines::{Smc, SmcGains, SuperTwisting, SuperTwistingGains, implicit_super_twisting};
use dsmc_core::{
    AccelerationSource, Actuation, Actuator, Adaptation, Config, ControlLaw, Controller, Discretization,
    Error, InvertedPendulum, Measurement, Mode, Model, Plant, ReferenceValues, Sample, SimConfig, Sine,
    Switching, simulate,
};

const SAMPLED: Mode = Mode::Sampled { plant_substeps: 1 };

fn run<C: ControlLaw<f64>>(c: &mut C, dt: f64, actuator: Actuator<f64>) -> Result<Vec<Sample<f64>>, Error> {
    let sim =
        SimConfig { actuator, ..SimConfig::over(10.0, dt, SAMPLED, AccelerationSource::Measured).unwrap() };
    let mut out = Vec::new();
    simulate(c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |s| out.push(*s))
        .map_err(|e| e.error)?;
    Ok(out)
}

fn max_abs_error_after(run: &[Sample<f64>], t0: f64) -> f64 {
    run.iter().filter(|p| p.t >= t0).map(|p| p.output.e.abs()).fold(0.0, f64::max)
}

fn total_variation(run: &[Sample<f64>]) -> f64 {
    run.windows(2).map(|w| (w[1].applied - w[0].applied).abs()).sum()
}

#[test]
fn rate_limit_bounds_every_step_and_holds_adaptation_while_it_clips() {
    let dt = 1e-3;
    let ideal = run(&mut Controller::new(Config::paper(1.0)).unwrap(), dt, Actuator::ideal()).unwrap();
    let ideal_rate = ideal.windows(2).map(|w| (w[1].output.u - w[0].output.u).abs() / dt).fold(0.0, f64::max);
    let limit = 0.8 * ideal_rate;
    let mut c = Controller::new(Config { rate_limit: Some(limit), ..Config::paper(1.0) }).unwrap();
    let limited = run(&mut c, dt, Actuator::ideal()).unwrap();
    let mut clipped = 0;
    for w in limited.windows(2) {
        // u(t + dt) - u(t) = dt u', |u'| <= r: one rounding of each.
        assert!((w[1].output.u - w[0].output.u).abs() <= limit * dt * (1.0 + 1e-12) + 1e-15);
        if w[0].output.u_dot.abs() == limit {
            clipped += 1;
            assert!(w[0].output.saturated && w[0].output.chi_hat_dot == 0.0, "chi^ held while u' is clipped");
        }
    }
    assert!(clipped > 10, "the limit binds ({clipped} samples)");
    assert!(max_abs_error_after(&limited, 5.0) < 0.05, "the loop still tracks");
}

/// The frozen plant of the closed-form tests: x1, x2, x2' constant, reference 0, f = 0, b = 1 and
/// no partials, past T so that l = 0: then s = g1 x1 + g2 x2 and s' = g1 x2 + g2 a are constant.
const FROZEN: Measurement<f64> = Measurement { x1: -0.5, x2: 0.0, acceleration: Some(0.0) };
const AT_ZERO: ReferenceValues<f64> = ReferenceValues { r: 0.0, r1: 0.0, r2: 0.0, r3: 0.0 };
const UNIT: Model<f64> =
    Model { f: 0.0, b: 1.0, df_dx1: 0.0, df_dx2: 0.0, df_dt: 0.0, db_dx1: 0.0, db_dx2: 0.0, db_dt: 0.0 };

/// The law (13) written out for the frozen plant with a fixed chi and sgn switching:
/// u' = -(kd g2)^-1 [kp (g1 x2 + g2 u) + ki s + kd g1 u + kappa |sigma|^eta sgn(sigma) + gamma sigma
/// + chi sgn(sigma)], sigma = kp s + ki int(s) + kd s'.
fn frozen_u_dot(c: &Config<f64>, u: f64, integral_s: f64, chi: f64) -> f64 {
    let g = c.gains;
    let (x1, x2, a) = (FROZEN.x1, FROZEN.x2, FROZEN.acceleration.unwrap());
    let s = g.g1 * x1 + g.g2 * x2;
    let sigma = g.kp * s + g.ki * integral_s + g.kd * (g.g1 * x2 + g.g2 * a);
    let sign = sigma.signum();
    let braces = g.kp * (g.g1 * x2 + g.g2 * u)
        + g.ki * s
        + g.kd * g.g1 * u
        + g.kappa * sigma.abs().powf(g.eta) * sign
        + g.gamma * sigma
        + chi * sign;
    -braces / (g.kd * g.g2)
}

fn frozen_controller(chi: f64) -> (Config<f64>, Controller<f64>) {
    let config =
        Config { switching: Switching::Sign, adaptation: Adaptation::Fixed { chi }, ..Config::paper(0.01) };
    let mut c = Controller::new(config).unwrap();
    for _ in 0..20 {
        c.step(&FROZEN, &AT_ZERO, &UNIT, 1e-3).unwrap(); // past T = 0.01 s: l = 0
    }
    (config, c)
}

#[test]
fn an_unreported_limit_winds_int_s_up_linearly() {
    // The controller not told: int(s) grows by dt s each step, the closed form int_n = int_0 + n dt s.
    let (config, mut c) = frozen_controller(1.0);
    let s = config.gains.g1 * FROZEN.x1;
    let start = c.state().integral_s;
    for n in 1..=100 {
        c.step(&FROZEN, &AT_ZERO, &UNIT, 1e-3).unwrap();
        let expected = start + n as f64 * 1e-3 * s;
        assert!((c.state().integral_s - expected).abs() <= 1e-12, "step {n}");
    }
}

#[test]
fn an_applied_limit_continues_from_it_and_holds_int_s() {
    let (config, mut c) = frozen_controller(1.0);
    let (dt, applied) = (1e-3, 0.5);
    let start = c.state();
    let u_dot = frozen_u_dot(&config, applied, start.integral_s, 1.0);
    assert!(u_dot > 0.0, "the law pushes u up, past the actuator's 0.5");
    for n in 0..50 {
        let out = c.step_actuated(&FROZEN, &AT_ZERO, &UNIT, dt, Actuation::Applied(applied)).unwrap();
        // From the applied u, one Euler step of the hand-written law; int(s) held (conditional integration).
        assert!((out.u_dot - u_dot).abs() <= 1e-9 * u_dot.abs(), "step {n}: u' {} vs {u_dot}", out.u_dot);
        assert!((out.u - (applied + dt * u_dot)).abs() <= 1e-12, "step {n}");
        if n > 0 {
            assert!(out.saturated, "step {n}: held while the actuator lags the controller's u");
            assert_eq!(c.state().integral_s, start.integral_s, "step {n}");
        }
    }
}

#[test]
fn an_applied_u_beyond_its_own_in_the_pushed_direction_holds_nothing() {
    // The actuator gave more than the controller's u where the law pushes u further: no shortfall,
    // so nothing is held; u goes on from the applied value and int(s) integrates, int + dt s.
    let (config, mut c) = frozen_controller(1.0);
    let (dt, start) = (1e-3, c.state());
    // A little past its own u, the way the law pushes it (u' falls with u: not too far).
    let push = frozen_u_dot(&config, start.u, start.integral_s, 1.0).signum();
    let applied = start.u + 1e-3 * push;
    let u_dot = frozen_u_dot(&config, applied, start.integral_s, 1.0);
    assert!(u_dot * push > 0.0, "the law still pushes u the way the actuator went past it");
    let out = c.step_actuated(&FROZEN, &AT_ZERO, &UNIT, dt, Actuation::Applied(applied)).unwrap();
    assert!(!out.saturated);
    assert!((out.u - (applied + dt * u_dot)).abs() <= 1e-12);
    let s = config.gains.g1 * FROZEN.x1;
    assert!((c.state().integral_s - (start.integral_s + dt * s)).abs() <= 1e-15);
}

#[test]
fn an_applied_u_equal_to_its_own_is_the_plain_step() {
    let (_, mut told) = frozen_controller(1.0);
    let mut plain = told;
    for _ in 0..30 {
        let own = told.state().u;
        let a = told.step_actuated(&FROZEN, &AT_ZERO, &UNIT, 1e-3, Actuation::Applied(own)).unwrap();
        let b = plain.step(&FROZEN, &AT_ZERO, &UNIT, 1e-3).unwrap();
        assert_eq!(a, b);
        assert_eq!(told, plain);
    }
}

#[test]
fn adaptation_is_held_while_the_applied_u_falls_short() {
    let config = Config { switching: Switching::Sign, ..Config::paper(0.01) };
    let mut c = Controller::new(config).unwrap();
    for _ in 0..20 {
        c.step(&FROZEN, &AT_ZERO, &UNIT, 1e-3).unwrap();
    }
    let (mut naive, chi0) = (c, c.state().chi_hat);
    for _ in 0..50 {
        c.step_actuated(&FROZEN, &AT_ZERO, &UNIT, 1e-3, Actuation::Applied(0.5)).unwrap();
        naive.step(&FROZEN, &AT_ZERO, &UNIT, 1e-3).unwrap();
    }
    // The first told step still adapts (the controller's u was its own until then); after it, chi^ is held.
    let first = c.state().chi_hat;
    c.step_actuated(&FROZEN, &AT_ZERO, &UNIT, 1e-3, Actuation::Applied(0.5)).unwrap();
    assert_eq!(c.state().chi_hat, first);
    assert!(
        naive.state().chi_hat > first + 1.0 && first - chi0 < 0.1,
        "{chi0} {first} {}",
        naive.state().chi_hat
    );
}

#[test]
fn a_saturation_flag_holds_u_in_the_pushed_direction_only() {
    let (_, mut c) = frozen_controller(1.0);
    // An actuator at 0.5 while the law pushes u up (as in the test above): then only a flag.
    c.step_actuated(&FROZEN, &AT_ZERO, &UNIT, 1e-3, Actuation::Applied(0.5)).unwrap();
    let before = c.state();
    assert!(before.u > 0.0);
    let out = c.step_actuated(&FROZEN, &AT_ZERO, &UNIT, 1e-3, Actuation::Saturated).unwrap();
    assert!(out.saturated && out.u_dot == 0.0);
    assert_eq!(c.state(), before, "u, int(s), chi held while the law pushes |u| further");
    // The law pulls back from the other side: the flag does not hold it.
    let pulled = Measurement { x1: 0.5, ..FROZEN };
    let out = c.step_actuated(&pulled, &AT_ZERO, &UNIT, 1e-3, Actuation::Saturated).unwrap();
    assert!(out.u_dot < 0.0 && !out.saturated && c.state().u < before.u);
}

#[test]
fn a_bad_applied_u_changes_nothing() {
    let (_, mut c) = frozen_controller(1.0);
    let before = c;
    let err = c.step_actuated(&FROZEN, &AT_ZERO, &UNIT, 1e-3, Actuation::Applied(f64::NAN));
    assert_eq!(err, Err(Error::NonFinite("applied u")));
    assert_eq!(c, before);
}

#[test]
fn implicit_switching_solves_its_inclusion() {
    // z = w - h v with v in sw(z): for sgn, v = sgn(z) where z != 0 and v in [-1, 1] where z = 0;
    // for the boundary layer, v = sat(z / phi).
    for switching in [Switching::Sign, Switching::Saturation { phi: 0.05 }] {
        for i in -200..=200 {
            for h in [0.0, 1e-4, 0.02, 0.3, 2.0] {
                let w = i as f64 * 0.013;
                let v = switching.implicit(w, h);
                let z = w - h * v;
                assert!(v.abs() <= 1.0, "{switching:?} w {w} h {h}: v {v}");
                let expected = match switching {
                    Switching::Sign if z.abs() > 1e-12 => z.signum(),
                    Switching::Sign => v, // any value in [-1, 1] at z = 0
                    Switching::Saturation { phi } => (z / phi).clamp(-1.0, 1.0),
                };
                assert!((v - expected).abs() <= 1e-12, "{switching:?} w {w} h {h}: v {v} vs {expected}");
                if matches!(switching, Switching::Sign) && w.abs() <= h {
                    assert!(z.abs() <= 1e-15, "on the sliding set within the sample");
                }
            }
        }
    }
}

#[test]
fn implicit_super_twisting_solves_its_discrete_equation() {
    // z + dt lambda |z|^(1/2) sgn(z) + dt^2 alpha xi = s + dt v, xi in Sgn(z).
    let (lambda, alpha) = (2.6, 3.3);
    for dt in [1e-4, 1e-3, 1e-2, 2e-2] {
        for i in -100..=100 {
            for v in [-2.0, -0.01, 0.0, 0.3, 5.0] {
                let s = i as f64 * i as f64 * i as f64 * 1e-7;
                let (z, xi) = implicit_super_twisting(s, v, lambda, alpha, dt);
                let lhs = z
                    + dt * lambda * z.abs().sqrt() * z.signum() * f64::from(z != 0.0)
                    + dt * dt * alpha * xi;
                assert!(
                    (lhs - (s + dt * v)).abs() <= 1e-12 * (1.0 + s.abs() + v.abs()),
                    "dt {dt} s {s} v {v}"
                );
                assert!(xi.abs() <= 1.0);
                if z != 0.0 {
                    assert_eq!(xi, z.signum());
                }
            }
        }
    }
}

#[test]
fn the_implicit_dsmc_switching_term_lies_within_its_gain() {
    // On the model the sample's sigma_next = sigma - dt (reaching) - dt chi v; v in [-1, 1]. The
    // explicit sgn gives |chi v| = chi at every sample; the implicit v, once sigma is within one
    // sample's reach, a fraction that lands it on 0: values strictly inside (0, chi) tell them apart.
    let switching_terms = |discretization| {
        let config = Config {
            switching: Switching::Sign,
            discretization,
            adaptation: Adaptation::Fixed { chi: 4.0 },
            ..Config::paper(1.0)
        };
        let mut c = Controller::new(config).unwrap();
        let g = config.gains;
        let r = run(&mut c, 1e-2, Actuator::ideal()).unwrap();
        r.iter()
            .map(|p| {
                -p.output.u_dot_switching * g.kd * g.g2 * InvertedPendulum::paper().model(p.t, p.x1, p.x2).b
            })
            .collect::<Vec<f64>>()
    };
    let implicit = switching_terms(Discretization::Implicit);
    assert!(implicit.iter().all(|v| v.abs() <= 4.0 * (1.0 + 1e-12)), "|chi v| <= chi");
    let inside = implicit.iter().filter(|v| v.abs() > 0.04 && v.abs() < 3.96).count();
    assert!(inside > implicit.len() / 2, "implicit: {inside} of {} strictly inside", implicit.len());
    let explicit = switching_terms(Discretization::Explicit);
    assert!(explicit.iter().skip(1).all(|v| (v.abs() - 4.0).abs() <= 1e-9), "explicit: |chi v| = chi");
}

/// TV(u) and max |e| after 2 s at dt = 1e-2: implicit against explicit.
fn compare<C: ControlLaw<f64>>(explicit: C, implicit: C) -> ([f64; 2], [f64; 2]) {
    let (mut a, mut b) = (explicit, implicit);
    let ra = run(&mut a, 1e-2, Actuator::ideal()).unwrap();
    let rb = run(&mut b, 1e-2, Actuator::ideal()).unwrap();
    (
        [total_variation(&ra), max_abs_error_after(&ra, 2.0)],
        [total_variation(&rb), max_abs_error_after(&rb, 2.0)],
    )
}

#[test]
fn implicit_discretization_removes_the_numerical_chattering_at_10_ms() {
    let smc = Smc::new(SmcGains::paper_like(Switching::Sign), None).unwrap();
    let st = SuperTwisting::new(SuperTwistingGains::paper_like(), None).unwrap();
    let dsmc = Controller::new(Config { switching: Switching::Sign, ..Config::paper(1.0) }).unwrap();
    let implicit_dsmc =
        Controller::new(Config { discretization: Discretization::Implicit, ..*dsmc.config() }).unwrap();
    let rows = [
        ("smc", compare(smc, smc.with_discretization(Discretization::Implicit))),
        ("super-twisting", compare(st, st.with_discretization(Discretization::Implicit))),
        ("dsmc sign", compare(dsmc, implicit_dsmc)),
    ];
    // Conventional SMC switches u itself: explicit, u flips by 2 k / b every sample (TV ~ 2e3 at
    // 10 ms); implicit, the switching value lands s on 0 and u is smooth.
    let ([tv_e, err_e], [tv_i, err_i]) = rows[0].1;
    assert!(tv_i <= 0.05 * tv_e, "smc: TV(u) implicit {tv_i} vs explicit {tv_e}");
    assert!(err_i <= 1.1 * err_e, "smc: max|e| implicit {err_i} vs explicit {err_e}");
    // Super-twisting and dsmc switch u' (v' or the law's u'), not u: explicit, their u chatters
    // little at these gains, and implicit still removes that part, though not half of TV(u), which
    // is mostly the tracking itself. The implicit super-twisting of Brogliato, Polyakov and Efimov
    // rejects the disturbance to O(dt) only (|s| ~ dt max|d|; explicit, O(dt^2) here), so its max|e|
    // is bounded by dt max|d| / c, not by the explicit run's.
    for (name, ([tv_e, _], [tv_i, _])) in &rows[1..] {
        assert!(tv_i < tv_e, "{name}: TV(u) implicit {tv_i} vs explicit {tv_e}");
    }
    let c = SuperTwistingGains::<f64>::paper_like().c;
    let ([_, _], [_, err_st]) = rows[1].1;
    assert!(err_st <= 2.0 * 1e-2 * 0.9 / c, "implicit super-twisting: max|e| {err_st}");
    let ([_, err_e], [_, err_i]) = rows[2].1;
    assert!(err_i <= 1.1 * err_e, "dsmc sign: max|e| implicit {err_i} vs explicit {err_e}");
}

#[test]
fn the_actuator_model_delays_quantizes_slews_lags_and_limits() {
    let dt = 1e-3;
    let mut c = Controller::new(Config::paper(1.0)).unwrap();
    let ideal = run(&mut c.clone(), dt, Actuator::ideal()).unwrap();
    assert!(ideal.iter().all(|p| p.applied == p.output.u));

    let delayed = run(&mut c.clone(), dt, Actuator { delay_samples: 3, ..Actuator::ideal() }).unwrap();
    for k in 3..delayed.len() {
        assert_eq!(delayed[k].applied, delayed[k - 3].output.u);
    }
    assert!(
        delayed[..3].iter().all(|p| p.applied == 0.0),
        "at rest at u0 = 0 before the first command arrives"
    );

    let q = 0.05;
    let quantized = run(&mut c.clone(), dt, Actuator { quantization: Some(q), ..Actuator::ideal() }).unwrap();
    for p in &quantized {
        assert!(
            (p.applied - p.output.u).abs() <= q / 2.0 + 1e-12
                && (p.applied / q - (p.applied / q).round()).abs() < 1e-9
        );
    }

    let rate = 5.0;
    let slewed = run(&mut c.clone(), dt, Actuator { rate_limit: Some(rate), ..Actuator::ideal() }).unwrap();
    assert!(slewed.windows(2).all(|w| (w[1].applied - w[0].applied).abs() <= rate * dt * (1.0 + 1e-12)));

    // Slew, then lag: the slew stage steps from its own last value, the lag follows it. Against the
    // same two stages written out from the recorded commands (exactly solved lag, its mean).
    let tau_slew = 0.05;
    let both = Actuator { rate_limit: Some(rate), lag: Some(tau_slew), ..Actuator::ideal() };
    let slewed_lagged = run(&mut c.clone(), dt, both).unwrap();
    let (mut slew, mut lag) = (0.0f64, 0.0f64);
    for p in &slewed_lagged {
        slew += (p.output.u - slew).clamp(-rate * dt, rate * dt);
        let decay = (-dt / tau_slew).exp();
        let mean = slew + (lag - slew) * (1.0 - decay) * tau_slew / dt;
        lag = slew + (lag - slew) * decay;
        assert!((p.applied - mean).abs() <= 1e-9 * (1.0 + slew.abs()), "t {}: {} vs {mean}", p.t, p.applied);
    }

    let limit = 2.0;
    let limited = run(&mut c.clone(), dt, Actuator { limit: Some(limit), ..Actuator::ideal() }).unwrap();
    assert!(
        limited
            .iter()
            .all(|p| p.applied.abs() <= limit && (p.applied == p.output.u || p.applied.abs() == limit))
    );
    assert!(limited.iter().any(|p| p.applied.abs() == limit), "the limit binds");

    // The lag against an independent integrator: a' = (c - a) / tau by 1000 trapezoidal
    // (Crank-Nicolson) substeps of each sample, its mean over the sample by the trapezoid rule.
    let tau = 0.02;
    let lagged = run(&mut c, dt, Actuator { lag: Some(tau), ..Actuator::ideal() }).unwrap();
    let mut a = 0.0;
    for p in &lagged {
        let (n, command) = (1000, p.output.u);
        let (mut mean, h) = (0.0, dt / n as f64);
        for _ in 0..n {
            let k = h / (2.0 * tau);
            let next = (a * (1.0 - k) + 2.0 * k * command) / (1.0 + k);
            mean += 0.5 * (a + next) * h / dt;
            a = next;
        }
        assert!(
            (p.applied - mean).abs() <= 1e-6 * (1.0 + command.abs()),
            "t {}: {} vs {mean}",
            p.t,
            p.applied
        );
    }
}

#[test]
fn an_actuator_model_is_refused_where_it_cannot_act() {
    let sim = SimConfig {
        actuator: Actuator { lag: Some(0.02), ..Actuator::ideal() },
        ..SimConfig::over(1.0, 1e-3, Mode::Continuous, AccelerationSource::Measured).unwrap()
    };
    let mut c = Controller::new(Config::paper(1.0)).unwrap();
    let err = simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |_| {});
    assert_eq!(err.unwrap_err().error, Error::NeedsSampledMode);
    let mut smc = Smc::new(SmcGains::paper_like(Switching::Sign), None).unwrap();
    let told = Actuator { limit: Some(1.0), reports_applied: true, ..Actuator::ideal() };
    assert!(matches!(run(&mut smc, 1e-3, told), Err(Error::Unsupported(_))));
    for bad in [
        Actuator { delay_samples: 17, ..Actuator::ideal() },
        Actuator { lag: Some(0.0), ..Actuator::ideal() },
        Actuator { quantization: Some(f64::NAN), ..Actuator::ideal() },
        // Told what a quantizer, a delay or a lag gave, the controller would continue from it: a
        // quantizer's step would then hold u wherever |u' dt| < q / 2.
        Actuator { quantization: Some(0.05), reports_applied: true, ..Actuator::ideal() },
        Actuator { delay_samples: 1, reports_applied: true, ..Actuator::ideal() },
        Actuator { lag: Some(0.02), reports_applied: true, ..Actuator::ideal() },
    ] {
        assert!(bad.validate().is_err());
        assert!(run(&mut c.clone(), 1e-3, bad).is_err());
    }
}
