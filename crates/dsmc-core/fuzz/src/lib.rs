//! Decoding arbitrary bytes into configurations and inputs for dsmc-core's fuzz targets, and the
//! checks every call must pass: no panic, finite outputs or an error, nothing changed by an error.

use arbitrary::Arbitrary;
use dsmc_core::{
    Adaptation, Config, DriftGuard, Gains, Measurement, Model, Output, Real, ReferenceValues, Switching,
};

/// A number from the fuzzer: log-scaled across 1e-10 .. 1e10 (the valid ranges and just past
/// them), any bit pattern, or one of the values that break arithmetic.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub enum Num {
    Scaled(i16, bool),
    Raw(f64),
    Special(u8),
}

const SPECIAL: [f64; 16] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    5e-324,
    1e-310,
    f64::MIN_POSITIVE,
    1e-45,
    3.5e38,
    1e300,
    f64::MAX,
    1e-9,
    1e9,
    1e-6,
    1e6,
];

impl Num {
    /// A magnitude (log-scaled) with the sign the fuzzer chose.
    pub fn magnitude(self) -> f64 {
        match self {
            Num::Scaled(k, negative) => {
                let x = 10f64.powf(f64::from(k) / 3276.8);
                if negative { -x } else { x }
            }
            Num::Raw(x) => x,
            Num::Special(i) => SPECIAL[usize::from(i) % SPECIAL.len()],
        }
    }

    /// A positive setting (log-scaled), or anything.
    pub fn positive(self) -> f64 {
        match self {
            Num::Scaled(..) => self.magnitude().abs(),
            _ => self.magnitude(),
        }
    }

    /// A plain value: +-32.768 in steps of 1e-3, or anything.
    pub fn value(self) -> f64 {
        match self {
            Num::Scaled(k, _) => f64::from(k) / 1000.0,
            _ => self.magnitude(),
        }
    }
}

#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct ConfigSpec {
    gains: [Num; 8],
    phi: Option<Num>,
    fixed: bool,
    adaptation: [Num; 4],
    max: Option<Num>,
    terminal_time: Num,
    u0: Num,
    output_limit: Option<Num>,
    min_input_gain: Option<Num>,
}

impl ConfigSpec {
    pub fn config(&self) -> Config<f64> {
        let g = self.gains.map(Num::positive);
        let a = self.adaptation.map(Num::positive);
        Config {
            gains: Gains {
                kp: g[0],
                ki: g[1],
                kd: g[2],
                g1: g[3],
                g2: g[4],
                gamma: g[5],
                kappa: g[6],
                eta: g[7].fract(),
            },
            switching: self.phi.map_or(Switching::Sign, |phi| Switching::Saturation { phi: phi.positive() }),
            adaptation: if self.fixed {
                Adaptation::Fixed { chi: a[0] }
            } else {
                let guard = DriftGuard { dead_zone: a[2], leakage: a[3], max: self.max.map(Num::positive) };
                Adaptation::Adaptive { psi: a[0], chi_hat0: a[1], guard }
            },
            terminal_time: self.terminal_time.positive(),
            u0: self.u0.value(),
            output_limit: self.output_limit.map(Num::positive),
            rate_limit: None,
            discretization: dsmc_core::Discretization::Explicit,
            min_input_gain: self
                .min_input_gain
                .map_or(Config::<f64>::default_min_input_gain(), Num::positive),
        }
    }
}

#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct StepSpec {
    x: [Num; 2],
    acceleration: Option<Num>,
    r: [Num; 4],
    f: Num,
    b: Num,
    partials: [Num; 6],
    dt: Num,
}

/// `x` in precision R (rounded as an `as` cast).
pub fn cast<R: Real>(x: f64) -> R {
    dsmc_core::nalgebra::convert(x)
}

impl StepSpec {
    pub fn inputs<R: Real>(&self) -> (Measurement<R>, ReferenceValues<R>, Model<R>, R) {
        let p = self.partials.map(|n| cast::<R>(n.value()));
        let r = self.r.map(|n| cast::<R>(n.value()));
        (
            Measurement {
                x1: cast(self.x[0].value()),
                x2: cast(self.x[1].value()),
                acceleration: self.acceleration.map(|a| cast(a.value())),
            },
            ReferenceValues { r: r[0], r1: r[1], r2: r[2], r3: r[3] },
            Model {
                f: cast(self.f.value()),
                b: cast(self.b.magnitude()),
                df_dx1: p[0],
                df_dx2: p[1],
                df_dt: p[2],
                db_dx1: p[3],
                db_dx2: p[4],
                db_dt: p[5],
            },
            cast(self.dt.positive()),
        )
    }
}

/// Every value of an output finite.
pub fn output_finite<R: Real>(o: &Output<R>) -> bool {
    let l = &o.terminal;
    [
        o.u,
        o.u_dot,
        o.u_dot_equivalent,
        o.u_dot_reaching,
        o.u_dot_switching,
        o.e,
        o.e_dot,
        o.acceleration,
        l.l,
        l.l1,
        l.l2,
        l.l3,
        o.s,
        o.s_dot,
        o.sigma,
        o.chi_hat,
        o.chi_hat_dot,
    ]
    .iter()
    .all(|x| x.is_finite())
}
