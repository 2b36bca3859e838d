//! wakesteer C ABI: the `no_std` runtime (`wakesteer-runtime`) behind plain C functions, for
//! turbine controllers written in C, C++ or anything that can call C.
//!
//! Built as `libwakesteer.a` (host and `thumbv7em-none-eabihf`); the header
//! `include/wakesteer.h` is generated from this crate by cbindgen (`cbindgen.toml`) and
//! committed. The integration guide for C programmers is `docs/c-api.md`.
//!
//! Design:
//! - **No heap on either side.** The caller provides the controller's storage, at least
//!   [`WAKESTEER_CONTROLLER_SIZE`] bytes aligned to [`WAKESTEER_CONTROLLER_ALIGN`]; the
//!   library writes its state there and keeps no global state.
//! - **Every failure is a code** ([`WakesteerError`], named by [`api::wakesteer_error_name`]);
//!   null pointers, misaligned or short storage and corrupted blobs are refused, never
//!   dereferenced. `unsafe` is confined to the pointer boundary in [`api`].
//! - **No panics.** The runtime has no panic path (link-time check), and neither has this
//!   crate: firmware-example's `nopanic-check-ffi` links every entry point with LTO and a
//!   panic handler that cannot link (the `nopanic-proof` feature).
//! - **The controller borrows the blob.** The weights are read in place from the caller's
//!   blob bytes (flash, typically): the blob must stay valid and unchanged as long as any
//!   controller made from it is used.
#![no_std]
#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

pub mod api;
pub mod error;

pub use api::*;
pub use error::WakesteerError;

/// Bytes of storage one controller needs (an upper bound for every supported target: 32-bit
/// Cortex-M and 64-bit hosts; checked at compile time on each). The exact size on the target
/// at hand is `wakesteer_controller_size()`.
pub const WAKESTEER_CONTROLLER_SIZE: usize = 1344;
/// Alignment, in bytes, that a controller's storage needs.
pub const WAKESTEER_CONTROLLER_ALIGN: usize = 8;
/// Most actors (turbines) one blob can hold (the runtime's compiled capacity).
pub const WAKESTEER_MAX_ACTORS: usize = 16;
const _: () = assert!(WAKESTEER_MAX_ACTORS == wakesteer_runtime::MAX_ACTORS);
/// Version of this C ABI (function set, structs, codes); bumped on any incompatible change.
pub const WAKESTEER_ABI_VERSION: u32 = 1;

/// The panic handler of the shipped library. No panic path is reachable (the runtime's and
/// this crate's are proven absent at link time), so this never runs; if it did, it traps
/// (`udf` on Arm: a HardFault; `ud2` on x86: SIGILL) rather than return into C.
#[cfg(all(not(test), not(feature = "nopanic-proof")))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        #[cfg(any(target_arch = "arm", target_arch = "aarch64"))]
        // SAFETY: `udf` raises an undefined-instruction exception and touches no memory.
        unsafe {
            core::arch::asm!("udf #0")
        };
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        // SAFETY: `ud2` raises an invalid-opcode exception and touches no memory.
        unsafe {
            core::arch::asm!("ud2")
        };
    }
}

#[cfg(all(not(test), feature = "nopanic-proof"))]
extern "Rust" {
    fn wakesteer_ffi_panic_path_is_reachable() -> !;
}

/// With `nopanic-proof`: a reachable panic is a link error naming
/// `wakesteer_ffi_panic_path_is_reachable`.
#[cfg(all(not(test), feature = "nopanic-proof"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // SAFETY: never runs; the symbol does not exist, so a reachable panic cannot link.
    unsafe { wakesteer_ffi_panic_path_is_reachable() }
}

/// Ready-made controller storage (`wakesteer_controller_storage` in C): declare one per
/// controller (static, or on a stack that outlives it) and pass its address with
/// `sizeof(wakesteer_controller_storage)`.
#[repr(C, align(8))]
pub struct WakesteerControllerStorage {
    /// Opaque.
    pub bytes: [u8; WAKESTEER_CONTROLLER_SIZE],
}

const _: () =
    assert!(core::mem::align_of::<WakesteerControllerStorage>() == WAKESTEER_CONTROLLER_ALIGN);
