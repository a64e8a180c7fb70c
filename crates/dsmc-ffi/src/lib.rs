//! C bindings of dsmc-core, the adaptive chattering-free PID sliding mode controller of Mobayen
//! (2015): a static library (`libdsmc_ffi.a`) and the header `include/dsmc.h` that cbindgen
//! generates from this crate (`generate-header.sh`; `tests/header.rs` fails when it is stale).
//!
//! The API follows CMSIS-DSP's `arm_pid_init_f32(&S, ...)` / `arm_pid_f32(&S, in)`: the caller owns
//! a complete state struct (`dsmc_controller_f32`, a static or a local), `dsmc_init_f32` validates
//! a configuration into it and `dsmc_step_f32` runs one sample. Every function exists in `_f32` and
//! `_f64`, returns a `dsmc_status`, checks each pointer for NULL and alignment, and on any error
//! writes nothing. Nothing allocates; nothing can unwind into C (see the panic handler below).
//!
//! Generics do not cross the C ABI, and cbindgen reads the source, not macro expansions: the value
//! structs are generic here (`dsmc_config<R>`, which cbindgen names `dsmc_config_f32` and
//! `dsmc_config_f64`), the exported functions are written out for each precision in [`api`], and
//! each forwards to one generic implementation in `ops`. All `unsafe` is in this crate (the
//! workspace forbids it elsewhere) and nearly all in `handle`, each block with its `// SAFETY:`.

#![no_std]
// The library's own code may not panic, even on paths the optimiser would remove.
#![cfg_attr(
    not(test),
    deny(clippy::panic, clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]
#![allow(non_camel_case_types)]

#[cfg(test)]
extern crate std;

pub mod api;
mod handle;
mod ops;
mod status;
mod types;
mod version;

pub use api::*;
pub use handle::{
    DSMC_CONTROLLER_F32_WORDS, DSMC_CONTROLLER_F64_WORDS, DSMC_ESTIMATOR_F32_WORDS, DSMC_ESTIMATOR_F64_WORDS,
    dsmc_controller_f32, dsmc_controller_f64, dsmc_estimator_f32, dsmc_estimator_f64,
};
pub use status::dsmc_status;
pub use types::{
    DSMC_ACTUATION_APPLIED, DSMC_ACTUATION_COMMANDED, DSMC_ACTUATION_SATURATED, DSMC_ADAPTATION_ADAPTIVE,
    DSMC_ADAPTATION_FIXED, DSMC_DISCRETIZATION_EXPLICIT, DSMC_DISCRETIZATION_IMPLICIT, DSMC_SENSORS_POSITION,
    DSMC_SENSORS_STATE, DSMC_SWITCHING_SATURATION, DSMC_SWITCHING_SIGN, dsmc_config, dsmc_design_point,
    dsmc_design_report, dsmc_design_task, dsmc_measurement, dsmc_model, dsmc_output, dsmc_reference,
    dsmc_state,
};
pub use version::{DSMC_VERSION_MAJOR, DSMC_VERSION_MINOR, DSMC_VERSION_PATCH};

/// The two precisions, and the caller-owned structs of each.
pub(crate) trait Float: dsmc_core::Real {
    /// +INFINITY: "no limit" in a `dsmc_config`.
    fn infinity() -> Self;
    /// The controller struct of this precision.
    type Controller: handle::Slot<Value = dsmc_core::Controller<Self>>;
    /// The estimator struct of this precision.
    type Estimator: handle::Slot<Value = dsmc_core::Estimator<Self>>;
}

impl Float for f32 {
    fn infinity() -> Self {
        f32::INFINITY
    }
    type Controller = dsmc_controller_f32;
    type Estimator = dsmc_estimator_f32;
}

impl Float for f64 {
    fn infinity() -> Self {
        f64::INFINITY
    }
    type Controller = dsmc_controller_f64;
    type Estimator = dsmc_estimator_f64;
}

/// On a bare-metal target nothing provides a panic handler, so the library brings one. dsmc-core
/// never panics by design and this crate's own code is denied every panicking construct, so the
/// handler is reached only through a bounds check the optimiser could not remove on a struct that C
/// code corrupted; it then stops the core with a permanent undefined-instruction fault (UsageFault,
/// escalated to HardFault), which the firmware's fault handler or watchdog sees, instead of
/// returning into corrupted state. It never unwinds (the target's panic strategy is abort). On a
/// hosted target std's handler is linked (dsmc-core uses std there), and a panic aborts the process
/// at the `extern "C"` boundary.
#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        #[cfg(target_arch = "arm")]
        // SAFETY: `udf` raises an undefined-instruction exception; it touches no memory or register
        // the compiler relies on, and control never comes back here (the fault handler does not
        // return to a permanently undefined instruction, and if it did the loop would fault again).
        unsafe {
            core::arch::asm!("udf #0", options(nomem, nostack));
        }
        #[cfg(not(target_arch = "arm"))]
        core::hint::spin_loop();
    }
}
