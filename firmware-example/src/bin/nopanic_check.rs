//! Link-time proof that `Policy::from_bytes`, `Controller::new` and `Controller::step` have no
//! panic path: the panic handler calls a function that does not exist, so if the optimiser
//! leaves any call to it (any reachable panic), linking fails with
//! `undefined symbol: wakesteer_runtime_panic_path_is_reachable`.
//! Inputs go through `black_box` so nothing is folded at compile time.
//! Build: `cargo build --release --bin nopanic-check` (add `--features canary` to see it fail).
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use wakesteer_firmware_example::{exit, POLICY};
use wakesteer_runtime::{Controller, Policy, ScadaSample};

#[cfg(not(feature = "locate"))]
extern "Rust" {
    fn wakesteer_runtime_panic_path_is_reachable() -> !;
}

#[cfg(not(feature = "locate"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // SAFETY: never runs; the symbol does not exist, so a reachable panic cannot link.
    unsafe { wakesteer_runtime_panic_path_is_reachable() }
}

/// With `--features locate` the check links, so `objdump` can show who calls the panic
/// machinery (`scripts/locate-panics.sh`).
#[cfg(feature = "locate")]
#[panic_handler]
#[inline(never)]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        cortex_m::asm::bkpt();
    }
}

#[entry]
fn main() -> ! {
    let bytes: &[u8] = black_box(&POLICY.0);
    let mut acc = 0u32;
    if let Ok(policy) = Policy::from_bytes(bytes) {
        if let Ok(mut c) = Controller::new(&policy, black_box(0)) {
            for _ in 0..black_box(4) {
                let s = ScadaSample {
                    wind_speed_ms: black_box(10.0),
                    wind_direction_deg: black_box(270.0),
                    yaw_offset_deg: black_box(0.0),
                };
                let cmd = c.step(black_box(&s));
                acc ^= cmd.yaw_offset_deg.to_bits() ^ cmd.status as u32;
            }
        }
    }
    #[cfg(feature = "canary")]
    {
        let v = [1u32, 2, 3, 4];
        acc ^= v[black_box(7usize)];
    }
    black_box(acc);
    exit(0)
}
