//! The Ainslie / eddy-viscosity DWM deficit (Madsen et al. 2010), tabulated.
//!
//! The thin-shear-layer equations, in units of the rotor radius R and the free-stream speed,
//! are marched downstream in steps of 0.1 R on a radial grid to 3 R with an implicit
//! (tridiagonal) scheme; continuity gives the radial velocity. Eddy viscosity
//! `nu = F1(x) k1 TI + F2(x) k2 width (1 - U_min)`, k1 = 0.07, k2 = 0.008, width = radius of
//! 95 % of the cumulative deficit. Initial profile: `1 - 2a(r)` on the radius expanded by mass
//! conservation (Madsen's boundary condition), with axial induction
//! `a = Ct (0.2460 + Ct (0.0586 + 0.0883 Ct))` shaped to vanish at root and tip.
//! Profiles depend only on (x, Ct, TI), so one table per TI serves every particle.

use super::DeficitModel;

const DR: f64 = 0.05;
const R_MAX: f64 = 3.0;
const DX: f64 = 0.1;
const K1: f64 = 0.07;
const K2: f64 = 0.008;
/// Tabulated downstream rows every this many R.
const X_ROW: f64 = 0.5;
const CT_STEP: f64 = 0.025;
const CT_MAX: f64 = 1.0;

fn f1(x: f64) -> f64 {
    (x / 4.0).min(1.0)
}

fn f2(x: f64) -> f64 {
    if x < 4.0 {
        0.0625
    } else if x < 12.0 {
        0.025 * x - 0.0375
    } else if x < 20.0 {
        0.00105 * (x - 12.0).powi(3) + 0.025 * x - 0.0375
    } else {
        1.0
    }
}

/// Mean axial induction from the thrust coefficient (polynomial fit used by DYNAMIKS/HAWC2).
pub fn axial_induction(ct: f64) -> f64 {
    ct * (0.2460 + ct * (0.0586 + 0.0883 * ct))
}

/// Radial shape of the induction (area-weighted mean 1 over the rotor): flat, zero at
/// the root and the tip.
fn induction_shape(s: f64) -> f64 {
    if !(0.0..=1.0).contains(&s) {
        return 0.0;
    }
    (s / 0.12).tanh() * ((1.0 - s) / 0.12).tanh()
}

/// Initial wake profile on the radial grid (Madsen's expanded-radius boundary condition).
fn initial_profile(ct: f64, r: &[f64]) -> Vec<f64> {
    let a_mean = axial_induction(ct.clamp(0.0, 1.2));
    // Normalise the shape to an area-weighted mean of 1 over the rotor.
    let n = 400;
    let norm: f64 = (0..n)
        .map(|i| {
            let s = (i as f64 + 0.5) / n as f64;
            2.0 * s * induction_shape(s) / n as f64
        })
        .sum();
    let a_of = |s: f64| (a_mean * induction_shape(s) / norm).min(0.45);
    // r_w(s)^2 = int_0^s 2 (1 - a) / (1 - 2a) s' ds'  (mass flow through each annulus).
    let mut rw = Vec::with_capacity(n + 1);
    let mut acc = 0.0;
    rw.push((0.0, 1.0 - 2.0 * a_of(0.0)));
    for i in 0..n {
        let s = (i as f64 + 0.5) / n as f64;
        let a = a_of(s);
        acc += 2.0 * (1.0 - a) / (1.0 - 2.0 * a) * s / n as f64;
        rw.push((acc.sqrt(), 1.0 - 2.0 * a_of((i + 1) as f64 / n as f64)));
    }
    r.iter()
        .map(|&ri| {
            if ri >= rw[n].0 {
                return 1.0;
            }
            let j = rw.partition_point(|p| p.0 <= ri).clamp(1, n);
            let (r0, u0) = rw[j - 1];
            let (r1, u1) = rw[j];
            let t = if r1 > r0 { (ri - r0) / (r1 - r0) } else { 0.0 };
            u0 + t * (u1 - u0)
        })
        .collect()
}

/// March one wake from the rotor to `x_max` (in R); returns profiles every [`X_ROW`].
fn march(ct: f64, ti: f64, x_max: f64) -> Vec<Vec<f64>> {
    let nr = (R_MAX / DR).round() as usize + 1;
    let r: Vec<f64> = (0..nr).map(|i| i as f64 * DR).collect();
    let mut u = initial_profile(ct, &r);
    let mut v = vec![0.0; nr];
    let mut rows = vec![u.clone()];
    let steps_per_row = (X_ROW / DX).round() as usize;
    let n_steps = (x_max / DX).ceil() as usize;
    let (mut a, mut b, mut c, mut d) = (vec![0.0; nr], vec![0.0; nr], vec![0.0; nr], vec![0.0; nr]);
    for step in 0..n_steps {
        let x = step as f64 * DX;
        // Eddy viscosity from the current profile.
        let deficit: Vec<f64> = u.iter().map(|&ui| 1.0 - ui).collect();
        let total: f64 = deficit.iter().zip(&r).map(|(d, ri)| d * ri).sum();
        let mut cum = 0.0;
        let mut width = R_MAX;
        for (i, (di, ri)) in deficit.iter().zip(&r).enumerate() {
            cum += di * ri;
            if total > 0.0 && cum >= 0.95 * total {
                width = r[i].max(*ri);
                break;
            }
        }
        let u_min = u.iter().cloned().fold(f64::INFINITY, f64::min);
        let nu = f1(x) * K1 * ti + f2(x) * K2 * width * (1.0 - u_min).max(0.0);
        let dr2 = DR * DR;
        // Centre row: symmetry, (1/r) d/dr (r dU/dr) -> 4 (U1 - U0) / dr^2.
        b[0] = u[0] / DX + 4.0 * nu / dr2;
        c[0] = -4.0 * nu / dr2;
        a[0] = 0.0;
        d[0] = u[0] * u[0] / DX;
        for i in 1..nr - 1 {
            let (rm, rp) = (r[i] - 0.5 * DR, r[i] + 0.5 * DR);
            a[i] = -v[i] / (2.0 * DR) - nu * rm / (r[i] * dr2);
            b[i] = u[i] / DX + nu * (rp + rm) / (r[i] * dr2);
            c[i] = v[i] / (2.0 * DR) - nu * rp / (r[i] * dr2);
            d[i] = u[i] * u[i] / DX;
        }
        a[nr - 1] = 0.0;
        b[nr - 1] = 1.0;
        c[nr - 1] = 0.0;
        d[nr - 1] = 1.0;
        let new_u = thomas(&a, &b, &c, &d);
        // Continuity: r V = -int_0^r r' dU/dx dr'.
        let mut flux = 0.0;
        v[0] = 0.0;
        for i in 1..nr {
            let g0 = r[i - 1] * (new_u[i - 1] - u[i - 1]) / DX;
            let g1 = r[i] * (new_u[i] - u[i]) / DX;
            flux += 0.5 * (g0 + g1) * DR;
            v[i] = -flux / r[i];
        }
        u = new_u;
        if (step + 1) % steps_per_row == 0 {
            rows.push(u.clone());
        }
    }
    rows
}

fn thomas(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut cp = vec![0.0; n];
    let mut dp = vec![0.0; n];
    cp[0] = c[0] / b[0];
    dp[0] = d[0] / b[0];
    for i in 1..n {
        let m = b[i] - a[i] * cp[i - 1];
        cp[i] = c[i] / m;
        dp[i] = (d[i] - a[i] * dp[i - 1]) / m;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = dp[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = dp[i] - cp[i] * x[i + 1];
    }
    x
}

/// Tabulated Ainslie deficits for one ambient TI: `deficit[ct][x row][r]` as fractions of the
/// emitting rotor's wind speed.
#[derive(Clone, Debug)]
pub struct AinslieDeficit {
    ti: f64,
    n_x: usize,
    n_r: usize,
    n_ct: usize,
    table: Vec<f32>,
    /// `1 - min U` per (ct, x row).
    max_table: Vec<f32>,
}

impl AinslieDeficit {
    /// Build the table for ambient `ti` up to `x_max_r` rotor radii downstream.
    pub fn new(ti: f64, x_max_r: f64) -> Self {
        let n_ct = (CT_MAX / CT_STEP).round() as usize + 1;
        let n_r = (R_MAX / DR).round() as usize + 1;
        let per_ct: Vec<Vec<Vec<f64>>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..n_ct)
                .map(|i| s.spawn(move || march(i as f64 * CT_STEP, ti, x_max_r)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("ainslie march"))
                .collect()
        });
        let n_x = per_ct[0].len();
        let mut table = Vec::with_capacity(n_ct * n_x * n_r);
        for rows in &per_ct {
            for row in rows {
                table.extend(row.iter().map(|&u| (1.0 - u) as f32));
            }
        }
        let max_table = table
            .chunks_exact(n_r)
            .map(|row| row.iter().cloned().fold(0.0f32, f32::max))
            .collect();
        AinslieDeficit {
            ti,
            n_x,
            n_r,
            n_ct,
            table,
            max_table,
        }
    }

    /// The ambient TI this table was built for.
    pub fn ti(&self) -> f64 {
        self.ti
    }

    #[inline]
    fn at(&self, ict: usize, ix: usize, ir: usize) -> f64 {
        self.table[(ict * self.n_x + ix) * self.n_r + ir] as f64
    }
}

impl DeficitModel for AinslieDeficit {
    fn max_deficit(&self, x_r: f64, ct: f64) -> f64 {
        if x_r.is_nan() || x_r < 0.0 {
            return 0.0;
        }
        let fx = (x_r / X_ROW).min((self.n_x - 1) as f64 - 1e-9);
        let fc = (ct / CT_STEP).clamp(0.0, (self.n_ct - 1) as f64 - 1e-9);
        let (ix, ic) = (fx as usize, fc as usize);
        let (tx, tc) = (fx - ix as f64, fc - ic as f64);
        let m = |c: usize, x: usize| self.max_table[c * self.n_x + x] as f64;
        let lo = m(ic, ix) * (1.0 - tx) + m(ic, ix + 1) * tx;
        let hi = m(ic + 1, ix) * (1.0 - tx) + m(ic + 1, ix + 1) * tx;
        lo * (1.0 - tc) + hi * tc
    }

    fn radial_extent_r(&self) -> f64 {
        R_MAX
    }

    fn deficit(&self, x_r: f64, ct: f64, r_r: f64) -> (f64, f64) {
        if x_r.is_nan() || x_r < 0.0 || r_r >= R_MAX {
            return (0.0, 0.0);
        }
        let fx = (x_r / X_ROW).min((self.n_x - 1) as f64 - 1e-9);
        let fc = (ct / CT_STEP).clamp(0.0, (self.n_ct - 1) as f64 - 1e-9);
        let fr = r_r / DR;
        let (ix, ic, ir) = (fx as usize, fc as usize, (fr as usize).min(self.n_r - 2));
        let (tx, tc, tr) = (fx - ix as f64, fc - ic as f64, fr - ir as f64);
        let mut val = [0.0; 2];
        for (k, v) in val.iter_mut().enumerate() {
            let r = ir + k;
            let lo = self.at(ic, ix, r) * (1.0 - tx) + self.at(ic, ix + 1, r) * tx;
            let hi = self.at(ic + 1, ix, r) * (1.0 - tx) + self.at(ic + 1, ix + 1, r) * tx;
            *v = lo * (1.0 - tc) + hi * tc;
        }
        let d = val[0] * (1.0 - tr) + val[1] * tr;
        (d, (val[1] - val[0]) / DR)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deficit_decays_downstream_and_spreads() {
        let t = AinslieDeficit::new(0.05, 40.0);
        // At 0.5 R (the centre line deepens over the first rotor radii, as in jDWM).
        let (d2, _) = t.deficit(4.0, 0.79, 0.5);
        let (d12, _) = t.deficit(12.0, 0.79, 0.5);
        let (d24, _) = t.deficit(24.0, 0.79, 0.5);
        assert!(d2 > d12 && d12 > d24 && d24 > 0.0, "{d2} {d12} {d24}");
        assert!(d2 < 1.0);
        let (edge2, _) = t.deficit(4.0, 0.79, 1.4);
        let (edge24, _) = t.deficit(24.0, 0.79, 1.4);
        assert!(edge24 > edge2 * 0.5, "wake spreads: {edge2} -> {edge24}");
        // Higher thrust, larger deficit; higher TI, faster recovery.
        assert!(t.deficit(12.0, 0.4, 0.5).0 < d12);
        let t2 = AinslieDeficit::new(0.15, 40.0);
        assert!(t2.deficit(12.0, 0.79, 0.5).0 < d12);
    }
}
