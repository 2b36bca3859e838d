//! The agents' observation: `[ws, mean ws, wd, mean wd, yaw, mean yaw]`, scaled to [-1, 1].
//!
//! This is the one code path for observations: the trainer's environment builds its
//! observations with [`ObservationWindows`] and [`ObsRange::scale`] too, so what the policy
//! sees in training is what it sees on the turbine.
//!
//! Sliding means are recomputed from the window buffer every step (no running sum), so there
//! is no drift and the result depends only on the samples in the window, in order.
//! The wind-direction mean is wrap-safe: samples are unwrapped relative to the newest one
//! before averaging, so 359 deg and 1 deg average to 0 deg, not 180 deg.

use crate::MAX_WINDOW;
use heapless::Deque;
use serde::{Deserialize, Serialize};

/// Number of observation features per agent.
pub const OBS_DIM: usize = 6;

/// Where the turbine's own yaw sits in the observation [`ObservationWindows::push`] builds
/// (`[ws, mean ws, wd, mean wd, yaw, mean yaw]`): the yaw offset and its sliding mean.
pub const YAW_FEATURES: [usize; 2] = [4, 5];

/// Linear map of a physical range `[lo, hi]` onto [-1, 1], clamped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObsRange {
    /// Physical value mapped to -1.
    pub lo: f32,
    /// Physical value mapped to +1.
    pub hi: f32,
}

impl ObsRange {
    /// `2 (x - lo) / (hi - lo) - 1`, clamped to [-1, 1]. NaN stays NaN (callers never pass it).
    // Explicit comparisons rather than `f32::clamp`: no assertion (panic path) to prove away.
    #[allow(clippy::manual_clamp)]
    #[inline]
    pub fn scale(&self, x: f32) -> f32 {
        let s = 2.0 * (x - self.lo) / (self.hi - self.lo) - 1.0;
        if s > 1.0 {
            1.0
        } else if s < -1.0 {
            -1.0
        } else {
            s
        }
    }
}

/// Wrap an angle in degrees into [-180, 180).
#[inline]
pub fn wrap_180(deg: f32) -> f32 {
    let mut d = libm::fmodf(deg + 180.0, 360.0);
    if d < 0.0 {
        d += 360.0;
    }
    d - 180.0
}

/// Wrap an angle in degrees into [0, 360).
#[inline]
pub fn wrap_360(deg: f32) -> f32 {
    let mut d = libm::fmodf(deg, 360.0);
    if d < 0.0 {
        d += 360.0;
    }
    if d >= 360.0 {
        d -= 360.0;
    }
    d
}

/// Fixed-capacity sliding window of the last `len` values.
#[derive(Clone, Debug)]
struct Window {
    buf: Deque<f32, MAX_WINDOW>,
    len: usize,
}

impl Window {
    fn new(len: usize) -> Self {
        Window {
            buf: Deque::new(),
            len: len.clamp(1, MAX_WINDOW),
        }
    }
    fn push(&mut self, x: f32) {
        if self.buf.len() >= self.len {
            let _ = self.buf.pop_front();
        }
        // Cannot fail: len <= capacity and we just made room.
        let _ = self.buf.push_back(x);
    }
    fn mean(&self) -> f32 {
        let mut s = 0.0f32;
        for &x in self.buf.iter() {
            s += x;
        }
        let n = self.buf.len();
        if n == 0 {
            0.0
        } else {
            s / n as f32
        }
    }
    /// Wrap-safe mean of directions in degrees, in [0, 360).
    fn mean_direction(&self) -> f32 {
        let Some(&newest) = self.buf.back() else {
            return 0.0;
        };
        let mut s = 0.0f32;
        for &x in self.buf.iter() {
            s += wrap_180(x - newest);
        }
        wrap_360(newest + s / self.buf.len() as f32)
    }
}

/// The three sliding windows behind one agent's observation.
#[derive(Clone, Debug)]
pub struct ObservationWindows {
    ws: Window,
    wd: Window,
    yaw: Window,
}

impl ObservationWindows {
    /// Windows of `len` control steps (clamped to 1..=[`MAX_WINDOW`]).
    pub fn new(len: usize) -> Self {
        ObservationWindows {
            ws: Window::new(len),
            wd: Window::new(len),
            yaw: Window::new(len),
        }
    }

    /// Forget all samples (environment reset).
    pub fn clear(&mut self) {
        self.ws.buf.clear();
        self.wd.buf.clear();
        self.yaw.buf.clear();
    }

    /// True once every window holds `len` samples.
    pub fn is_full(&self) -> bool {
        self.ws.buf.len() >= self.ws.len
    }

    /// Add one valid sample: global wind speed (m/s), global wind direction (deg), own yaw
    /// offset (deg); returns the raw (unscaled) observation.
    pub fn push(&mut self, ws_ms: f32, wd_deg: f32, yaw_deg: f32) -> [f32; OBS_DIM] {
        let wd = wrap_360(wd_deg);
        self.ws.push(ws_ms);
        self.wd.push(wd);
        self.yaw.push(yaw_deg);
        [
            ws_ms,
            self.ws.mean(),
            wd,
            self.wd.mean_direction(),
            yaw_deg,
            self.yaw.mean(),
        ]
    }

    /// Scale a raw observation feature by feature.
    pub fn scale(raw: &[f32; OBS_DIM], ranges: &[ObsRange; OBS_DIM]) -> [f32; OBS_DIM] {
        let mut out = [0.0f32; OBS_DIM];
        for ((o, &x), r) in out.iter_mut().zip(raw).zip(ranges) {
            *o = r.scale(x);
        }
        out
    }
}
