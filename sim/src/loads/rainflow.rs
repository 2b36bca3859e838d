//! Rainflow counting (ASTM E1049-85, section 5.4.4, with half cycles) and damage-equivalent
//! loads.
//!
//! DEL = (sum_i n_i S_i^m / N_ref)^(1/m): the constant-amplitude range that, applied N_ref
//! times, does the same Miner damage as the counted cycles. wakesteer uses m = 10 (blade
//! root, composite) and N_ref = 600 for a 10-minute series (1 Hz over 600 s).

/// Wöhler exponent for the blade-root flapwise moment.
pub const WOHLER_M_BLADE: f64 = 10.0;
/// Reference cycles for a 10-minute series: 1 Hz x 600 s.
pub const N_REF_10MIN: f64 = 600.0;

/// The peaks and valleys of a series (plateaus and points that do not reverse are dropped;
/// the first and last points are kept).
pub fn turning_points(x: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(x.len() / 2 + 2);
    push_turning_points(x.iter().copied(), &mut out);
    out
}

/// Append the turning points of `x` to `out` (which is cleared first); allocates only if
/// `out` has too little capacity.
fn push_turning_points(x: impl Iterator<Item = f64>, out: &mut Vec<f64>) {
    out.clear();
    for v in x.filter(|v| v.is_finite()) {
        match out.len() {
            0 => out.push(v),
            1 => {
                if v != out[0] {
                    out.push(v)
                }
            }
            n => {
                let (a, b) = (out[n - 2], out[n - 1]);
                if (b - a) * (v - b) > 0.0 {
                    out[n - 1] = v; // still rising (or falling): extend
                } else if v != b {
                    out.push(v);
                }
            }
        }
    }
}

/// Reusable rainflow counter: the turning-point and stack buffers are kept between calls, so
/// counting a series of at most `capacity` points allocates nothing (the in-the-loop DEL of
/// `SlidingDel` counts a 6,000-sample window every control step).
#[derive(Clone, Debug, Default)]
pub struct RainflowCounter {
    turning: Vec<f64>,
    stack: Vec<f64>,
}

impl RainflowCounter {
    /// A counter for series of up to `capacity` points.
    pub fn with_capacity(capacity: usize) -> Self {
        RainflowCounter {
            turning: Vec::with_capacity(capacity + 2),
            stack: Vec::with_capacity(capacity + 2),
        }
    }

    /// Count the cycles of `x`, calling `cycle(range, count)` with count 1.0 or 0.5, in the
    /// order ASTM E1049-85 (5.4.4) counts them.
    pub fn count(&mut self, x: impl Iterator<Item = f64>, mut cycle: impl FnMut(f64, f64)) {
        push_turning_points(x, &mut self.turning);
        let stack = &mut self.stack;
        stack.clear();
        // stack[start] is the current starting point S: a range Y that begins there is a
        // half cycle, after which the next point becomes S (a moving start instead of
        // removing the first element keeps this O(n)).
        let mut start = 0usize;
        for &p in &self.turning {
            stack.push(p);
            while stack.len() - start >= 3 {
                let n = stack.len();
                let x_range = (stack[n - 1] - stack[n - 2]).abs();
                let y_range = (stack[n - 2] - stack[n - 3]).abs();
                if x_range < y_range {
                    break;
                }
                if n - start == 3 {
                    // Y contains the starting point: half cycle, discard the first point.
                    cycle(y_range, 0.5);
                    start += 1;
                } else {
                    cycle(y_range, 1.0);
                    let last = stack[n - 1];
                    stack.truncate(n - 3);
                    stack.push(last);
                }
            }
        }
        for w in stack[start..].windows(2) {
            cycle((w[1] - w[0]).abs(), 0.5);
        }
    }

    /// Damage-equivalent load of `x` for Wöhler exponent `m` and `n_ref` reference cycles.
    pub fn del(&mut self, x: impl Iterator<Item = f64>, m: f64, n_ref: f64) -> f64 {
        let mut damage = 0.0;
        self.count(x, |s, n| damage += n * s.powf(m));
        (damage / n_ref).powf(1.0 / m)
    }
}

/// Rainflow cycles as (range, count) with count 1.0 or 0.5, in the order ASTM counts them.
pub fn rainflow(x: &[f64]) -> Vec<(f64, f64)> {
    let mut cycles = Vec::new();
    RainflowCounter::with_capacity(x.len()).count(x.iter().copied(), |s, n| cycles.push((s, n)));
    cycles
}

/// Damage-equivalent load of a series for Wöhler exponent `m` and `n_ref` reference cycles.
pub fn damage_equivalent_load(x: &[f64], m: f64, n_ref: f64) -> f64 {
    RainflowCounter::with_capacity(x.len()).del(x.iter().copied(), m, n_ref)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ASTM E1049-85, figure 6 / table 4: ranges 3 (0.5), 4 (1.5), 6 (0.5), 8 (1.0), 9 (0.5).
    #[test]
    fn astm_worked_example() {
        let x = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        let mut by_range = std::collections::BTreeMap::new();
        for (s, n) in rainflow(&x) {
            *by_range.entry(s as i64).or_insert(0.0) += n;
        }
        let want: std::collections::BTreeMap<i64, f64> =
            [(3, 0.5), (4, 1.5), (6, 0.5), (8, 1.0), (9, 0.5)]
                .into_iter()
                .collect();
        assert_eq!(by_range, want);
    }

    #[test]
    fn hand_computed_series() {
        // A pure sine of amplitude A over k whole periods: k full cycles of range 2A
        // (plus the half cycles at the ends that pair up).
        let x: Vec<f64> = (0..=400)
            .map(|i| 3.0 * (i as f64 * std::f64::consts::TAU / 40.0).sin())
            .collect();
        let total: f64 = rainflow(&x)
            .iter()
            .filter(|(s, _)| (s - 6.0).abs() < 1e-6)
            .map(|c| c.1)
            .sum();
        assert!((total - 10.0).abs() < 0.51, "{total}");
        // DEL of n cycles of range S with N_ref = n is S; with N_ref = 2n it is S / 2^(1/m).
        let tri: Vec<f64> = (0..201)
            .map(|i| if i % 2 == 0 { 0.0 } else { 5.0 })
            .collect();
        let del = damage_equivalent_load(&tri, 10.0, 100.0);
        assert!((del - 5.0).abs() < 0.05, "{del}");
        assert!((damage_equivalent_load(&tri, 10.0, 200.0) - 5.0 / 2f64.powf(0.1)).abs() < 0.05);
        // Constant series: no cycles.
        assert_eq!(damage_equivalent_load(&[1.0; 50], 10.0, 600.0), 0.0);
        // Turning points drop monotone runs and plateaus.
        assert_eq!(
            turning_points(&[0.0, 1.0, 2.0, 2.0, 1.0, 1.0, 3.0]),
            vec![0.0, 2.0, 1.0, 3.0]
        );
    }

    #[test]
    fn counter_reuses_its_buffers() {
        // A window's worth of samples never grows the buffers reserved for it, so the
        // in-the-loop DEL allocates nothing after construction.
        let mut c = RainflowCounter::with_capacity(6000);
        let caps = (c.turning.capacity(), c.stack.capacity());
        let mut state = 12345u64;
        let x: Vec<f64> = (0..6000)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect();
        for _ in 0..3 {
            let d = c.del(x.iter().copied(), 10.0, 600.0);
            assert!(d.is_finite() && d > 0.0);
            assert_eq!((c.turning.capacity(), c.stack.capacity()), caps);
        }
        assert_eq!(
            c.del(x.iter().copied(), 10.0, 600.0),
            damage_equivalent_load(&x, 10.0, 600.0)
        );
    }
}
