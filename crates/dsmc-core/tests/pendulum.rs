//! The pendulum of eq. (29): its analytic partials against finite differences.

use dsmc_core::{InvertedPendulum, Plant, Reference, Sine};

#[test]
fn partials_match_central_differences() {
    let p = InvertedPendulum::<f64>::paper();
    let h = 1e-6;
    // Central differences: error h^2/6 |f'''| (here |f'''| < 1e3) plus rounding eps |f| / h.
    let tol = 1e-6;
    for &x1 in &[-1.2, -0.5, 0.0, 0.3, 0.9, 1.4] {
        for &x2 in &[-3.0, -1.0, 0.0, 2.0] {
            let m = p.model(0.0, x1, x2);
            let (px, mx) = (p.model(0.0, x1 + h, x2), p.model(0.0, x1 - h, x2));
            let (pv, mv) = (p.model(0.0, x1, x2 + h), p.model(0.0, x1, x2 - h));
            assert!(((px.f - mx.f) / (2.0 * h) - m.df_dx1).abs() < tol, "df/dx1 at {x1}, {x2}");
            assert!(((pv.f - mv.f) / (2.0 * h) - m.df_dx2).abs() < tol, "df/dx2 at {x1}, {x2}");
            assert!(((px.b - mx.b) / (2.0 * h) - m.db_dx1).abs() < tol, "db/dx1 at {x1}, {x2}");
            assert!(((pv.b - mv.b) / (2.0 * h) - m.db_dx2).abs() < tol);
            assert_eq!(p.model(1.0, x1, x2), m, "time-invariant model");
        }
    }
}

#[test]
fn model_is_equation_29_and_acceleration_adds_the_paper_disturbance() {
    let p = InvertedPendulum::<f64>::paper();
    let (x1, x2, u, t) = (0.4_f64, -0.7_f64, 2.5_f64, 0.8_f64);
    let denom = 0.5 * (4.0 / 3.0 * 1.1 - 0.1 * x1.cos().powi(2));
    let f = (9.8 * 1.1 * x1.sin() - 0.1 * 0.5 * x2 * x2 * x1.sin() * x1.cos()) / denom;
    let b = x1.cos() / denom;
    let m = p.model(t, x1, x2);
    assert!((m.f - f).abs() < 1e-14 && (m.b - b).abs() < 1e-14);
    let d = 0.3 * x1.cos() + 0.2 * (std::f64::consts::PI * t).cos() + 0.1 * (1.5 * t).sin() * u;
    assert!((p.acceleration(t, x1, x2, u) - (f + b * u + d)).abs() < 1e-14);
    assert!(p.model(0.0, std::f64::consts::FRAC_PI_2, 0.0).b.abs() < 1e-15, "b vanishes at pi/2");
}

#[test]
fn sine_reference_derivatives_match_central_differences() {
    let r = Sine { amplitude: 0.7, omega: 2.0, phase: 0.3, offset: 0.1 };
    let h = 1e-5;
    for k in 0..50 {
        let t = 0.1 * f64::from(k);
        let (p, m, c) = (r.at(t + h), r.at(t - h), r.at(t));
        assert!(((p.r - m.r) / (2.0 * h) - c.r1).abs() < 1e-8);
        assert!(((p.r1 - m.r1) / (2.0 * h) - c.r2).abs() < 1e-8);
        assert!(((p.r2 - m.r2) / (2.0 * h) - c.r3).abs() < 1e-8);
    }
}

/// The pendulum with only `model` and `acceleration`: the simulator's general path.
struct Opaque(InvertedPendulum<f64>);

impl Plant<f64> for Opaque {
    fn model(&self, t: f64, x1: f64, x2: f64) -> dsmc_core::Model<f64> {
        self.0.model(t, x1, x2)
    }

    fn acceleration(&self, t: f64, x1: f64, x2: f64, u: f64) -> f64 {
        self.0.acceleration(t, x1, x2, u)
    }
}

#[test]
fn affine_acceleration_is_the_acceleration_bit_for_bit() {
    let p = InvertedPendulum::<f64>::paper();
    for &(t, x1, x2) in &[(0.0, 0.5, -1.0), (0.37, -1.3, 2.5), (7.9, 0.0, 0.0), (1e4, 3.0, -40.0)] {
        let affine = p.affine_acceleration(t, x1, x2).expect("the pendulum is affine in u");
        let (model, shared) = p.model_and_acceleration(t, x1, x2);
        let model = model.expect("the pendulum gives its model with the acceleration");
        assert_eq!(model, p.model(t, x1, x2));
        assert_eq!(shared, Some(affine));
        for &u in &[0.0, -7.5, 1e3, 3.1e-9] {
            assert_eq!(
                affine.at(u).to_bits(),
                p.acceleration(t, x1, x2, u).to_bits(),
                "at {t}, {x1}, {x2}, {u}"
            );
        }
        // The time terms, shared by a simulator at one instant, are d's: 0.2 cos(pi t), 0.1 sin(1.5 t).
        let time = p.time_terms(t);
        assert_eq!(time.t, t);
        assert!((time.values[0] - 0.2 * (std::f64::consts::PI * t).cos()).abs() <= 1e-15);
        assert!((time.values[1] - 0.1 * (1.5 * t).sin()).abs() <= 1e-15);
        assert_eq!(p.model_and_acceleration_with(&time, x1, x2), (Some(model), shared));
        for &u in &[0.0, -7.5, 1e3] {
            assert_eq!(
                p.acceleration_with(&time, x1, x2, u).to_bits(),
                p.acceleration(t, x1, x2, u).to_bits()
            );
        }
        // Affine in u: the parts are f, b and the disturbance at u = 0 and its slope.
        assert_eq!(affine.f, model.f);
        assert_eq!(affine.b, model.b);
        let d = p.disturbance;
        assert!((affine.d0 - d.eval(t, x1, 0.0)).abs() <= 1e-15);
        assert!((affine.d1 - (d.eval(t, x1, 1.0) - d.eval(t, x1, 0.0))).abs() <= 1e-15);
    }
}

/// Every sample's (x1, x2, u) and the final state of the paper's loop on `plant`.
fn sampled_run<P: Plant<f64>>(plant: &P, sim: &dsmc_core::SimConfig<f64>) -> (Vec<[f64; 3]>, [f64; 2]) {
    let mut controller = dsmc_core::Controller::new(dsmc_core::Config::paper(1.0)).unwrap();
    let mut log = Vec::new();
    let end = dsmc_core::simulate(&mut controller, plant, &Sine::paper(), [0.5, -1.0], sim, |s| {
        log.push([s.x1, s.x2, s.output.u]);
    })
    .unwrap();
    (log, end)
}

#[test]
fn sampled_simulation_shares_the_acceleration_without_changing_a_bit() {
    use dsmc_core::{AccelerationSource, Mode, SimConfig};
    let cases = [
        (AccelerationSource::Measured, 1),
        (AccelerationSource::Nominal, 1),
        (AccelerationSource::Measured, 3),
    ];
    for (source, substeps) in cases {
        let sim = SimConfig::over(3.0, 1e-3, Mode::Sampled { plant_substeps: substeps }, source).unwrap();
        let shared = sampled_run(&InvertedPendulum::paper(), &sim);
        let general = sampled_run(&Opaque(InvertedPendulum::paper()), &sim);
        assert_eq!(shared, general, "{source:?}, {substeps} substeps");
    }
}
