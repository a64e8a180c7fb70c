//! The references: `Sine::at` and `SineOscillator` for any time, step and parameters; the
//! oscillator's phase stays in [0, 2 pi) (NaN only after a non-finite step) and every step returns.

use dsmc_core::{Real, Reference, Sine, SineOscillator};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::runner::check;
use crate::values::{cast, dt, mostly, to_f64, wild};

fn oscillate<R: Real>(sine: [f64; 4], steps: &[f64]) -> Result<u64, TestCaseError> {
    let [amplitude, omega, phase, offset] = sine.map(cast::<R>);
    let sine = Sine { amplitude, omega, phase, offset };
    let mut o = SineOscillator::new(sine);
    let mut finite = [amplitude, omega, phase, offset].iter().all(|x| x.is_finite());
    for &dt in steps {
        o.advance(cast(dt));
        finite &= (omega * cast::<R>(dt)).is_finite();
        if finite {
            let p = o.phase();
            prop_assert!(p >= R::zero() && p < R::two_pi(), "phase {} after {dt}", to_f64(p));
            let v = o.values();
            // |x1d^(k)| <= |offset| + |amplitude| max(1, |omega|)^3: finite when that is.
            let w = omega.abs().max(R::one());
            let bounded = (offset.abs() + amplitude.abs() * w * w * w).is_finite();
            prop_assert!(!bounded || [v.r, v.r1, v.r2, v.r3].iter().all(|x| x.is_finite()), "{v:?}");
        }
        let _ = sine.at(cast(dt));
    }
    Ok(steps.len() as u64)
}

#[test]
fn oscillators_stay_in_one_turn() {
    let sine = [
        mostly(-2.0..2.0f64, 6),
        mostly(0.0..100.0f64, 6),
        mostly(-10.0..10.0f64, 6),
        mostly(-1.0..1.0f64, 6),
    ];
    let steps = proptest::collection::vec(prop_oneof![6 => dt(), 1 => wild()], 1..60);
    check("oscillators_stay_in_one_turn", 400, (sine, steps), |(sine, steps)| {
        Ok(oscillate::<f64>(sine, &steps)? + oscillate::<f32>(sine, &steps)?)
    });
}
