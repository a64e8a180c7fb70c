//! The two-link arm: its analytic partials against finite differences, its dynamics against the
//! Lagrangian written from the kinematics of the two centres of mass, energy conservation under
//! RK4, the mass matrix, and f32 against f64.

use std::f64::consts::PI;

use dsmc_core::plant::{ArmDisturbance, Link, MultiModel, MultiPlant};
use dsmc_core::sim::rk4;
use dsmc_core::{Error, TwoLinkArm};
use nalgebra::{Matrix2, Vector2};

/// The standard arm with the disturbance switched off.
fn standard() -> TwoLinkArm<f64> {
    TwoLinkArm { disturbance: ArmDisturbance::none(), ..TwoLinkArm::standard() }
}

/// An arm with every parameter different, so a swapped m1/m2 or lc1/lc2 cannot cancel out.
fn lopsided() -> TwoLinkArm<f64> {
    TwoLinkArm::new(
        Link { mass: 2.3, length: 0.6, com: 0.21, inertia: 0.07 },
        Link { mass: 0.9, length: 0.45, com: 0.17, inertia: 0.02 },
        9.81,
        ArmDisturbance::none(),
    )
    .expect("physical parameters")
}

/// Kinetic and potential energy from the positions and velocities of the two centres of mass
/// (q1 from the horizontal, q2 relative, gravity along -y): independent of the crate's M, C, g.
fn kinematic_energy(arm: &TwoLinkArm<f64>, q: [f64; 2], v: [f64; 2]) -> (f64, f64) {
    let (a, b) = (&arm.link1, &arm.link2);
    let (q12, v12) = (q[0] + q[1], v[0] + v[1]);
    let (x1d, y1d) = (-a.com * q[0].sin() * v[0], a.com * q[0].cos() * v[0]);
    let x2d = -a.length * q[0].sin() * v[0] - b.com * q12.sin() * v12;
    let y2d = a.length * q[0].cos() * v[0] + b.com * q12.cos() * v12;
    let kinetic = 0.5 * a.mass * (x1d * x1d + y1d * y1d)
        + 0.5 * a.inertia * v[0] * v[0]
        + 0.5 * b.mass * (x2d * x2d + y2d * y2d)
        + 0.5 * b.inertia * v12 * v12;
    let height1 = a.com * q[0].sin();
    let height2 = a.length * q[0].sin() + b.com * q12.sin();
    (kinetic, arm.gravity * (a.mass * height1 + b.mass * height2))
}

fn v2(x: [f64; 2]) -> Vector2<f64> {
    Vector2::new(x[0], x[1])
}

/// f and B as six numbers.
fn outputs(m: &MultiModel<f64, 2>) -> [f64; 6] {
    [m.f.x, m.f.y, m.b.m11, m.b.m12, m.b.m21, m.b.m22]
}

/// The model's partials of the six outputs with respect to state variable j (q1, q2, q1', q2').
fn analytic(m: &MultiModel<f64, 2>, j: usize) -> [f64; 6] {
    let (df, db) =
        if j < 2 { (m.df_dx1.column(j), m.db_dx1[j]) } else { (m.df_dx2.column(j - 2), m.db_dx2[j - 2]) };
    [df[0], df[1], db.m11, db.m12, db.m21, db.m22]
}

fn states() -> Vec<[f64; 4]> {
    let mut out = Vec::new();
    for &q1 in &[-2.5, -PI / 2.0, -0.4, 0.0, 0.7, 2.2] {
        for &q2 in &[-2.8, -1.3, 0.0, 0.4, 1.9, PI] {
            for &(v1, v2) in &[(0.0, 0.0), (1.5, -2.0), (-3.0, 0.5), (0.8, 2.6)] {
                out.push([q1, q2, v1, v2]);
            }
        }
    }
    out
}

#[test]
fn partials_match_central_differences() {
    // Central difference at step h: error h^2/6 |F'''| (truncation) + eps |F| / h (rounding of the
    // two evaluations, each good to a few eps |F|). |F'''| is estimated per entry by the five-point
    // third difference at H = 1e-2 (its own error O(H^2) relative, rounding eps |F| / H^3 ~ 1e-9),
    // and the tolerance is 4x that bound plus 16 eps |F|_max / h.
    let (h, big_h, eps) = (1e-5, 1e-2, f64::EPSILON);
    let mut worst_ratio: f64 = 0.0;
    let mut largest_tolerance: f64 = 0.0;
    for arm in [standard(), lopsided()] {
        let eval = |x: [f64; 4]| outputs(&arm.model(0.0, &v2([x[0], x[1]]), &v2([x[2], x[3]])));
        for x in states() {
            let m = arm.model(0.0, &v2([x[0], x[1]]), &v2([x[2], x[3]]));
            let scale = outputs(&m).iter().fold(1.0_f64, |a, v| a.max(v.abs()));
            for j in 0..4 {
                let at = |d: f64| {
                    let mut y = x;
                    y[j] += d;
                    eval(y)
                };
                let (p, n) = (at(h), at(-h));
                let (p1, n1, p2, n2) = (at(big_h), at(-big_h), at(2.0 * big_h), at(-2.0 * big_h));
                let want = analytic(&m, j);
                for i in 0..6 {
                    let fd = (p[i] - n[i]) / (2.0 * h);
                    let third = (p2[i] - 2.0 * p1[i] + 2.0 * n1[i] - n2[i]) / (2.0 * big_h.powi(3));
                    let tol = 4.0 * (h * h / 6.0 * third.abs()) + 16.0 * eps * scale / h;
                    let err = (fd - want[i]).abs();
                    assert!(
                        err <= tol,
                        "d(output {i})/d(x {j}) at {x:?}: analytic {} fd {fd} err {err:e} tol {tol:e}",
                        want[i]
                    );
                    worst_ratio = worst_ratio.max(err / tol);
                    largest_tolerance = largest_tolerance.max(tol / (1.0 + want[i].abs()));
                }
            }
            // Time-invariant: the model at another time is the same, df/dt = dB/dt = 0.
            let later = arm.model(3.7, &v2([x[0], x[1]]), &v2([x[2], x[3]]));
            assert_eq!(later, m);
            assert_eq!(m.df_dt, Vector2::zeros());
            assert_eq!(m.db_dt, Matrix2::zeros());
        }
    }
    // The check has teeth: no tolerance exceeds 1e-6 of its partial (plus 1e-6 absolute), while a
    // dropped or mis-signed term changes a partial by O(0.1) or more.
    assert!(largest_tolerance < 1e-6, "largest relative tolerance {largest_tolerance:e}");
    println!("worst err/tol {worst_ratio:.3}, largest tol/(1+|partial|) {largest_tolerance:e}");
}

#[test]
fn dynamics_are_the_euler_lagrange_equations_of_the_kinematic_lagrangian() {
    // d/dt dT/dq' - dT/dq + dV/dq = tau + tau_d, with T, V from `kinematic_energy` and every
    // derivative by central differences. T is quadratic in q', so dT/dq' = p = M(q) q' is exact at
    // any step hv up to rounding. Its rate along the tangent (q', q''), p(q + s q', q' + s q''), errs
    // by h^2/6 |M'''(q')^3 q' + 3 M''(q')^2 q''| <= 1.7e-11 * 4e3 (|q'| <= 3, |q''| <= 300 on this
    // grid, |M''|, |M'''| <= p2 <= 0.5) ~ 7e-8 N m; rounding adds eps |p| / h ~ 1e-10. Tolerance:
    // 1e-6 N m, against torques of ~20 N m.
    let (hv, h) = (0.5, 1e-5);
    let friction = ArmDisturbance {
        amplitude: Vector2::new(0.7, -0.4),
        frequency: Vector2::new(2.0, 5.0),
        viscous: Vector2::new(0.3, 0.12),
        coulomb: Vector2::new(0.5, 0.2),
        coulomb_width: 0.05,
    };
    let mut worst: f64 = 0.0;
    for base in [standard(), lopsided()] {
        for disturbance in [ArmDisturbance::none(), ArmDisturbance::standard(), friction] {
            let arm = TwoLinkArm { disturbance, ..base };
            let momentum = |q: [f64; 2], v: [f64; 2]| -> [f64; 2] {
                core::array::from_fn(|i| {
                    let (mut p, mut n) = (v, v);
                    p[i] += hv;
                    n[i] -= hv;
                    (kinematic_energy(&arm, q, p).0 - kinematic_energy(&arm, q, n).0) / (2.0 * hv)
                })
            };
            let lagrangian = |q: [f64; 2], v: [f64; 2]| {
                let (t, v_) = kinematic_energy(&arm, q, v);
                t - v_
            };
            for x in states() {
                let (q, v, t) = ([x[0], x[1]], [x[2], x[3]], 0.9);
                let u = [3.0 * x[1] - 1.0, 2.0 * x[0] + 0.5];
                let a = arm.acceleration(t, &v2(q), &v2(v), &v2(u));
                // d/dt of the momentum along the trajectory's tangent (q', q'').
                let along =
                    |s: f64| momentum([q[0] + s * v[0], q[1] + s * v[1]], [v[0] + s * a.x, v[1] + s * a.y]);
                let (p, n) = (along(h), along(-h));
                for i in 0..2 {
                    let (mut qp, mut qn) = (q, q);
                    qp[i] += h;
                    qn[i] -= h;
                    let dl_dq = (lagrangian(qp, v) - lagrangian(qn, v)) / (2.0 * h);
                    let dp_dt = (p[i] - n[i]) / (2.0 * h);
                    let rate = v[i];
                    let (amp, freq, visc, coul) = [
                        (
                            disturbance.amplitude.x,
                            disturbance.frequency.x,
                            disturbance.viscous.x,
                            disturbance.coulomb.x,
                        ),
                        (
                            disturbance.amplitude.y,
                            disturbance.frequency.y,
                            disturbance.viscous.y,
                            disturbance.coulomb.y,
                        ),
                    ][i];
                    let tau_d = amp * (freq * t).sin()
                        - visc * rate
                        - coul * (rate / disturbance.coulomb_width).tanh();
                    let residual = dp_dt - dl_dq - u[i] - tau_d;
                    assert!(residual.abs() < 1e-6, "joint {i} at {x:?}: residual {residual:e}");
                    worst = worst.max(residual.abs());
                }
            }
        }
    }
    println!("worst Euler-Lagrange residual {worst:e} N m");
}

#[test]
fn mass_matrix_is_the_kinetic_energy_and_b_is_its_inverse() {
    for arm in [standard(), lopsided()] {
        for x in states() {
            let q = [x[0], x[1]];
            let t = |v: [f64; 2]| kinematic_energy(&arm, q, v).0;
            let m = arm.mass_matrix(&v2(q));
            // T = q'^T M q' / 2 is quadratic: its coefficients recovered exactly up to rounding.
            let m12 = t([1.0, 1.0]) - t([1.0, 0.0]) - t([0.0, 1.0]);
            let want = Matrix2::new(2.0 * t([1.0, 0.0]), m12, m12, 2.0 * t([0.0, 1.0]));
            assert!((m - want).abs().max() < 1e-14, "M at {q:?}: {m} vs {want}");
            let model = arm.model(0.0, &v2(q), &v2([x[2], x[3]]));
            // B M = I, to the conditioning of M (< 100 here) times eps.
            assert!((model.b * m - Matrix2::identity()).abs().max() < 1e-13);
            // f = -M^-1 (C q' + g) with the public C and g.
            let v = v2([x[2], x[3]]);
            let f = -(model.b * (arm.coriolis_matrix(&v2(q), &v) * v + arm.gravity_torque(&v2(q))));
            assert!((model.f - f).abs().max() < 1e-12);
            let (kin, pot) = kinematic_energy(&arm, q, [x[2], x[3]]);
            assert!((arm.energy(&v2(q), &v) - (kin + pot)).abs() < 1e-12);
            // Nominal model + input = true acceleration when tau_d = 0.
            let u = v2([1.3, -0.6]);
            let a = arm.acceleration(2.0, &v2(q), &v, &u);
            assert!((a - (model.f + model.b * u)).abs().max() < 1e-12);
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_over_a_grid() {
    for arm in [standard(), lopsided()] {
        let floor = arm.min_determinant();
        assert!(floor > 0.0);
        for i in 0..=48 {
            for j in 0..=48 {
                let q = v2([-PI + PI * f64::from(i) / 24.0, -PI + PI * f64::from(j) / 24.0]);
                let m = arm.mass_matrix(&q);
                assert_eq!(m.m12, m.m21, "symmetric at {q}");
                assert_eq!(m, arm.mass_matrix(&v2([q.x + 1.0, q.y])), "independent of q1");
                let det = m.m11 * m.m22 - m.m12 * m.m21;
                assert!(m.m11 > 0.0 && det > 0.0, "positive definite at {q}");
                let eig = m.symmetric_eigenvalues();
                assert!(eig.min() > 0.0);
                // det M >= min_determinant, and equals it plus (p2 s2)^2: the closed form.
                let p2 = arm.link2.mass * arm.link1.length * arm.link2.com;
                let closed = floor + (p2 * q.y.sin()).powi(2);
                assert!(det >= floor * (1.0 - 1e-13) && (det - closed).abs() < 1e-14 * m.norm().powi(2));
            }
        }
    }
    let s = TwoLinkArm::<f64>::standard();
    assert!((s.min_determinant() - 7.0 / 36.0).abs() < 1e-15);
}

#[test]
fn christoffel_coriolis_makes_m_dot_minus_2c_skew() {
    // Mdot = dM/dq2 q2' by central difference (M is trigonometric: error h^2/6 p2 |q2'| ~ 1e-11).
    let h = 1e-5;
    for arm in [standard(), lopsided()] {
        for x in states() {
            let (q, v) = (v2([x[0], x[1]]), v2([x[2], x[3]]));
            let m_dot = (arm.mass_matrix(&(q + h * v)) - arm.mass_matrix(&(q - h * v))) / (2.0 * h);
            let n = m_dot - 2.0 * arm.coriolis_matrix(&q, &v);
            assert!((n + n.transpose()).abs().max() < 1e-9, "not skew at {x:?}: {n}");
        }
    }
}

/// Max |E(t) - E(0)| over `t_final` with RK4 at `dt`, tau = tau_d = 0, and the energy from the
/// kinematics (not the crate's M).
fn energy_drift(arm: &TwoLinkArm<f64>, x0: [f64; 4], dt: f64, t_final: f64) -> (f64, f64) {
    let energy = |x: &[f64; 4]| {
        let (t, v) = kinematic_energy(arm, [x[0], x[1]], [x[2], x[3]]);
        t + v
    };
    let e0 = energy(&x0);
    let (mut x, mut drift) = (x0, 0.0_f64);
    let steps = (t_final / dt).round() as usize;
    for k in 0..steps {
        x = rk4(dt * k as f64, &x, dt, |t, x| {
            let a = arm.acceleration(t, &v2([x[0], x[1]]), &v2([x[2], x[3]]), &Vector2::zeros());
            Ok::<_, core::convert::Infallible>([x[2], x[3], a.x, a.y])
        })
        .expect("infallible");
        drift = drift.max((energy(&x) - e0).abs());
    }
    (drift, e0)
}

#[test]
fn energy_is_conserved_without_input_disturbance_or_friction() {
    // RK4 errs by O(dt^5) per step in any smooth invariant, so by ~ t_final dt^4 / tau^5 E in total,
    // where tau is the arm's fastest time scale; swinging through the folded pose at up to ~6 rad/s,
    // 1 / tau <= 10 / s, giving 10 s * (1e-3 s)^4 * (10 / s)^5 E = 1e-6 E at dt = 1e-3 s. A model
    // that did not conserve energy (a wrong Coriolis or gravity term) would drift by O(E) regardless
    // of dt; so the test also asks that halving dt divides the drift by about 2^4 = 16.
    let t_final = 10.0;
    for (arm, x0) in [(standard(), [-0.6, 1.1, 2.0, -3.0]), (lopsided(), [0.4, -2.0, -1.5, 4.0])] {
        let (coarse, e0) = energy_drift(&arm, x0, 2e-3, t_final);
        let (fine, _) = energy_drift(&arm, x0, 1e-3, t_final);
        let (kin, pot) = kinematic_energy(&arm, [x0[0], x0[1]], [x0[2], x0[3]]);
        let scale = kin + pot.abs() + arm.gravity * (arm.link1.mass + arm.link2.mass) * 2.0;
        println!("E0 {e0:.4} J scale {scale:.2} J: drift {coarse:e} (dt 2e-3), {fine:e} (dt 1e-3)");
        assert!(fine < 1e-6 * scale, "drift {fine:e} J over {t_final} s");
        let ratio = coarse / fine;
        assert!((8.0..32.0).contains(&ratio), "drift ratio {ratio} for dt 2e-3 / 1e-3, expected ~16");
    }
}

#[test]
fn viscous_friction_only_removes_energy() {
    // dE/dt = -q'^T F_v q' <= 0: with RK4's per-step energy error ~1e-13 J, each step may at most
    // gain that much.
    let mut arm = standard();
    arm.disturbance.viscous = Vector2::new(0.4, 0.15);
    let energy = |x: &[f64; 4]| arm.energy(&v2([x[0], x[1]]), &v2([x[2], x[3]]));
    let (mut x, dt) = ([-0.6, 1.1, 2.0, -3.0], 1e-3);
    let e0 = energy(&x);
    let mut last = e0;
    for k in 0..5000 {
        x = rk4(dt * k as f64, &x, dt, |t, x| {
            let a = arm.acceleration(t, &v2([x[0], x[1]]), &v2([x[2], x[3]]), &Vector2::zeros());
            Ok::<_, core::convert::Infallible>([x[2], x[3], a.x, a.y])
        })
        .expect("infallible");
        let e = energy(&x);
        assert!(e <= last + 1e-10, "energy rose at step {k}: {last} -> {e}");
        last = e;
    }
    assert!(last < e0 - 1.0, "friction removed only {} J", e0 - last);
}

#[test]
fn f32_agrees_with_f64() {
    // Both evaluate the same f32-representable states. Each output is a chain of ~100 flops and two
    // sin_cos on parameters rounded to f32 (9.81, 1/12: relative error eps32 / 2 each); det M carries
    // no cancellation, so M^-1 keeps a few eps32 of relative error, and every output errs by at most
    // ~ (number of terms) eps32 times the magnitude of its largest term. The tolerance is
    // 16 eps32 (1.9e-6) relative to the largest magnitude of that output over the grid, which bounds
    // those terms here (the cancellation inside f is at most a factor ~10 of it); measured: 2.4 eps32.
    let (a32, a64) = (TwoLinkArm::<f32>::standard(), TwoLinkArm::<f64>::standard());
    let flat = |m: &MultiModel<f64, 2>| -> Vec<f64> {
        let mut v: Vec<f64> =
            m.f.iter().chain(m.b.iter()).chain(m.df_dx1.iter()).chain(m.df_dx2.iter()).copied().collect();
        v.extend(m.db_dx1[1].iter());
        v
    };
    let widen = |m: &MultiModel<f32, 2>| MultiModel::<f64, 2> {
        f: m.f.cast(),
        b: m.b.cast(),
        df_dx1: m.df_dx1.cast(),
        df_dx2: m.df_dx2.cast(),
        df_dt: m.df_dt.cast(),
        db_dx1: [m.db_dx1[0].cast(), m.db_dx1[1].cast()],
        db_dx2: [m.db_dx2[0].cast(), m.db_dx2[1].cast()],
        db_dt: m.db_dt.cast(),
    };
    let mut pairs = Vec::new();
    for x in states() {
        let x32 = x.map(|v| v as f32);
        let x64 = x32.map(f64::from);
        let m32 = a32.model(0.0, &Vector2::new(x32[0], x32[1]), &Vector2::new(x32[2], x32[3]));
        let m64 = a64.model(0.0, &v2([x64[0], x64[1]]), &v2([x64[2], x64[3]]));
        let acc32 = a32.acceleration(
            0.5,
            &Vector2::new(x32[0], x32[1]),
            &Vector2::new(x32[2], x32[3]),
            &Vector2::new(1.0, -2.0),
        );
        let acc64 = a64.acceleration(0.5, &v2([x64[0], x64[1]]), &v2([x64[2], x64[3]]), &v2([1.0, -2.0]));
        let (mut lo, mut hi) = (flat(&widen(&m32)), flat(&m64));
        lo.extend(acc32.cast::<f64>().iter());
        hi.extend(acc64.iter());
        pairs.push((lo, hi));
    }
    let n = pairs[0].1.len();
    let scale: Vec<f64> = (0..n).map(|i| pairs.iter().fold(0.0_f64, |a, p| a.max(p.1[i].abs()))).collect();
    let tol = 16.0 * f64::from(f32::EPSILON);
    let mut worst: f64 = 0.0;
    for (lo, hi) in &pairs {
        for i in 0..n {
            let rel = (lo[i] - hi[i]).abs() / scale[i].max(f64::MIN_POSITIVE);
            worst = worst.max(rel);
            assert!(
                rel < tol,
                "output {i}: f32 {} vs f64 {} (relative to scale {}: {rel:e})",
                lo[i],
                hi[i],
                scale[i]
            );
        }
    }
    println!("worst f32 error {worst:e} of scale ({:.1} eps32)", worst / f64::from(f32::EPSILON));
}

#[test]
fn disturbance_torque_is_its_formula() {
    let d = ArmDisturbance::<f64>::standard();
    assert_eq!(d.viscous, Vector2::zeros());
    assert_eq!(d.coulomb, Vector2::zeros());
    let t = 0.37;
    let tau = d.torque(t, &v2([2.0, -1.0]));
    assert!((tau.x - (PI * t).sin()).abs() < 1e-15 && (tau.y - 0.5 * (1.5 * t).sin()).abs() < 1e-15);
    // Ideal Coulomb friction with zero width: sgn, and sgn(0) = 0.
    let ideal =
        ArmDisturbance { coulomb: Vector2::new(0.5, 0.2), coulomb_width: 0.0, ..ArmDisturbance::none() };
    assert_eq!(ideal.torque(1.0, &v2([0.0, -3.0])), v2([0.0, 0.2]));
    assert_eq!(ArmDisturbance::<f64>::none().torque(1.0, &v2([5.0, -3.0])), Vector2::zeros());
}

#[test]
fn new_validates_and_bad_fields_give_nan_not_a_panic() {
    let rod = Link::uniform_rod(1.0, 1.0);
    let ok = |l1: Link<f64>, l2: Link<f64>| TwoLinkArm::new(l1, l2, 9.81, ArmDisturbance::none());
    assert!(ok(rod, rod).is_ok());
    assert_eq!(ok(Link { mass: 0.0, ..rod }, rod), Err(Error::NotPositive("link1.mass")));
    assert_eq!(ok(rod, Link { length: f64::NAN, ..rod }), Err(Error::NonFinite("link2.length")));
    assert_eq!(ok(rod, Link { inertia: -0.1, ..rod }), Err(Error::Negative("link2.inertia")));
    assert_eq!(TwoLinkArm::new(rod, rod, -1.0, ArmDisturbance::none()), Err(Error::Negative("gravity")));
    let sticky = ArmDisturbance { viscous: Vector2::new(0.1, -0.1), ..ArmDisturbance::none() };
    assert_eq!(TwoLinkArm::new(rod, rod, 9.81, sticky), Err(Error::Negative("disturbance.viscous")));
    // A point mass on the shoulder axis and a point-mass link 2: M is singular with the arm straight.
    let point = Link { com: 0.0, inertia: 0.0, ..rod };
    let tip = Link { com: 1.0, inertia: 0.0, ..rod };
    assert_eq!(ok(point, tip), Err(Error::NotPositive("min_determinant (mass-matrix determinant)")));
    // Set by hand anyway: NaN where M is singular (the controller reports it), finite elsewhere.
    let arm = TwoLinkArm { link1: point, link2: tip, ..standard() };
    let singular = arm.model(0.0, &v2([0.2, 0.0]), &v2([0.0, 0.0]));
    assert!(singular.f.iter().chain(singular.b.iter()).all(|v| v.is_nan()));
    assert!(
        arm.acceleration(0.0, &v2([0.2, 0.0]), &Vector2::zeros(), &Vector2::zeros())
            .iter()
            .all(|v| v.is_nan())
    );
    let bent = arm.model(0.0, &v2([0.2, 0.5]), &v2([0.0, 0.0]));
    assert!(bent.f.iter().chain(bent.b.iter()).all(|v| v.is_finite()));
    // The standard arm's constructor passes its own validation.
    let s = TwoLinkArm::<f64>::standard();
    assert_eq!(TwoLinkArm::new(s.link1, s.link2, s.gravity, s.disturbance), Ok(s));
}
