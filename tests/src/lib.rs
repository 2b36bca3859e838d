//! Helpers for the cross-crate tests: build the firmware, run it under QEMU, replay the same
//! trace through the host runtime, and compare.

/// The README's code blocks, compiled as doctests (`cargo test --doc -p wakesteer-tests`).
#[doc = include_str!("../../README.md")]
pub struct ReadmeExamples;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;
use wakesteer_export::trace::ScadaTrace;
use wakesteer_export::AlignedBytes;
use wakesteer_runtime::{Controller, Policy, ScadaSample};

/// One command as the firmware prints it: step, turbine, yaw bits, status, action bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CommandBits {
    /// Control step.
    pub step: u32,
    /// Turbine.
    pub turbine: u32,
    /// `yaw_offset_deg.to_bits()`.
    pub yaw_bits: u32,
    /// `Status as u32`.
    pub status: u32,
    /// `action.to_bits()`.
    pub action_bits: u32,
}

/// f32 bit patterns equal, or both NaN (NaN sign bits differ between x86_64 and ARM).
pub fn same_f32(a: u32, b: u32) -> bool {
    a == b || (f32::from_bits(a).is_nan() && f32::from_bits(b).is_nan())
}

impl CommandBits {
    /// Equal, with NaN compared as a class.
    pub fn matches(&self, o: &CommandBits) -> bool {
        self.step == o.step
            && self.turbine == o.turbine
            && self.status == o.status
            && same_f32(self.yaw_bits, o.yaw_bits)
            && same_f32(self.action_bits, o.action_bits)
    }
}

/// The trace sample turbine `t` sees at step `k`.
pub fn trace_sample(trace: &ScadaTrace, k: usize, t: usize) -> ScadaSample {
    let (ws, wd, yaw) = trace.sample(k, t);
    ScadaSample {
        wind_speed_ms: ws,
        wind_direction_deg: wd,
        yaw_offset_deg: yaw,
    }
}

/// Replay `trace` through the host runtime, in the firmware's order.
pub fn host_commands(blob: &[u8], trace: &ScadaTrace) -> Vec<CommandBits> {
    let bytes = AlignedBytes::new(blob);
    let policy = Policy::from_bytes(bytes.as_bytes()).expect("valid policy");
    let mut ctrls: Vec<Controller> = (0..trace.n_turbines)
        .map(|t| Controller::new(&policy, t as u8).expect("actor"))
        .collect();
    let mut out = Vec::new();
    for k in 0..trace.len() {
        for (t, c) in ctrls.iter_mut().enumerate() {
            let cmd = c.step(&trace_sample(trace, k, t));
            out.push(CommandBits {
                step: k as u32,
                turbine: t as u32,
                yaw_bits: cmd.yaw_offset_deg.to_bits(),
                status: cmd.status as u32,
                action_bits: cmd.action.to_bits(),
            });
        }
    }
    out
}

/// Parse the firmware's `C ...` lines.
pub fn parse_firmware_output(text: &str) -> Result<Vec<CommandBits>, String> {
    let mut out = Vec::new();
    for line in text.lines().filter(|l| l.starts_with("C ")) {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 6 {
            return Err(format!("bad line {line:?}"));
        }
        let dec = |s: &str| s.parse::<u32>().map_err(|e| format!("{line:?}: {e}"));
        let hex = |s: &str| u32::from_str_radix(s, 16).map_err(|e| format!("{line:?}: {e}"));
        out.push(CommandBits {
            step: dec(f[1])?,
            turbine: dec(f[2])?,
            yaw_bits: hex(f[3])?,
            status: dec(f[4])?,
            action_bits: hex(f[5])?,
        });
    }
    Ok(out)
}

/// The firmware crate's folder.
pub fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../firmware-example")
}

/// `cargo build --release --bin <bin>` in the firmware crate (its own target and config),
/// embedding `policy` and `trace`. Returns the ELF path, or cargo's stderr on failure.
pub fn build_firmware(
    bin: &str,
    features: &[&str],
    policy: &Path,
    trace: &Path,
) -> Result<PathBuf, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(firmware_dir())
        .args(["build", "--release", "--bin", bin])
        .env("WAKESTEER_POLICY", policy)
        .env("WAKESTEER_TRACE", trace)
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    if !features.is_empty() {
        cmd.args(["--features", &features.join(",")]);
    }
    let out = cmd.output().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    Ok(firmware_dir()
        .join("target/thumbv7em-none-eabihf/release")
        .join(bin))
}

/// Run an ELF on QEMU mps2-an386 (Cortex-M4F) with semihosting; returns (exit code, stdout).
pub fn run_qemu(elf: &Path, timeout: Duration) -> Result<(i32, String), String> {
    let out = Command::new("timeout")
        .arg(format!("{}", timeout.as_secs().max(1)))
        .args([
            "qemu-system-arm",
            "-machine",
            "mps2-an386",
            "-cpu",
            "cortex-m4",
            "-nographic",
        ])
        .args([
            "-monitor",
            "none",
            "-serial",
            "null",
            "-semihosting-config",
            "enable=on,target=native",
        ])
        .arg("-kernel")
        .arg(elf)
        .output()
        .map_err(|e| format!("cannot start qemu-system-arm: {e}"))?;
    Ok((
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    ))
}

/// A small policy (6-8-4-1, two turbines) for exhaustive tests.
pub fn small_policy_spec(seed: u64) -> wakesteer_export::PolicySpec {
    wakesteer_export::synthetic::synthetic_policy(seed, 2, &[8, 4])
}

/// Samples of the fault trace (seed 7, 3 turbines) behind the committed command fixtures.
pub const FIXTURE_TRACE_SAMPLES: usize = 1000;

/// Command fixture file: `"WSCB"`, u32 LE turbines, u32 LE samples, then per command
/// (step-major, turbine-minor, so step and turbine are implied) u32 yaw bits, u32 status,
/// u32 action bits, all LE.
pub fn write_command_bits(n_turbines: usize, cmds: &[CommandBits]) -> Vec<u8> {
    let mut out = b"WSCB".to_vec();
    out.extend_from_slice(&(n_turbines as u32).to_le_bytes());
    out.extend_from_slice(&((cmds.len() / n_turbines.max(1)) as u32).to_le_bytes());
    for c in cmds {
        for v in [c.yaw_bits, c.status, c.action_bits] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// Read a file written by [`write_command_bits`].
pub fn read_command_bits(bytes: &[u8]) -> Result<Vec<CommandBits>, String> {
    if bytes.get(..4) != Some(b"WSCB".as_slice()) {
        return Err("not a command fixture (magic)".into());
    }
    let word = |k: usize| -> Result<u32, String> {
        bytes
            .get(4 + 4 * k..8 + 4 * k)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .ok_or_else(|| format!("truncated at word {k}"))
    };
    let (nt, ns) = (word(0)? as usize, word(1)? as usize);
    if nt == 0 || bytes.len() != 12 + 12 * nt * ns {
        return Err(format!("{} bytes for {ns} x {nt} commands", bytes.len()));
    }
    (0..nt * ns)
        .map(|i| {
            let w = |j: usize| word(2 + 3 * i + j);
            Ok(CommandBits {
                step: (i / nt) as u32,
                turbine: (i % nt) as u32,
                yaw_bits: w(0)?,
                status: w(1)?,
                action_bits: w(2)?,
            })
        })
        .collect()
}
