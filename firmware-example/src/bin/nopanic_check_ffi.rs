//! Link-time proof that the C ABI (`wakesteer-ffi`) has no panic path: every `extern "C"`
//! entry point is called on black-boxed pointers and lengths (null, misaligned, short and
//! valid ones alike, so no check is folded away), linked with LTO against the C ABI built
//! with its `nopanic-proof` feature, whose panic handler calls a function that does not
//! exist. Any panic the optimiser cannot remove fails the link with
//! `undefined symbol: wakesteer_ffi_panic_path_is_reachable`.
//! Build: `cargo build --release --bin nopanic-check-ffi` (`--features canary` to see it fail).
#![no_std]
#![no_main]

use core::ffi::c_void;
use core::hint::black_box;
use core::mem::MaybeUninit;
use cortex_m_rt::entry;
use wakesteer::{
    wakesteer_abi_version, wakesteer_blob_validate, wakesteer_controller_command,
    wakesteer_controller_init, wakesteer_controller_release, wakesteer_controller_reset,
    wakesteer_controller_size, wakesteer_controller_step, wakesteer_error_name,
    wakesteer_kind_name, wakesteer_status_name, WakesteerBlobInfo, WakesteerCommand,
    WakesteerControllerStorage, WakesteerSample,
};
use wakesteer_firmware_example::{exit, POLICY};

#[entry]
fn main() -> ! {
    let blob: *const u8 = black_box(POLICY.0.as_ptr());
    let blob_len: usize = black_box(POLICY.0.len());
    let mut storage = MaybeUninit::<WakesteerControllerStorage>::uninit();
    let ctrl: *mut c_void = black_box(storage.as_mut_ptr().cast());
    let mut info = MaybeUninit::<WakesteerBlobInfo>::uninit();
    let mut cmd = MaybeUninit::<WakesteerCommand>::uninit();
    let mut acc = 0i32;
    // SAFETY: every pointer is null or points to live memory of the size passed; the blob
    // (flash) outlives the controller; nothing else uses `storage`.
    unsafe {
        acc ^= wakesteer_blob_validate(blob, blob_len, black_box(info.as_mut_ptr())) as i32;
        acc ^= wakesteer_controller_init(
            ctrl,
            black_box(core::mem::size_of::<WakesteerControllerStorage>()),
            blob,
            blob_len,
            black_box(0),
        ) as i32;
        for _ in 0..black_box(4) {
            let s = WakesteerSample {
                wind_speed_ms: black_box(10.0),
                wind_direction_deg: black_box(270.0),
                yaw_offset_deg: black_box(0.0),
            };
            acc ^=
                wakesteer_controller_step(ctrl, black_box(&s), black_box(cmd.as_mut_ptr())) as i32;
        }
        acc ^= wakesteer_controller_command(black_box(ctrl), black_box(cmd.as_mut_ptr())) as i32;
        acc ^= wakesteer_controller_reset(black_box(ctrl)) as i32;
        acc ^= wakesteer_controller_release(black_box(ctrl)) as i32;
    }
    acc ^= wakesteer_controller_size() as i32 ^ wakesteer_abi_version() as i32;
    let code = black_box(acc);
    black_box(wakesteer_error_name(code));
    black_box(wakesteer_status_name(code));
    black_box(wakesteer_kind_name(code));
    #[cfg(feature = "canary")]
    {
        let v = [1u32, 2, 3, 4];
        acc ^= v[black_box(7usize)] as i32;
    }
    black_box(acc);
    exit(0)
}
