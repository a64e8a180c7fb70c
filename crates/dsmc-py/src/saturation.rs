//! Saturation is never silent: the share of the samples after the first second at which the
//! output limit held u, and one UserWarning when it passes 5 %.

use std::ffi::CString;

use pyo3::exceptions::PyUserWarning;
use pyo3::prelude::*;

/// Samples in the first second are not counted: a start far from the reference may saturate
/// briefly by design.
pub const SETTLE_SECONDS: f64 = 1.0;

/// The share above which a run warns.
pub const WARN_SHARE: f64 = 0.05;

/// Counts the samples after the first second and those the output limit held.
#[derive(Clone, Copy, Debug, Default)]
pub struct Share {
    start: Option<f64>,
    last: f64,
    after: u64,
    held: u64,
    warned: bool,
}

impl Share {
    /// One sample at time `t`; `saturated` when the limit held u there. Cost: a few comparisons.
    #[inline(always)]
    pub fn push(&mut self, t: f64, saturated: bool) {
        let start = *self.start.get_or_insert(t);
        self.last = t;
        if t >= start + SETTLE_SECONDS {
            self.after += 1;
            self.held += u64::from(saturated);
        }
    }

    /// The share of the samples after the first second held at the limit (None before any).
    pub fn share(&self) -> Option<f64> {
        (self.after > 0).then(|| self.held as f64 / self.after as f64)
    }

    /// Warns once, when the share exceeds [`WARN_SHARE`] and at least `span` seconds were counted.
    pub fn warn(&mut self, py: Python<'_>, limit: Option<f64>, span: f64) -> PyResult<()> {
        let (Some(share), Some(limit), Some(start)) = (self.share(), limit, self.start) else {
            return Ok(());
        };
        if self.warned || share <= WARN_SHARE || self.last - start - SETTLE_SECONDS < span {
            return Ok(());
        }
        self.warned = true;
        let message = format!(
            "u sat at the output limit (|u| = {limit}) in {:.1} % of the samples after the first second: the \
             actuator cannot give what the loop asks, and the tracking is not what the gains promise. Raise \
             output_limit if the actuator allows, slow the reference, lengthen terminal_time, or size the \
             controller with dsmc.design, which checks the limit against the model's feedforward",
            100.0 * share
        );
        let message = CString::new(message).unwrap_or_default();
        PyErr::warn(py, py.get_type::<PyUserWarning>().as_any(), &message, 1)
    }
}
