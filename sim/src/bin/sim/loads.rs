//! `sim loads-dataset` and `sim loads-case`: the DEL surrogate's training data (farm cases,
//! one row per turbine per 10-minute window) and single load cases.

use anyhow::{anyhow, Context};
use std::path::PathBuf;
use wakesteer_plot::progress::bar;

/// Generate surrogate training data from farm simulations: one row per turbine per
/// 10-minute window (sector inputs, window-mean yaw, rainflow DEL).
#[derive(clap::Args)]
pub struct LoadsDatasetArgs {
    /// Number of farm cases (each gives 3 windows x its 2-5 turbines rows).
    #[arg(long, default_value_t = 1200)]
    cases: usize,
    /// Further cases of the paper's layout at the two checked conditions (10 m/s / TI 5 %,
    /// 8 m/s / TI 8 %) on rolled base boxes, appended after the random ones (ids from
    /// `--cases`).
    #[arg(long, default_value_t = 0)]
    paper_cases: usize,
    /// Seed of the case draw (and first seed of the base boxes).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Base Mann boxes (4096x64x64 at 3x4x4 m, scaled per case); `box` column 0.. (the fit holds out
    /// whole boxes).
    #[arg(long, default_value_t = 30)]
    boxes: usize,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Output CSV.
    #[arg(long, default_value = "loads.csv")]
    out: PathBuf,
}

/// Simulate load cases and print one CSV row each (sector inputs and rainflow DEL).
#[derive(clap::Args)]
pub struct LoadsCaseArgs {
    /// Wind speeds, m/s.
    #[arg(long, value_delimiter = ',', default_values_t = [10.0])]
    ws: Vec<f64>,
    /// Turbulence intensities.
    #[arg(long, value_delimiter = ',', default_values_t = [0.06])]
    ti: Vec<f64>,
    /// Target yaw offsets, deg.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, default_values_t = [0.0])]
    yaw: Vec<f64>,
    /// Upstream turbine as spacing_d,offset_d,yaw_deg (free stream if absent).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    upstream: Option<Vec<f64>>,
    /// Base boxes to average over (seeds 1..).
    #[arg(long, default_value_t = 2)]
    boxes: usize,
}

impl LoadsDatasetArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let LoadsDatasetArgs {
            cases,
            paper_cases,
            seed,
            boxes,
            threads,
            out,
        } = self;
        use wakesteer_sim::loads::cases::BaseBoxes;
        use wakesteer_sim::loads::farm_cases::{
            paper_farm_cases, random_farm_cases, simulate_farm_case, FARM_CSV_HEADER,
        };
        if boxes == 0 || cases + paper_cases == 0 {
            return Err(anyhow!("--boxes and --cases + --paper-cases must be > 0"));
        }
        let pb = bar(boxes as u64, "base boxes");
        let base = BaseBoxes::generate_on(
            wakesteer_sim::loads::farm_cases::farm_case_grid(),
            boxes,
            seed,
        );
        pb.finish_and_clear();
        let box_ids: Vec<usize> = (0..boxes).collect();
        let mut list = random_farm_cases(cases, seed, &box_ids);
        list.extend(paper_farm_cases(paper_cases, seed, &box_ids, cases));
        let pb = bar(list.len() as u64, "farm load cases");
        let rows = wakesteer_sim::parallel::map_in_order(&list, threads, |case| {
            let text: Vec<String> = simulate_farm_case(case, &base)
                .iter()
                .map(|r| r.csv_row(case))
                .collect();
            pb.inc(1);
            text.join("\n")
        });
        pb.finish_and_clear();
        let mut text = String::from(FARM_CSV_HEADER);
        text.push('\n');
        let mut n_rows = 0;
        for r in rows {
            n_rows += r.lines().count();
            text.push_str(&r);
            text.push('\n');
        }
        std::fs::write(&out, text).with_context(|| out.display().to_string())?;
        println!(
            "wrote {} ({cases} random + {paper_cases} paper-case farm cases, {n_rows} turbine-windows, {boxes} boxes)",
            out.display()
        );
        Ok(())
    }
}

impl LoadsCaseArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let LoadsCaseArgs {
            ws,
            ti,
            yaw,
            upstream,
            boxes,
        } = self;
        use wakesteer_sim::loads::cases::{simulate, BaseBoxes, LoadCase, CSV_HEADER};
        let up = match upstream.as_deref() {
            None => None,
            Some([a, b, c]) => Some((*a, *b, *c)),
            Some(_) => return Err(anyhow!("--upstream needs spacing_d,offset_d,yaw_deg")),
        };
        let base = BaseBoxes::generate(boxes, 1);
        println!("{CSV_HEADER}");
        for &w in &ws {
            for &t in &ti {
                for &y in &yaw {
                    for b in 0..boxes as u64 {
                        let case = LoadCase {
                            ws_ms: w,
                            ti: t,
                            yaw_deg: y,
                            upstream: up,
                            box_seed: b,
                        };
                        println!("{}", simulate(&case, &base).csv_row());
                    }
                }
            }
        }
        Ok(())
    }
}
