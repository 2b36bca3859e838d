//! Mann boxes against the analytical spectral tensor summed over the same wave-number grid:
//! component variance ratios and the shape of the u spectrum along x; scaling to the TI.

use wakesteer_sim::mann::{
    self, grid_u_spectrum, grid_variances, hyp2f1_mann, EddyLifetime, MannParams,
};
use wakesteer_sim::BoxGrid;

#[test]
fn hypergeometric_and_eddy_lifetime_limits() {
    assert!((hyp2f1_mann(0.0) - 1.0).abs() < 1e-12);
    // Series against direct summation where it converges (x < 1): 2F1(1/3, 17/6; 4/3; -0.5).
    let (a, b, c, z) = (1.0 / 3.0, 17.0 / 6.0, 4.0 / 3.0, -0.5f64);
    let (mut term, mut sum) = (1.0f64, 1.0f64);
    for n in 0..400 {
        let nf = n as f64;
        term *= (a + nf) * (b + nf) / ((c + nf) * (nf + 1.0)) * z;
        sum += term;
    }
    assert!(
        (hyp2f1_mann(0.5) - sum).abs() < 1e-9,
        "{} vs {}",
        hyp2f1_mann(0.5),
        sum
    );
    let life = EddyLifetime::new();
    // Large kL: beta -> (kL)^(-2/3); small kL: beta grows like (kL)^-1.
    assert!((life.at(1000.0) / 1000f64.powf(-2.0 / 3.0) - 1.0).abs() < 0.01);
    assert!(life.at(0.01) / life.at(0.02) > 1.8);
}

/// An ensemble of boxes, because the u variance of one box sits in a few large eddies and
/// varies by about 15 % from seed to seed; the mean over 10 seeds is within a few percent.
#[test]
fn variance_ratios_and_u_spectrum_match_the_tensor() {
    let grid = BoxGrid {
        nx: 512,
        ny: 32,
        nz: 32,
        dx: 3.0,
        dy: 4.0,
        dz: 4.0,
    };
    let p = MannParams::default();
    let (nx, ny, nz) = (grid.nx, grid.ny, grid.nz);
    let mut var = [0.0f64; 3];
    let mut spec = vec![0.0f64; nx / 2 + 1];
    let mut planner = rustfft::FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(nx);
    let mut line = vec![rustfft::num_complex::Complex64::default(); nx];
    let seeds = 10;
    for seed in 0..seeds {
        // Unscaled fields: scaling each box to its own std(u) would bias the ratios.
        let f = mann::synthesize(grid, p, 100 + seed);
        for c in 0..3 {
            var[c] += f[c].iter().map(|&x| (x as f64).powi(2)).sum::<f64>()
                / (seeds as usize * grid.len()) as f64;
        }
        let u = &f[0];
        for iy in 0..ny {
            for iz in 0..nz {
                for ix in 0..nx {
                    line[ix] = rustfft::num_complex::Complex64::new(
                        u[(ix * ny + iy) * nz + iz] as f64,
                        0.0,
                    );
                }
                fft.process(&mut line);
                for k in 1..nx / 2 {
                    spec[k] += line[k].norm_sqr() + line[nx - k].norm_sqr();
                }
            }
        }
    }
    let want = grid_variances(&p, &grid);
    // Each mode's power is exponentially distributed, so the relative standard error of the
    // ensemble variance is sqrt(sum Phi^2) / sum Phi / sqrt(seeds): u, whose energy sits in few
    // large eddies, needs a wider band than v and w. Test each component within 4 standard errors
    // of the expectation (half the tensor sum: the real part of the synthesised field).
    let mut sum_sq = [0.0f64; 3];
    mann::for_each_cell(&p, &grid, |_, phi| {
        for c in 0..3 {
            sum_sq[c] += phi[c][c] * phi[c][c];
        }
    });
    for c in 0..3 {
        // x sqrt(2): the real part pairs the modes k and -k into one independent mode.
        let rel_se = (2.0 * sum_sq[c]).sqrt() / want[c] / (seeds as f64).sqrt();
        let err = var[c] / (0.5 * want[c]) - 1.0;
        assert!(
            err.abs() < 4.0 * rel_se.max(0.005),
            "variance {c}: boxes/tensor - 1 = {err:.3}, standard error {rel_se:.3}"
        );
        eprintln!("component {c}: boxes/tensor - 1 = {err:+.3} (standard error {rel_se:.3})");
    }
    // Mann's Gamma = 3.9 ratios (IEC 61400-1: 0.7, 0.5); on this small grid 0.756 and 0.536.
    assert!(
        ((want[1] / want[0]).sqrt() - 0.7).abs() < 0.08
            && ((want[2] / want[0]).sqrt() - 0.5).abs() < 0.08
    );

    let b = mann::generate(grid, p, 0.05, 10.0, 7);
    assert!(
        (b.std()[0] - 0.5).abs() < 1e-4,
        "std(u) scaled to TI x U: {}",
        b.std()[0]
    );

    let theory = grid_u_spectrum(&p, &grid);
    let total_s: f64 = spec[1..nx / 2].iter().sum();
    let total_t: f64 = theory[1..nx / 2].iter().sum();
    let mut lo = 2;
    while lo < nx / 4 {
        let hi = 2 * lo;
        let bs: f64 = spec[lo..hi].iter().sum::<f64>() / total_s;
        let bt: f64 = theory[lo..hi].iter().sum::<f64>() / total_t;
        assert!(
            (bs / bt - 1.0).abs() < 0.2,
            "band {lo}..{hi}: boxes {bs:.4} vs tensor {bt:.4}"
        );
        lo = hi;
    }
}

#[test]
fn isotropic_box_has_equal_component_variances() {
    let grid = BoxGrid {
        nx: 128,
        ny: 64,
        nz: 64,
        dx: 2.0,
        dy: 2.0,
        dz: 2.0,
    };
    let p = MannParams {
        length_scale_m: 10.0,
        gamma: 0.0,
        alpha_eps: 1.0,
    };
    let s = mann::generate(grid, p, 0.1, 10.0, 2).std();
    for c in 1..3 {
        assert!(
            (s[c] / s[0] - 1.0).abs() < 0.08,
            "isotropic sigma ratio {c}: {}",
            s[c] / s[0]
        );
    }
}
