//! The static yaw settings of a study's grid evaluated box by box, for the robust deployable
//! reference of `reports/pilots/validated`: which setting a user could deploy knowing only
//! boxes other than the study's, if it must keep the limit on every one of them.
//!
//! ```text
//! cargo build --release -p wakesteer-env --example robust_static
//! target/release/examples/robust_static --config <study config> \
//!     --grid reports/paper-lagrangian-blind-yaw/static_yaw.csv \
//!     --boxes 1,2,3,2000,2001,2002,2003 [--threads 2] > per_box.csv
//! ```
//!
//! Each setting (`yaw0_deg,yaw1_deg` of every row of `--grid`, the last turbine at 0) runs
//! on each box exactly as the study's static reference does (`static_yaw::evaluate_point`:
//! developed flow at zero yaw, 3000 s, analysis from 1000 s, mean rainflow Delta). Output:
//! `box_seed,yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct`, one row per box and setting.

use std::path::PathBuf;
use wakesteer_env::config::Config;
use wakesteer_env::episodes::pool_box;
use wakesteer_env::eval::evaluation_env;
use wakesteer_env::static_yaw::{evaluate_point, StaticSearch};
use wakesteer_sim::parallel::map_in_order;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut config, mut grid, mut boxes, mut threads) =
        (PathBuf::new(), PathBuf::new(), Vec::<u64>::new(), 2usize);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--config" => config = value()?.into(),
            "--grid" => grid = value()?.into(),
            "--boxes" => {
                boxes = value()?
                    .split(',')
                    .map(|s| s.trim().parse())
                    .collect::<Result<_, _>>()?
            }
            "--threads" => threads = value()?.parse()?,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    if boxes.is_empty() {
        return Err("--boxes needs at least one box seed".into());
    }
    let (cfg, _) = Config::load(&config)?;
    let text = std::fs::read_to_string(&grid).map_err(|e| format!("{}: {e}", grid.display()))?;
    let settings: Vec<[f64; 2]> = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Ok([f[0].trim().parse()?, f[1].trim().parse()?])
        })
        .collect::<Result<_, std::num::ParseFloatError>>()?;
    let search = StaticSearch {
        coarse_deg: 0.0,
        fine_deg: 0.0,
        duration_s: 3000.0,
        analysis_from_s: 1000.0,
        threads,
    };
    println!("box_seed,yaw0_deg,yaw1_deg,power_gain,delta_rainflow_pct");
    for seed in boxes {
        let env = evaluation_env(&cfg, pool_box(&cfg, seed)?)?;
        let points = map_in_order(&settings, threads, |yaw| {
            evaluate_point(&env, *yaw, cfg.env.control_interval_s, &search)
        });
        for p in points {
            let p = p?;
            println!(
                "{seed},{},{},{:.6},{:.4}",
                p.yaw0_deg, p.yaw1_deg, p.power_gain, p.delta_rainflow_pct
            );
        }
        eprintln!("box {seed}: {} settings", settings.len());
    }
    Ok(())
}
