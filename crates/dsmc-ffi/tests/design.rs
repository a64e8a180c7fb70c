//! `dsmc_design_f64` / `_f32` give exactly what `Config::design` gives, refuse what it refuses,
//! and write nothing on an error.

use dsmc_core::{Adaptation, Config, DesignPoint, Model, ReferenceValues, Sensors, Switching, Task};
use dsmc_ffi::{
    DSMC_SENSORS_POSITION, DSMC_SENSORS_STATE, dsmc_config, dsmc_design_f32, dsmc_design_f64,
    dsmc_design_point, dsmc_design_report, dsmc_design_task, dsmc_model, dsmc_reference, dsmc_status,
};

/// A stage in metres, f = -(B x2 + F_c tanh(x2 / v)) / m, b = 1 / m, on x1d = 0.1 sin(3 t).
fn stage_points() -> Vec<dsmc_design_point<f64>> {
    let (m, b_v, f_c, v) = (2.0, 5.0, 2.0, 0.01);
    (0..128)
        .map(|k| {
            let t = 2.0 * core::f64::consts::PI / 3.0 * k as f64 / 128.0;
            let (s, c) = (3.0 * t).sin_cos();
            let (r, r1, r2, r3) = (0.1 * s, 0.3 * c, -0.9 * s, -2.7 * c);
            let sech2 = 1.0 / (r1 / v).cosh().powi(2);
            dsmc_design_point {
                reference: dsmc_reference { r, r1, r2, r3 },
                model: dsmc_model {
                    f: -(b_v * r1 + f_c * (r1 / v).tanh()) / m,
                    b: 1.0 / m,
                    df_dx2: -(b_v + f_c / v * sech2) / m,
                    ..dsmc_model::default()
                },
            }
        })
        .collect()
}

fn task(sensors: u32) -> dsmc_design_task<f64> {
    dsmc_design_task {
        dt: 1e-3,
        output_limit: 20.0,
        d_max: 4.0,
        d_rate_max: 40.0,
        period: 2.0 * core::f64::consts::PI / 3.0,
        x1: 0.01,
        x2: 0.0,
        start_model: dsmc_model {
            f: 0.0,
            b: 0.5,
            df_dx2: -(5.0 + 2.0 / 0.01) / 2.0,
            ..dsmc_model::default()
        },
        sensors,
        noise: 1e-6 / 12f64.sqrt(),
    }
}

fn core_points(points: &[dsmc_design_point<f64>]) -> Vec<DesignPoint<f64>> {
    points
        .iter()
        .map(|p| DesignPoint {
            reference: ReferenceValues {
                r: p.reference.r,
                r1: p.reference.r1,
                r2: p.reference.r2,
                r3: p.reference.r3,
            },
            model: Model {
                f: p.model.f,
                b: p.model.b,
                df_dx1: p.model.df_dx1,
                df_dx2: p.model.df_dx2,
                df_dt: p.model.df_dt,
                db_dx1: p.model.db_dx1,
                db_dx2: p.model.db_dx2,
                db_dt: p.model.db_dt,
            },
        })
        .collect()
}

fn core_task(t: &dsmc_design_task<f64>) -> Task<f64> {
    let m = t.start_model;
    Task {
        dt: t.dt,
        output_limit: t.output_limit,
        d_max: t.d_max,
        d_rate_max: t.d_rate_max,
        period: t.period,
        x0: [t.x1, t.x2],
        start_model: Model {
            f: m.f,
            b: m.b,
            df_dx1: m.df_dx1,
            df_dx2: m.df_dx2,
            df_dt: m.df_dt,
            db_dx1: m.db_dx1,
            db_dx2: m.db_dx2,
            db_dt: m.db_dt,
        },
        sensors: if t.sensors == DSMC_SENSORS_POSITION {
            Sensors::Position { noise: t.noise }
        } else {
            Sensors::State
        },
    }
}

#[test]
fn c_design_is_the_cores_to_the_bit() {
    let points = stage_points();
    for sensors in [DSMC_SENSORS_STATE, DSMC_SENSORS_POSITION] {
        let task = task(sensors);
        let mut config = core::mem::MaybeUninit::<dsmc_config<f64>>::uninit();
        let mut report = core::mem::MaybeUninit::<dsmc_design_report<f64>>::uninit();
        // SAFETY: every pointer is valid for its type; `points` holds `points.len()` points.
        let status = unsafe {
            dsmc_design_f64(&task, points.as_ptr(), points.len(), config.as_mut_ptr(), report.as_mut_ptr())
        };
        assert_eq!(status, dsmc_status::Ok);
        // SAFETY: an OK status wrote both.
        let (config, report) = unsafe { (config.assume_init(), report.assume_init()) };
        let core = Config::design(&core_task(&task), &core_points(&points)).expect("the core designs it too");
        let c = core.config;
        assert_eq!(
            [config.kp, config.ki, config.kd, config.g1, config.g2, config.gamma, config.kappa, config.eta],
            [
                c.gains.kp,
                c.gains.ki,
                c.gains.kd,
                c.gains.g1,
                c.gains.g2,
                c.gains.gamma,
                c.gains.kappa,
                c.gains.eta
            ]
        );
        let (Switching::Saturation { phi }, Adaptation::Adaptive { psi, guard, .. }) =
            (c.switching, c.adaptation)
        else {
            panic!("the design is adaptive with a boundary layer")
        };
        assert_eq!([config.phi, config.psi, config.leakage], [phi, psi, guard.leakage]);
        assert_eq!(Some(config.chi_hat_max), guard.max);
        assert_eq!([config.terminal_time, config.u0, config.output_limit], [c.terminal_time, c.u0, 20.0]);
        assert_eq!(
            [report.pole, report.required_input, report.transient_peak],
            [core.pole, core.required_input, core.transient_peak]
        );
        match core.observer {
            Some(o) => {
                assert_eq!((report.observer_order, report.observer_filtering), (2, 1));
                assert_eq!([report.observer_lipschitz, report.warmup], [o.lipschitz, o.warmup]);
            }
            None => assert_eq!(report.observer_order, 0),
        }
    }
}

#[test]
fn c_design_refuses_and_writes_nothing() {
    let points = stage_points();
    let sentinel = dsmc_config::<f64> { kp: -7.0, ..sentinel_config() };
    let cases: [(dsmc_design_task<f64>, usize, dsmc_status); 4] = [
        (
            dsmc_design_task { output_limit: 1.0, ..task(DSMC_SENSORS_STATE) },
            points.len(),
            dsmc_status::OutOfRange,
        ),
        (dsmc_design_task { dt: f64::NAN, ..task(DSMC_SENSORS_STATE) }, points.len(), dsmc_status::NonFinite),
        (dsmc_design_task { sensors: 9, ..task(DSMC_SENSORS_STATE) }, points.len(), dsmc_status::InvalidKind),
        (task(DSMC_SENSORS_STATE), 0, dsmc_status::LengthMismatch),
    ];
    for (task, count, expected) in cases {
        let mut config = sentinel;
        let mut report = dsmc_design_report::<f64>::default();
        // SAFETY: valid pointers; `count` <= points.len().
        let status = unsafe { dsmc_design_f64(&task, points.as_ptr(), count, &mut config, &mut report) };
        assert_eq!(status, expected);
        assert_eq!(config, sentinel, "nothing written on {expected:?}");
        assert_eq!(report, dsmc_design_report::default());
    }
    let mut config = sentinel;
    let mut report = dsmc_design_report::<f64>::default();
    // SAFETY: a NULL task is refused before anything is read.
    let status = unsafe { dsmc_design_f64(core::ptr::null(), points.as_ptr(), 1, &mut config, &mut report) };
    assert_eq!(status, dsmc_status::NullPointer);
}

#[test]
fn c_design_in_f32() {
    let wide = stage_points();
    let points: Vec<dsmc_design_point<f32>> = wide
        .iter()
        .map(|p| dsmc_design_point {
            reference: dsmc_reference {
                r: p.reference.r as f32,
                r1: p.reference.r1 as f32,
                r2: p.reference.r2 as f32,
                r3: p.reference.r3 as f32,
            },
            model: dsmc_model {
                f: p.model.f as f32,
                b: p.model.b as f32,
                df_dx2: p.model.df_dx2 as f32,
                ..Default::default()
            },
        })
        .collect();
    let t = task(DSMC_SENSORS_STATE);
    let narrow = dsmc_design_task::<f32> {
        dt: 1e-3,
        output_limit: 20.0,
        d_max: 4.0,
        d_rate_max: 40.0,
        period: t.period as f32,
        x1: 0.01,
        x2: 0.0,
        start_model: dsmc_model { f: 0.0, b: 0.5, df_dx2: t.start_model.df_dx2 as f32, ..Default::default() },
        sensors: DSMC_SENSORS_STATE,
        noise: 0.0,
    };
    let mut config = core::mem::MaybeUninit::<dsmc_config<f32>>::uninit();
    let mut report = core::mem::MaybeUninit::<dsmc_design_report<f32>>::uninit();
    // SAFETY: valid pointers.
    let status = unsafe {
        dsmc_design_f32(&narrow, points.as_ptr(), points.len(), config.as_mut_ptr(), report.as_mut_ptr())
    };
    assert_eq!(status, dsmc_status::Ok);
    // SAFETY: written on OK.
    let config = unsafe { config.assume_init() };
    let wide = Config::design(&core_task(&t), &core_points(&wide)).expect("designs");
    let close = |a: f32, b: f64| (f64::from(a) - b).abs() <= 1e-4 * b.abs();
    assert!(close(config.kp, wide.config.gains.kp) && close(config.terminal_time, wide.config.terminal_time));
}

/// A configuration with every field set, as a sentinel.
fn sentinel_config() -> dsmc_config<f64> {
    dsmc_config {
        kp: 1.0,
        ki: 1.0,
        kd: 1.0,
        g1: 1.0,
        g2: 1.0,
        gamma: 1.0,
        kappa: 1.0,
        eta: 0.5,
        switching: 2,
        adaptation: 2,
        phi: 1.0,
        chi: 0.0,
        psi: 1.0,
        chi_hat0: 0.0,
        dead_zone: 0.0,
        leakage: 0.0,
        chi_hat_max: f64::INFINITY,
        terminal_time: 1.0,
        u0: 0.0,
        output_limit: f64::INFINITY,
        rate_limit: f64::INFINITY,
        discretization: 2,
        min_input_gain: 1e-8,
    }
}
