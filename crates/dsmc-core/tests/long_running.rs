//! A controller left running (issue 9): its own time base, a wrapping tick counter, the oscillator
//! for days in f32, the bumpless changes, RK4's order across T, divergence reported as such, and the
//! compile-time constructor.

mod common;

use dsmc_core::plant::Disturbance;
use dsmc_core::{
    AccelerationSource, Adaptation, Clock, Config, Controller, DriftGuard, Error, Gains, InvertedPendulum,
    Measurement, Mode, Model, Output, Plant, Real, Reference, SimConfig, Sine, SineOscillator, Switching,
    simulate,
};

/// A sampled loop as firmware runs it: the plant (the paper's pendulum, its disturbance taken from
/// the loop's own elapsed time) integrated in f64, the controller and the reference in `R`, and the
/// model and reference evaluated at the "absolute" time `clock(k)` the firmware's counter gives.
/// The reference is the paper's x1d = 0.5 sin t as an oscillator stepped by dt.
fn firmware_loop<R: Real>(steps: usize, clock: impl Fn(usize) -> R) -> Vec<Output<R>> {
    let c = |x: f64| -> R { nalgebra::convert(x) };
    let f = common::f::<R>;
    let plant = InvertedPendulum::<f64>::paper();
    let nominal = InvertedPendulum::<R>::paper();
    let mut controller = Controller::new(Config::<R>::paper(c(1.0))).unwrap();
    let mut reference = SineOscillator::new(Sine::<R>::paper());
    let (dt, mut x) = (1e-3, [0.5, -1.0]);
    let mut outputs = Vec::with_capacity(steps);
    for k in 0..steps {
        let elapsed = k as f64 * dt;
        let t = clock(k);
        let a = plant.acceleration(elapsed, x[0], x[1], f(controller.state().u));
        let m = Measurement { x1: c(x[0]), x2: c(x[1]), acceleration: Some(c(a)) };
        let model = nominal.model(t, m.x1, m.x2);
        let out = controller.step(&m, &reference.values(), &model, c(dt)).unwrap();
        reference.advance(c(dt));
        let u = f(out.u);
        x = dsmc_core::sim::rk4(elapsed, &x, dt, |t, x| {
            Ok::<_, Error>([x[1], plant.acceleration(t, x[0], x[1], u)])
        })
        .unwrap();
        outputs.push(out);
    }
    outputs
}

/// "Same" means bit for bit: no computation of the controller involves the absolute time (it counts
/// its own from dt), and the reference oscillator and the plant's disturbance go by the loop's
/// elapsed time, so the start time can only enter through the model, which for the pendulum does
/// not depend on t. Any difference would show a dependence on t that should not be there.
#[test]
fn outputs_do_not_depend_on_the_absolute_start_time() {
    fn check<R: Real>() {
        let at = |t0: f64| firmware_loop::<R>(3000, move |k| nalgebra::convert(t0 + k as f64 * 1e-3));
        let base = at(0.0);
        for t0 in [1e5, 1e6, 1e7] {
            assert!(
                at(t0) == base,
                "{}: outputs differ when started at t0 = {t0} s",
                core::any::type_name::<R>()
            );
        }
        let tail = base.iter().skip(2000).map(|o| common::f(o.e).abs()).fold(0.0, f64::max);
        assert!(tail < 5e-3, "the loop tracks: max |e| after 2 s = {tail}");
    }
    check::<f32>();
    check::<f64>();
}

/// With time taken from a u32 tick counter that wraps mid-run, every step still succeeds and the
/// outputs are those of a counter that does not wrap (before this design, a wrap made every later
/// step fail with "time before start").
#[test]
fn a_wrapping_tick_counter_never_stops_it() {
    let ticks = |start: u32| move |k: usize| start.wrapping_add(k as u32) as f32 * 1e-3;
    let wrapping = firmware_loop::<f32>(3000, ticks(u32::MAX - 1000));
    let counting = firmware_loop::<f32>(3000, ticks(0));
    assert!(wrapping == counting);
}

#[test]
fn the_clock_sums_dt_to_an_ulp_in_f32_and_stops_at_t() {
    let dt = 1e-3_f32;
    let (mut clock, mut naive) = (Clock::<f32>::zero(), 0.0_f32);
    for k in 1..=999 {
        clock = clock.advanced(dt, 1.0);
        naive += dt;
        let exact = k as f64 * f64::from(dt);
        assert!((f64::from(clock.tau()) - exact).abs() <= f64::from(f32::EPSILON), "k = {k}");
    }
    // The plain sum has strayed by far more than an ulp: the compensation is what holds tau.
    assert!((f64::from(naive) - 999.0 * f64::from(dt)).abs() > 10.0 * f64::from(f32::EPSILON));
    for _ in 0..10 {
        clock = clock.advanced(dt, 1.0);
    }
    assert_eq!(clock.tau(), 1.0, "held at T");
}

/// The oscillator against the f64 phase of the same f32 increments: after 1e7 steps (2.8 h at
/// 1 kHz) it is still within a few f32 ulp of [0, 2 pi), while sin(omega t) of an f32 seconds
/// counter has lost its resolution (ulp(1e4 s) = 1 ms).
#[test]
fn the_oscillator_keeps_its_resolution_for_hours_in_f32() {
    let sine = Sine { amplitude: 0.5_f32, omega: 1.3, phase: 0.4, offset: 0.1 };
    let dt = 1e-3_f32;
    let increment = f64::from(sine.omega * dt);
    let mut oscillator = SineOscillator::new(sine);
    let mut worst = 0.0_f64;
    for k in 1..=10_000_000_u64 {
        oscillator.advance(dt);
        if k % 100_003 == 0 {
            let exact = (f64::from(sine.phase) + k as f64 * increment).rem_euclid(std::f64::consts::TAU);
            let got = f64::from(oscillator.phase());
            let d = (got - exact).abs().min(std::f64::consts::TAU - (got - exact).abs());
            worst = worst.max(d);
            let r = oscillator.values();
            let expected = 0.1 + 0.5 * exact.sin();
            assert!((f64::from(r.r) - expected).abs() < 1e-6, "k = {k}: {} against {expected}", r.r);
        }
    }
    assert!(worst < 4.0 * f64::from(f32::EPSILON), "phase strays by {worst:e} rad");
    // What the oscillator avoids: at t = 1e4 s, f32 time moves in steps of 1 ms.
    let t = 1e4_f32;
    assert_eq!(t + 1e-4, t);
}

/// The paper's pendulum holding x1d = 1 rad, a set-point step to -0.5 rad at t = 5 s, and what the
/// controller does with it: (overshoot as a fraction of the step, max |u(k+1) - u(k)| over the
/// change, the first step's sigma and s after it).
fn set_point_step(bumpless: bool) -> (f64, f64, f64, f64) {
    let plant = InvertedPendulum::<f64>::paper();
    let mut controller = Controller::new(Config::paper(1.0)).unwrap();
    let (dt, mut x) = (1e-3, [1.0, 0.0]);
    let (mut set_point, mut u_prev) = (1.0_f64, 0.0);
    let (mut min_x1, mut max_du, mut first) = (f64::INFINITY, 0.0_f64, None);
    for k in 0..10_000 {
        let t = k as f64 * dt;
        if k == 5000 {
            set_point = -0.5;
            if bumpless {
                controller.retarget();
            }
        }
        let m =
            Measurement { x1: x[0], x2: x[1], acceleration: Some(plant.acceleration(t, x[0], x[1], u_prev)) };
        let out = controller.step(&m, &set_point.at(t), &plant.model(t, x[0], x[1]), dt).unwrap();
        if k == 5000 {
            first = Some((out.sigma, out.s));
        }
        if (4990..5100).contains(&k) {
            max_du = max_du.max((out.u - u_prev).abs());
        }
        if k >= 5000 {
            min_x1 = min_x1.min(x[0]);
        }
        u_prev = out.u;
        x = dsmc_core::sim::rk4(t, &x, dt, |t, x| {
            Ok::<_, Error>([x[1], plant.acceleration(t, x[0], x[1], out.u)])
        })
        .unwrap();
    }
    let (sigma, s) = first.unwrap();
    ((-0.5 - min_x1).max(0.0) / 1.5, max_du, sigma, s)
}

#[test]
fn a_retargeted_set_point_step_is_bumpless_and_does_not_overshoot() {
    let (naive_overshoot, naive_du, naive_sigma, _) = set_point_step(false);
    let (overshoot, du, sigma, s) = set_point_step(true);
    eprintln!(
        "set point 1 -> -0.5 rad: naive overshoot {naive_overshoot:.3}, max du {naive_du:.3} N, sigma {naive_sigma:.2}; \
         retargeted overshoot {overshoot:.4}, max du {du:.4} N, sigma {sigma:e}"
    );
    assert!(sigma.abs() < 1e-12 && s.abs() < 1e-12, "the re-fit puts s and sigma at 0");
    assert!(naive_sigma.abs() > 1.0, "without it sigma jumps by kp g1 1.5 = 30");
    assert!(overshoot <= 0.01 && overshoot < naive_overshoot, "{overshoot} vs {naive_overshoot}");
    assert!(du < naive_du, "{du} vs {naive_du}");
}

/// A gain change while running, through `set_config`: u goes on continuously (its step is dt u', as
/// at any sample) and sigma restarts at 0.
#[test]
fn a_gain_change_while_running_is_bumpless() {
    let plant = InvertedPendulum::<f64>::paper();
    let mut controller = Controller::new(Config::paper(1.0)).unwrap();
    let reference = Sine::paper();
    let (dt, mut x) = (1e-3, [0.5, -1.0]);
    let mut u_prev = 0.0;
    for k in 0..6000 {
        let t = k as f64 * dt;
        if k == 3000 {
            let stiffer =
                Config { gains: Gains { kp: 20.0, ki: 100.0, ..Gains::paper() }, ..Config::paper(0.5) };
            controller.set_config(stiffer).unwrap();
            assert_eq!(controller.state().u, u_prev, "u is kept");
        }
        let m =
            Measurement { x1: x[0], x2: x[1], acceleration: Some(plant.acceleration(t, x[0], x[1], u_prev)) };
        let out = controller.step(&m, &reference.at(t), &plant.model(t, x[0], x[1]), dt).unwrap();
        if k == 3000 {
            assert!(out.sigma.abs() < 1e-12 && out.s.abs() < 1e-12, "sigma = {}", out.sigma);
            assert!((out.u - u_prev).abs() < 0.05, "u moved by {} N", out.u - u_prev);
        }
        u_prev = out.u;
        x = dsmc_core::sim::rk4(t, &x, dt, |t, x| {
            Ok::<_, Error>([x[1], plant.acceleration(t, x[0], x[1], out.u)])
        })
        .unwrap();
    }
    assert!((x[0] - reference.at(6.0).r).abs() < 5e-3, "still tracks");
}

/// E14 (issue 24): `start_from` accepted the largest double (FLT_MAX in f32), after which every
/// step failed with an overflow; now u has u0's range, [-1e9, 1e9], and the edges step.
#[test]
fn start_from_refuses_an_output_past_u0s_range() {
    let range = Error::OutOfRange { name: "u", range: "[-1e9, 1e9], as u0: outside it b u could overflow" };
    let mut c = Controller::new(Config::<f64>::paper(1.0)).unwrap();
    let before = c;
    for u in [f64::MAX, -f64::MAX, 1.000_000_1e9, -1e10, 1e300] {
        assert_eq!(c.start_from(u), Err(range), "{u}");
    }
    assert_eq!(c, before);
    let mut f = Controller::new(Config::<f32>::paper(1.0)).unwrap();
    assert_eq!(f.start_from(f32::MAX), Err(range));
    let model = InvertedPendulum::paper().model(0.0, 0.2, 0.0);
    let m = Measurement { x1: 0.2, x2: 0.0, acceleration: None };
    for u in [1e9, -1e9] {
        c.start_from(u).unwrap();
        let out = c.step(&m, &0.2.at(0.0), &model, 1e-3).unwrap();
        assert!(out.u.is_finite() && (out.u - u).abs() <= 1e-3 * out.u_dot.abs() + 1.0, "{u}: {}", out.u);
    }
    let model32 = InvertedPendulum::<f32>::paper().model(0.0, 0.2, 0.0);
    let m32 = Measurement { x1: 0.2f32, x2: 0.0, acceleration: None };
    f.start_from(1e9).unwrap();
    assert!(f.step(&m32, &0.2f32.at(0.0), &model32, 1e-3).unwrap().u.is_finite());
}

#[test]
fn start_from_takes_over_the_actuator_without_a_bump() {
    let mut c = Controller::new(Config::<f64>::paper(1.0)).unwrap();
    c.start_from(-3.0).unwrap();
    let model = InvertedPendulum::paper().model(0.0, 0.2, 0.0);
    let m = Measurement { x1: 0.2, x2: 0.0, acceleration: None };
    let out = c.step(&m, &0.2.at(0.0), &model, 1e-3).unwrap();
    assert!((out.u + 3.0).abs() < 1e-3 * out.u_dot.abs() + 1e-15, "u starts from -3 N: {}", out.u);
    assert_eq!((out.s, out.sigma), (0.0, 0.0));
    // Bad input changes nothing.
    let before = c;
    let limited = Config { output_limit: Some(1.0), ..Config::paper(1.0) };
    let mut l = Controller::new(limited).unwrap();
    assert_eq!(l.start_from(2.0), Err(Error::InitialOutputOutsideLimit));
    assert_eq!(c.start_from(f64::NAN), Err(Error::NonFinite("u")));
    assert_eq!(c, before);
    assert_eq!(
        c.set_config(Config { terminal_time: -1.0, ..Config::paper(1.0) }),
        Err(Error::NotPositive("terminal_time"))
    );
    assert_eq!(c, before);
}

/// A law that is smooth but for the end T of its terminal function (no |sigma|^eta, no switching
/// term, no saturation kink): with the step split at T, RK4's error falls by 2^4 per halving of dt
/// over the whole run; taken through T in one step it would fall by 2 (the O(dt) jump of l''').
#[test]
fn continuous_mode_keeps_rk4_order_across_the_terminal_time() {
    let mut config = Config::<f64>::paper(0.7013);
    config.gains.kappa = 0.0;
    config.adaptation = Adaptation::Fixed { chi: 0.0 };
    let plant = InvertedPendulum { disturbance: Disturbance::none(), ..InvertedPendulum::paper() };
    let run = |dt: f64| common::run(config, &plant, 2.0, dt, Mode::Continuous, AccelerationSource::Measured);
    let runs = [run(4e-3), run(2e-3), run(1e-3)];
    let diff = |a: usize, b: usize| {
        runs[a].iter().zip(runs[b].iter().step_by(2)).map(|(p, q)| (p.x1 - q.x1).abs()).fold(0.0, f64::max)
    };
    let (d1, d2) = (diff(0, 1), diff(1, 2));
    eprintln!("smooth law through T = 0.7013 s: {d1:.3e}, {d2:.3e} (ratio {:.1})", d1 / d2);
    // T = 0.7013 s is no multiple of 1e-3, so every run splits a step there.
    assert!(d1 / d2 > 12.0 && d1 < 1e-8, "{d1} then {d2}");
}

/// A plant that runs away faster than any input can hold it: the run stops with `Diverged`, naming
/// the plant state, not with a complaint about a non-finite measurement.
#[test]
fn a_diverging_loop_is_reported_as_diverging() {
    #[derive(Clone, Copy)]
    struct Runaway;
    impl Plant<f64> for Runaway {
        fn model(&self, _: f64, _: f64, _: f64) -> Model<f64> {
            Model { b: 1.0, ..Model::default() }
        }
        fn acceleration(&self, _: f64, x1: f64, x2: f64, u: f64) -> f64 {
            1e4 * x1 + 10.0 * x2 + u.clamp(-1.0, 1.0)
        }
    }
    for mode in [Mode::Sampled { plant_substeps: 1 }, Mode::Continuous] {
        let sim = SimConfig::over(20.0, 1e-3, mode, AccelerationSource::Measured).unwrap();
        let mut c = Controller::new(Config::paper(1.0)).unwrap();
        let err = simulate(&mut c, &Runaway, &0.0, [0.1, 0.0], &sim, |_| {}).unwrap_err();
        assert_eq!(err.error, Error::Diverged("plant state"), "{mode:?}: {err}");
        assert!(err.to_string().contains("diverged"), "{err}");
    }
}

#[test]
fn the_compile_time_constructor_equals_the_runtime_one() {
    const C32: Controller<f32> = match Controller::<f32>::const_new(Config::<f32>::paper_const(1.0)) {
        Ok(c) => c,
        Err(_) => panic!("the paper's configuration is valid"),
    };
    assert_eq!(Controller::new(Config::<f32>::paper(1.0)), Ok(C32));
    assert_eq!(
        Controller::new(Config::<f64>::paper(2.0)),
        Controller::<f64>::const_new(Config::<f64>::paper_const(2.0))
    );
    assert_eq!(Config::<f32>::DEFAULT_MIN_INPUT_GAIN, Config::<f32>::default_min_input_gain());
    assert_eq!(Config::<f64>::DEFAULT_MIN_INPUT_GAIN, Config::<f64>::default_min_input_gain());
    // Both paths reject the same configurations with the same error.
    let bad: [fn(&mut Config<f32>); 7] = [
        |c| c.gains.kd = 1e-30,
        |c| c.gains.eta = 1.0,
        |c| c.terminal_time = 1e-7,
        |c| c.terminal_time = 1e7,
        |c| c.switching = Switching::Saturation { phi: f32::NAN },
        |c| {
            c.adaptation = Adaptation::Adaptive {
                psi: 1.0,
                chi_hat0: 2.0,
                guard: DriftGuard { max: Some(1.0), ..DriftGuard::none() },
            }
        },
        |c| c.output_limit = Some(0.0),
    ];
    for spoil in bad {
        let mut config = Config::<f32>::paper_const(1.0);
        spoil(&mut config);
        let expected = config.validate().unwrap_err();
        assert_eq!(Controller::<f32>::const_new(config).unwrap_err(), expected);
        assert_eq!(config.map(f64::from).validate().unwrap_err(), expected, "f32 and f64 agree");
    }
}

#[test]
fn the_recommended_configuration_is_the_same_at_compile_time() {
    assert_eq!(Config::<f32>::recommended_const(1.0), Config::<f32>::recommended(1.0));
    assert_eq!(Config::<f64>::recommended_const(1.0), Config::<f64>::recommended(1.0));
    assert!(Controller::<f32>::const_new(Config::<f32>::recommended_const(1.0)).is_ok());
}
