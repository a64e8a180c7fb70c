//! The caller-owned controller and estimator structs, and every conversion of a C pointer into a
//! Rust reference. All of this crate's `unsafe` is here, except the exported functions, which only
//! forward their own contract to these.
//!
//! A struct is a tag word and storage words. `dsmc_init_*` writes a validated `Controller<R>` (or
//! `Estimator<R>`) into the storage and then the tag; every other function reads the tag first and
//! refuses the struct with `DSMC_STATUS_NOT_INITIALISED` unless it is this kind's and precision's.
//! A zeroed struct (a C static) or one of the other precision is therefore refused, and so is a
//! stack variable never initialised, unless its first word happens to equal the tag (one chance in
//! 2^32). The storage is only ever interpreted as the Rust value behind that tag. Storage sizes are
//! constants in the header (C needs a complete type); the assertions below fail the build if
//! dsmc-core's types outgrow them or need a stricter alignment.

use core::ffi::c_char;
use core::mem::{MaybeUninit, align_of, offset_of, size_of};

use dsmc_core::{Controller, Estimator};

use crate::status::Fault;
use crate::types::{dsmc_config, dsmc_measurement, dsmc_model, dsmc_reference};

/// Storage words (`uint32_t`) of a `dsmc_controller_f32`: `Controller<f32>` is 148 bytes.
pub const DSMC_CONTROLLER_F32_WORDS: usize = 37;
/// Storage words (`uint64_t`) of a `dsmc_controller_f64`: `Controller<f64>` is 296 bytes.
pub const DSMC_CONTROLLER_F64_WORDS: usize = 37;
/// Storage words (`uint64_t`) of a `dsmc_estimator_f32`: `Estimator<f32>` is 96 bytes on a 64-bit
/// host, less on a 32-bit target (it holds two `usize`s).
pub const DSMC_ESTIMATOR_F32_WORDS: usize = 12;
/// Storage words (`uint64_t`) of a `dsmc_estimator_f64`: `Estimator<f64>` is 168 bytes on a 64-bit host.
pub const DSMC_ESTIMATOR_F64_WORDS: usize = 21;

/// The controller in single precision (float): the paper's adaptive PID dynamic sliding mode
/// controller, 140 bytes, owned by the caller (a static, a local, a member of its own struct) and
/// written by dsmc functions alone. Initialise it with `dsmc_init_f32` before any other call; a
/// zeroed one is refused with `DSMC_STATUS_NOT_INITIALISED`. It may be copied by assignment or
/// memcpy (the copy is an independent controller). Its fields are private.
#[repr(C)]
pub struct dsmc_controller_f32 {
    /// Private: the tag of an initialised f32 controller.
    _tag: u32,
    /// Private: the controller's state, configuration and terminal function.
    _storage: [u32; DSMC_CONTROLLER_F32_WORDS],
}

/// The controller in double precision, as `dsmc_controller_f32`: 280 bytes, aligned to 8.
#[repr(C)]
pub struct dsmc_controller_f64 {
    /// Private: the tag of an initialised f64 controller.
    _tag: u32,
    /// Private: padding, kept 0.
    _reserved: u32,
    /// Private: the controller's state, configuration and terminal function.
    _storage: [u64; DSMC_CONTROLLER_F64_WORDS],
}

/// A velocity estimator in single precision for position-only control (a robust exact
/// differentiator, a model-assisted observer, or a filtered difference), 104 bytes, owned by the
/// caller as `dsmc_controller_f32` is. Initialise it with `dsmc_differentiator_init_f32`,
/// `dsmc_observer_init_f32` or `dsmc_filtered_difference_init_f32`. Its fields are private.
#[repr(C)]
pub struct dsmc_estimator_f32 {
    /// Private: the tag of an initialised f32 estimator.
    _tag: u32,
    /// Private: padding, kept 0.
    _reserved: u32,
    /// Private: the estimator's gains and state.
    _storage: [u64; DSMC_ESTIMATOR_F32_WORDS],
}

/// A velocity estimator in double precision, as `dsmc_estimator_f32`: 176 bytes.
#[repr(C)]
pub struct dsmc_estimator_f64 {
    /// Private: the tag of an initialised f64 estimator.
    _tag: u32,
    /// Private: padding, kept 0.
    _reserved: u32,
    /// Private: the estimator's gains and state.
    _storage: [u64; DSMC_ESTIMATOR_F64_WORDS],
}

/// A caller-owned struct that holds one Rust value behind a tag.
pub(crate) trait Slot: Sized {
    /// What the storage holds once the tag is set.
    type Value: Copy;
    /// The tag of an initialised struct of this kind and precision.
    const TAG: u32;
    /// Byte offset of the storage.
    const STORAGE: usize;
}

/// Asserts at compile time that `$slot`'s storage holds `$value`: large enough, aligned enough,
/// and no more than `$slack` bytes larger (so that the header's size stays honest).
macro_rules! slot {
    ($slot:ty, $value:ty, $tag:expr, $slack:expr) => {
        impl Slot for $slot {
            type Value = $value;
            const TAG: u32 = $tag;
            const STORAGE: usize = offset_of!($slot, _storage);
        }
        const _: () = {
            let storage = size_of::<$slot>() - offset_of!($slot, _storage);
            assert!(size_of::<$value>() <= storage, "the storage is too small: raise its WORDS constant");
            assert!(storage - size_of::<$value>() <= $slack, "the storage is too large: lower its WORDS");
            assert!(align_of::<$value>() <= align_of::<$slot>(), "the storage is not aligned enough");
            assert!(offset_of!($slot, _storage) % align_of::<$value>() == 0, "misaligned storage");
        };
        impl Default for $slot {
            /// Zeroed, as a C static is: not initialised.
            fn default() -> Self {
                // SAFETY: the struct is integers only, for which all-zero bytes are a valid value.
                unsafe { core::mem::zeroed() }
            }
        }
    };
}

slot!(dsmc_controller_f32, Controller<f32>, 0xD5C0_F032, 3);
slot!(dsmc_controller_f64, Controller<f64>, 0xD5C0_F064, 7);
slot!(dsmc_estimator_f32, Estimator<f32>, 0xD5E5_F032, 16);
slot!(dsmc_estimator_f64, Estimator<f64>, 0xD5E5_F064, 16);

/// Types that C writes and Rust reads: every bit pattern is a valid value.
///
/// # Safety
/// Implement only for `#[repr(C)]` types made of floats and integers.
pub(crate) unsafe trait Plain: Copy {}

// SAFETY: each is a #[repr(C)] struct of floats and u32s only.
unsafe impl<R: crate::Float> Plain for dsmc_config<R> {}
// SAFETY: as above.
unsafe impl<R: crate::Float> Plain for dsmc_measurement<R> {}
// SAFETY: as above.
unsafe impl<R: crate::Float> Plain for dsmc_reference<R> {}
// SAFETY: as above.
unsafe impl<R: crate::Float> Plain for dsmc_model<R> {}
// SAFETY: as above.
unsafe impl<R: crate::Float> Plain for crate::types::dsmc_design_task<R> {}

/// The caller's array `p[0 .. count]` of design points as dsmc-core's, in place, for the call.
///
/// # Safety
/// `p` is NULL, misaligned, or points to `count` consecutive `dsmc_design_point`s readable for the
/// call that no argument written by the call overlaps.
pub(crate) unsafe fn design_points<'a, R: crate::Float>(
    p: *const crate::types::dsmc_design_point<R>,
    count: usize,
) -> Result<&'a [dsmc_core::DesignPoint<R>], Fault> {
    check(p, "points")?;
    // SAFETY: p is non-null and aligned (checked) and points to `count` readable points (the
    // contract); dsmc_design_point and DesignPoint are #[repr(C)] structs of the same twelve R
    // fields in the same order (the layout assertions in `types`), and any bits are valid floats.
    Ok(unsafe { core::slice::from_raw_parts(p.cast::<dsmc_core::DesignPoint<R>>(), count) })
}

/// Null and alignment checks of a pointer argument named `name`.
#[inline(always)]
fn check<T>(p: *const T, name: &'static str) -> Result<(), Fault> {
    if p.is_null() {
        Err(Fault::Null(name))
    } else if !p.is_aligned() {
        Err(Fault::Misaligned(name))
    } else {
        Ok(())
    }
}

/// A copy of the caller's `*p`.
///
/// # Safety
/// `p` is NULL, misaligned, or points to an object of type `T` readable for the call.
#[inline(always)]
pub(crate) unsafe fn input<T: Plain>(p: *const T, name: &'static str) -> Result<T, Fault> {
    check(p, name)?;
    // SAFETY: p is non-null and aligned (checked) and points to a readable T (the contract); any
    // bit pattern is a valid T (`Plain`), whatever C stored there.
    Ok(unsafe { p.read() })
}

/// The caller's `*p` in place, for the call.
///
/// # Safety
/// `p` is NULL, misaligned, or points to an object of type `T` readable for the call that no
/// argument written by the call overlaps.
#[inline(always)]
pub(crate) unsafe fn borrowed<'a, T: Plain>(p: *const T, name: &'static str) -> Result<&'a T, Fault> {
    check(p, name)?;
    // SAFETY: p is non-null and aligned (checked), readable and not written for the call (the
    // contract); any bit pattern is a valid T (`Plain`).
    Ok(unsafe { &*p })
}

/// The caller's `*p` as a place to write a `T` into (not read: it may hold anything).
///
/// # Safety
/// `p` is NULL, misaligned, or points to an object of type `T` writable for the call that no other
/// argument overlaps.
#[inline(always)]
pub(crate) unsafe fn output<'a, T>(p: *mut T, name: &'static str) -> Result<&'a mut MaybeUninit<T>, Fault> {
    check(p, name)?;
    // SAFETY: p is non-null and aligned (checked), writable and unaliased for the call (the
    // contract); MaybeUninit<T> has the layout of T and no validity requirement.
    Ok(unsafe { &mut *p.cast::<MaybeUninit<T>>() })
}

/// The tag word of `*p`, read through a raw pointer (no reference to the struct is formed).
///
/// # Safety
/// `p` is non-null, aligned and points to a readable `S`.
#[inline(always)]
unsafe fn tag<S: Slot>(p: *const S) -> u32 {
    // The tag is the first field of every slot (offset 0).
    // SAFETY: p points to a readable, aligned S (the contract) whose first field is a u32; C's
    // memory always holds some bit pattern there, and every bit pattern is a valid u32.
    unsafe { p.cast::<u32>().read() }
}

/// The storage of `*p` as a pointer to its value.
#[inline(always)]
fn storage<S: Slot>(p: *const S) -> *mut S::Value {
    p.cast::<u8>().wrapping_add(S::STORAGE).cast::<S::Value>().cast_mut()
}

/// The value behind an initialised struct, to change in place.
///
/// # Safety
/// `p` is NULL, misaligned, or points to an `S` readable and writable for the call that no other
/// argument overlaps, and which only dsmc functions wrote since its initialisation (copies of
/// whole structs are fine).
#[inline(always)]
pub(crate) unsafe fn value_mut<'a, S: Slot>(
    p: *mut S,
    name: &'static str,
) -> Result<&'a mut S::Value, Fault> {
    check(p, name)?;
    // SAFETY: checked non-null and aligned; readable by the contract.
    if unsafe { tag(p) } != S::TAG {
        return Err(Fault::NotInitialised(name));
    }
    // SAFETY: the tag is set only by `Init::set`, after it wrote a valid S::Value into the storage,
    // which lies inside *p and is aligned for the value (the assertions of `slot!`); only dsmc
    // functions write the struct (the contract), and they keep a valid value there. Unaliased for
    // the call by the contract.
    Ok(unsafe { &mut *storage(p) })
}

/// The value behind an initialised struct, to read.
///
/// # Safety
/// As [`value_mut`], read-only: `p` is NULL, misaligned, or points to an `S` readable for the call
/// and written by dsmc functions alone.
#[inline(always)]
pub(crate) unsafe fn value<'a, S: Slot>(p: *const S, name: &'static str) -> Result<&'a S::Value, Fault> {
    check(p, name)?;
    // SAFETY: checked non-null and aligned; readable by the contract.
    if unsafe { tag(p) } != S::TAG {
        return Err(Fault::NotInitialised(name));
    }
    // SAFETY: as in `value_mut`: a valid, aligned S::Value lies in the storage behind this tag.
    Ok(unsafe { &*storage(p) })
}

/// A checked struct that `set` initialises.
pub(crate) struct Init<S: Slot> {
    p: *mut S,
}

/// A struct to initialise (its present content, initialised or not, is not read).
///
/// # Safety
/// `p` is NULL, misaligned, or points to an `S` writable for the call that no other argument
/// overlaps; `set` must be called, if at all, within the call.
#[inline(always)]
pub(crate) unsafe fn init<S: Slot>(p: *mut S, name: &'static str) -> Result<Init<S>, Fault> {
    check(p, name)?;
    Ok(Init { p })
}

impl<S: Slot> Init<S> {
    /// Writes `value` into the storage, then the tag (and zeroes the padding word, if any).
    #[inline(always)]
    pub(crate) fn set(self, value: S::Value) {
        // SAFETY: `init`'s contract: p is non-null, aligned and writable for the call; the storage
        // lies inside *p, aligned for the value (the assertions of `slot!`). The value is written
        // before the tag, so the tag never stands in front of anything but a valid value.
        unsafe {
            storage(self.p).write(value);
            if S::STORAGE == 8 {
                self.p.cast::<u32>().wrapping_add(1).write(0);
            }
            self.p.cast::<u32>().write(S::TAG);
        }
    }
}

/// The caller's text buffer of `len` bytes; `None` when `len` is 0 (nothing is written).
///
/// # Safety
/// `buffer` is NULL or points to `len` writable bytes that no other argument overlaps.
pub(crate) unsafe fn text<'a>(buffer: *mut c_char, len: usize) -> Result<Option<&'a mut [u8]>, Fault> {
    if len == 0 {
        return Ok(None);
    }
    if buffer.is_null() {
        return Err(Fault::Null("buffer"));
    }
    // SAFETY: non-null (checked), `len` writable bytes, unaliased (the contract); u8 has alignment 1
    // and any bit pattern; `len` <= isize::MAX since the caller has an object that large.
    Ok(Some(unsafe { core::slice::from_raw_parts_mut(buffer.cast::<u8>(), len) }))
}
