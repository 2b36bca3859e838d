//! Measurement firmware: runs 40 valid control steps of turbine 0, with the 41st framed by
//! two marker functions so an instruction trace can count the instructions of one
//! `Controller::step`, and measures that step's stack use by painting the stack.
//! Prints `STACK <bytes>` and exits 0. Driven by `scripts/measure-firmware.sh`.
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use panic_semihosting as _;
use wakesteer_firmware_example::{code, exit, POLICY};
use wakesteer_runtime::{Controller, Policy, ScadaSample, YawCommand};

#[no_mangle]
#[inline(never)]
pub extern "C" fn wakesteer_mark_begin() {
    black_box(0xB1u32);
}

#[no_mangle]
#[inline(never)]
pub extern "C" fn wakesteer_mark_end() {
    black_box(0xE2u32);
    black_box(0xE3u32);
}

const PAINT: u32 = 0xDEAD_BEEF;
const PAINT_BYTES: usize = 16 * 1024;

#[inline(never)]
fn measured_step(c: &mut Controller, s: &ScadaSample) -> YawCommand {
    c.step(s)
}

#[entry]
fn main() -> ! {
    let Ok(policy) = Policy::from_bytes(&POLICY.0) else {
        exit(code::BAD_POLICY)
    };
    let Ok(mut c) = Controller::new(&policy, 0) else {
        exit(code::NO_ACTOR)
    };
    let sample = |k: u32| ScadaSample {
        wind_speed_ms: black_box(10.0 + 0.01 * k as f32),
        wind_direction_deg: black_box(270.0),
        yaw_offset_deg: black_box(0.1 * k as f32),
    };
    for k in 0..40 {
        black_box(c.step(&sample(k)));
    }
    // Paint the stack below the current stack pointer, run one step, find the deepest word
    // that changed. The margin keeps this frame's own locals out of the painted region.
    let sp = cortex_m::register::msp::read() as usize;
    let lo = sp - PAINT_BYTES;
    let hi = sp - 64;
    let mut a = lo;
    while a < hi {
        // SAFETY: RAM below the stack pointer is unused stack (4 MiB RAM, stack at the top).
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
    let s = sample(40);
    wakesteer_mark_begin();
    let cmd = measured_step(&mut c, &s);
    wakesteer_mark_end();
    black_box(cmd);
    let mut deepest = hi;
    let mut a = lo;
    while a < hi {
        // SAFETY: as above.
        if unsafe { core::ptr::read_volatile(a as *const u32) } != PAINT {
            deepest = a;
            break;
        }
        a += 4;
    }
    hprintln!("STACK {}", sp - deepest);
    hprintln!(
        "SIZES policy {} controller {} macs {}",
        core::mem::size_of::<Policy>(),
        core::mem::size_of::<Controller>(),
        policy.actor(0).map_or(0, |a| a.mac_count())
    );
    exit(code::OK)
}
