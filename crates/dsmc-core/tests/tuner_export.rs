//! The tuner's Rust export (`python -m dsmc tuner`, Export, Rust) compiles and is the
//! configuration the tuner plotted. `data/tuner_export.rs` is the export of the paper's
//! controller with sign switching, chi^ <= 20, a leakage of 0.05 1/s and |u| <= 5;
//! tests/test_tuner.py checks that the tuner still writes exactly that file.

mod export {
    include!("data/tuner_export.rs");
}

use dsmc_core::{Adaptation, Config, Controller, DriftGuard, Switching};

#[test]
fn the_tuners_rust_export_is_the_configuration_it_plotted() {
    let guard = DriftGuard { dead_zone: 0.0, leakage: 0.05, max: Some(20.0) };
    let expected = Config {
        switching: Switching::Sign,
        adaptation: Adaptation::Adaptive { psi: 4.5, chi_hat0: 0.0, guard },
        output_limit: Some(5.0),
        ..Config::paper(1.0)
    };
    assert_eq!(export::tuned_config(), expected);
    assert!(export::tuned_config().validate().is_ok());
    assert!(Controller::new(export::tuned_config()).is_ok());
}
