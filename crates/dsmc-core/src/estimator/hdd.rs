//! Levant's arbitrary-order robust exact differentiator, with his optional filtering, in the
//! homogeneous discretization of Livne and Levant; and the same scheme with a known input as a
//! model-assisted observer.
//!
//! Continuous, non-recursive form of order n (A. Levant, "Higher-order sliding modes,
//! differentiation and output-feedback control", Int. J. Control 76(9-10), 2003), with
//! e = z0 - f and \[e\]^p = |e|^p sgn(e):
//!
//!   z_i' = -k_i \[e\]^((n - i) / (n + 1)) + z_(i+1),  i = 0 .. n-1;   z_n' = -k_n sgn(e),
//!   k_i = lambda~_(n-i) L^((i + 1) / (n + 1)),
//!
//! lambda~ the non-recursive form of Levant's gains (1.1, 1.5, 2, 3, 5, 7, 10, 12; A. Levant,
//! M. Livne, "Robust exact filtering differentiators", Eur. J. Control 55, 2020).
//!
//! Filtering of order n_f (same paper): n_f more states w_1 .. w_(n_f) in front of z, the whole a
//! differentiator of order N = n + n_f driven by sigma = w_1, with z0 - f entering w_(n_f)':
//!
//!   w_k' = -k_(k-1) \[w_1\]^((N + 1 - k) / (N + 1)) + w_(k+1),  w_(n_f)' = ... + z_0 - f,
//!   z_i' = -k_(n_f + i) \[w_1\]^((n - i) / (N + 1)) + z_(i+1),   z_n' = -k_N sgn(w_1),
//!
//! gains k_s = lambda~_(N-s) L^((s + 1) / (N + 1)) of order N. The w states integrate z0 - f, so
//! noise whose local average is small is filtered out instead of passed through.
//!
//! Discretized as the homogeneous discrete differentiator (HDD) of M. Livne, A. Levant, "Proper
//! discretization of homogeneous differentiators", Automatica 50(8), 2014: from the sample f(t_j),
//!
//!   z_i(t_(j+1)) = z_i - tau k [.]^p + sum_(s = 1 .. n - i) tau^s / s! z_(i+s),
//!
//! every right-hand side at t_j (the w states by plain Euler). Their theorem: if |f^(n+1)| <= L and
//! the samples carry noise (or quantization, q / 2) bounded by eps, then after a finite transient
//! |z_i(t_j) - f^(i)(t_j)| <= mu_i L rho^(n + 1 - i), rho = max(tau, (eps / L)^(1 / (n + 1))), the
//! accuracy of the continuous differentiator; plain Euler loses it for n >= 2. The estimate at t_j
//! is z(t_j), computed from the samples up to t_(j-1).
//!
//! The observer runs the same scheme on x1 with its second derivative split into a known part
//! a = f + b u (the model) and an unknown one, d = z_2: the Taylor terms use a + z_2. Its L bounds
//! |d^(n - 1)| instead of |x1^(n + 1)|: what the model does not explain, usually far less.

use crate::Real;
use crate::error::{Error, finite};
use crate::real::{lit, sgn};

/// The largest order n + n_f supported.
pub const MAX_ORDER: usize = 7;
/// States of the largest differentiator.
const STATES: usize = MAX_ORDER + 1;

/// Levant's recursive gains lambda_0 .. lambda_7 (Levant and Livne 2020; 2003 has 8 for lambda_5).
const RECURSIVE_GAINS: [f64; STATES] = [1.1, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0, 12.0];

/// The non-recursive gains lambda~_0 .. lambda~_n of order n <= 7: lambda~_n = lambda_n,
/// lambda~_j = lambda_j lambda~_(j+1)^(j / (j + 1)) (n = 2: 1.1, 2.12, 2).
pub fn nonrecursive_gains(order: usize) -> [f64; STATES] {
    let mut g = [0.0; STATES];
    let n = order.min(MAX_ORDER);
    g[n] = RECURSIVE_GAINS[n];
    for j in (1..n).rev() {
        g[j] = RECURSIVE_GAINS[j] * powf64(g[j + 1], j as f64 / (j as f64 + 1.0));
    }
    g[0] = RECURSIVE_GAINS[0];
    g
}

/// x^p in f64 through the crate's float backend.
fn powf64(x: f64, p: f64) -> f64 {
    <f64 as nalgebra::ComplexField>::powf(x, p)
}

/// The state and gains of an HDD, shared by [`super::Differentiator`] and [`super::Observer`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Hdd<R> {
    /// The differentiation order n (u8: the same size on every target).
    order: u8,
    /// The filtering order n_f.
    filtering: u8,
    lipschitz: R,
    /// k_s = lambda~_(N-s) L^((s + 1) / (N + 1)), s = 0 ..= N = n + n_f.
    gains: [R; STATES],
    /// w_1 .. w_(n_f), z_0 ..= z_n; `None` until the first sample sets z_0.
    state: Option<[R; STATES]>,
}

impl<R: Real> Hdd<R> {
    /// An HDD of order `order` (at least `min_order`) with filtering order `filtering`,
    /// `order + filtering` <= 7, for signals with |f^(n+1)| <= `lipschitz`.
    pub(crate) fn new(order: usize, filtering: usize, lipschitz: R, min_order: usize) -> Result<Self, Error> {
        // Checked: a restored or C caller's order near usize::MAX must not wrap into range.
        if order < min_order || order.checked_add(filtering).is_none_or(|total| total > MAX_ORDER) {
            return Err(Error::OutOfRange {
                name: "order",
                range: "1 ..= 7 with the filtering order (from 2 for the observer)",
            });
        }
        let l = crate::real::to_checked_f64(lipschitz);
        if !l.is_finite() {
            return Err(Error::NonFinite("lipschitz"));
        }
        if l <= 0.0 {
            return Err(Error::NotPositive("lipschitz"));
        }
        if !(1e-9..=1e9).contains(&l) {
            return Err(Error::OutOfRange { name: "lipschitz", range: "[1e-9, 1e9]" });
        }
        let total = order + filtering;
        let lambda = nonrecursive_gains(total);
        let n1 = total as f64 + 1.0;
        let gains = core::array::from_fn(|s| {
            if s <= total { lit(lambda[total - s] * powf64(l, (s as f64 + 1.0) / n1)) } else { R::zero() }
        });
        Ok(Self { order: order as u8, filtering: filtering as u8, lipschitz, gains, state: None })
    }

    pub(crate) fn order(&self) -> usize {
        usize::from(self.order)
    }

    pub(crate) fn filtering(&self) -> usize {
        usize::from(self.filtering)
    }

    pub(crate) fn lipschitz(&self) -> R {
        self.lipschitz
    }

    /// z_i now (0 before the first sample).
    #[inline]
    pub(crate) fn z(&self, i: usize) -> R {
        self.state.and_then(|s| s.get(self.filtering() + i).copied()).unwrap_or(R::zero())
    }

    /// Starts from the given z_0, z_1, ... (the rest 0, the filter states 0). Errors: a non-finite
    /// value, or more than n + 1 of them.
    pub(crate) fn start_at(&mut self, values: &[R]) -> Result<(), Error> {
        if values.len() > self.order() + 1 {
            return Err(Error::LengthMismatch);
        }
        if !values.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite("initial estimate"));
        }
        let nf = self.filtering();
        self.state = Some(core::array::from_fn(|s| {
            if s >= nf { values.get(s - nf).copied().unwrap_or(R::zero()) } else { R::zero() }
        }));
        Ok(())
    }

    /// The states w, z (zeros past N = n + n_f), `None` before the first sample.
    pub(crate) fn memory(&self) -> Option<[R; STATES]> {
        self.state
    }

    /// Sets the states saved by [`Hdd::memory`]. Errors, changing nothing: a non-finite value, or a
    /// nonzero entry past N.
    pub(crate) fn set_memory(&mut self, memory: Option<[R; STATES]>) -> Result<(), Error> {
        if let Some(m) = memory {
            if !m.iter().all(|v| v.is_finite()) {
                return Err(Error::NonFinite("estimator state"));
            }
            if m.iter().skip(self.order() + self.filtering() + 1).any(|v| *v != R::zero()) {
                return Err(Error::OutOfRange { name: "estimator state", range: "zeros past the order" });
            }
        }
        self.state = memory;
        Ok(())
    }

    /// Forgets every sample.
    pub(crate) fn reset(&mut self) {
        self.state = None;
    }

    /// The state after the sample `f` and a step of `tau`, with `known` added to z_2 in the Taylor
    /// terms (the observer's model part; 0 for the differentiator). The first sample starts from
    /// z = (f, 0, ..., 0). Errors, changing nothing: a non-finite sample, tau <= 0, or an overflow.
    /// Cost: one `powf` (`sqrt` for N = 1, `cbrt` for N = 2) and about (N + 1)(n + 4) flops.
    pub(crate) fn update(&mut self, f: R, tau: R, known: R) -> Result<(), Error> {
        finite(f, "x1")?;
        crate::error::positive(tau, "dt")?;
        // Clamped so that every index below is provably in bounds (new() keeps n + n_f <= 7).
        let (n, nf) = (self.order(), self.filtering().min(MAX_ORDER));
        let total = (n + nf).min(MAX_ORDER);
        let mut s =
            self.state.unwrap_or_else(|| core::array::from_fn(|k| if k == nf { f } else { R::zero() }));
        // The sliding variable: z0 - f, or w_1 with filtering.
        let sigma = if nf == 0 { s[0] - f } else { s[0] };
        let magnitude = sigma.abs();
        // r = |sigma|^(1 / (N + 1)); [sigma]^((N - k) / (N + 1)) = r^(N - k) sgn(sigma).
        let r = match total {
            1 => magnitude.sqrt(),
            2 => magnitude.fast_cbrt(),
            _ if magnitude == R::zero() => R::zero(),
            _ => magnitude.fast_powf(R::one() / lit::<R>(total as f64 + 1.0)),
        };
        let sign = sgn(sigma);
        // The values at t_j the Taylor terms and the filter chain use, z_2 with the known input.
        let mut old = s;
        if n >= 2
            && let Some(z2) = old.get_mut(nf + 2)
        {
            *z2 += known;
        }
        let mut power = R::one(); // r^(N - k), from k = N down
        for k in (0..=total).rev() {
            let at = |i: usize| old.get(i).copied().unwrap_or(R::zero());
            let injection = tau * self.gains.get(k).copied().unwrap_or(R::zero()) * power * sign;
            let drift = if k < nf {
                // The filter chain by plain Euler; w_(n_f) integrates z_0 - f.
                let next = if k + 1 == nf { at(nf) - f } else { at(k + 1) };
                tau * next
            } else {
                let mut taylor = R::zero();
                let mut factor = R::one();
                for step in 1..=(total - k) {
                    factor = factor * tau / lit::<R>(step as f64);
                    taylor += factor * at(k + step);
                }
                taylor
            };
            if let Some(value) = s.get_mut(k) {
                *value = *value - injection + drift;
            }
            power *= r;
        }
        if s.iter().all(|v| v.is_finite()) {
            self.state = Some(s);
            Ok(())
        } else {
            Err(Error::Overflow("estimator state"))
        }
    }
}
