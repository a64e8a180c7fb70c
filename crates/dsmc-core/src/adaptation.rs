//! The switching gain: a known constant chi (Theorem 1) or the adaptive estimate chi^ (eq. 22).

/// How the gain of the switching term is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Adaptation<R> {
    /// A known bound chi >= max(Lambda), eq. (14) (Theorem 1).
    Fixed {
        /// chi >= 0.
        chi: R,
    },
    /// chi^' = psi |sigma|, eq. (22) (Theorem 2); chi^ never decreases.
    Adaptive {
        /// Adaptation rate psi > 0.
        psi: R,
        /// Initial estimate chi^(0) >= 0.
        chi_hat0: R,
    },
}
