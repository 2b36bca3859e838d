//! Rotor-sector inflow sensors: 4 sectors (left, right, top, bottom) x 15 points on the rotor
//! disk, each point's wind speed kept over a sliding window (10 minutes by default), giving
//! per sector the space-averaged mean wind speed and turbulence intensity the DEL surrogate
//! takes as inputs (paper, section DEL surrogate), and, beyond the paper, the standard
//! deviation over the window of the left-right and top-bottom sector-mean differences: the
//! rotor-scale asymmetry a blade sweeps through once per revolution (a meandering wake edge),
//! which per-sector TIs alone do not tell apart from turbulence that moves the whole rotor.

/// Sectors in output order.
pub const SECTORS: [&str; 4] = ["left", "right", "top", "bottom"];
/// Points per sector.
pub const POINTS_PER_SECTOR: usize = 15;

/// Sensor positions, (y/R, z/R), sector-major (15 left, 15 right, 15 top, 15 bottom).
/// Each sector is the 90 deg quadrant around its direction ("left" = +y, looking downwind),
/// sampled at radii 0.35, 0.65, 0.9 R and azimuths -36, -18, 0, 18, 36 deg about its centre.
pub fn sector_points() -> Vec<(f64, f64)> {
    let centres = [90.0f64, 270.0, 0.0, 180.0]; // azimuth from +z toward +y: left, right, top, bottom
    let mut pts = Vec::with_capacity(60);
    for c in centres {
        for r in [0.35, 0.65, 0.9] {
            for da in [-36.0, -18.0, 0.0, 18.0, 36.0] {
                let a = (c + da).to_radians();
                pts.push((r * a.sin(), r * a.cos()));
            }
        }
    }
    pts
}

/// Sector averages over the window.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectorInputs {
    /// Mean wind speed per sector (left, right, top, bottom), m/s.
    pub ws_ms: [f64; 4],
    /// Turbulence intensity per sector (mean over the sector's points of std/mean).
    pub ti: [f64; 4],
    /// Standard deviation over the window of (left - right) and (top - bottom) sector-mean
    /// wind speed, m/s.
    pub asym_std_ms: [f64; 2],
}

/// The two sector-mean differences of one sample: (left - right, top - bottom), m/s.
fn sector_differences(u: &[f32; 60]) -> [f64; 2] {
    let mean = |s: usize| {
        u[s * POINTS_PER_SECTOR..(s + 1) * POINTS_PER_SECTOR]
            .iter()
            .map(|&v| v as f64)
            .sum::<f64>()
            / POINTS_PER_SECTOR as f64
    };
    [mean(0) - mean(1), mean(2) - mean(3)]
}

/// Sliding-window statistics of the 60 sensor points of one rotor.
#[derive(Clone, Debug)]
pub struct SectorSensors {
    window: usize,
    buf: Vec<[f32; 60]>,
    head: usize,
    filled: usize,
    sum: [f64; 60],
    sumsq: [f64; 60],
    /// Running sums of the two sector differences and of their squares.
    diff_sum: [f64; 2],
    diff_sumsq: [f64; 2],
    since_resum: usize,
}

impl SectorSensors {
    /// A window of `window` samples (600 at 1 s steps = 10 minutes).
    pub fn new(window: usize) -> Self {
        let window = window.max(1);
        SectorSensors {
            window,
            buf: vec![[0.0; 60]; window],
            head: 0,
            filled: 0,
            sum: [0.0; 60],
            sumsq: [0.0; 60],
            diff_sum: [0.0; 2],
            diff_sumsq: [0.0; 2],
            since_resum: 0,
        }
    }

    /// Forget all samples.
    pub fn clear(&mut self) {
        *self = Self::new(self.window);
    }

    /// Add one sample of the 60 point wind speeds.
    pub fn push(&mut self, u: &[f32; 60]) {
        if self.filled == self.window {
            let old = self.buf[self.head];
            self.subtract(&old);
        } else {
            self.filled += 1;
        }
        self.buf[self.head] = *u;
        self.add(u);
        self.head = (self.head + 1) % self.window;
        self.since_resum += 1;
        if self.since_resum >= 4 * self.window {
            // Re-sum from the buffer now and then so running sums carry no drift.
            self.since_resum = 0;
            self.sum = [0.0; 60];
            self.sumsq = [0.0; 60];
            self.diff_sum = [0.0; 2];
            self.diff_sumsq = [0.0; 2];
            let n = self.filled;
            for k in 0..n {
                let row = self.buf[(self.head + self.window - n + k) % self.window];
                self.add(&row);
            }
        }
    }

    /// Adds one sample to the running sums.
    fn add(&mut self, row: &[f32; 60]) {
        for ((s, q), &v) in self.sum.iter_mut().zip(&mut self.sumsq).zip(row) {
            *s += v as f64;
            *q += (v as f64).powi(2);
        }
        let d = sector_differences(row);
        for ((s, q), d) in self.diff_sum.iter_mut().zip(&mut self.diff_sumsq).zip(d) {
            *s += d;
            *q += d * d;
        }
    }

    /// Removes one sample from the running sums.
    fn subtract(&mut self, row: &[f32; 60]) {
        for ((s, q), &v) in self.sum.iter_mut().zip(&mut self.sumsq).zip(row) {
            *s -= v as f64;
            *q -= (v as f64).powi(2);
        }
        let d = sector_differences(row);
        for ((s, q), d) in self.diff_sum.iter_mut().zip(&mut self.diff_sumsq).zip(d) {
            *s -= d;
            *q -= d * d;
        }
    }

    /// Samples in the window.
    pub fn len(&self) -> usize {
        self.filled
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.filled == 0
    }

    /// Sector means, TIs and asymmetry spreads over the window so far.
    pub fn inputs(&self) -> SectorInputs {
        let n = self.filled.max(1) as f64;
        let mut out = SectorInputs::default();
        for s in 0..4 {
            let (mut ws, mut ti) = (0.0, 0.0);
            for p in 0..POINTS_PER_SECTOR {
                let i = s * POINTS_PER_SECTOR + p;
                let m = self.sum[i] / n;
                let var = (self.sumsq[i] / n - m * m).max(0.0);
                ws += m;
                ti += if m > 0.0 { var.sqrt() / m } else { 0.0 };
            }
            out.ws_ms[s] = ws / POINTS_PER_SECTOR as f64;
            out.ti[s] = ti / POINTS_PER_SECTOR as f64;
        }
        for k in 0..2 {
            let m = self.diff_sum[k] / n;
            out.asym_std_ms[k] = (self.diff_sumsq[k] / n - m * m).max(0.0).sqrt();
        }
        out
    }
}

/// Sliding mean of one scalar (the yaw offset over the sensor window), with the same
/// occasional re-summation as [`SectorSensors`] so the running sum carries no drift.
#[derive(Clone, Debug)]
pub struct SlidingMean {
    buf: Vec<f64>,
    head: usize,
    filled: usize,
    sum: f64,
    since_resum: usize,
}

impl SlidingMean {
    /// A window of `window` samples.
    pub fn new(window: usize) -> Self {
        SlidingMean {
            buf: vec![0.0; window.max(1)],
            head: 0,
            filled: 0,
            sum: 0.0,
            since_resum: 0,
        }
    }

    /// Forget all samples.
    pub fn clear(&mut self) {
        self.head = 0;
        self.filled = 0;
        self.sum = 0.0;
        self.since_resum = 0;
    }

    /// Add one sample.
    pub fn push(&mut self, x: f64) {
        let n = self.buf.len();
        if self.filled == n {
            self.sum -= self.buf[self.head];
        } else {
            self.filled += 1;
        }
        self.buf[self.head] = x;
        self.sum += x;
        self.head = (self.head + 1) % n;
        self.since_resum += 1;
        if self.since_resum >= 4 * n {
            self.since_resum = 0;
            let first = (self.head + n - self.filled) % n;
            self.sum = (0..self.filled).map(|k| self.buf[(first + k) % n]).sum();
        }
    }

    /// Mean over the window (0 while empty).
    pub fn mean(&self) -> f64 {
        if self.filled == 0 {
            0.0
        } else {
            self.sum / self.filled as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Left and right swing against each other (+-1 m/s about 10), top and bottom stay at 10:
    /// the left-right difference is +-2 m/s (std 2), the top-bottom difference 0; a sliding
    /// window that has dropped old samples gives the same as one that never held them.
    #[test]
    fn asymmetry_spreads_are_the_std_of_the_sector_differences() {
        let sample = |a: f32| {
            let mut u = [10.0f32; 60];
            for p in 0..POINTS_PER_SECTOR {
                u[p] = 10.0 + a;
                u[POINTS_PER_SECTOR + p] = 10.0 - a;
            }
            u
        };
        let mut s = SectorSensors::new(4);
        for k in 0..4 {
            s.push(&sample(if k % 2 == 0 { 1.0 } else { -1.0 }));
        }
        let i = s.inputs();
        assert!((i.asym_std_ms[0] - 2.0).abs() < 1e-9, "{:?}", i.asym_std_ms);
        assert!(i.asym_std_ms[1].abs() < 1e-9);
        assert!((i.ws_ms[0] - 10.0).abs() < 1e-9 && (i.ws_ms[1] - 10.0).abs() < 1e-9);
        // Forty calm samples push the swings out of the window (and through a re-sum).
        for _ in 0..40 {
            s.push(&sample(0.0));
        }
        assert!(s.inputs().asym_std_ms[0].abs() < 1e-6);
    }
}
