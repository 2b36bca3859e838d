//! `sim surrogate-check`: the DEL surrogate against rainflow DEL where the reward uses it.

use anyhow::{anyhow, Context};
use std::path::PathBuf;
use wakesteer_plot::progress::bar;
use wakesteer_sim::pool::{self, BoxSpec};

/// Check the DEL surrogate where the reward uses it: the paper's case on held-out boxes,
/// yaw settings of the first two turbines against the greedy baseline, run-mean
/// max-to-max Delta from the surrogate vs 10-minute sliding-window rainflow DEL.
#[derive(clap::Args)]
pub struct SurrogateCheckArgs {
    /// Surrogate file.
    #[arg(long, default_value = "sim/data/del_surrogate.bin")]
    surrogate: PathBuf,
    /// Conditions as ws:ti pairs.
    #[arg(long, value_delimiter = ',', default_values_t = ["10:0.05".to_string(), "8:0.08".to_string()])]
    conditions: Vec<String>,
    /// Held-out boxes per condition (paper grid, seeds from --box-seed).
    #[arg(long, default_value_t = 12)]
    boxes: usize,
    /// First box seed (keep it outside every training pool and the surrogate data).
    #[arg(long, default_value_t = 9001)]
    box_seed: u64,
    /// Box cache folder.
    #[arg(long, default_value = "boxes")]
    cache: PathBuf,
    /// Simulated time after the developed-flow spin-up, s.
    #[arg(long, default_value_t = 3000.0)]
    duration: f64,
    /// Start of the analysis region, s.
    #[arg(long, default_value_t = 1000.0)]
    analysis_from: f64,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Table CSV.
    #[arg(long, default_value = "surrogate_check.csv")]
    out: PathBuf,
    /// Markdown tables.
    #[arg(long)]
    md_out: Option<PathBuf>,
    /// Scatter figure.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Recorded rows (surrogate inputs, both DELs) for the regression test and for
    /// `trainer surrogate fit --check-rows`.
    #[arg(long)]
    rows_out: Option<PathBuf>,
    /// Boxes per condition in --rows-out.
    #[arg(long, default_value_t = 2)]
    rows_boxes: usize,
    /// Every this many control steps in --rows-out.
    #[arg(long, default_value_t = 20)]
    rows_every: usize,
    /// Score --surrogate on rows recorded by an earlier run (all boxes, every step:
    /// `--rows-boxes 6 --rows-every 1`) instead of simulating; prints the summary lines.
    #[arg(long)]
    from_rows: Option<PathBuf>,
}

impl SurrogateCheckArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let SurrogateCheckArgs {
            surrogate,
            conditions,
            boxes,
            box_seed,
            cache,
            duration,
            analysis_from,
            threads,
            out,
            md_out,
            plot,
            rows_out,
            rows_boxes,
            rows_every,
            from_rows,
        } = self;
        use wakesteer_sim::loads::check::{default_settings, run_check, CheckCondition};
        let sur = wakesteer_sim::loads::surrogate::DelSurrogate::open(&surrogate)?;
        if let Some(rows) = from_rows {
            let text =
                std::fs::read_to_string(&rows).with_context(|| rows.display().to_string())?;
            let (stats, _) = wakesteer_sim::loads::check::agreement_from_rows(&text, &sur)?;
            for ((ws, ti), s) in stats {
                println!(
                    "{ws} m/s, TI {ti}: Delta |surrogate - rainflow| mean {:.2} pp, worst {:.2} pp; per-turbine mean DEL worst {:.1} %",
                    s.mean_abs_diff_pp, s.worst_abs_diff_pp, s.worst_del_pct
                );
            }
            return Ok(());
        }
        let conds: Vec<CheckCondition> = conditions
            .iter()
            .map(|c| {
                let (a, b) = c
                    .split_once(':')
                    .ok_or_else(|| anyhow!("--conditions: '{c}' is not ws:ti"))?;
                Ok(CheckCondition {
                    ws_ms: a
                        .parse()
                        .map_err(|_| anyhow!("--conditions: bad ws in '{c}'"))?,
                    ti: b
                        .parse()
                        .map_err(|_| anyhow!("--conditions: bad ti in '{c}'"))?,
                })
            })
            .collect::<anyhow::Result<_>>()?;
        let seeds: Vec<u64> = (0..boxes as u64).map(|k| box_seed + k).collect();
        let open = |c: CheckCondition, seed: u64| {
            pool::get_or_generate(&cache, &BoxSpec::paper(c.ws_ms, c.ti), seed)
                .map(|(b, _)| b.shared())
        };
        let pb = bar((conds.len() * boxes) as u64, "boxes checked");
        let settings = default_settings();
        let report = run_check(
            &conds,
            &seeds,
            &open,
            &sur,
            &settings,
            duration,
            analysis_from,
            threads,
            &|| pb.inc(1),
        )?;
        pb.finish_and_clear();
        let md = report.markdown();
        println!("{md}");
        std::fs::write(&out, report.csv()).with_context(|| out.display().to_string())?;
        if let Some(p) = md_out {
            std::fs::write(&p, &md).with_context(|| p.display().to_string())?;
        }
        if let Some(p) = rows_out {
            std::fs::write(&p, report.recorded_rows(rows_boxes, rows_every))
                .with_context(|| p.display().to_string())?;
        }
        if let Some(p) = plot {
            report.scatter_png(&p)?;
            println!("wrote {}", p.display());
        }
        println!("wrote {}", out.display());
        Ok(())
    }
}
