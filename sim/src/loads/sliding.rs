//! Sliding-window rainflow DEL: the paper's Fig. 4a estimator (10-minute windows of the
//! simulated blade-root flapwise moment), kept for every turbine of a farm and evaluated
//! every control step without allocating.
//!
//! A window that is not full yet (the first 10 minutes of a run) gives the DEL of what it
//! holds with the reference cycles scaled to its length (1 Hz equivalent), so values are
//! comparable throughout; callers that need full windows check [`SlidingDel::is_full`].

use super::blade::FlapLoads;
use super::rainflow::{RainflowCounter, N_REF_10MIN, WOHLER_M_BLADE};
use crate::farm::Farm;

/// Load-model samples per 1 s flow step (10 Hz resolves 1P and 3P at 16 rpm).
pub const SUB_STEPS: usize = 10;

/// The last `window` samples of one moment series and the DEL over them.
#[derive(Clone, Debug)]
pub struct SlidingDel {
    buf: Vec<f64>,
    head: usize,
    filled: usize,
    rate_hz: f64,
    counter: RainflowCounter,
}

impl SlidingDel {
    /// A window of `window_s` seconds of a series sampled at `rate_hz`.
    pub fn new(window_s: f64, rate_hz: f64) -> Self {
        let n = ((window_s * rate_hz).round() as usize).max(2);
        SlidingDel {
            buf: vec![0.0; n],
            head: 0,
            filled: 0,
            rate_hz,
            counter: RainflowCounter::with_capacity(n),
        }
    }

    /// Add one sample (kNm).
    pub fn push(&mut self, x: f64) {
        self.buf[self.head] = x;
        self.head = (self.head + 1) % self.buf.len();
        self.filled = (self.filled + 1).min(self.buf.len());
    }

    /// Forget all samples.
    pub fn clear(&mut self) {
        self.head = 0;
        self.filled = 0;
    }

    /// True once the window holds `window_s` of samples.
    pub fn is_full(&self) -> bool {
        self.filled == self.buf.len()
    }

    /// Samples in the window.
    pub fn len(&self) -> usize {
        self.filled
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.filled == 0
    }

    /// The samples in time order.
    pub fn samples(&self) -> impl Iterator<Item = f64> + '_ {
        in_time_order(&self.buf, self.head, self.filled)
    }

    /// Rainflow DEL over the window, kNm (Wöhler m = 10; N_ref = 600 per 10 minutes, scaled
    /// to the window's length); 0 while empty.
    pub fn del_knm(&mut self) -> f64 {
        if self.filled < 2 {
            return 0.0;
        }
        let n_ref = N_REF_10MIN * (self.filled as f64 / self.rate_hz) / 600.0;
        let series = in_time_order(&self.buf, self.head, self.filled);
        self.counter.del(series, WOHLER_M_BLADE, n_ref)
    }
}

/// The `filled` newest samples of a ring buffer whose next write goes to `head`, oldest first.
fn in_time_order(buf: &[f64], head: usize, filled: usize) -> impl Iterator<Item = f64> + '_ {
    let n = buf.len();
    let first = (head + n - filled) % n;
    (0..filled).map(move |k| buf[(first + k) % n])
}

/// Blade-root flapwise loads of every turbine of one farm, each with its sliding-window DEL.
#[derive(Clone, Debug)]
pub struct FarmLoads {
    flap: Vec<FlapLoads>,
    windows: Vec<SlidingDel>,
}

impl FarmLoads {
    /// Loads of `n_turbines` turbines, `window_s` windows (600 s) at flow step `dt_s`.
    pub fn new(n_turbines: usize, window_s: f64, dt_s: f64) -> Self {
        let rate = SUB_STEPS as f64 / dt_s;
        FarmLoads {
            flap: (0..n_turbines)
                .map(|i| FlapLoads::new(i, SUB_STEPS))
                .collect(),
            windows: (0..n_turbines)
                .map(|_| SlidingDel::new(window_s, rate))
                .collect(),
        }
    }

    /// Simulate the farm's current flow step's moments (call after every `Farm::step`).
    pub fn record(&mut self, farm: &Farm) {
        for (f, w) in self.flap.iter_mut().zip(self.windows.iter_mut()) {
            f.sample(farm, |m| w.push(m));
        }
    }

    /// Each turbine's sliding-window rainflow DEL, kNm, into `out` (no allocation).
    pub fn dels_into(&mut self, out: &mut [f64]) {
        for (o, w) in out.iter_mut().zip(self.windows.iter_mut()) {
            *o = w.del_knm();
        }
    }

    /// Each turbine's sliding-window rainflow DEL, kNm.
    pub fn dels(&mut self) -> Vec<f64> {
        let mut v = vec![0.0; self.windows.len()];
        self.dels_into(&mut v);
        v
    }

    /// True once every window is full.
    pub fn is_full(&self) -> bool {
        self.windows.iter().all(|w| w.is_full())
    }

    /// The windows (samples in time order), one per turbine.
    pub fn windows(&self) -> &[SlidingDel] {
        &self.windows
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::loads::damage_equivalent_load;

    #[test]
    fn sliding_window_equals_del_of_the_last_samples() {
        let x: Vec<f64> = (0..2500)
            .map(|i| {
                let t = i as f64 * 0.1;
                100.0 * (0.7 * t).sin() + 30.0 * (2.3 * t).cos() + (i % 7) as f64
            })
            .collect();
        let mut w = SlidingDel::new(60.0, 10.0);
        for (k, &v) in x.iter().enumerate() {
            w.push(v);
            if k % 97 == 0 || k == x.len() - 1 {
                let lo = (k + 1).saturating_sub(600);
                let n_ref = 600.0 * ((k + 1 - lo) as f64 / 10.0) / 600.0;
                let want = damage_equivalent_load(&x[lo..=k], 10.0, n_ref);
                let got = w.del_knm();
                assert!(
                    (got - want).abs() <= 1e-9 * want.max(1.0),
                    "{k}: {got} vs {want}"
                );
                assert_eq!(w.is_full(), k + 1 >= 600);
                assert!(w.samples().eq(x[lo..=k].iter().copied()));
            }
        }
    }
}
