//! The invariants a controller holds after every successful call.

use dsmc_core::{Adaptation, Controller, Real};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::inputs::state_finite;

/// Finite state, |u| within the limit, chi^ in [0, max] (the fixed chi), and a fitted clock in [0, T].
pub fn controller_invariants<R: Real>(c: &Controller<R>) -> Result<(), TestCaseError> {
    let (config, s) = (c.config(), c.state());
    prop_assert!(state_finite(&s), "state not finite: {s:?}");
    if let Some(limit) = config.output_limit {
        prop_assert!(s.u.abs() <= limit, "|u| = {:?} past the limit {limit:?}", s.u);
    }
    match config.adaptation {
        Adaptation::Fixed { chi } => prop_assert!(s.chi_hat == chi, "chi^ {:?} != fixed chi", s.chi_hat),
        Adaptation::Adaptive { guard, .. } => {
            prop_assert!(s.chi_hat >= R::zero(), "chi^ < 0: {:?}", s.chi_hat);
            if let Some(max) = guard.max {
                prop_assert!(s.chi_hat <= max, "chi^ {:?} past its bound {max:?}", s.chi_hat);
            }
        }
    }
    if let Some(fit) = c.fit() {
        let tau = fit.clock.tau();
        prop_assert!(tau >= R::zero() && tau <= config.terminal_time, "clock {tau:?} outside [0, T]");
        prop_assert!(
            fit.terminal.coefficients().iter().all(|x| x.is_finite()),
            "terminal function not finite"
        );
        prop_assert!(fit.terminal.terminal_time() == config.terminal_time);
    }
    Ok(())
}
