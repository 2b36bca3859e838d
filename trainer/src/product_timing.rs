//! Where a run's matrix products spend their time, by shape: an opt-in tally of every
//! [`group_gemm`](crate::fma_gemm::group_gemm) call (its shape, operand layouts, start and
//! finish; calls, seconds, FLOPs), for `update_profile --by-product`.
//!
//! Off by default: then each product pays one relaxed atomic load. On, it pays a clock read
//! and a locked map update per call (about a microsecond against the 20-1,500 us a product
//! of the paper's update takes). The tally is process-wide; products run from the team's
//! threads are timed once, by the thread that called `group_gemm`.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

static ENABLED: AtomicBool = AtomicBool::new(false);
static TALLY: Mutex<BTreeMap<String, Entry>> = Mutex::new(BTreeMap::new());

/// One shape's totals.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Entry {
    /// Calls.
    pub calls: usize,
    /// Wall seconds summed over the calls.
    pub secs: f64,
    /// Floating-point operations summed over the calls (`2 groups m n k` each).
    pub flops: f64,
}

impl Entry {
    /// GFLOP/s over the calls.
    pub fn gflops(&self) -> f64 {
        if self.secs > 0.0 {
            self.flops / self.secs / 1e9
        } else {
            0.0
        }
    }
}

/// Start tallying (and clear what was tallied before).
pub fn enable() {
    clear();
    ENABLED.store(true, Ordering::Relaxed);
}

/// Stop tallying; what was tallied stays readable.
pub fn disable() {
    ENABLED.store(false, Ordering::Relaxed);
}

/// Whether products are being tallied.
#[inline]
pub fn enabled() -> bool {
    ENABLED.load(Ordering::Relaxed)
}

/// Forget what was tallied.
pub fn clear() {
    TALLY.lock().unwrap_or_else(|e| e.into_inner()).clear();
}

/// Add one call of the product named `shape`.
pub fn record(shape: String, secs: f64, flops: f64) {
    let mut tally = TALLY.lock().unwrap_or_else(|e| e.into_inner());
    let e = tally.entry(shape).or_default();
    e.calls += 1;
    e.secs += secs;
    e.flops += flops;
}

/// What was tallied, by shape name (sorted).
pub fn snapshot() -> Vec<(String, Entry)> {
    TALLY
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .map(|(k, v)| (k.clone(), *v))
        .collect()
}

/// The tally as a Markdown table: shape, calls, share of the products' time, GFLOP/s.
pub fn markdown(rows: &[(String, Entry)]) -> String {
    let total: f64 = rows.iter().map(|(_, e)| e.secs).sum();
    let mut s = String::from(
        "| product (groups, m x n x k, A / B layout, start, finish) | calls | share of the \
         products' time | GFLOP/s |\n|---|---|---|---|\n",
    );
    for (name, e) in rows {
        s += &format!(
            "| {name} | {} | {:.1} % | {:.1} |\n",
            e.calls,
            100.0 * e.secs / total.max(f64::MIN_POSITIVE),
            e.gflops()
        );
    }
    let flops: f64 = rows.iter().map(|(_, e)| e.flops).sum();
    s += &format!(
        "| all | {} | 100 % | {:.1} |\n",
        rows.iter().map(|(_, e)| e.calls).sum::<usize>(),
        if total > 0.0 {
            flops / total / 1e9
        } else {
            0.0
        }
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fma_gemm::{group_gemm, Finish, Layout, Start};

    #[test]
    fn a_tallied_product_is_counted_with_its_flops() {
        enable();
        let (g, m, n, k) = (2, 3, 4, 5);
        let a = vec![1.0f32; g * m * k];
        let b = vec![1.0f32; g * k * n];
        let mut c = vec![0.0f32; g * m * n];
        let product = |c: &mut [f32]| {
            group_gemm(
                c,
                &a,
                Layout::RowMajor,
                &b,
                Layout::Transposed,
                (g, m, n, k),
                Start::Zero,
                Finish::Relu,
            )
        };
        for _ in 0..3 {
            product(&mut c);
        }
        disable();
        let rows = snapshot();
        let (name, e) = rows
            .iter()
            .find(|(name, _)| name.starts_with("g2 3x4x5"))
            .expect("the product was tallied");
        assert!(name.contains("A row-major, B transposed") && name.contains("zero, relu"));
        assert_eq!(e.calls, 3);
        assert_eq!(e.flops, 3.0 * 2.0 * (g * m * n * k) as f64);
        assert!(c.iter().all(|&v| v == 5.0));
        // Off again: further products are not counted.
        product(&mut c);
        let again = snapshot();
        let e2 = again.iter().find(|(n2, _)| n2 == name).unwrap().1;
        assert_eq!(e2.calls, 3);
        assert!(markdown(&again).contains("| all |"));
    }
}
