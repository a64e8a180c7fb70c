//! What a sweep shares between its pendulums is, to the bit, what each computes alone: the time
//! terms from the disturbance's time functions, and a nominal model from the true pendulum's
//! sin_cos of x1.

use dsmc_core::plant::Disturbance;
use dsmc_core::{InvertedPendulum, Plant};

fn pendulums() -> [InvertedPendulum<f64>; 3] {
    let scaled = Disturbance { state_amp: 0.7, time_amp: 0.45, input_amp: 0.25, ..Disturbance::paper() };
    [
        InvertedPendulum::paper(),
        InvertedPendulum {
            cart_mass: 1.21,
            pole_mass: 0.087,
            half_length: 0.61,
            gravity: 9.8,
            disturbance: scaled,
        },
        InvertedPendulum {
            disturbance: Disturbance { time_freq: 2.0, input_freq: 0.7, ..scaled },
            ..InvertedPendulum::paper()
        },
    ]
}

#[test]
fn time_terms_from_the_time_functions_are_the_time_terms() {
    for p in pendulums() {
        for t in [0.0, 1e-3, 0.0015, 2.6931, 9.9995, 1e4 + 1e-3] {
            let d = &p.disturbance;
            assert_eq!(d.time_terms_from(t, d.time_functions(t)), p.time_terms(t), "t = {t}");
        }
    }
}

#[test]
fn the_nominal_model_with_the_acceleration_is_the_models_alone() {
    let nominal = InvertedPendulum::paper();
    for p in pendulums() {
        for (t, x1, x2) in [(0.0, 0.5, -1.0), (0.25, -1.3, 4.0), (7.5, 3.0, 0.0), (1.0, 0.0, 1e-3)] {
            let time = p.time_terms(t);
            let (model, affine) = p.nominal_model_and_acceleration_with(&nominal, &time, x1, x2);
            assert_eq!(model, nominal.model(t, x1, x2));
            assert_eq!(Some(affine), p.model_and_acceleration_with(&time, x1, x2).1);
        }
    }
}
