//! The values that cross the boundary, as `#[repr(C)]` structs of plain numbers (generic here,
//! `dsmc_config_f32` and `dsmc_config_f64` in the header), and their conversions to and from
//! dsmc-core's types. Every field a C caller writes is a float or a `uint32_t`, so that no bit
//! pattern C can put there is invalid in Rust: kinds are `uint32_t` constants checked on
//! conversion, never Rust enums or `bool`s.

use dsmc_core::{
    Actuation, Adaptation, Config, Discretization, DriftGuard, Gains, Measurement, Model, Output,
    ReferenceValues, State, Switching,
};

use crate::Float;
use crate::status::Fault;

/// `dsmc_config_*.switching`: sgn(sigma), eq. (13).
pub const DSMC_SWITCHING_SIGN: u32 = 1;
/// `dsmc_config_*.switching`: the boundary layer sat(sigma / phi), eq. (28).
pub const DSMC_SWITCHING_SATURATION: u32 = 2;
/// `dsmc_config_*.discretization`: the switching term at the sample's sigma (the paper's).
pub const DSMC_DISCRETIZATION_EXPLICIT: u32 = 1;
/// `dsmc_config_*.discretization`: the switching term solved implicitly per sample on the model
/// (Acary and Brogliato 2010): on the sliding set it takes the value in [-chi, chi] that lands on 0.
pub const DSMC_DISCRETIZATION_IMPLICIT: u32 = 2;
/// `dsmc_step_actuated_*`: the actuator applied the controller's own u (as `dsmc_step_*`).
pub const DSMC_ACTUATION_COMMANDED: u32 = 1;
/// `dsmc_step_actuated_*`: the actuator applied `applied` over the interval that just ended.
pub const DSMC_ACTUATION_APPLIED: u32 = 2;
/// `dsmc_step_actuated_*`: the actuator held u at a limit the controller is not told of.
pub const DSMC_ACTUATION_SATURATED: u32 = 3;
/// `dsmc_config_*.adaptation`: a fixed switching gain chi (Theorem 1).
pub const DSMC_ADAPTATION_FIXED: u32 = 1;
/// `dsmc_config_*.adaptation`: chi^' = psi |sigma| (eq. 22, Theorem 2) with the drift guard.
pub const DSMC_ADAPTATION_ADAPTIVE: u32 = 2;

/// The controller's parameters (dsmc-core's `Config`). Fill one with `dsmc_config_paper_*` or
/// `dsmc_config_recommended_*`, change what you need, and pass it to `dsmc_init_*`, which validates
/// it. A limit of +INFINITY means "none". Fields that the chosen kinds do not use (phi for
/// `DSMC_SWITCHING_SIGN`; chi for adaptive; psi, chi_hat0, dead_zone, leakage, chi_hat_max for
/// fixed) are ignored, and read back as 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct dsmc_config<R> {
    /// Proportional gain kp > 0 of the PID manifold sigma (eq. 11). Paper: 4.
    pub kp: R,
    /// Integral gain ki > 0. Paper: 2.
    pub ki: R,
    /// Derivative gain kd > 0. Paper: 1.
    pub kd: R,
    /// Weight g1 > 0 of e' - l' in the dynamic surface s (eq. 4). Paper: 5.
    pub g1: R,
    /// Weight g2 > 0 of e'' - l''. Paper: 0.6.
    pub g2: R,
    /// Linear reaching gain gamma >= 0 (eq. 13). Paper: 3.
    pub gamma: R,
    /// Power reaching gain kappa >= 0. Paper: 15.
    pub kappa: R,
    /// Reaching exponent eta in (0, 1); 1/2 takes a sqrt instead of a pow. Paper: 0.6.
    pub eta: R,
    /// `DSMC_SWITCHING_SIGN` or `DSMC_SWITCHING_SATURATION` (paper's simulation: saturation).
    pub switching: u32,
    /// `DSMC_ADAPTATION_FIXED` or `DSMC_ADAPTATION_ADAPTIVE` (paper: adaptive).
    pub adaptation: u32,
    /// Boundary-layer thickness phi > 0 (saturation only). Paper: 0.05.
    pub phi: R,
    /// The fixed switching gain chi >= 0 (fixed only).
    pub chi: R,
    /// Adaptation rate psi > 0 (adaptive only). Paper: 4.5.
    pub psi: R,
    /// Initial estimate chi^(0) >= 0 (adaptive only). Paper: 0.
    pub chi_hat0: R,
    /// Drift guard: no adaptation while |sigma| <= dead_zone (>= 0; adaptive only). Paper: 0.
    pub dead_zone: R,
    /// Drift guard: leakage rho >= 0, chi^' = psi |sigma| - rho (chi^ - chi^(0)) (adaptive only).
    /// Paper: 0; recommended: 0.048 1/s.
    pub leakage: R,
    /// Drift guard: chi^ <= chi_hat_max (> 0, >= chi_hat0), +INFINITY for no bound (adaptive only).
    /// Paper: +INFINITY; recommended: 19.7.
    pub chi_hat_max: R,
    /// Terminal time T in [1e-6, 1e6] s: the terminal function brings e to 0 by T after each fit.
    pub terminal_time: R,
    /// Initial control u(0), |u0| <= 1e9 and <= output_limit. Paper: 0.
    pub u0: R,
    /// |u| <= output_limit (> 0), with anti-windup while it holds u; +INFINITY for none. Paper: none.
    pub output_limit: R,
    /// A step refuses |b| < min_input_gain (> 0). Default: sqrt(machine epsilon).
    pub min_input_gain: R,
    /// |u'| <= rate_limit (> 0), so |u(t + dt) - u(t)| <= rate_limit dt, with int(s) and chi^ held
    /// while u' is clipped; +INFINITY for none. Paper: none.
    pub rate_limit: R,
    /// `DSMC_DISCRETIZATION_EXPLICIT` (the paper's) or `DSMC_DISCRETIZATION_IMPLICIT`.
    pub discretization: u32,
}

/// What the controller is told at one sample (dsmc-core's `Measurement`). There is no time: the
/// controller keeps its own from the dt of each step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dsmc_measurement<R> {
    /// Position x1.
    pub x1: R,
    /// Velocity x2.
    pub x2: R,
    /// Measured acceleration x2' (read only when `has_acceleration` is nonzero).
    pub acceleration: R,
    /// Nonzero: `acceleration` is measured. 0: the controller uses the nominal f + b u instead
    /// (then the switching term must absorb the disturbance).
    pub has_acceleration: u32,
}

/// The reference x1d and its first three derivatives at this sample (dsmc-core's `ReferenceValues`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dsmc_reference<R> {
    /// x1d.
    pub r: R,
    /// x1d'.
    pub r1: R,
    /// x1d''.
    pub r2: R,
    /// x1d''' (the derivative law needs it).
    pub r3: R,
}

/// The nominal model x2' = f + b u at this sample, and its partial derivatives (dsmc-core's `Model`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dsmc_model<R> {
    /// f(x, t).
    pub f: R,
    /// b(x, t), the input gain (|b| >= min_input_gain).
    pub b: R,
    /// df/dx1.
    pub df_dx1: R,
    /// df/dx2.
    pub df_dx2: R,
    /// df/dt.
    pub df_dt: R,
    /// db/dx1.
    pub db_dx1: R,
    /// db/dx2.
    pub db_dx2: R,
    /// db/dt.
    pub db_dt: R,
}

/// Everything one step computed (dsmc-core's `Output`, the terminal values flattened).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dsmc_output<R> {
    /// The control to hold until the next step: u(t + dt), clamped to the output limit.
    pub u: R,
    /// u' as integrated: the law (13) clipped to the rate limit, or 0 while the output limit holds u.
    pub u_dot: R,
    /// Part of u' that cancels the nominal dynamics.
    pub u_dot_equivalent: R,
    /// Part of u' from the reaching law.
    pub u_dot_reaching: R,
    /// Part of u' from the switching term.
    pub u_dot_switching: R,
    /// Tracking error e = x1 - x1d.
    pub e: R,
    /// Its rate e' = x2 - x1d'.
    pub e_dot: R,
    /// The acceleration used: measured, or the nominal f + b u.
    pub acceleration: R,
    /// The terminal function l (eq. 7).
    pub l: R,
    /// l'.
    pub l1: R,
    /// l''.
    pub l2: R,
    /// l'''.
    pub l3: R,
    /// The dynamic sliding surface s (eq. 4).
    pub s: R,
    /// s' (eq. 16).
    pub s_dot: R,
    /// The PID sliding manifold sigma (eq. 11).
    pub sigma: R,
    /// The switching gain used: chi, or chi^ before this step.
    pub chi_hat: R,
    /// chi^' (eq. 22); 0 for a fixed chi or while the output limit holds u.
    pub chi_hat_dot: R,
    /// True while the anti-windup holds int(s) and chi^: the output limit holds u, the rate limit
    /// clips u', or the actuator fell short of the controller's u (`dsmc_step_actuated_*`).
    pub saturated: bool,
}

/// The controller's integrated states (dsmc-core's `State`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dsmc_state<R> {
    /// The control u now (what the actuator holds).
    pub u: R,
    /// The integral of s since the last fit of the terminal function.
    pub integral_s: R,
    /// The switching gain chi^ (or the fixed chi).
    pub chi_hat: R,
}

/// The core's actuation from a `DSMC_ACTUATION_*` kind and the applied u (read for `APPLIED` only).
pub(crate) fn actuation<R: Float>(kind: u32, applied: R) -> Result<Actuation<R>, Fault> {
    match kind {
        DSMC_ACTUATION_COMMANDED => Ok(Actuation::Commanded),
        DSMC_ACTUATION_APPLIED => Ok(Actuation::Applied(applied)),
        DSMC_ACTUATION_SATURATED => Ok(Actuation::Saturated),
        _ => Err(Fault::InvalidKind(
            "actuation",
            "DSMC_ACTUATION_COMMANDED (1), DSMC_ACTUATION_APPLIED (2) or DSMC_ACTUATION_SATURATED (3)",
        )),
    }
}

/// `x`, or `None` for +INFINITY (the C spelling of "no limit").
fn limit<R: Float>(x: R) -> Option<R> {
    if x == R::infinity() { None } else { Some(x) }
}

// The methods are pub(crate): the private bound exposes nothing.
#[allow(private_bounds)]
impl<R: Float> dsmc_config<R> {
    /// The core's configuration, not yet validated. Errors: an unknown kind constant.
    pub(crate) fn to_core(self) -> Result<Config<R>, Fault> {
        let gains = Gains {
            kp: self.kp,
            ki: self.ki,
            kd: self.kd,
            g1: self.g1,
            g2: self.g2,
            gamma: self.gamma,
            kappa: self.kappa,
            eta: self.eta,
        };
        let switching = match self.switching {
            DSMC_SWITCHING_SIGN => Switching::Sign,
            DSMC_SWITCHING_SATURATION => Switching::Saturation { phi: self.phi },
            _ => {
                return Err(Fault::InvalidKind(
                    "switching",
                    "DSMC_SWITCHING_SIGN (1) or DSMC_SWITCHING_SATURATION (2)",
                ));
            }
        };
        let adaptation = match self.adaptation {
            DSMC_ADAPTATION_FIXED => Adaptation::Fixed { chi: self.chi },
            DSMC_ADAPTATION_ADAPTIVE => Adaptation::Adaptive {
                psi: self.psi,
                chi_hat0: self.chi_hat0,
                guard: DriftGuard {
                    dead_zone: self.dead_zone,
                    leakage: self.leakage,
                    max: limit(self.chi_hat_max),
                },
            },
            _ => {
                return Err(Fault::InvalidKind(
                    "adaptation",
                    "DSMC_ADAPTATION_FIXED (1) or DSMC_ADAPTATION_ADAPTIVE (2)",
                ));
            }
        };
        let discretization = match self.discretization {
            DSMC_DISCRETIZATION_EXPLICIT => Discretization::Explicit,
            DSMC_DISCRETIZATION_IMPLICIT => Discretization::Implicit,
            _ => {
                return Err(Fault::InvalidKind(
                    "discretization",
                    "DSMC_DISCRETIZATION_EXPLICIT (1) or DSMC_DISCRETIZATION_IMPLICIT (2)",
                ));
            }
        };
        Ok(Config {
            gains,
            switching,
            adaptation,
            terminal_time: self.terminal_time,
            u0: self.u0,
            output_limit: limit(self.output_limit),
            rate_limit: limit(self.rate_limit),
            discretization,
            min_input_gain: self.min_input_gain,
        })
    }

    /// The C form of a core configuration: `None` as +INFINITY, unused fields 0.
    pub(crate) fn from_core(c: &Config<R>) -> Self {
        let zero = R::zero();
        let g = c.gains;
        let (switching, phi) = match c.switching {
            Switching::Sign => (DSMC_SWITCHING_SIGN, zero),
            Switching::Saturation { phi } => (DSMC_SWITCHING_SATURATION, phi),
        };
        let (adaptation, chi, psi, chi_hat0, dead_zone, leakage, chi_hat_max) = match c.adaptation {
            Adaptation::Fixed { chi } => (DSMC_ADAPTATION_FIXED, chi, zero, zero, zero, zero, zero),
            Adaptation::Adaptive { psi, chi_hat0, guard } => (
                DSMC_ADAPTATION_ADAPTIVE,
                zero,
                psi,
                chi_hat0,
                guard.dead_zone,
                guard.leakage,
                guard.max.unwrap_or(R::infinity()),
            ),
        };
        Self {
            kp: g.kp,
            ki: g.ki,
            kd: g.kd,
            g1: g.g1,
            g2: g.g2,
            gamma: g.gamma,
            kappa: g.kappa,
            eta: g.eta,
            switching,
            adaptation,
            phi,
            chi,
            psi,
            chi_hat0,
            dead_zone,
            leakage,
            chi_hat_max,
            terminal_time: c.terminal_time,
            u0: c.u0,
            output_limit: c.output_limit.unwrap_or(R::infinity()),
            min_input_gain: c.min_input_gain,
            rate_limit: c.rate_limit.unwrap_or(R::infinity()),
            discretization: match c.discretization {
                Discretization::Explicit => DSMC_DISCRETIZATION_EXPLICIT,
                Discretization::Implicit => DSMC_DISCRETIZATION_IMPLICIT,
            },
        }
    }
}

// The methods are pub(crate): the private bound exposes nothing.
#[allow(private_bounds)]
impl<R: Float> dsmc_measurement<R> {
    #[inline(always)]
    pub(crate) fn to_core(self) -> Measurement<R> {
        Measurement {
            x1: self.x1,
            x2: self.x2,
            acceleration: if self.has_acceleration != 0 { Some(self.acceleration) } else { None },
        }
    }
}

// The methods are pub(crate): the private bound exposes nothing.
#[allow(private_bounds)]
impl<R: Float> dsmc_reference<R> {
    /// The same values as dsmc-core's `ReferenceValues`, in place (no copy on the hot path).
    #[inline(always)]
    pub(crate) fn as_core(&self) -> &ReferenceValues<R> {
        // SAFETY: both are #[repr(C)] structs of four R fields in the same order (r, r1, r2,
        // r3), so they have one layout (checked for f32 and f64 below); any bits are valid.
        unsafe { &*(self as *const Self).cast::<ReferenceValues<R>>() }
    }
}

// The methods are pub(crate): the private bound exposes nothing.
#[allow(private_bounds)]
impl<R: Float> dsmc_model<R> {
    /// The same values as dsmc-core's `Model`, in place (no copy on the hot path).
    #[inline(always)]
    pub(crate) fn as_core(&self) -> &Model<R> {
        // SAFETY: both are #[repr(C)] structs of eight R fields in the same order (f, b, df_dx1,
        // df_dx2, df_dt, db_dx1, db_dx2, db_dt): one layout (checked below); any bits are valid.
        unsafe { &*(self as *const Self).cast::<Model<R>>() }
    }
}

/// The layouts `as_core` relies on: the same size and alignment for each precision, and each
/// field at the same offset (spot-checked at the last field).
const _: () = {
    use core::mem::{align_of, offset_of, size_of};
    macro_rules! same_layout {
        ($c:ty, $core:ty, $last:ident) => {
            assert!(size_of::<$c>() == size_of::<$core>());
            assert!(align_of::<$c>() == align_of::<$core>());
            assert!(offset_of!($c, $last) == offset_of!($core, $last));
        };
    }
    same_layout!(dsmc_reference<f32>, ReferenceValues<f32>, r3);
    same_layout!(dsmc_reference<f64>, ReferenceValues<f64>, r3);
    same_layout!(dsmc_model<f32>, Model<f32>, db_dt);
    same_layout!(dsmc_model<f64>, Model<f64>, db_dt);
};

// The methods are pub(crate): the private bound exposes nothing.
#[allow(private_bounds)]
impl<R: Float> dsmc_output<R> {
    #[inline(always)]
    pub(crate) fn from_core(o: &Output<R>) -> Self {
        Self {
            u: o.u,
            u_dot: o.u_dot,
            u_dot_equivalent: o.u_dot_equivalent,
            u_dot_reaching: o.u_dot_reaching,
            u_dot_switching: o.u_dot_switching,
            e: o.e,
            e_dot: o.e_dot,
            acceleration: o.acceleration,
            l: o.terminal.l,
            l1: o.terminal.l1,
            l2: o.terminal.l2,
            l3: o.terminal.l3,
            s: o.s,
            s_dot: o.s_dot,
            sigma: o.sigma,
            chi_hat: o.chi_hat,
            chi_hat_dot: o.chi_hat_dot,
            saturated: o.saturated,
        }
    }
}

// The methods are pub(crate): the private bound exposes nothing.
#[allow(private_bounds)]
impl<R: Float> dsmc_state<R> {
    pub(crate) fn from_core(s: &State<R>) -> Self {
        Self { u: s.u, integral_s: s.integral_s, chi_hat: s.chi_hat }
    }
}

/// `dsmc_design_task_*.sensors`: the controller measures x1 and x2.
pub const DSMC_SENSORS_STATE: u32 = 1;
/// `dsmc_design_task_*.sensors`: x1 alone (with `noise`), x2 and x2' from an observer.
pub const DSMC_SENSORS_POSITION: u32 = 2;

/// The model on the reference at one instant (dsmc-core's `DesignPoint`): the reference's values
/// at t and f, b and their partials at (x1d(t), x1d'(t), t).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dsmc_design_point<R> {
    /// x1d and its first three derivatives at t.
    pub reference: dsmc_reference<R>,
    /// The model at (x1d, x1d', t).
    pub model: dsmc_model<R>,
}

/// The task `dsmc_design_*` sizes a controller for (dsmc-core's `Task`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dsmc_design_task<R> {
    /// The sample time dt > 0, s.
    pub dt: R,
    /// The actuator's limit |u| <= output_limit (> 0).
    pub output_limit: R,
    /// A bound on |d| >= 0, the model's error in x2'' units.
    pub d_max: R,
    /// A bound on |d'| >= 0 (not both 0).
    pub d_rate_max: R,
    /// The reference's longest period (or the run's length), s, > 0.
    pub period: R,
    /// The position at the start.
    pub x1: R,
    /// The velocity at the start.
    pub x2: R,
    /// The model at the start, at (x1, x2, t0).
    pub start_model: dsmc_model<R>,
    /// `DSMC_SENSORS_STATE` or `DSMC_SENSORS_POSITION`.
    pub sensors: u32,
    /// The position measurement's standard deviation (>= 0; an encoder of step q: q / sqrt(12)),
    /// read for `DSMC_SENSORS_POSITION` only.
    pub noise: R,
}

/// What `dsmc_design_*` chose besides the configuration, and the numbers it chose from (dsmc-core's
/// `Design`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct dsmc_design_report<R> {
    /// p0 > 0: every pole of the sliding dynamics at -p0, rad/s.
    pub pole: R,
    /// max over the points of (|x1d'' - f| + d_max) / |b|, in u's unit.
    pub required_input: R,
    /// The index of the point where it is largest.
    pub required_at: u32,
    /// The acceleration left for the transient.
    pub transient_headroom: R,
    /// max |l''| over [0, T] at the chosen T.
    pub transient_peak: R,
    /// The bound on |Lambda| (eq. 14) the switching term is sized for.
    pub lambda_bound: R,
    /// The observer's order (2), or 0 with `DSMC_SENSORS_STATE` (no observer).
    pub observer_order: u32,
    /// Its L >= |d'| (for `dsmc_observer_init_*`).
    pub observer_lipschitz: R,
    /// Its filtering order.
    pub observer_filtering: u32,
    /// Its warm-up, s: steps with the observer alone and u held at u0.
    pub warmup: R,
}

// The methods are pub(crate): the private bound exposes nothing.
#[allow(private_bounds)]
impl<R: Float> dsmc_design_task<R> {
    /// dsmc-core's `Task`; InvalidKind for an unknown `sensors`.
    pub(crate) fn to_core(self) -> Result<dsmc_core::Task<R>, Fault> {
        let sensors = match self.sensors {
            DSMC_SENSORS_STATE => dsmc_core::Sensors::State,
            DSMC_SENSORS_POSITION => dsmc_core::Sensors::Position { noise: self.noise },
            _ => return Err(Fault::InvalidKind("sensors", "DSMC_SENSORS_STATE or DSMC_SENSORS_POSITION")),
        };
        Ok(dsmc_core::Task {
            dt: self.dt,
            output_limit: self.output_limit,
            d_max: self.d_max,
            d_rate_max: self.d_rate_max,
            period: self.period,
            x0: [self.x1, self.x2],
            start_model: *self.start_model.as_core(),
            sensors,
        })
    }
}

#[allow(private_bounds)]
impl<R: Float> dsmc_design_report<R> {
    pub(crate) fn from_core(d: &dsmc_core::Design<R>) -> Self {
        let observer = d.observer;
        Self {
            pole: d.pole,
            required_input: d.required_input,
            required_at: u32::try_from(d.required_at).unwrap_or(u32::MAX),
            transient_headroom: d.transient_headroom,
            transient_peak: d.transient_peak,
            lambda_bound: d.lambda_bound,
            observer_order: observer.map_or(0, |o| o.order as u32),
            observer_lipschitz: observer.map_or(R::zero(), |o| o.lipschitz),
            observer_filtering: observer.map_or(0, |o| o.filtering as u32),
            warmup: observer.map_or(R::zero(), |o| o.warmup),
        }
    }
}

const _: () = {
    use core::mem::{align_of, size_of};
    assert!(size_of::<dsmc_design_point<f32>>() == size_of::<dsmc_core::DesignPoint<f32>>());
    assert!(size_of::<dsmc_design_point<f64>>() == size_of::<dsmc_core::DesignPoint<f64>>());
    assert!(align_of::<dsmc_design_point<f64>>() == align_of::<dsmc_core::DesignPoint<f64>>());
    assert!(
        core::mem::offset_of!(dsmc_design_point<f64>, model)
            == core::mem::offset_of!(dsmc_core::DesignPoint<f64>, model)
    );
};
