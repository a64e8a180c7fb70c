//! Construction: every configuration in the documented ranges builds and can take a step (no
//! configuration that can never step, the class of `terminal_time = 1e-70`), every one outside is
//! an error, and the compile-time constructor agrees.

use dsmc_core::{
    Config, Controller, Measurement, Model, MultiConfig, MultiController, Real, ReferenceValues,
};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::inputs::{output_finite, state_finite};
use crate::runner::check;
use crate::values::{any_config, cast, config, config_as, log_uniform, spoil};

/// A plant near equilibrium under u0 (f = -b u0 + a moderate offset), moderate errors and
/// partials, |b| from max(1, min_input_gain) to 10 times that: inputs every valid configuration
/// must step on.
#[derive(Clone, Copy, Debug)]
struct Benign {
    x: [f64; 2],
    acceleration: Option<f64>,
    r: [f64; 4],
    f: f64,
    b_scale: f64,
    negative_b: bool,
    partials: [f64; 6],
    dt: f64,
}

fn benign() -> impl Strategy<Value = Benign> {
    let unit = || -1.0..=1.0f64;
    (
        [unit(), unit()],
        proptest::option::of(-10.0..=10.0f64),
        [unit(), unit(), unit(), unit()],
        -10.0..=10.0f64,
        1.0..=10.0f64,
        any::<bool>(),
        proptest::array::uniform6(unit()),
        log_uniform(1e-6, 1.0),
    )
        .prop_map(|(x, acceleration, r, f, b_scale, negative_b, partials, dt)| Benign {
            x,
            acceleration,
            r,
            f,
            b_scale,
            negative_b,
            partials,
            dt,
        })
}

/// The first step of `c` on benign inputs.
fn step_benign<R: Real>(c: &mut Controller<R>, i: &Benign) -> Result<dsmc_core::Output<R>, dsmc_core::Error> {
    let b = c.config().min_input_gain.max(R::one()) * cast(i.b_scale);
    let model = Model {
        f: cast::<R>(i.f) - if i.negative_b { -b } else { b } * c.state().u,
        b: if i.negative_b { -b } else { b },
        df_dx1: cast(i.partials[0]),
        df_dx2: cast(i.partials[1]),
        df_dt: cast(i.partials[2]),
        db_dx1: cast(i.partials[3]),
        db_dx2: cast(i.partials[4]),
        db_dt: cast(i.partials[5]),
    };
    let m = Measurement { x1: cast(i.x[0]), x2: cast(i.x[1]), acceleration: i.acceleration.map(cast) };
    let r = ReferenceValues { r: cast(i.r[0]), r1: cast(i.r[1]), r2: cast(i.r[2]), r3: cast(i.r[3]) };
    c.step(&m, &r, &model, cast(i.dt))
}

/// The first step on benign inputs succeeds with finite outputs and state.
fn first_step<R: Real>(config: &Config<f64>, i: &Benign) -> Result<(), TestCaseError> {
    let Ok(mut c) = Controller::<R>::new(config_as(config)) else {
        // f32 rounds some edges out of range (1e-9 becomes 9.99e-10): that must be an error, not a panic.
        return Ok(());
    };
    let out = step_benign(&mut c, i);
    prop_assert!(out.is_ok(), "a valid configuration cannot step: {:?} on {config:?}", out);
    prop_assert!(out.is_ok_and(|o| output_finite(&o)) && state_finite(&c.state()));
    Ok(())
}

#[test]
fn valid_configurations_build_and_step() {
    check("valid_configurations_build_and_step", 600, (config(), benign()), |(config, inputs)| {
        prop_assert!(Controller::new(config).is_ok(), "refused {config:?}: {:?}", Controller::new(config));
        prop_assert!(MultiController::<f64, 2>::new(MultiConfig::shared(config)).is_ok());
        first_step::<f64>(&config, &inputs)?;
        first_step::<f32>(&config, &inputs)?;
        Ok(4)
    });
}

#[test]
fn configurations_out_of_range_are_errors() {
    check(
        "configurations_out_of_range_are_errors",
        600,
        (config(), config(), 0..17usize, 0..64usize, benign()),
        |(good, base, which, pick, inputs)| {
            let bad = spoil(base, which, pick);
            prop_assert!(Controller::new(bad).is_err(), "accepted {bad:?}");
            prop_assert!(bad.validate().is_err());
            prop_assert!(
                MultiController::<f64, 2>::new(MultiConfig { channels: [good, bad] }).is_err(),
                "N channels accepted it"
            );
            // A running controller refuses it and keeps everything.
            let mut c = Controller::new(good).map_err(|e| TestCaseError::fail(format!("{e}")))?;
            let _ = step_benign(&mut c, &inputs);
            let before = c;
            prop_assert!(c.set_config(bad).is_err());
            prop_assert_eq!(c, before);
            Ok(5)
        },
    );
}

#[test]
fn compile_time_construction_agrees() {
    check("compile_time_construction_agrees", 600, any_config(), |(config, _)| {
        prop_assert_eq!(Controller::<f64>::const_new(config), Controller::new(config));
        let narrow = config.map(|x| x as f32);
        prop_assert_eq!(Controller::<f32>::const_new(narrow), Controller::new(narrow));
        Ok(4)
    });
}
