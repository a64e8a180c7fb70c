//! Long runs that answer Ctrl-C: a check the simulators' record callbacks call every sample, which
//! looks for a pending signal about every 50 ms (re-taking the GIL for it when the run has released
//! it), runs the caller's hook there (a sweep's progress and its executor's cancellation), looks for
//! a cancellation by another thread, and says whether to go on.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use pyo3::prelude::*;

/// How often a run looks for Ctrl-C.
const POLL: Duration = Duration::from_millis(50);
/// Samples between looks at the clock.
const EVERY: u32 = 256;

/// What a watch runs at each look (see [`Watch::with_hook`]).
pub type Hook<'a> = &'a dyn Fn(Python<'_>) -> PyResult<()>;

/// The state of the checks of one run.
pub struct Watch<'a> {
    count: u32,
    /// Samples between looks at the clock: `EVERY`, fewer when each sample is heavy.
    every: u32,
    last: Instant,
    /// Another thread's request to stop (a sweep's cancellation), if any.
    cancel: Option<&'a AtomicBool>,
    /// Whether this thread looks for signals itself (only Python's main thread can: a sweep's
    /// workers leave it to the calling thread, which sets `cancel`).
    poll: bool,
    /// Called at each look, after the signals (a sweep's progress, its executor's cancellation):
    /// an error stops the run as a signal does.
    hook: Option<Hook<'a>>,
    /// The exception that stopped the run (KeyboardInterrupt, or a signal handler's).
    pub error: Option<PyErr>,
}

impl<'a> Watch<'a> {
    /// A watch of the calling thread's signals.
    pub fn signals() -> Self {
        Self {
            count: 0,
            every: EVERY,
            last: Instant::now(),
            cancel: None,
            poll: true,
            hook: None,
            error: None,
        }
    }

    /// The same watch, running `hook` at each look (about every 50 ms).
    pub fn with_hook(mut self, hook: Hook<'a>) -> Self {
        self.hook = Some(hook);
        self
    }

    /// A watch of another thread's cancellation only (a sweep's worker).
    pub fn cancelled_by(cancel: &'a AtomicBool) -> Self {
        Self {
            count: 0,
            every: EVERY,
            last: Instant::now(),
            cancel: Some(cancel),
            poll: false,
            hook: None,
            error: None,
        }
    }

    /// The same watch for a run in `mode`: with k plant substeps per sample it looks at the clock
    /// every 256 / k samples (every sample from k = 256), so that a sample of many substeps does
    /// not put off the look past 50 ms (about 256 RK4 substeps between looks, a few microseconds).
    pub fn for_mode(mut self, mode: dsmc_core::Mode) -> Self {
        let substeps = match mode {
            dsmc_core::Mode::Sampled { plant_substeps } => plant_substeps,
            dsmc_core::Mode::Continuous => 1,
        };
        self.every = (EVERY / substeps.max(1)).max(1);
        self
    }

    /// True to go on. Cheap: a counter most samples (inlined into the caller's loop), the clock
    /// every 256, Python every 50 ms.
    #[inline(always)]
    pub fn go_on(&mut self) -> bool {
        self.count += 1;
        self.count < self.every || self.look()
    }

    /// The look of [`Watch::go_on`] every `every` samples, out of line: the cancellation, the clock,
    /// and Python's signals and the hook every 50 ms.
    #[cold]
    #[inline(never)]
    fn look(&mut self) -> bool {
        self.count = 0;
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return false;
        }
        if !self.poll || self.last.elapsed() < POLL {
            return true;
        }
        self.last = Instant::now();
        // Takes the GIL if this thread does not hold it (a run that released it), else reuses it.
        let hook = self.hook;
        match Python::attach(|py| py.check_signals().and_then(|()| hook.map_or(Ok(()), |h| h(py)))) {
            Ok(()) => true,
            Err(error) => {
                self.error = Some(error);
                false
            }
        }
    }
}
