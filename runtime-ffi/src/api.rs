//! The `extern "C"` entry points and the C-visible structs.
//!
//! Call sequence (C): `wakesteer_blob_validate` (optional: what the blob is) ->
//! `wakesteer_controller_init` into caller storage -> `wakesteer_controller_step` once per
//! control interval -> `wakesteer_controller_release` (optional). Every function checks its
//! pointers (null, alignment, storage size, an initialised controller) before it reads or
//! writes through any of them, and returns a [`WakesteerError`] code; on an error nothing
//! the caller passed is modified, except that a failed `wakesteer_controller_init` leaves
//! the storage marked as holding no controller.
//!
//! Lifetimes: a controller keeps views of the weights inside the caller's blob bytes (it
//! copies the header and its actor's layer table, not the weights). The runtime's
//! `Controller<'a>` borrows the blob for `'a`; across the C boundary that borrow becomes the
//! documented contract "the blob stays valid and unchanged while a controller made from it
//! is used", and the state stores a `Controller<'static>` made from the caller's pointer.
//! This is the only place a lifetime is asserted rather than checked.

use crate::error::WakesteerError;
use crate::{
    WAKESTEER_ABI_VERSION, WAKESTEER_CONTROLLER_ALIGN, WAKESTEER_CONTROLLER_SIZE,
    WAKESTEER_MAX_ACTORS,
};
use core::ffi::{c_char, c_void};
use core::mem::{align_of, size_of};
use wakesteer_runtime::{Controller, Policy, ScadaSample, Status, YawCommand};

/// One SCADA sample for one control interval (`wakesteer_sample`). Any bit pattern is
/// allowed: NaN, infinities and out-of-range values are sensor faults, not errors.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WakesteerSample {
    /// Farm-global wind speed (mean of the nacelle anemometers), m/s.
    pub wind_speed_ms: f32,
    /// Farm-global wind direction, deg in [0, 360].
    pub wind_direction_deg: f32,
    /// This turbine's measured yaw offset from the wind direction, deg.
    pub yaw_offset_deg: f32,
}

/// The controller's output for one control interval (`wakesteer_command`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WakesteerCommand {
    /// Yaw-offset setpoint for the yaw drive, deg: always finite, inside the blob's yaw
    /// range, and at most one rate step from the previous command.
    pub yaw_offset_deg: f32,
    /// Raw actor output in [-1, 1] (0 when the network did not run).
    pub action: f32,
    /// How the command was made: a `wakesteer_status` code (`WAKESTEER_STATUS_*`).
    pub status: i32,
}

/// `wakesteer_command.status` codes (`wakesteer_status`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum WakesteerStatus {
    /// Valid sample, full sliding windows, the network ran.
    Ok = 0,
    /// Valid sample, the network ran, the sliding windows are not full yet (also the
    /// status of the initial command, before the first step).
    WarmingUp = 1,
    /// Invalid sample (NaN, infinite, out of range): the command returns toward 0 deg at
    /// the rate limit.
    SensorFault = 2,
    /// The network gave a non-finite action: the command returns toward 0 deg.
    NetworkFault = 3,
}

/// `wakesteer_blob_info.kind` codes (`wakesteer_kind`), the blob header's kind byte.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum WakesteerKind {
    /// A yaw policy: the only kind a controller runs.
    YawPolicy = 1,
    /// A DEL surrogate (load estimator): valid, but refused by `wakesteer_controller_init`.
    DelSurrogate = 2,
}

/// `wakesteer_blob_info.source` codes (`wakesteer_source`): who made the weights.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum WakesteerSource {
    /// Seeded random weights (tests, measurements).
    Synthetic = 0,
    /// Trained by `trainer train`.
    Trained = 1,
    /// Fitted by `trainer surrogate fit`.
    SurrogateFit = 2,
    /// Trained outside wakesteer, exported by the Python package.
    External = 3,
}

/// What a valid blob is and holds (`wakesteer_blob_info`), filled by
/// `wakesteer_blob_validate`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WakesteerBlobInfo {
    /// FNV-1a 64 hash of the training config (0 for synthetic weights).
    pub config_hash: u64,
    /// Seed of the training run (or of the synthetic weights).
    pub seed: u64,
    /// Environment steps trained.
    pub train_steps: u64,
    /// Length of the blob, bytes.
    pub total_len: u32,
    /// Control interval the policy was trained for, s: call `wakesteer_controller_step`
    /// once per interval.
    pub control_interval_s: f32,
    /// Lowest yaw offset the controller commands, deg.
    pub yaw_min_deg: f32,
    /// Highest yaw offset the controller commands, deg.
    pub yaw_max_deg: f32,
    /// Yaw rate limit, deg/s (one step moves at most this x the control interval).
    pub yaw_rate_deg_s: f32,
    /// Yaw dead band, deg (0 = none).
    pub yaw_deadband_deg: f32,
    /// DEL-increase limit the policy was trained with, percent (valid if `has_delta_max`).
    pub delta_max_pct: f32,
    /// Format version: 1 or 2.
    pub format_version: u16,
    /// Sliding-mean window, control steps (`WAKESTEER_STATUS_OK` once this many valid
    /// samples were seen).
    pub window_len: u16,
    /// `wakesteer_kind` code (`WAKESTEER_KIND_*`).
    pub kind: u8,
    /// Turbines in the farm the blob was made for.
    pub n_turbines: u8,
    /// Inputs of each network (6 for a yaw policy).
    pub input_dim: u8,
    /// 0 = setpoint, 1 = yaw change.
    pub action_mode: u8,
    /// `wakesteer_source` code (`WAKESTEER_SOURCE_*`).
    pub source: u8,
    /// Actors (networks) in the blob; their turbines are `actor_turbines[0..n_actors]`.
    pub n_actors: u8,
    /// 1 if the policy was trained under a DEL limit (`delta_max_pct`), else 0.
    pub has_delta_max: u8,
    /// Always 0.
    pub reserved: u8,
    /// Turbine index of each actor, in blob order (unused entries 0).
    pub actor_turbines: [u8; WAKESTEER_MAX_ACTORS],
}

/// Marks storage that holds a live controller ("WSCT").
const MAGIC: u32 = 0x5753_4354;

/// What a controller's storage holds. `magic` first, so it can be read before the rest is
/// trusted.
#[repr(C)]
struct State {
    magic: u32,
    last: WakesteerCommand,
    controller: Controller<'static>,
}

const _: () = assert!(size_of::<State>() <= WAKESTEER_CONTROLLER_SIZE);
const _: () = assert!(align_of::<State>() <= WAKESTEER_CONTROLLER_ALIGN);
const _: () = assert!(WAKESTEER_CONTROLLER_ALIGN.is_power_of_two());

fn command_of(c: &YawCommand) -> WakesteerCommand {
    WakesteerCommand {
        yaw_offset_deg: c.yaw_offset_deg,
        action: c.action,
        status: match c.status {
            Status::Ok => WakesteerStatus::Ok,
            Status::WarmingUp => WakesteerStatus::WarmingUp,
            Status::SensorFault => WakesteerStatus::SensorFault,
            Status::NetworkFault => WakesteerStatus::NetworkFault,
        } as i32,
    }
}

fn aligned<T>(p: *const T, align: usize) -> bool {
    (p as usize) % align == 0
}

/// The caller's blob as a slice, after the checks a pointer and length allow.
///
/// # Safety
/// `blob` must point to `len` readable bytes that nobody writes while the slice (or a
/// controller made from it) is used.
unsafe fn blob_slice(blob: *const u8, len: usize) -> Result<&'static [u8], WakesteerError> {
    if blob.is_null() {
        return Err(WakesteerError::NullPointer);
    }
    if len > isize::MAX as usize || (blob as usize).checked_add(len).is_none() {
        return Err(WakesteerError::InvalidArgument);
    }
    // SAFETY: non-null, `len` fits `isize` and does not wrap the address space (checked);
    // readability and immutability for as long as it is used are the caller's contract
    // (the blob outlives its controllers), which is what the `'static` borrow stands for.
    Ok(unsafe { core::slice::from_raw_parts(blob, len) })
}

/// The controller in `ctrl`, if the pointer is usable and the storage holds one.
///
/// # Safety
/// `ctrl`, if non-null and aligned, must point to storage that was passed to
/// `wakesteer_controller_init` or holds no controller (its first word is not [`MAGIC`]).
unsafe fn state<'s>(ctrl: *const c_void) -> Result<&'s State, WakesteerError> {
    if ctrl.is_null() {
        return Err(WakesteerError::NullPointer);
    }
    if !aligned(ctrl, WAKESTEER_CONTROLLER_ALIGN) {
        return Err(WakesteerError::Misaligned);
    }
    // SAFETY: non-null and aligned for `u32` (ALIGN >= 4); the storage is at least 4 bytes
    // (the caller's contract). Volatile: the word may be anything the caller left there.
    let magic = unsafe { core::ptr::read_volatile(ctrl as *const u32) };
    if magic != MAGIC {
        return Err(WakesteerError::NotInitialized);
    }
    // SAFETY: the magic word says `wakesteer_controller_init` wrote a `State` here (aligned,
    // WAKESTEER_CONTROLLER_SIZE >= size_of::<State>() bytes), and nothing else writes it.
    Ok(unsafe { &*(ctrl as *const State) })
}

/// Mutable form of [`state`].
///
/// # Safety
/// As [`state`]; and no other reference to this controller is in use (the controller is not
/// used from two threads at once).
unsafe fn state_mut<'s>(ctrl: *mut c_void) -> Result<&'s mut State, WakesteerError> {
    // SAFETY: forwarded contract.
    unsafe { state(ctrl)? };
    // SAFETY: checked by `state` just above (a live `State`); exclusive by the contract.
    Ok(unsafe { &mut *(ctrl as *mut State) })
}

fn info_of(policy: &Policy<'_>, total_len: usize) -> WakesteerBlobInfo {
    let h = policy.header();
    let mut actor_turbines = [0u8; WAKESTEER_MAX_ACTORS];
    for (slot, a) in actor_turbines.iter_mut().zip(policy.actors()) {
        *slot = a.turbine;
    }
    WakesteerBlobInfo {
        config_hash: h.provenance.config_hash,
        seed: h.provenance.seed,
        train_steps: h.provenance.train_steps,
        total_len: total_len as u32,
        control_interval_s: h.control_interval_s,
        yaw_min_deg: h.yaw_min_deg,
        yaw_max_deg: h.yaw_max_deg,
        yaw_rate_deg_s: h.yaw_rate_deg_s,
        yaw_deadband_deg: h.yaw_deadband_deg,
        delta_max_pct: h.provenance.delta_max_pct.unwrap_or(0.0),
        format_version: policy.format_version(),
        window_len: h.window_len,
        kind: h.kind.code(),
        n_turbines: h.n_turbines,
        input_dim: h.input_dim,
        action_mode: h.action_mode,
        source: h.provenance.source.code(),
        n_actors: policy.actors().len() as u8,
        has_delta_max: h.provenance.delta_max_pct.is_some() as u8,
        reserved: 0,
        actor_turbines,
    }
}

/// Validates a blob in place (length, magic, version, CRC-32, every header field, every
/// layer shape and weight) and, if `info` is not NULL, describes it there.
///
/// A valid DEL surrogate is `WAKESTEER_OK` here (with `info->kind` 2); only
/// `wakesteer_controller_init` refuses it. Needs no storage; 6,656 bytes of stack on a
/// Cortex-M4F (measured). `blob` must be 4-byte aligned (`WAKESTEER_ERROR_BLOB_MISALIGNED`).
/// Reads the whole blob once (CRC-32): milliseconds for a paper-sized blob, so call it at
/// start-up, not per control interval.
///
/// # Safety
/// `blob` must be NULL or point to `blob_len` readable bytes; `info` must be NULL or point
/// to a writable `wakesteer_blob_info`.
#[no_mangle]
pub unsafe extern "C" fn wakesteer_blob_validate(
    blob: *const u8,
    blob_len: usize,
    info: *mut WakesteerBlobInfo,
) -> WakesteerError {
    if !info.is_null() && !aligned(info, align_of::<WakesteerBlobInfo>()) {
        return WakesteerError::Misaligned;
    }
    // SAFETY: forwarded contract on `blob`.
    let bytes = match unsafe { blob_slice(blob, blob_len) } {
        Ok(b) => b,
        Err(e) => return e,
    };
    let policy = match Policy::from_bytes(bytes) {
        Ok(p) => p,
        Err(e) => return WakesteerError::of_blob(&e),
    };
    if !info.is_null() {
        // SAFETY: non-null and aligned (checked above); writable by the contract.
        unsafe { info.write(info_of(&policy, bytes.len())) };
    }
    WakesteerError::Ok
}

/// Creates the controller of `turbine` from a blob, in caller storage of at least
/// `WAKESTEER_CONTROLLER_SIZE` bytes aligned to `WAKESTEER_CONTROLLER_ALIGN`.
///
/// Validates the blob completely first (as `wakesteer_blob_validate`), then refuses
/// anything but a yaw policy (`WAKESTEER_ERROR_NOT_A_POLICY`) and a turbine without an actor
/// (`WAKESTEER_ERROR_NO_ACTOR`). The first command is 0 deg (clamped into the yaw range).
/// The controller reads the weights in place: **the blob must stay valid and unchanged as
/// long as the controller is used.** On failure the storage holds no controller (a later
/// step returns `WAKESTEER_ERROR_NOT_INITIALIZED`), unless the storage itself was refused
/// (null, misaligned, too small, or overlapping the blob: `WAKESTEER_ERROR_INVALID_ARGUMENT`),
/// in which case it is not touched. Validates (CRC-32) the
/// whole blob: a start-up call; 7,688 bytes of stack on a Cortex-M4F (measured).
///
/// # Safety
/// `storage` must be NULL or point to `storage_len` writable bytes not used for anything
/// else while the controller lives; `blob` must be NULL or point to `blob_len` readable
/// bytes that outlive the controller unchanged.
#[no_mangle]
pub unsafe extern "C" fn wakesteer_controller_init(
    storage: *mut c_void,
    storage_len: usize,
    blob: *const u8,
    blob_len: usize,
    turbine: u32,
) -> WakesteerError {
    if storage.is_null() {
        return WakesteerError::NullPointer;
    }
    if !aligned(storage, WAKESTEER_CONTROLLER_ALIGN) {
        return WakesteerError::Misaligned;
    }
    if storage_len < WAKESTEER_CONTROLLER_SIZE {
        return WakesteerError::StorageTooSmall;
    }
    // Storage inside the blob would overwrite the weights it is about to read.
    let (s0, b0) = (storage as usize, blob as usize);
    if !blob.is_null()
        && s0 < b0.saturating_add(blob_len)
        && b0 < s0.saturating_add(WAKESTEER_CONTROLLER_SIZE)
    {
        return WakesteerError::InvalidArgument;
    }
    // SAFETY: non-null, aligned, and at least 4 of its `storage_len` bytes are writable
    // (contract): clear the magic first, so a failure below leaves no controller behind.
    unsafe { core::ptr::write_volatile(storage as *mut u32, 0) };
    // SAFETY: forwarded contract on `blob`, including that it outlives the controller.
    let bytes = match unsafe { blob_slice(blob, blob_len) } {
        Ok(b) => b,
        Err(e) => return e,
    };
    let policy = match Policy::from_bytes(bytes) {
        Ok(p) => p,
        Err(e) => return WakesteerError::of_blob(&e),
    };
    let Ok(turbine) = u8::try_from(turbine) else {
        // Turbine indices are one byte in the blob: no actor can have this one.
        return WakesteerError::NoActor;
    };
    let controller = match Controller::new(&policy, turbine) {
        Ok(c) => c,
        Err(e) => return WakesteerError::of_controller(&e),
    };
    let first = WakesteerCommand {
        yaw_offset_deg: controller.command_deg(),
        action: 0.0,
        status: WakesteerStatus::WarmingUp as i32,
    };
    let state = State {
        magic: MAGIC,
        last: first,
        controller,
    };
    // SAFETY: aligned to WAKESTEER_CONTROLLER_ALIGN >= align_of::<State>() and at least
    // WAKESTEER_CONTROLLER_SIZE >= size_of::<State>() writable bytes (checked above and at
    // compile time); `write` does not read or drop the old contents.
    unsafe { (storage as *mut State).write(state) };
    WakesteerError::Ok
}

/// One control interval: feeds `sample` to the controller, and writes the command to `out`
/// if `out` is not NULL (it is also kept for `wakesteer_controller_command`).
///
/// Whatever the sample's values (NaN, infinite, out of range: a sensor fault, not an
/// error), the command is finite, inside the yaw range and rate-limited. On an error the
/// controller does not step and `out` is not written. Allocation-free and bounded in time:
/// 189,917 Cortex-M4F instructions and 2,324 bytes of stack for the paper's 6-256-256-1
/// actor (measured, `docs/c-api.md`).
///
/// # Safety
/// `ctrl` must be NULL, misaligned, or point to storage given to
/// `wakesteer_controller_init` (whose blob is still valid); `sample` must be NULL or point to
/// a readable `wakesteer_sample`; `out` NULL or a writable `wakesteer_command`. The same
/// controller must not be used from two threads at once.
#[no_mangle]
pub unsafe extern "C" fn wakesteer_controller_step(
    ctrl: *mut c_void,
    sample: *const WakesteerSample,
    out: *mut WakesteerCommand,
) -> WakesteerError {
    // SAFETY: forwarded contract on `ctrl`.
    let st = match unsafe { state_mut(ctrl) } {
        Ok(s) => s,
        Err(e) => return e,
    };
    if sample.is_null() {
        return WakesteerError::NullPointer;
    }
    if !aligned(sample, align_of::<WakesteerSample>())
        || (!out.is_null() && !aligned(out, align_of::<WakesteerCommand>()))
    {
        return WakesteerError::Misaligned;
    }
    // SAFETY: non-null and aligned (checked); readable by the contract; every bit pattern
    // is a valid `WakesteerSample` (three f32).
    let s = unsafe { sample.read() };
    let cmd = st.controller.step(&ScadaSample {
        wind_speed_ms: s.wind_speed_ms,
        wind_direction_deg: s.wind_direction_deg,
        yaw_offset_deg: s.yaw_offset_deg,
    });
    st.last = command_of(&cmd);
    if !out.is_null() {
        // SAFETY: non-null and aligned (checked); writable by the contract.
        unsafe { out.write(st.last) };
    }
    WakesteerError::Ok
}

/// The last command (that of the last step; before the first step the initial command:
/// 0 deg clamped into the yaw range, status `WAKESTEER_STATUS_WARMING_UP`, action 0).
///
/// # Safety
/// As `wakesteer_controller_step` for `ctrl`; `out` NULL or a writable `wakesteer_command`.
#[no_mangle]
pub unsafe extern "C" fn wakesteer_controller_command(
    ctrl: *const c_void,
    out: *mut WakesteerCommand,
) -> WakesteerError {
    // SAFETY: forwarded contract on `ctrl`.
    let st = match unsafe { state(ctrl) } {
        Ok(s) => s,
        Err(e) => return e,
    };
    if out.is_null() {
        return WakesteerError::NullPointer;
    }
    if !aligned(out, align_of::<WakesteerCommand>()) {
        return WakesteerError::Misaligned;
    }
    // SAFETY: non-null and aligned (checked); writable by the contract.
    unsafe { out.write(st.last) };
    WakesteerError::Ok
}

/// Back to the state right after `wakesteer_controller_init`: 0 deg (clamped), empty
/// sliding windows, dead band not yawing.
///
/// # Safety
/// As `wakesteer_controller_step` for `ctrl`.
#[no_mangle]
pub unsafe extern "C" fn wakesteer_controller_reset(ctrl: *mut c_void) -> WakesteerError {
    // SAFETY: forwarded contract on `ctrl`.
    let st = match unsafe { state_mut(ctrl) } {
        Ok(s) => s,
        Err(e) => return e,
    };
    st.controller.reset();
    st.last = WakesteerCommand {
        yaw_offset_deg: st.controller.command_deg(),
        action: 0.0,
        status: WakesteerStatus::WarmingUp as i32,
    };
    WakesteerError::Ok
}

/// Marks the storage as holding no controller (later calls with it return
/// `WAKESTEER_ERROR_NOT_INITIALIZED`). Optional: a controller owns no resources, so storage
/// may also simply be reused; releasing first makes a stale pointer fail loudly.
///
/// # Safety
/// As `wakesteer_controller_step` for `ctrl`.
#[no_mangle]
pub unsafe extern "C" fn wakesteer_controller_release(ctrl: *mut c_void) -> WakesteerError {
    // SAFETY: forwarded contract on `ctrl`.
    let st = match unsafe { state_mut(ctrl) } {
        Ok(s) => s,
        Err(e) => return e,
    };
    st.magic = 0;
    WakesteerError::Ok
}

/// `size_of` the controller state on this target, bytes (at most
/// `WAKESTEER_CONTROLLER_SIZE`, which is what storage must provide).
#[no_mangle]
pub extern "C" fn wakesteer_controller_size() -> usize {
    size_of::<State>()
}

/// The `WAKESTEER_ABI_VERSION` the library was built with: compare it with the header's to
/// catch a header and library of different versions.
#[no_mangle]
pub extern "C" fn wakesteer_abi_version() -> u32 {
    WAKESTEER_ABI_VERSION
}

/// The name of an error code (`"WAKESTEER_ERROR_BLOB_CHECKSUM_MISMATCH"`, ...), a static
/// NUL-terminated string; `"WAKESTEER_ERROR_UNKNOWN_CODE"` for a value that is no code.
#[no_mangle]
pub extern "C" fn wakesteer_error_name(code: i32) -> *const c_char {
    match WakesteerError::from_code(code) {
        Some(e) => e.name().as_ptr(),
        None => c"WAKESTEER_ERROR_UNKNOWN_CODE".as_ptr(),
    }
}

/// The name of a command status (`"WAKESTEER_STATUS_SENSOR_FAULT"`, ...), a static
/// NUL-terminated string; `"WAKESTEER_STATUS_UNKNOWN"` for any other value.
#[no_mangle]
pub extern "C" fn wakesteer_status_name(status: i32) -> *const c_char {
    match status {
        0 => c"WAKESTEER_STATUS_OK",
        1 => c"WAKESTEER_STATUS_WARMING_UP",
        2 => c"WAKESTEER_STATUS_SENSOR_FAULT",
        3 => c"WAKESTEER_STATUS_NETWORK_FAULT",
        _ => c"WAKESTEER_STATUS_UNKNOWN",
    }
    .as_ptr()
}

/// The name of a blob kind (`"WAKESTEER_KIND_YAW_POLICY"`, `"WAKESTEER_KIND_DEL_SURROGATE"`),
/// a static NUL-terminated string; `"WAKESTEER_KIND_UNKNOWN"` for any other value.
#[no_mangle]
pub extern "C" fn wakesteer_kind_name(kind: i32) -> *const c_char {
    match kind {
        1 => c"WAKESTEER_KIND_YAW_POLICY",
        2 => c"WAKESTEER_KIND_DEL_SURROGATE",
        _ => c"WAKESTEER_KIND_UNKNOWN",
    }
    .as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_kind_and_source_codes_are_the_runtime_codes() {
        for (s, w) in [
            (Status::Ok, WakesteerStatus::Ok),
            (Status::WarmingUp, WakesteerStatus::WarmingUp),
            (Status::SensorFault, WakesteerStatus::SensorFault),
            (Status::NetworkFault, WakesteerStatus::NetworkFault),
        ] {
            assert_eq!(s as i32, w as i32);
        }
        use wakesteer_runtime::{BlobKind, Source};
        assert_eq!(
            BlobKind::YawPolicy.code() as i32,
            WakesteerKind::YawPolicy as i32
        );
        assert_eq!(
            BlobKind::DelSurrogate.code() as i32,
            WakesteerKind::DelSurrogate as i32
        );
        for (s, w) in [
            (Source::Synthetic, WakesteerSource::Synthetic),
            (Source::Trained, WakesteerSource::Trained),
            (Source::SurrogateFit, WakesteerSource::SurrogateFit),
            (Source::External, WakesteerSource::External),
        ] {
            assert_eq!(s.code() as i32, w as i32);
        }
    }

    #[test]
    fn info_struct_has_no_implicit_padding() {
        assert_eq!(size_of::<WakesteerBlobInfo>(), 80);
        assert_eq!(size_of::<WakesteerCommand>(), 12);
        assert_eq!(size_of::<WakesteerSample>(), 12);
    }
}
