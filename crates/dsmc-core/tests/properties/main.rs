//! Property tests over the whole input space of dsmc-core: random configurations across their
//! valid range (extremes included) and outside it, random, non-finite, subnormal and huge inputs,
//! long-running clocks. Every output is finite or an error, and an error leaves the object exactly
//! as it was (compared whole), for the scalar and N-channel controllers, the baselines, the
//! estimators, `simulate` and `metrics`, in f64 and f32.
//!
//! `PROPTEST_CASES` sets the cases of every property (the quick default is a few hundred each);
//! the long run, 16 properties x 62,500 = 10^6 cases (docs/reliability.md):
//!
//! ```sh
//! PROPTEST_CASES=62500 cargo test --release -p dsmc-core --test properties -- --nocapture
//! ```

mod baselines;
mod checks;
mod config;
mod controller;
mod estimators;
mod inputs;
mod metrics;
mod multi;
mod reference;
mod regressions;
mod runner;
mod sim;
mod values;
