//! `sim hawc2-export`: a box as HAWC2 binary files.

use crate::inflow::{load_inflow, InflowArgs};
use std::path::PathBuf;

/// Write a box (given or generated from --ws/--ti/--seed) as HAWC2 binary files u.bin, v.bin, w.bin.
#[derive(clap::Args)]
pub struct Hawc2ExportArgs {
    #[command(flatten)]
    inflow: InflowArgs,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

impl Hawc2ExportArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let Hawc2ExportArgs { inflow, out } = self;
        let b = load_inflow(&inflow)?;
        let paths = b.export_hawc2(&out, "")?;
        let g = b.grid();
        println!(
            "wrote {} ({}x{}x{}, spacing {},{},{} m)",
            paths.map(|p| p.display().to_string()).join(", "),
            g.nx,
            g.ny,
            g.nz,
            g.dx,
            g.dy,
            g.dz
        );
        Ok(())
    }
}
