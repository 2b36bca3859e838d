//! Boxes cached on disk: a box is named by everything that determines it, so a pool is
//! generated once and reused (`sim boxes`, the trainer's box pool, `sim run` without `--box`).

use crate::mann::{self, MannParams};
use crate::turbulence_box::{BoxError, BoxGrid, TurbulenceBox};
use std::path::{Path, PathBuf};

/// Everything that determines a generated box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxSpec {
    /// Grid.
    pub grid: BoxGrid,
    /// Mann parameters.
    pub mann: MannParams,
    /// Target TI at the hub.
    pub ti: f64,
    /// Hub wind speed, m/s.
    pub ws_ms: f64,
}

impl BoxSpec {
    /// The paper's box (4096 x 64 x 64, L = 33.6 m, Gamma = 3.9) for `ws`, `ti`.
    pub fn paper(ws_ms: f64, ti: f64) -> Self {
        BoxSpec {
            grid: BoxGrid::paper(),
            mann: MannParams::default(),
            ti,
            ws_ms,
        }
    }

    /// A small box for tests and quick looks: 1024 x 32 x 32 at 3 x 8 x 8 m (3 km by 256 m by
    /// 256 m), the paper's Mann parameters.
    pub fn small(ws_ms: f64, ti: f64) -> Self {
        BoxSpec {
            grid: BoxGrid {
                nx: 1024,
                ny: 32,
                nz: 32,
                dx: 3.0,
                dy: 8.0,
                dz: 8.0,
            },
            ..Self::paper(ws_ms, ti)
        }
    }

    /// File name for `seed`.
    pub fn file_name(&self, seed: u64) -> String {
        let g = &self.grid;
        format!(
            "mann_{}x{}x{}_d{:.4}-{:.4}-{:.4}_L{:.2}_G{:.2}_ti{:.4}_ws{:.2}_s{}.wsbox",
            g.nx,
            g.ny,
            g.nz,
            g.dx,
            g.dy,
            g.dz,
            self.mann.length_scale_m,
            self.mann.gamma,
            self.ti,
            self.ws_ms,
            seed
        )
    }

    /// Generate the box for `seed` (not cached).
    pub fn generate(&self, seed: u64) -> TurbulenceBox {
        mann::generate(self.grid, self.mann, self.ti, self.ws_ms, seed)
    }
}

/// Open the cached box for `seed` in `dir`, generating and writing it first if it is missing
/// or unreadable. Returns the box and whether it was generated.
pub fn get_or_generate(
    dir: &Path,
    spec: &BoxSpec,
    seed: u64,
) -> Result<(TurbulenceBox, bool), BoxError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        BoxError::Io(std::io::Error::new(
            e.kind(),
            format!("box cache {}: {e}", dir.display()),
        ))
    })?;
    let path = dir.join(spec.file_name(seed));
    if path.exists() {
        match TurbulenceBox::open(&path, false) {
            Ok(b) => return Ok((b, false)),
            Err(e) => eprintln!("warning: {e}; regenerating {}", path.display()),
        }
    }
    let b = spec.generate(seed);
    // `write` writes under a name of its own, then renames: a reader (or a second process
    // or thread generating the same box) never sees a half-written file.
    b.write(&path)?;
    Ok((TurbulenceBox::open(&path, false)?, true))
}

/// Paths of a pool of `count` boxes with seeds `seed0..seed0+count`.
pub fn pool_paths(dir: &Path, spec: &BoxSpec, count: usize, seed0: u64) -> Vec<PathBuf> {
    (0..count as u64)
        .map(|k| dir.join(spec.file_name(seed0 + k)))
        .collect()
}

/// Default cache folder: `$WAKESTEER_BOX_CACHE`, else `boxes/` under the current folder.
pub fn default_cache_dir() -> PathBuf {
    std::env::var_os("WAKESTEER_BOX_CACHE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("boxes"))
}
