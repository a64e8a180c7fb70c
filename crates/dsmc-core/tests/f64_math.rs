//! The f64 sin/cos of the simulator's hot path against the platform's libm (glibc's sin and cos
//! are correctly rounded in practice, so libm stands in for the exact value to half an ulp), over
//! the whole range it serves, the multiples of pi/4 where the reduction changes quadrant and the
//! zeros near multiples of pi/2 where the reduction cancels included.

use dsmc_core::real::f64_functions::{SIN_COS_RANGE, cos, sin, sin_cos};

/// The error of `value` in units in the last place of `exact` (an ulp of the larger of |exact|
/// and the smallest normal, so that values near a zero are judged absolutely there).
fn ulps(value: f64, exact: f64) -> f64 {
    let scale = exact.abs().max(f64::MIN_POSITIVE);
    (value - exact).abs() / (f64::EPSILON * 2f64.powi(scale.log2().floor() as i32))
}

/// A deterministic spread of points over [-range, range]: uniform, log-spaced near zero, and the
/// multiples of pi/4 with their neighbours.
fn points(range: f64) -> Vec<f64> {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out: Vec<f64> = (0..300_000).map(|_| (2.0 * uniform() - 1.0) * range).collect();
    out.extend((0..20_000).map(|_| (2.0 * uniform() - 1.0) * 100.0));
    out.extend((-300..=20).map(|e| 10f64.powf(e as f64 * 0.05)).flat_map(|x| [x, -x]));
    for k in (0..200_000).chain([636_619, 500_000, 123_457]) {
        let x = k as f64 * core::f64::consts::FRAC_PI_4;
        for y in [x, f64::from_bits(x.to_bits() + 1), f64::from_bits(x.to_bits().saturating_sub(1))] {
            out.extend([y, -y]);
        }
    }
    out.extend([0.0, -0.0, f64::MIN_POSITIVE, 5e-324]);
    out.retain(|x| x.abs() <= range);
    out
}

#[test]
fn sin_cos_is_within_one_ulp_of_libm_over_its_range() {
    let (mut worst_sin, mut worst_cos, mut worst_abs) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut above_one = 0;
    let all = points(SIN_COS_RANGE);
    for &x in &all {
        let (s, c) = sin_cos(x).expect("in range");
        let (es, ec) = (x.sin(), x.cos());
        above_one += usize::from(ulps(s, es) > 1.0 || ulps(c, ec) > 1.0);
        worst_sin = worst_sin.max(ulps(s, es));
        worst_cos = worst_cos.max(ulps(c, ec));
        worst_abs = worst_abs.max((s - es).abs()).max((c - ec).abs());
        assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "at {x}: {s}, {c}");
        assert_eq!((sin(x), cos(x)), (Some(s), Some(c)), "sin and cos alone are sin_cos's, at {x}");
    }
    eprintln!(
        "f64 sin_cos over {} points: max error {worst_sin:.3} ulp (sin), {worst_cos:.3} ulp (cos), {worst_abs:.2e} absolute; {above_one} points above 1 ulp",
        all.len()
    );
    // fdlibm's kernels are within 1 ulp of the true value and libm within half an ulp of it, so
    // the two are less than 1.5 ulp apart: as both are floats of one binade, at most 1 ulp; and 1
    // ulp of a value below 1 in magnitude is at most 2^-53 (1.1e-16) absolute.
    assert!(worst_sin <= 1.0 && worst_cos <= 1.0, "sin {worst_sin} ulp, cos {worst_cos} ulp");
    assert!(worst_abs <= 1.2e-16, "{worst_abs}");
}

#[test]
fn sin_cos_keeps_the_identities_and_falls_back_outside_its_range() {
    assert_eq!(sin_cos(0.0), Some((0.0, 1.0)));
    assert!(sin_cos(-0.0).is_some_and(|(s, c)| s.to_bits() == (-0.0f64).to_bits() && c == 1.0));
    for x in [0.3, 1.7, -2.9, 1234.5, -98_765.432_1] {
        let (s, c) = sin_cos(x).unwrap();
        assert!((s * s + c * c - 1.0).abs() <= 4.0 * f64::EPSILON, "at {x}");
        let (ns, nc) = sin_cos(-x).unwrap();
        assert_eq!((ns, nc), (-s, c), "odd sin, even cos at {x}");
    }
    for x in [SIN_COS_RANGE * 1.0001, -SIN_COS_RANGE * 2.0, f64::INFINITY, f64::NAN, 1e300] {
        assert!(sin_cos(x).is_none(), "{x}");
    }
    // Through the Real trait, outside the range is libm's.
    use dsmc_core::Real;
    assert_eq!(1e7_f64.fast_sin_cos(), (1e7_f64.sin(), 1e7_f64.cos()));
    assert!(f64::NAN.fast_sin().is_nan() && f64::INFINITY.fast_cos().is_nan());
}
