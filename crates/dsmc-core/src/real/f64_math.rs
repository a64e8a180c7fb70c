//! sin and cos together in f64, for the simulator's hot path on a host.
//!
//! A sample of the paper's loop evaluates sin/cos nine times (sin_cos of the pendulum's angle at
//! four RK4 stages and of the reference's phase; the disturbance's cos(pi t) and sin(1.5 t) at two
//! instants, t + h/2 and t + h); glibc's `sincos`, `sin` and `cos` take about 115, 81 and 87
//! instructions a call, two thirds of the sample. This one takes about 40 for both:
//! a Cody-Waite reduction by pi/2 carried in two doubles, then fdlibm's minimax polynomials of sin
//! and cos on |r| <= pi/4 with the reduction's tail folded in. Within 1 ulp of libm over |x| <= 1e6
//! at the 1.5 million points `tests/f64_math.rs` tries (1.1e-16 absolute); outside, libm.

/// pi/2 = P1 + P2 + P2_TAIL: P1 and P2 hold 33 bits each, so k P1 and k P2 are exact for
/// |k| < 2^20; P2_TAIL is the rest, rounded.
const P1: f64 = 1.570_796_326_734_125_6;
const P2: f64 = 6.077_100_506_303_966e-11;
const P2_TAIL: f64 = 2.022_266_248_795_950_6e-21;

/// The range of the reduction: |x| <= 1e6 (k below 2^20 with room to spare).
pub const SIN_COS_RANGE: f64 = 1e6;

/// fdlibm's minimax coefficients of sin r = r + S1 r^3 + ... + S6 r^13 on |r| <= pi/4.
const S: [f64; 6] = [
    -1.666_666_666_666_663_2e-1,
    8.333_333_333_322_49e-3,
    -1.984_126_982_985_795e-4,
    2.755_731_370_707_006_8e-6,
    -2.505_076_025_340_686_3e-8,
    1.589_690_995_211_55e-10,
];

/// fdlibm's minimax coefficients of cos r = 1 - r^2 / 2 + C1 r^4 + ... + C6 r^14 on |r| <= pi/4.
const C: [f64; 6] = [
    4.166_666_666_666_66e-2,
    -1.388_888_888_887_411e-3,
    2.480_158_728_947_673e-5,
    -2.755_731_435_139_066_3e-7,
    2.087_572_321_298_175e-9,
    -1.135_964_755_778_819_5e-11,
];

/// sin(r + tail) for |r| <= pi/4 and |tail| tiny against r.
#[inline(always)]
fn sin_kernel(r: f64, tail: f64) -> f64 {
    let z = r * r;
    let v = z * r;
    let p = S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])));
    // sin(r + t) = sin r + t cos r, cos r ~ 1 - r^2 / 2 at the tail's size.
    r - ((z * (0.5 * tail - v * p) - tail) - v * S[0])
}

/// cos(r + tail) for |r| <= pi/4 and |tail| tiny against r.
#[inline(always)]
fn cos_kernel(r: f64, tail: f64) -> f64 {
    let z = r * r;
    let p = z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
    let half = 0.5 * z;
    let w = 1.0 - half;
    // w + ((1 - w) - half) is 1 - z/2 to twice the precision; cos(r + t) = cos r - t sin r.
    w + (((1.0 - w) - half) + (z * p - r * tail))
}

/// 1.5 * 2^52: adding it rounds a double of magnitude below 2^51 to an integer, whose low bits
/// then hold that integer in two's complement.
const TO_INTEGER: f64 = 6_755_399_441_055_744.0;

/// x = k pi/2 + (r + tail) with |r| <= pi/4 (about), for |x| <= 1e6; `None` outside or for NaN.
#[inline(always)]
fn reduce(x: f64) -> Option<(u32, f64, f64)> {
    // Written so that NaN fails it too.
    let in_range = x.abs() <= SIN_COS_RANGE;
    if !in_range {
        return None;
    }
    let shifted = x * core::f64::consts::FRAC_2_PI + TO_INTEGER;
    let kf = shifted - TO_INTEGER;
    // x - k P1 is exact (Sterbenz); subtracting k P2 (exact) as a two-sum keeps what rounds off.
    let a = x - kf * P1;
    let b = kf * P2;
    let r = a - b;
    let tail = ((a - r) - b) - kf * P2_TAIL;
    // Renormalized, so that the tail lies within half an ulp of r, as the kernels assume (a zero
    // tail leaves r as it is: -0 + 0 would lose sin(-0) = -0).
    if tail == 0.0 {
        return Some((shifted.to_bits() as u32, r, tail));
    }
    let sum = r + tail;
    Some((shifted.to_bits() as u32, sum, tail - (sum - r)))
}

/// (sin x, cos x) for |x| <= 1e6; `None` outside (or for a non-finite x).
#[inline]
pub fn sin_cos(x: f64) -> Option<(f64, f64)> {
    let (k, r, tail) = reduce(x)?;
    let (s, c) = (sin_kernel(r, tail), cos_kernel(r, tail));
    Some(match k & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    })
}

/// sin x alone for |x| <= 1e6 (one polynomial, the quadrant's); `None` outside.
#[inline]
pub fn sin(x: f64) -> Option<f64> {
    let (k, r, tail) = reduce(x)?;
    let v = if k & 1 == 0 { sin_kernel(r, tail) } else { cos_kernel(r, tail) };
    Some(if k & 2 == 0 { v } else { -v })
}

/// cos x alone for |x| <= 1e6 (one polynomial, the quadrant's); `None` outside.
#[inline]
pub fn cos(x: f64) -> Option<f64> {
    let (k, r, tail) = reduce(x)?;
    let v = if k & 1 == 0 { cos_kernel(r, tail) } else { sin_kernel(r, tail) };
    Some(if k.wrapping_add(1) & 2 == 0 { v } else { -v })
}
