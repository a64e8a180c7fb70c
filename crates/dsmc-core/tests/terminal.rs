//! The terminal function (eq. 7-10) against the systems it must solve and its boundary conditions.

use dsmc_core::TerminalFunction;
use dsmc_core::terminal::COEFFICIENTS;
use nalgebra::{Matrix3, Vector3};

/// Solves (8)-(10) anew: column j of the printed a_ij is the solution for e0^(j).
#[test]
fn coefficients_solve_equations_8_to_10_and_equal_the_printed_values() {
    let m = Matrix3::new(1.0, 1.0, 1.0, 3.0, 4.0, 5.0, 6.0, 12.0, 20.0);
    let rhs = [Vector3::new(-1.0, 0.0, 0.0), Vector3::new(-1.0, -1.0, 0.0), Vector3::new(-0.5, -1.0, -1.0)];
    let printed: [[f64; 3]; 3] = [[-10.0, 15.0, -6.0], [-6.0, 8.0, -3.0], [-1.5, 1.5, -0.5]];
    let lu = m.lu();
    for j in 0..3 {
        let a = lu.solve(&rhs[j]).expect("(8)-(10) are regular");
        for i in 0..3 {
            assert!((a[i] - printed[j][i]).abs() < 1e-12, "a_{i}{j} = {}", a[i]);
            assert_eq!(COEFFICIENTS[i][j], printed[j][i]);
        }
    }
}

const CASES: [(f64, f64, f64, f64); 4] =
    [(0.5, -1.5, 3.0, 1.0), (-0.2, 0.7, -9.0, 2.0), (1e-3, 0.0, 0.0, 0.25), (0.0, 0.0, 25.0, 3.5)];

#[test]
fn starts_at_the_initial_errors_and_vanishes_with_two_derivatives_at_t() {
    for (e0, e1, e2, t) in CASES {
        let l = TerminalFunction::new(e0, e1, e2, t);
        let at0 = l.eval(0.0);
        assert!((at0.l - e0).abs() < 1e-15 && (at0.l1 - e1).abs() < 1e-15 && (at0.l2 - e2).abs() < 1e-14);
        // Just before T the polynomial itself must be ~0 (its value at T is exactly zero).
        let tol = 1e-12 * (e0.abs() + e1.abs() * t + e2.abs() * t * t) / t.powi(2).min(1.0);
        let near = l.eval(t * (1.0 - 1e-15));
        assert!(near.l.abs() < tol && near.l1.abs() < tol && near.l2.abs() < tol, "{near:?} at T = {t}");
        assert_eq!(l.eval(t), Default::default());
        assert_eq!(l.eval(t + 1.0), Default::default());
    }
}

/// l', l'', l''' against central differences: truncation h^2/6 max|next derivative|, rounding eps/h.
#[test]
fn derivatives_match_central_differences() {
    let h = 1e-5;
    for (e0, e1, e2, t) in CASES {
        let l = TerminalFunction::new(e0, e1, e2, t);
        for k in 1..20 {
            let tau = t * f64::from(k) / 20.0;
            let (p, m, c) = (l.eval(tau + h), l.eval(tau - h), l.eval(tau));
            let scale = 1.0 + e0.abs() / t.powi(4) + e1.abs() / t.powi(3) + e2.abs() / t.powi(2);
            let tol = 1e-6 * scale * 60.0;
            assert!(((p.l - m.l) / (2.0 * h) - c.l1).abs() < tol);
            assert!(((p.l1 - m.l1) / (2.0 * h) - c.l2).abs() < tol);
            assert!(((p.l2 - m.l2) / (2.0 * h) - c.l3).abs() < tol);
        }
    }
}

#[test]
fn f32_matches_f64() {
    for (e0, e1, e2, t) in CASES {
        let (l64, l32) = (
            TerminalFunction::new(e0, e1, e2, t),
            TerminalFunction::new(e0 as f32, e1 as f32, e2 as f32, t as f32),
        );
        for k in 0..=20 {
            let tau = t * f64::from(k) / 21.0;
            let (a, b) = (l64.eval(tau), l32.eval(tau as f32));
            let scale = e0.abs() + e1.abs() + e2.abs();
            // A dozen rounding errors of f32 (eps 1.2e-7) on terms of size ~ scale * max(1, 60 / T^3).
            let tol = 1e-5 * scale * (1.0f64).max(60.0 / t.powi(3));
            assert!((a.l3 - f64::from(b.l3)).abs() < tol && (a.l - f64::from(b.l)).abs() < tol);
        }
    }
}

/// l, l', l'' start at e0, e0', e0'' exactly, subnormal ones included (s(0) = 0 exactly, Remark 2):
/// halving the smallest subnormal rounds to 0, so the fit keeps l''(0) itself.
#[test]
fn the_fit_starts_exactly_at_the_errors_even_subnormal_ones() {
    let tiny = f64::from_bits(1); // 5e-324
    for (e0, e1, e2) in
        [(tiny, -tiny, tiny), (0.0, 0.0, -tiny), (0.5, -1.0, 3.0 * tiny), (1e-310, 2e-310, -7e-310)]
    {
        let l = TerminalFunction::new(e0, e1, e2, 1.0).eval(0.0);
        assert_eq!((l.l, l.l1, l.l2), (e0, e1, e2));
        let restored =
            TerminalFunction::from_coefficients(TerminalFunction::new(e0, e1, 1.0, 1.0).coefficients(), 1.0);
        assert_eq!(restored.unwrap(), TerminalFunction::new(e0, e1, 1.0, 1.0));
    }
}

#[test]
fn restoring_coefficients_that_are_not_a_fit_is_an_error() {
    let fit = TerminalFunction::new(0.3, -1.2, 4.0, 1.5);
    assert_eq!(TerminalFunction::from_coefficients(fit.coefficients(), 1.5), Ok(fit));
    for k in 3..6 {
        let mut c = fit.coefficients();
        c[k] *= 1.0 + 1e-12;
        assert!(
            matches!(TerminalFunction::from_coefficients(c, 1.5), Err(dsmc_core::Error::OutOfRange { .. })),
            "a changed c{k} gives a quintic that does not vanish at T"
        );
    }
    // The same coefficients with another T are not that T's fit either.
    assert!(TerminalFunction::from_coefficients(fit.coefficients(), 2.0).is_err());
}
