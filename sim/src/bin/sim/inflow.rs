//! The inflow flags: a box file, a HAWC2 box, or a generated (cached) Mann box of a grid,
//! wind speed (m/s), turbulence intensity and seed.

use anyhow::{anyhow, Context};
use std::path::PathBuf;
use wakesteer_sim::pool::{self, BoxSpec};
use wakesteer_sim::validate;
use wakesteer_sim::{BoxGrid, BoxMeta, FarmSpec, TurbulenceBox};

/// Box grid and spacing (the paper's box by default).
#[derive(clap::Args, Clone)]
pub struct GridArgs {
    /// Grid nx,ny,nz.
    #[arg(long, value_delimiter = ',', default_values_t = [4096usize, 64, 64])]
    pub grid: Vec<usize>,
    /// Spacing dx,dy,dz, m.
    #[arg(long, value_delimiter = ',', default_values_t = [12276.0 / 4096.0, 4.0, 4.0])]
    pub spacing: Vec<f64>,
}

impl GridArgs {
    /// The grid, checked (`--grid`, `--spacing`).
    pub fn box_grid(&self) -> anyhow::Result<BoxGrid> {
        let g = grid_from(&self.grid, &self.spacing)?;
        validate::box_grid("--grid", "--spacing", &g)?;
        Ok(g)
    }
}

impl InflowArgs {
    /// The box generated when no file is given: the farm spec's ([`FarmSpec::box_spec`]) of
    /// `--grid`, `--spacing`, `--ws` and `--ti`, as for the trainer's `[env]`.
    pub fn box_spec(&self) -> anyhow::Result<BoxSpec> {
        Ok(FarmSpec {
            box_grid: self.grid.box_grid()?,
            ws_ms: self.ws,
            ti: self.ti,
            ..FarmSpec::paper()
        }
        .box_spec())
    }

    /// Check `--ws` and `--ti` (the grid is checked where a box is made from it).
    pub fn check(&self) -> anyhow::Result<()> {
        validate::wind_speed("--ws", self.ws)?;
        Ok(validate::turbulence_intensity("--ti", self.ti)?)
    }
}

#[derive(clap::Args, Clone)]
pub struct InflowArgs {
    /// Wakesteer box file (.wsbox).
    #[arg(long = "box")]
    pub box_file: Option<PathBuf>,
    /// Folder with HAWC2 binary files (u.bin, v.bin, w.bin or *u.bin ...).
    #[arg(long)]
    pub hawc2_box: Option<PathBuf>,
    /// Grid of the HAWC2 box, or of the box generated when none is given.
    #[command(flatten)]
    pub grid: GridArgs,
    /// Mean wind speed, m/s.
    #[arg(long, default_value_t = 10.0)]
    pub ws: f64,
    /// Turbulence intensity.
    #[arg(long, default_value_t = 0.05)]
    pub ti: f64,
    /// Seed of the generated box (when no box is given).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Box cache folder.
    #[arg(long)]
    pub cache: Option<PathBuf>,
}

pub fn grid_from(g: &[usize], s: &[f64]) -> anyhow::Result<BoxGrid> {
    match (g, s) {
        ([nx, ny, nz], [dx, dy, dz]) => Ok(BoxGrid {
            nx: *nx,
            ny: *ny,
            nz: *nz,
            dx: *dx,
            dy: *dy,
            dz: *dz,
        }),
        _ => Err(anyhow!("--grid needs nx,ny,nz and --spacing dx,dy,dz")),
    }
}

pub fn load_inflow(a: &InflowArgs) -> anyhow::Result<TurbulenceBox> {
    a.check()?;
    if let Some(p) = &a.box_file {
        return TurbulenceBox::open(p, true).with_context(|| p.display().to_string());
    }
    if let Some(dir) = &a.hawc2_box {
        let grid = a.grid.box_grid()?;
        let find = |c: &str| -> anyhow::Result<PathBuf> {
            let entries = std::fs::read_dir(dir).with_context(|| dir.display().to_string())?;
            let mut hits: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                        n.ends_with(&format!("{c}.bin")) || n.ends_with(&format!("{c}.turb"))
                    })
                })
                .collect();
            hits.sort();
            hits.into_iter()
                .next()
                .ok_or_else(|| anyhow!("{}: no *{c}.bin file", dir.display()))
        };
        let (u, v, w) = (find("u")?, find("v")?, find("w")?);
        let meta = BoxMeta {
            length_scale_m: 0.0,
            gamma: 0.0,
            ti: a.ti,
            hub_ws_ms: a.ws,
            seed: 0,
            source: 1,
        };
        return TurbulenceBox::import_hawc2([&u, &v, &w], grid, meta)
            .with_context(|| format!("HAWC2 box in {}", dir.display()));
    }
    let spec = a.box_spec()?;
    let dir = a.cache.clone().unwrap_or_else(pool::default_cache_dir);
    let (b, made) = pool::get_or_generate(&dir, &spec, a.seed)?;
    if made {
        eprintln!(
            "generated and cached {}",
            dir.join(spec.file_name(a.seed)).display()
        );
    }
    Ok(b)
}
