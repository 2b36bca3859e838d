//! SCADA trace files: the samples a firmware replays through the controllers.
//!
//! Format (little-endian): `"WSTR"`, u32 n_turbines, u32 n_samples, then per sample
//! `ws_ms, wd_deg, yaw_deg[n_turbines]` as f32. The synthetic trace mixes a plausible
//! 10 m/s, 270 deg inflow with the faults a controller must survive: NaN, infinities, spikes,
//! negative speeds, out-of-range directions and yaw readings, and 359 -> 1 deg wraps.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A trace held in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct ScadaTrace {
    /// Turbines (yaw columns).
    pub n_turbines: usize,
    /// Row-major samples, `2 + n_turbines` values each.
    pub values: Vec<f32>,
}

impl ScadaTrace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.values.len() / (2 + self.n_turbines)
    }
    /// True if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// `(ws, wd, yaw of turbine)` for sample `k`.
    pub fn sample(&self, k: usize, turbine: usize) -> (f32, f32, f32) {
        let row = &self.values[k * (2 + self.n_turbines)..];
        (row[0], row[1], row[2 + turbine])
    }
    /// Serialise to the file format.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = b"WSTR".to_vec();
        out.extend_from_slice(&(self.n_turbines as u32).to_le_bytes());
        out.extend_from_slice(&(self.len() as u32).to_le_bytes());
        for v in &self.values {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }
}

/// A seeded synthetic trace of `n` samples with faults sprinkled in.
pub fn synthetic_trace(seed: u64, n: usize, n_turbines: usize) -> ScadaTrace {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut values = Vec::with_capacity(n * (2 + n_turbines));
    let (mut ws_noise, mut wd_noise) = (0.0f32, 0.0f32);
    let mut yaw: Vec<f32> = vec![0.0; n_turbines];
    let specials = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e30,
        -1e30,
        -5.0,
        400.0,
        1e-40,
        -0.0,
        1000.0,
    ];
    for k in 0..n {
        ws_noise = 0.95 * ws_noise + 0.3 * rng.gen_range(-1.0f32..1.0);
        wd_noise = 0.9 * wd_noise + 1.0 * rng.gen_range(-1.0f32..1.0);
        let mut ws = 10.0 + 2.0 * ws_noise;
        // The second quarter of the trace veers through north: 350 -> 10 deg and back.
        let phase = k as f32 / n as f32;
        let base_wd = if (0.25..0.5).contains(&phase) {
            let s = (phase - 0.25) / 0.25 * std::f32::consts::TAU;
            360.0 + 12.0 * s.sin()
        } else {
            270.0
        };
        let mut wd = base_wd + wd_noise;
        wd = wd.rem_euclid(360.0);
        for (i, y) in yaw.iter_mut().enumerate() {
            *y = (*y + rng.gen_range(-1.0f32..1.0)).clamp(-30.0, 30.0) * 0.999 + 0.01 * i as f32;
        }
        let mut row_yaw = yaw.clone();
        // Faults: a burst of NaN, then random single faults in any column.
        if (n / 10..n / 10 + 20).contains(&k) {
            ws = f32::NAN;
        } else if rng.gen_bool(0.03) {
            let v = specials[rng.gen_range(0..specials.len())];
            match rng.gen_range(0..3) {
                0 => ws = v,
                1 => wd = v,
                _ => {
                    let t = rng.gen_range(0..n_turbines);
                    row_yaw[t] = v;
                }
            }
        }
        values.push(ws);
        values.push(wd);
        values.extend_from_slice(&row_yaw);
    }
    ScadaTrace { n_turbines, values }
}
