//! Mann (1994, 1998) turbulence: the sheared spectral tensor and FFT synthesis of 3-component
//! boxes, periodic in every direction and fully determined by a seed.
//!
//! Synthesis: for every wave vector of the box grid, `u_hat(k) = C(k) n(k)` with `n` complex
//! unit Gaussian noise and `C = D(k) A(k0)` (the isotropic von Kármán "square root" `A`,
//! evaluated at the undistorted wave vector `k0`, times the rapid-distortion matrix `D` of the
//! shear with the eddy lifetime `beta(k)`); then an inverse 3-D FFT per component, the real
//! part, and one common factor for all components so that std(u) = TI x U at the hub.
//! Where a grid cell is wide compared with |k| (near the k1 axis), the tensor is averaged
//! over the cell first (Mann 1998), which keeps the component variances right on coarse
//! lateral grids.
//! The common factor keeps the Mann variance ratios between components.

use crate::turbulence_box::{BoxGrid, BoxMeta, TurbulenceBox};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rustfft::num_complex::Complex32;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Parameters of the Mann model (paper Table 1: L = 33.6 m, Gamma = 3.9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MannParams {
    /// Length scale L, m.
    pub length_scale_m: f64,
    /// Shear distortion Gamma (0 = isotropic).
    pub gamma: f64,
    /// alpha eps^(2/3) before TI scaling (only the product with the scale matters).
    pub alpha_eps: f64,
}

impl Default for MannParams {
    fn default() -> Self {
        MannParams {
            length_scale_m: 33.6,
            gamma: 3.9,
            alpha_eps: 1.0,
        }
    }
}

/// Gauss hypergeometric 2F1(1/3, 17/6; 4/3; -x) for x >= 0, through the Pfaff transform
/// (1+x)^(-1/3) 2F1(1/3, -3/2; 4/3; x/(1+x)), whose series converges on [0, 1].
pub fn hyp2f1_mann(x: f64) -> f64 {
    let w = x / (1.0 + x);
    let (a, b, c) = (1.0 / 3.0, -1.5, 4.0 / 3.0);
    let mut term = 1.0;
    let mut sum = 1.0;
    for n in 0..20000 {
        let nf = n as f64;
        term *= (a + nf) * (b + nf) / ((c + nf) * (nf + 1.0)) * w;
        sum += term;
        if term.abs() < 1e-12 * sum.abs() {
            break;
        }
    }
    (1.0 + x).powf(-1.0 / 3.0) * sum
}

/// Mann's non-dimensional eddy lifetime beta(kL) = Gamma (kL)^(-2/3) / sqrt(2F1(..; -(kL)^-2)),
/// tabulated on a log grid (the series is slow for small kL).
#[derive(Clone, Debug)]
pub struct EddyLifetime {
    log_kl0: f64,
    dlog: f64,
    table: Vec<f64>,
}

impl EddyLifetime {
    /// Table over kL in [1e-4, 1e4].
    pub fn new() -> Self {
        let (lo, hi, n) = (1e-4f64.ln(), 1e4f64.ln(), 801);
        let dlog = (hi - lo) / (n - 1) as f64;
        let table = (0..n)
            .map(|i| {
                let kl = (lo + i as f64 * dlog).exp();
                kl.powf(-2.0 / 3.0) / hyp2f1_mann(kl.powi(-2)).sqrt()
            })
            .collect();
        EddyLifetime {
            log_kl0: lo,
            dlog,
            table,
        }
    }

    /// beta / Gamma at kL (linear interpolation in log kL; asymptotes outside the table).
    pub fn at(&self, kl: f64) -> f64 {
        let s = (kl.ln() - self.log_kl0) / self.dlog;
        if s <= 0.0 {
            return self.table[0] * (kl / 1e-4).powf(-1.0); // beta ~ (kL)^-1 as kL -> 0
        }
        let i = s as usize;
        if i + 1 >= self.table.len() {
            return kl.powf(-2.0 / 3.0);
        }
        let t = s - i as f64;
        self.table[i] * (1.0 - t) + self.table[i + 1] * t
    }
}

impl Default for EddyLifetime {
    fn default() -> Self {
        Self::new()
    }
}

/// Von Kármán energy spectrum E(k) = alpha eps^(2/3) L^(5/3) (kL)^4 / (1 + (kL)^2)^(17/6).
pub fn energy_spectrum(p: &MannParams, k: f64) -> f64 {
    let kl = k * p.length_scale_m;
    p.alpha_eps * p.length_scale_m.powf(5.0 / 3.0) * kl.powi(4) / (1.0 + kl * kl).powf(17.0 / 6.0)
}

/// The 3x3 matrix C(k) with u_hat = C n (without the sqrt(dk1 dk2 dk3) factor).
pub fn tensor_sqrt(p: &MannParams, life: &EddyLifetime, k: [f64; 3]) -> [[f64; 3]; 3] {
    let [k1, k2, k3] = k;
    let kk = k1 * k1 + k2 * k2 + k3 * k3;
    if kk == 0.0 {
        return [[0.0; 3]; 3];
    }
    let beta = p.gamma * life.at(kk.sqrt() * p.length_scale_m);
    let k30 = k3 + beta * k1;
    let k0k0 = k1 * k1 + k2 * k2 + k30 * k30;
    let e = energy_spectrum(p, k0k0.sqrt());
    let s = (e / (4.0 * PI)).sqrt() / k0k0;
    let kh2 = k1 * k1 + k2 * k2;
    let (zeta1, zeta2) = if k1 == 0.0 {
        // The k1 -> 0 limit: u1 grows linearly from u3 under the shear, u2 is untouched.
        (-beta, 0.0)
    } else {
        let c1 = beta * k1 * k1 * (k0k0 - 2.0 * k30 * k30 + beta * k1 * k30) / (kk * kh2);
        // atan2, not atan: for strongly sheared modes the denominator turns negative and
        // the angle belongs in the second quadrant (Mann 1994, eq. 3.17).
        let c2 = k2 * k0k0 / kh2.powf(1.5) * (beta * k1 * kh2.sqrt()).atan2(k0k0 - k30 * k1 * beta);
        (c1 - k2 / k1 * c2, k2 / k1 * c1 + c2)
    };
    let r = k0k0 / kk;
    [
        [s * zeta1 * k2, s * (k30 - zeta1 * k1), -s * k2],
        [s * (zeta2 * k2 - k30), -s * zeta2 * k1, s * k1],
        [s * r * k2, -s * r * k1, 0.0],
    ]
}

/// Sub-points per axis used to average the tensor over a wave-number cell whose lateral
/// width is comparable to |k| (near the k1 axis the tensor changes within a cell: on the
/// line k2 = k3 = 0 it holds only w energy, so a point value would give w far too much).
const CELL_SUB: usize = 4;

/// The 3x3 spectral tensor Phi = C C^T averaged over the cell around `k` of lateral size
/// (dk2, dk3) when that cell is wide compared with |k|; otherwise Phi at `k`.
pub fn cell_tensor(
    p: &MannParams,
    life: &EddyLifetime,
    k: [f64; 3],
    dk2: f64,
    dk3: f64,
) -> ([[f64; 3]; 3], bool) {
    let kn = (k[0] * k[0] + k[1] * k[1] + k[2] * k[2]).sqrt();
    let averaged = dk2.max(dk3) > 0.5 * kn;
    let mut phi = [[0.0; 3]; 3];
    let subs: Vec<(f64, f64)> = if averaged {
        let n = CELL_SUB;
        (0..n * n)
            .map(|i| {
                let (a, b) = ((i / n) as f64, (i % n) as f64);
                (
                    ((a + 0.5) / n as f64 - 0.5) * dk2,
                    ((b + 0.5) / n as f64 - 0.5) * dk3,
                )
            })
            .collect()
    } else {
        vec![(0.0, 0.0)]
    };
    let w = 1.0 / subs.len() as f64;
    for (o2, o3) in &subs {
        let c = tensor_sqrt(p, life, [k[0], k[1] + o2, k[2] + o3]);
        for i in 0..3 {
            for j in 0..3 {
                phi[i][j] += w * (0..3).map(|m| c[i][m] * c[j][m]).sum::<f64>();
            }
        }
    }
    (phi, averaged)
}

/// A square root of a symmetric positive semi-definite 3x3 matrix (V sqrt(L), negative
/// eigenvalues from round-off clamped to 0).
fn psd_sqrt(phi: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let m = nalgebra::Matrix3::from_fn(|i, j| phi[i][j]);
    let e = nalgebra::SymmetricEigen::new(m);
    std::array::from_fn(|i| {
        std::array::from_fn(|j| e.eigenvectors[(i, j)] * e.eigenvalues[j].max(0.0).sqrt())
    })
}

/// The matrix that maps unit complex noise to the Fourier amplitudes of one grid cell:
/// `tensor_sqrt` where a point value represents the cell, else a square root of the
/// cell-averaged tensor.
pub fn cell_sqrt(
    p: &MannParams,
    life: &EddyLifetime,
    k: [f64; 3],
    dk2: f64,
    dk3: f64,
) -> [[f64; 3]; 3] {
    let kn = (k[0] * k[0] + k[1] * k[1] + k[2] * k[2]).sqrt();
    if dk2.max(dk3) > 0.5 * kn {
        psd_sqrt(&cell_tensor(p, life, k, dk2, dk3).0)
    } else {
        tensor_sqrt(p, life, k)
    }
}

/// Wave number of FFT bin `i` of `n` on a period `len_m`.
pub fn wavenumber(i: usize, n: usize, len_m: f64) -> f64 {
    let m = if i <= n / 2 {
        i as f64
    } else {
        i as f64 - n as f64
    };
    2.0 * PI * m / len_m
}

/// Visit every wave-number cell of the grid with its x bin and (cell-averaged) tensor.
pub fn for_each_cell(p: &MannParams, grid: &BoxGrid, mut f: impl FnMut(usize, &[[f64; 3]; 3])) {
    let life = EddyLifetime::new();
    let (dk2, dk3) = (2.0 * PI / grid.ly(), 2.0 * PI / grid.lz());
    for ix in 0..grid.nx {
        let k1 = wavenumber(ix, grid.nx, grid.lx());
        for iy in 0..grid.ny {
            let k2 = wavenumber(iy, grid.ny, grid.ly());
            for iz in 0..grid.nz {
                let (phi, _) = cell_tensor(
                    p,
                    &life,
                    [k1, k2, wavenumber(iz, grid.nz, grid.lz())],
                    dk2,
                    dk3,
                );
                f(ix, &phi);
            }
        }
    }
}

/// Expected variance of each component on this grid, up to the common factor (the sum of
/// the tensor's diagonal over all cells): the analytical reference for the generated boxes.
pub fn grid_variances(p: &MannParams, grid: &BoxGrid) -> [f64; 3] {
    let mut var = [0.0; 3];
    for_each_cell(p, grid, |_, phi| {
        for (c, v) in var.iter_mut().enumerate() {
            *v += phi[c][c];
        }
    });
    var
}

/// Expected one-sided u spectrum shape along x on this grid: for each k1 bin 0..nx/2, the sum
/// of Phi_11 over (k2, k3) and over +-k1.
pub fn grid_u_spectrum(p: &MannParams, grid: &BoxGrid) -> Vec<f64> {
    let mut out = vec![0.0; grid.nx / 2 + 1];
    for_each_cell(p, grid, |ix, phi| {
        let bin = if ix <= grid.nx / 2 { ix } else { grid.nx - ix };
        out[bin] += phi[0][0];
    });
    out
}

/// Inverse FFT along every axis of a `[nx][ny][nz]` complex field (z contiguous).
fn ifft3(data: &mut [Complex32], nx: usize, ny: usize, nz: usize) {
    let mut planner = FftPlanner::<f32>::new();
    planner.plan_fft_inverse(nz).process(data);
    let fy = planner.plan_fft_inverse(ny);
    let mut line = vec![Complex32::default(); ny.max(nx)];
    for ix in 0..nx {
        for iz in 0..nz {
            for iy in 0..ny {
                line[iy] = data[(ix * ny + iy) * nz + iz];
            }
            fy.process(&mut line[..ny]);
            for iy in 0..ny {
                data[(ix * ny + iy) * nz + iz] = line[iy];
            }
        }
    }
    let fx = planner.plan_fft_inverse(nx);
    // Gather x-lines a block of (y, z) columns at a time to keep memory access sequential.
    let cols = ny * nz;
    let block = 64.min(cols);
    let mut lines = vec![Complex32::default(); nx * block];
    let mut c0 = 0;
    while c0 < cols {
        let b = block.min(cols - c0);
        for ix in 0..nx {
            for j in 0..b {
                lines[j * nx + ix] = data[ix * cols + c0 + j];
            }
        }
        fx.process(&mut lines[..b * nx]);
        for ix in 0..nx {
            for j in 0..b {
                data[ix * cols + c0 + j] = lines[j * nx + ix];
            }
        }
        c0 += b;
    }
}

/// The unscaled field (u, v, w), each `[x][y][z]`, zero mean, in the units of the tensor.
pub fn synthesize(grid: BoxGrid, p: MannParams, seed: u64) -> [Vec<f32>; 3] {
    let (nx, ny, nz) = (grid.nx, grid.ny, grid.nz);
    let n = nx * ny * nz;
    let life = EddyLifetime::new();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut fields: Vec<Vec<Complex32>> = (0..3).map(|_| vec![Complex32::default(); n]).collect();
    let kz: Vec<f64> = (0..nz).map(|i| wavenumber(i, nz, grid.lz())).collect();
    let (dk2, dk3) = (2.0 * PI / grid.ly(), 2.0 * PI / grid.lz());
    let inv_sqrt2 = std::f64::consts::FRAC_1_SQRT_2;
    for ix in 0..nx {
        let k1 = wavenumber(ix, nx, grid.lx());
        for iy in 0..ny {
            let k2 = wavenumber(iy, ny, grid.ly());
            for (iz, &k3) in kz.iter().enumerate() {
                let idx = (ix * ny + iy) * nz + iz;
                let mut noise = [(0.0f64, 0.0f64); 3];
                for v in noise.iter_mut() {
                    let re: f64 = StandardNormal.sample(&mut rng);
                    let im: f64 = StandardNormal.sample(&mut rng);
                    *v = (re * inv_sqrt2, im * inv_sqrt2);
                }
                let c = cell_sqrt(&p, &life, [k1, k2, k3], dk2, dk3);
                for (f, row) in fields.iter_mut().zip(&c) {
                    let re: f64 = row.iter().zip(&noise).map(|(a, nj)| a * nj.0).sum();
                    let im: f64 = row.iter().zip(&noise).map(|(a, nj)| a * nj.1).sum();
                    f[idx] = Complex32::new(re as f32, im as f32);
                }
            }
        }
    }
    std::thread::scope(|s| {
        for f in fields.iter_mut() {
            s.spawn(move || ifft3(f, nx, ny, nz));
        }
    });
    let mut comps: Vec<Vec<f32>> = fields
        .into_iter()
        .map(|f| f.into_iter().map(|c| c.re).collect())
        .collect();
    for c in comps.iter_mut() {
        let mean = c.iter().map(|&v| v as f64).sum::<f64>() / n as f64;
        c.iter_mut().for_each(|v| *v -= mean as f32);
    }
    let w = comps.pop().expect("w");
    let v = comps.pop().expect("v");
    let u = comps.pop().expect("u");
    [u, v, w]
}

/// Generate a box: `hub_ws_ms` and `ti` set the scale (std(u) = ti x hub_ws_ms).
pub fn generate(grid: BoxGrid, p: MannParams, ti: f64, hub_ws_ms: f64, seed: u64) -> TurbulenceBox {
    let n = grid.len();
    let comps = synthesize(grid, p, seed);
    let std_u = (comps[0].iter().map(|&v| (v as f64).powi(2)).sum::<f64>() / n as f64).sqrt();
    let scale = if std_u > 0.0 {
        ti * hub_ws_ms / std_u
    } else {
        0.0
    };
    let mut data = vec![0.0f32; 3 * n];
    for (c, comp) in comps.iter().enumerate() {
        for (i, &v) in comp.iter().enumerate() {
            data[3 * i + c] = (v as f64 * scale) as f32;
        }
    }
    let meta = BoxMeta {
        length_scale_m: p.length_scale_m,
        gamma: p.gamma,
        ti,
        hub_ws_ms,
        seed,
        source: 0,
    };
    TurbulenceBox::from_vec(grid, meta, data)
}
