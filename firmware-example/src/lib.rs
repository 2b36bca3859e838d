//! Shared pieces of the firmware binaries: the embedded blob and trace, semihosting exit
//! with a code, and the trace reader.
#![no_std]

use wakesteer_runtime::ScadaSample;

/// 4-byte alignment for `include_bytes!`, so the runtime can view weights as `&[f32]`.
#[repr(C, align(4))]
pub struct Aligned<B: ?Sized>(pub B);

/// The embedded policy blob.
pub static POLICY: &Aligned<[u8]> =
    &Aligned(*include_bytes!(concat!(env!("OUT_DIR"), "/policy.bin")));
/// The embedded SCADA trace (format in `export::trace`).
pub static TRACE: &Aligned<[u8]> =
    &Aligned(*include_bytes!(concat!(env!("OUT_DIR"), "/trace.bin")));

/// Exit codes.
pub mod code {
    /// All steps ran.
    pub const OK: u32 = 0;
    /// Policy missing or rejected.
    pub const BAD_POLICY: u32 = 2;
    /// Trace missing or malformed.
    pub const BAD_TRACE: u32 = 3;
    /// The policy has no actor for a trace column.
    pub const NO_ACTOR: u32 = 4;
    /// The blob is valid but not a yaw policy (a DEL surrogate, say).
    pub const NOT_A_POLICY: u32 = 5;
}

/// Stop QEMU with `code` (semihosting SYS_EXIT_EXTENDED, ADP_Stopped_ApplicationExit).
pub fn exit(code: u32) -> ! {
    let block: [usize; 2] = [0x20026, code as usize];
    // SAFETY: a semihosting call with a valid parameter block; QEMU does not return.
    unsafe {
        cortex_m_semihosting::syscall1(0x20, block.as_ptr() as usize);
    }
    loop {
        cortex_m::asm::bkpt();
    }
}

fn le_u32(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at + 4)?;
    Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// A view of the trace: `n_turbines` yaw columns per sample.
pub struct Trace<'a> {
    /// Yaw columns.
    pub n_turbines: usize,
    /// Samples.
    pub n_samples: usize,
    data: &'a [u8],
}

impl<'a> Trace<'a> {
    /// Parse the header; `None` if the trace is malformed.
    pub fn parse(b: &'a [u8]) -> Option<Self> {
        if b.get(0..4)? != b"WSTR" {
            return None;
        }
        let n_turbines = le_u32(b, 4)? as usize;
        let n_samples = le_u32(b, 8)? as usize;
        let data = b.get(12..)?;
        if n_turbines == 0 || data.len() != n_samples * (2 + n_turbines) * 4 {
            return None;
        }
        Some(Trace {
            n_turbines,
            n_samples,
            data,
        })
    }

    fn value(&self, k: usize, col: usize) -> f32 {
        let at = (k * (2 + self.n_turbines) + col) * 4;
        le_u32(self.data, at).map_or(f32::NAN, f32::from_bits)
    }

    /// The sample turbine `t` sees at step `k`.
    pub fn sample(&self, k: usize, t: usize) -> ScadaSample {
        ScadaSample {
            wind_speed_ms: self.value(k, 0),
            wind_direction_deg: self.value(k, 1),
            yaw_offset_deg: self.value(k, 2 + t),
        }
    }
}
