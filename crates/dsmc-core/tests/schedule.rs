//! Gain schedules (issue 22): interpolation against its definition, and a schedule over the cart
//! mass on a pendulum whose cart gets heavier mid-run while the controller's model stays nominal.

use dsmc_core::sim::rk4;
use dsmc_core::{
    Config, Controller, Error, Gains, InvertedPendulum, Measurement, Plant, Reference, Schedule, Sine,
};

/// The gains for a 2 kg cart: with the model's b of the 1 kg one, the law's u' reaches the plant
/// scaled by b_true / b_model ~ (0.1 + 1) / (0.1 + 2) ~ 1 / 1.9, so the PID and reaching gains
/// (kp, ki, kappa, gamma) are scaled back up by 2.
fn heavy_gains() -> Gains<f64> {
    Gains { kp: 8.0, ki: 4.0, kappa: 30.0, gamma: 6.0, ..Gains::paper() }
}

#[test]
fn interpolation_is_linear_between_breakpoints_and_held_outside() {
    let points = [1.0, 2.0];
    let gains = [Gains::paper(), heavy_gains()];
    let s = Schedule::new(&points, &gains).unwrap();
    assert_eq!(s.gains_at(0.0).unwrap(), gains[0]);
    assert_eq!(s.gains_at(1.0).unwrap(), gains[0]);
    assert_eq!(s.gains_at(9.0).unwrap(), gains[1]);
    let mid = s.gains_at(1.25).unwrap();
    assert!((mid.kappa - (0.75 * 15.0 + 0.25 * 30.0)).abs() < 1e-12 && (mid.kp - 5.0).abs() < 1e-12);
    assert_eq!((mid.kd, mid.g1, mid.g2, mid.eta), (1.0, 5.0, 0.6, 0.6), "the gains both ends share stay");
    assert!(Schedule::new(&[1.0, 1.0], &gains).unwrap_err().to_string().contains("increasing"));
    assert_eq!(Schedule::new(&[1.0], &gains), Err(Error::LengthMismatch));
    let bad = [Gains { kp: -1.0, ..Gains::paper() }, Gains::paper()];
    assert!(Schedule::new(&points, &bad).is_err());
    assert_eq!(s.gains_at(f64::NAN), Err(Error::NonFinite("scheduling variable")));
}

#[test]
fn interpolation_stays_between_the_neighbours_where_rounding_would_leave_them() {
    // Just below p1 the weight rounds to 1 and a + w (b - a) rounds past b: kp from 100 to 1e-6
    // in f32 gave 0 (below kp's range), in f64 from 1 to 1e-9 gave 9.9999997e-10.
    let points32 = [-1.0f32, 1.0];
    let gains32 = [Gains { kp: 100.0f32, ..Gains::paper() }, Gains { kp: 1e-6, ..Gains::paper() }];
    let s32 = Schedule::new(&points32, &gains32).unwrap();
    let kp = s32.gains_at(1.0 - f32::EPSILON / 2.0).unwrap().kp;
    assert!((1e-6..=100.0).contains(&kp), "f32 kp {kp}");
    let points = [0.0, 1.0];
    let gains = [Gains { kp: 1.0, ..Gains::paper() }, Gains { kp: 1e-9, ..Gains::paper() }];
    let s = Schedule::new(&points, &gains).unwrap();
    for p in [1.0 - f64::EPSILON, 1.0 - f64::EPSILON / 2.0, 0.999_999_999_999] {
        let kp = s.gains_at(p).unwrap().kp;
        assert!((1e-9..=1.0).contains(&kp), "f64 kp {kp} at p = {p}");
    }
}

/// max |e| over [5, 10] s and the largest |u(t + dt) - u(t)| - |u'(t)| dt, with the gains fixed or
/// scheduled over the cart mass, which ramps from 1 kg to 2 kg over [4, 4.2] s (a load picked up);
/// the controller's model is the nominal 1 kg pendulum throughout.
fn run(scheduled: bool) -> (f64, f64) {
    let (dt, nominal) = (1e-3, InvertedPendulum::paper());
    let points = [1.0, 2.0];
    let gains = [Gains::paper(), heavy_gains()];
    let schedule = Schedule::new(&points, &gains).unwrap();
    let mut c = Controller::new(Config::recommended(1.0)).unwrap();
    let (mut x, mut worst, mut jump) = ([0.5, -1.0], 0.0f64, 0.0f64);
    for k in 0..10_000 {
        let t = k as f64 * dt;
        let mass = 1.0 + ((t - 4.0) / 0.2).clamp(0.0, 1.0);
        let plant = InvertedPendulum { cart_mass: mass, ..nominal };
        if scheduled {
            c.set_gains(schedule.gains_at(mass).unwrap()).unwrap();
        }
        let held = c.state().u;
        let m =
            Measurement { x1: x[0], x2: x[1], acceleration: Some(plant.acceleration(t, x[0], x[1], held)) };
        let r = Sine::paper().at(t);
        let out = c.step(&m, &r, &nominal.model(t, x[0], x[1]), dt).unwrap();
        jump = jump.max((out.u - held).abs() - out.u_dot.abs() * dt);
        if t >= 5.0 {
            worst = worst.max(out.e.abs());
        }
        let u = out.u;
        x = rk4(t, &x, dt, |t, x: &[f64; 2]| Ok::<_, ()>([x[1], plant.acceleration(t, x[0], x[1], u)]))
            .unwrap();
    }
    (worst, jump)
}

#[test]
fn a_schedule_over_the_cart_mass_is_bumpless_and_beats_fixed_gains() {
    let (fixed, _) = run(false);
    let (scheduled, jump) = run(true);
    // u moves by exactly one step's u' dt, also while the gains move with the mass (rounding only).
    assert!(jump <= 1e-12, "u jumped by {jump} beyond |u'| dt");
    assert!(scheduled < 0.7 * fixed, "max|e| after the load: scheduled {scheduled} vs fixed {fixed}");
}
