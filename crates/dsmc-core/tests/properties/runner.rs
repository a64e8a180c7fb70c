//! Runs a property for a configurable number of cases and counts the calls it made.

use std::fmt::Debug;
use std::sync::atomic::{AtomicU64, Ordering};

use proptest::strategy::Strategy;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

/// Cases of each property: `PROPTEST_CASES`, else `default`.
pub fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// Runs `test` on `cases(default)` values of `strategy` (shrinking a failure to a minimal case, then
/// panicking with it); `test` returns how many calls of the API it made. Prints the counts (seen
/// with `-- --nocapture`). Runs on a thread with a large stack: the strategies' values are large
/// and deeply nested, more than the test threads' 2 MiB hold in a debug build.
pub fn check<S>(
    name: &str,
    default: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<u64, TestCaseError> + Sync,
) where
    S: Strategy + Send,
    S::Value: Debug,
{
    let cases = cases(default);
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    let calls = AtomicU64::new(0);
    let result = std::thread::scope(|scope| {
        let (calls, test) = (&calls, &test);
        let run = move || {
            TestRunner::new(config)
                .run(&strategy, |value| {
                    calls.fetch_add(test(value)?, Ordering::Relaxed);
                    Ok(())
                })
                .map_err(|e| e.to_string())
        };
        let thread = std::thread::Builder::new().stack_size(256 << 20).spawn_scoped(scope, run);
        thread.expect("a thread for the property").join()
    });
    match result {
        Ok(Ok(())) => eprintln!("property {name}: {cases} cases, {} calls", calls.load(Ordering::Relaxed)),
        Ok(Err(e)) => panic!("property {name} failed: {e}"),
        Err(panic) => std::panic::resume_unwind(panic),
    }
}
