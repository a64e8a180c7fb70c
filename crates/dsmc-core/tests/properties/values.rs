//! Strategies: values across the whole f64 line (with the ones that break arithmetic), and
//! configurations across their whole valid range, extremes included, or spoiled in one field.

use dsmc_core::{Adaptation, Config, Discretization, DriftGuard, Gains, Real, Switching};
use proptest::prelude::*;

/// Values that break arithmetic: NaN, infinities, signed zeros, subnormals (f64's and f32's),
/// f32's and f64's extremes.
pub const SPECIAL: [f64; 24] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    5e-324,
    -5e-324,
    1e-310,
    f64::MIN_POSITIVE,
    1e-45,
    -1e-40,
    1.2e-38,
    1e-20,
    1e20,
    3.4e38,
    -3.5e38,
    1e200,
    -1e200,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN,
    1.0,
    -1.0,
];

/// One of [`SPECIAL`].
pub fn special() -> impl Strategy<Value = f64> {
    proptest::sample::select(&SPECIAL[..])
}

/// Log-uniform in [lo, hi] (0 < lo < hi).
pub fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..=hi.ln()).prop_map(move |l| l.exp().clamp(lo, hi))
}

/// A magnitude in [lo, hi], log-uniform, with either sign.
pub fn signed(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (log_uniform(lo, hi), any::<bool>()).prop_map(|(x, negative)| if negative { -x } else { x })
}

/// Any f64: moderate, huge or tiny, any bit pattern, or special.
pub fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -10.0..10.0f64,
        2 => signed(1e-30, 1e30),
        1 => any::<f64>(),
        2 => special(),
    ]
}

/// `tame` mostly, [`wild`] one time in `1 + odds`.
pub fn mostly(tame: impl Strategy<Value = f64>, odds: u32) -> impl Strategy<Value = f64> {
    prop_oneof![odds => tame, 1 => wild()]
}

/// A step: mostly 10 us to 0.1 s, sometimes anything.
pub fn dt() -> impl Strategy<Value = f64> {
    prop_oneof![8 => log_uniform(1e-5, 0.1), 1 => Just(1e-3), 1 => wild()]
}

/// A strictly positive gain across its whole valid range [1e-9, 1e9], edges included, with
/// moderate values weighted up so that closed loops also work.
pub fn gain() -> impl Strategy<Value = f64> {
    prop_oneof![
        5 => log_uniform(1e-9, 1e9),
        1 => proptest::sample::select(&[1e-9, 1e9][..]),
        4 => log_uniform(0.1, 100.0),
    ]
}

/// A non-negative setting: 0 or a gain.
pub fn setting() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 4 => gain()]
}

/// eta in (0, 1), its edges included.
pub fn eta() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => f64::MIN_POSITIVE..1.0,
        1 => proptest::sample::select(&[5e-324, 1e-9, 0.5, 0.6, 1.0 - f64::EPSILON][..]),
    ]
}

/// T across [1e-6, 1e6] s, edges included.
pub fn terminal_time() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => log_uniform(1e-6, 1e6),
        1 => proptest::sample::select(&[1e-6, 1e6][..]),
        3 => log_uniform(0.1, 10.0),
    ]
}

pub fn gains() -> impl Strategy<Value = Gains<f64>> {
    (gain(), gain(), gain(), gain(), gain(), setting(), setting(), eta())
        .prop_map(|(kp, ki, kd, g1, g2, gamma, kappa, eta)| Gains { kp, ki, kd, g1, g2, gamma, kappa, eta })
}

pub fn switching() -> impl Strategy<Value = Switching<f64>> {
    prop_oneof![1 => Just(Switching::Sign), 3 => gain().prop_map(|phi| Switching::Saturation { phi })]
}

/// Fixed, or adaptive with any drift guard (DriftGuard among them), chi^(0) <= max.
pub fn adaptation() -> impl Strategy<Value = Adaptation<f64>> {
    let adaptive = (gain(), setting(), setting(), proptest::option::of(gain()), 0.0..=1.0f64, setting())
        .prop_map(|(psi, dead_zone, leakage, max, fraction, chi_hat0)| {
            let chi_hat0 = max.map_or(chi_hat0, |m| m * fraction);
            Adaptation::Adaptive { psi, chi_hat0, guard: DriftGuard { dead_zone, leakage, max } }
        });
    prop_oneof![1 => setting().prop_map(|chi| Adaptation::Fixed { chi }), 3 => adaptive]
}

/// min_input_gain: the default, or anything > 0 up to 1e9.
pub fn min_input_gain() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => Just(Config::<f64>::default_min_input_gain()),
        2 => log_uniform(1e-12, 1e9),
        1 => proptest::sample::select(&[5e-324, 1e-300, 1e9][..]),
    ]
}

/// A configuration across the whole valid range.
pub fn config() -> impl Strategy<Value = Config<f64>> {
    let u0 = prop_oneof![3 => Just(0.0), 2 => signed(1e-12, 1e9), 1 => proptest::sample::select(&[1e9, -1e9, 5e-324][..])];
    let limits = (proptest::option::of(gain()), proptest::option::of(gain()), proptest::bool::ANY);
    (gains(), switching(), adaptation(), terminal_time(), u0, limits, min_input_gain()).prop_map(
        |(gains, switching, adaptation, terminal_time, u0, (limit, rate, implicit), min_input_gain)| Config {
            gains,
            switching,
            adaptation,
            terminal_time,
            u0,
            output_limit: limit.map(|l| l.max(u0.abs())),
            rate_limit: rate,
            discretization: if implicit { Discretization::Implicit } else { Discretization::Explicit },
            min_input_gain,
        },
    )
}

/// Values no strictly positive gain may take.
const BAD_GAIN: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    -1.0,
    5e-324,
    1e-10,
    9.9e-10,
    1.01e9,
    1e200,
    f64::MAX,
];
/// Values no non-negative setting may take.
const BAD_SETTING: [f64; 8] =
    [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -5e-324, -1.0, 1.01e9, 1e200, f64::MAX];

/// `config` with one field (`which`, by index) set to a value outside its documented range.
pub fn spoil(config: Config<f64>, which: usize, pick: usize) -> Config<f64> {
    let gain = BAD_GAIN[pick % BAD_GAIN.len()];
    let setting = BAD_SETTING[pick % BAD_SETTING.len()];
    let mut c = config;
    let g = &mut c.gains;
    match which % 18 {
        0 => g.kp = gain,
        1 => g.ki = gain,
        2 => g.kd = gain,
        3 => g.g1 = gain,
        4 => g.g2 = gain,
        5 => g.gamma = setting,
        6 => g.kappa = setting,
        7 => g.eta = [f64::NAN, 0.0, -0.0, 1.0, 1.5, -0.5, f64::INFINITY][pick % 7],
        8 => c.switching = Switching::Saturation { phi: gain },
        9 => c.adaptation = Adaptation::Fixed { chi: setting },
        10 => c.adaptation = Adaptation::Adaptive { psi: gain, chi_hat0: 0.0, guard: DriftGuard::none() },
        11 => {
            let guard = DriftGuard { dead_zone: setting, leakage: 0.0, max: None };
            c.adaptation = Adaptation::Adaptive { psi: 1.0, chi_hat0: 0.0, guard }
        }
        12 => {
            // A bound below chi^(0), or a bad bound.
            let max = if pick.is_multiple_of(2) { Some(gain) } else { Some(1.0) };
            let guard = DriftGuard { dead_zone: 0.0, leakage: 0.0, max };
            c.adaptation = Adaptation::Adaptive { psi: 1.0, chi_hat0: 2.0, guard }
        }
        13 => c.terminal_time = [f64::NAN, 0.0, -1.0, 9.9e-7, 1e-70, 1.01e6, 1e200, f64::INFINITY][pick % 8],
        14 => c.u0 = [f64::NAN, f64::INFINITY, 1.01e9, -1e200, f64::MIN][pick % 5],
        15 => {
            c.output_limit =
                Some(if pick.is_multiple_of(2) { gain } else { c.u0.abs() * 0.5 + f64::MIN_POSITIVE })
        }
        16 => c.rate_limit = Some(gain),
        _ => c.min_input_gain = [f64::NAN, 0.0, -1.0, f64::INFINITY, 1.01e9, 1e300][pick % 6],
    }
    c
}

/// A configuration valid (3 in 4) or spoiled in one field, with whether it was spoiled.
pub fn any_config() -> impl Strategy<Value = (Config<f64>, bool)> {
    prop_oneof![
        3 => config().prop_map(|c| (c, false)),
        1 => (config(), 0..18usize, 0..64usize).prop_map(|(c, which, pick)| (spoil(c, which, pick), true)),
    ]
}

/// `c` in precision R, each value rounded up where R cannot hold it (f32: 1e-9 becomes the
/// smallest f32 above it rather than below), so that a configuration at the edge of a range stays
/// there instead of falling out of it.
pub fn config_as<R: Real>(c: &Config<f64>) -> Config<R> {
    c.map(|x| {
        let y: R = cast(x);
        if to_f64(y) < x { y + y.abs() * R::default_epsilon() } else { y }
    })
}

/// `x` as f64 (exact).
pub fn to_f64<R: Real>(x: R) -> f64 {
    nalgebra::try_convert(x).unwrap_or(f64::NAN)
}

/// `x` in precision R (rounded; out of range becomes infinite or zero, as an `as` cast).
pub fn cast<R: Real>(x: f64) -> R {
    nalgebra::convert(x)
}
