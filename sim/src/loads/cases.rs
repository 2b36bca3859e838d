//! Load cases for the DEL surrogate: 10-minute simulations of one target turbine, free or
//! waked by an upstream turbine at a random spacing, lateral offset and yaw, over a grid of
//! wind speed, TI and target yaw. Each case gives the surrogate's inputs (10-minute sector
//! means of wind speed and TI, yaw) and the rainflow DEL of the simulated flapwise moment.

use super::blade::FlapLoads;
use super::rainflow::{damage_equivalent_load, N_REF_10MIN, WOHLER_M_BLADE};
use crate::farm::{Farm, FarmConfig, FarmModels};
use crate::mann::{self, MannParams};
use crate::sensors::SectorInputs;
use crate::turbine::ROTOR_DIAMETER_M;
use crate::turbulence_box::{BoxGrid, TurbulenceBox};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// One load case's definition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadCase {
    /// Mean wind speed, m/s.
    pub ws_ms: f64,
    /// Ambient TI.
    pub ti: f64,
    /// Target turbine's yaw offset, deg.
    pub yaw_deg: f64,
    /// Upstream turbine: (spacing in D, lateral offset in D, yaw in deg), or free stream.
    pub upstream: Option<(f64, f64, f64)>,
    /// Which base box.
    pub box_seed: u64,
}

/// A simulated case.
#[derive(Clone, Copy, Debug)]
pub struct LoadSample {
    /// The case.
    pub case: LoadCase,
    /// Sector inputs over the 10-minute window.
    pub sectors: SectorInputs,
    /// Rainflow DEL of blade 0's root flapwise moment, kNm (m = 10, N_ref = 600).
    pub del_knm: f64,
}

/// Base boxes: unit-scaled Mann boxes (std(u) = 1 m/s), scaled per case to TI x U.
pub struct BaseBoxes {
    boxes: Vec<TurbulenceBox>,
}

/// 2048 x 64 x 64 at 3 x 4 x 4 m: 6.1 km long, 10 minutes of flow at 10 m/s.
pub fn case_grid() -> BoxGrid {
    BoxGrid {
        nx: 2048,
        ny: 64,
        nz: 64,
        dx: 3.0,
        dy: 4.0,
        dz: 4.0,
    }
}

impl BaseBoxes {
    /// `n` boxes with seeds `seed0..` on the [`case_grid`].
    pub fn generate(n: usize, seed0: u64) -> Self {
        Self::generate_on(case_grid(), n, seed0)
    }

    /// `n` boxes with seeds `seed0..` on `grid`.
    pub fn generate_on(grid: BoxGrid, n: usize, seed0: u64) -> Self {
        let boxes = (0..n as u64)
            .map(|k| mann::generate(grid, MannParams::default(), 1.0, 1.0, seed0 + k))
            .collect();
        BaseBoxes { boxes }
    }

    /// Number of boxes.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    pub(crate) fn scaled(&self, k: usize, sigma_ms: f64) -> Arc<TurbulenceBox> {
        self.scaled_shifted(k, sigma_ms, (0, 0))
    }

    /// Box `k` scaled to `sigma_ms` and rolled cyclically by `shift_cells` = (lateral,
    /// vertical) cells. A Mann box is periodic and statistically homogeneous, so a rolled box
    /// is another realisation at the rotor (the rotor sees other eddies) with the same
    /// spectrum, and it stays inside box `k`: data held out by box stays held out.
    pub(crate) fn scaled_shifted(
        &self,
        k: usize,
        sigma_ms: f64,
        shift_cells: (usize, usize),
    ) -> Arc<TurbulenceBox> {
        let b = &self.boxes[k % self.boxes.len()];
        let g = *b.grid();
        let (sy, sz) = (shift_cells.0 % g.ny.max(1), shift_cells.1 % g.nz.max(1));
        let src = b.data();
        let mut data = Vec::with_capacity(src.len());
        for ix in 0..g.nx {
            for iy in 0..g.ny {
                let jy = (iy + sy) % g.ny;
                for iz in 0..g.nz {
                    let jz = (iz + sz) % g.nz;
                    let at = 3 * ((ix * g.ny + jy) * g.nz + jz);
                    data.extend(
                        src[at..at + 3]
                            .iter()
                            .map(|&v| (v as f64 * sigma_ms) as f32),
                    );
                }
            }
        }
        let meta = crate::turbulence_box::BoxMeta {
            ti: sigma_ms,
            ..*b.meta()
        };
        Arc::new(TurbulenceBox::from_vec(*b.grid(), meta, data))
    }
}

/// Random cases: ws in [5, 15] m/s, TI in [0.03, 0.15], yaw in [-30, 30] deg; 70 % waked by
/// an upstream turbine at 4-8 D, lateral offset within +-1.5 D, yaw within +-30 deg.
pub fn random_cases(n: usize, seed: u64, n_boxes: usize) -> Vec<LoadCase> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|k| LoadCase {
            ws_ms: rng.gen_range(5.0..15.0),
            ti: rng.gen_range(0.03..0.15),
            yaw_deg: rng.gen_range(-30.0..30.0),
            upstream: if rng.gen_bool(0.7) {
                Some((
                    rng.gen_range(4.0..8.0),
                    rng.gen_range(-1.5..1.5),
                    rng.gen_range(-30.0..30.0),
                ))
            } else {
                None
            },
            box_seed: (k % n_boxes.max(1)) as u64,
        })
        .collect()
}

/// Simulate one case: spin-up until the upstream wake has reached the target and filled a
/// few minutes, then 600 s of sensors and loads.
pub fn simulate(case: &LoadCase, boxes: &BaseBoxes) -> LoadSample {
    let d = ROTOR_DIAMETER_M;
    let mut cfg = FarmConfig::paper(6.0);
    cfg.ws_ms = case.ws_ms;
    cfg.ti = case.ti;
    let (target, yaws) = match case.upstream {
        Some((dx, dy, up_yaw)) => {
            cfg.turbines_xy_m = vec![(0.0, 0.0), (dx * d, dy * d)];
            (1, vec![up_yaw, case.yaw_deg])
        }
        None => {
            cfg.turbines_xy_m = vec![(0.0, 0.0)];
            (0, vec![case.yaw_deg])
        }
    };
    let turb = boxes.scaled(case.box_seed as usize, case.ti * case.ws_ms);
    let models = Arc::new(FarmModels::new(&cfg, 1 + case.box_seed));
    let spin_up = 60.0 + 1.3 * cfg.turbines_xy_m.last().map_or(0.0, |p| p.0) / case.ws_ms;
    let mut farm = Farm::new(cfg, turb, models);
    farm.reset_yaw_to(&yaws);
    while farm.time_s() < spin_up {
        farm.step();
    }
    farm.clear_sensors();
    let mut loads = FlapLoads::new(target, 10);
    let t_end = farm.time_s() + 600.0;
    while farm.time_s() < t_end - 1e-9 {
        farm.step();
        loads.record(&farm);
    }
    let del_knm = damage_equivalent_load(&loads.series_knm, WOHLER_M_BLADE, N_REF_10MIN);
    LoadSample {
        case: *case,
        sectors: farm.sector_inputs(target),
        del_knm,
    }
}

/// CSV header of [`LoadSample`] rows.
pub const CSV_HEADER: &str = "ws_ms,ti,yaw_deg,waked,up_dx_d,up_dy_d,up_yaw_deg,box,ws_left,ws_right,ws_top,ws_bottom,ti_left,ti_right,ti_top,ti_bottom,asym_lr_std,asym_tb_std,del_knm";

impl LoadSample {
    /// One CSV row.
    pub fn csv_row(&self) -> String {
        let c = &self.case;
        let (w, dx, dy, uy) = c
            .upstream
            .map_or((0, 0.0, 0.0, 0.0), |(a, b, y)| (1, a, b, y));
        let s = &self.sectors;
        format!(
            "{:.4},{:.5},{:.3},{w},{dx:.3},{dy:.3},{uy:.3},{},{:.4},{:.4},{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{:.4},{:.4},{:.3}",
            c.ws_ms, c.ti, c.yaw_deg, c.box_seed, s.ws_ms[0], s.ws_ms[1], s.ws_ms[2], s.ws_ms[3], s.ti[0], s.ti[1], s.ti[2], s.ti[3], s.asym_std_ms[0], s.asym_std_ms[1], self.del_knm
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rolled_box_is_the_box_sampled_at_shifted_coordinates() {
        let grid = BoxGrid {
            nx: 8,
            ny: 6,
            nz: 4,
            dx: 3.0,
            dy: 4.0,
            dz: 4.0,
        };
        let base = BaseBoxes::generate_on(grid, 1, 7);
        let plain = base.scaled(0, 0.5);
        assert_eq!(plain.data(), base.scaled_shifted(0, 0.5, (0, 0)).data());
        let rolled = base.scaled_shifted(0, 0.5, (2, 3));
        for ix in 0..grid.nx {
            for iy in 0..grid.ny {
                for iz in 0..grid.nz {
                    let (x, y, z) = (ix as f64 * 3.0, iy as f64 * 4.0, iz as f64 * 4.0);
                    let want = plain.sample_uvw(x, y + 8.0, z + 12.0);
                    assert_eq!(rolled.sample_uvw(x, y, z), want, "{ix} {iy} {iz}");
                }
            }
        }
        assert_ne!(rolled.data(), plain.data());
    }
}
