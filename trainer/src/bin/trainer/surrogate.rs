//! `trainer surrogate fit`: the DEL surrogate fitted on `sim loads-dataset` output.

use anyhow::Context;
use clap::Subcommand;
use std::path::PathBuf;
use wakesteer_trainer::surrogate;

#[derive(Subcommand)]
pub enum SurrogateCommand {
    /// Fit the three-layer network on `sim loads-dataset` output and export it.
    Fit(FitArgs),
}

/// Which inputs `trainer surrogate fit` feeds the network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SurrogateInputs {
    /// The paper's nine: sector wind speeds and TIs, yaw offset.
    Paper,
    /// The paper's nine and the farm's ambient wind speed and TI.
    Ambient,
}

/// `trainer surrogate fit`.
#[derive(clap::Args)]
pub struct FitArgs {
    /// Load cases CSV.
    #[arg(long, default_value = "loads.csv")]
    data: PathBuf,
    /// Output blob.
    #[arg(long, default_value = "del_surrogate.bin")]
    out: PathBuf,
    /// Held-out cases with predictions (CSV).
    #[arg(long)]
    holdout_out: Option<PathBuf>,
    /// Adam epochs (full batch).
    #[arg(long, default_value_t = 3000)]
    epochs: usize,
    /// Hidden width of the two hidden layers (64: about 1.2 us per turbine in the loop).
    #[arg(long, default_value_t = 64)]
    hidden: i64,
    /// Adam learning rate.
    #[arg(long, default_value_t = 2e-3)]
    lr: f64,
    /// Minimise the relative instead of the absolute squared error.
    #[arg(long)]
    relative_loss: bool,
    /// Adam weight decay.
    #[arg(long, default_value_t = 0.0)]
    weight_decay: f64,
    /// Loss weight of the paper-layout rows (1: like every other row).
    #[arg(long, default_value_t = 4.0)]
    paper_weight: f64,
    /// Inputs: `ambient` (the paper's 9 and the farm's ambient wind speed and TI, 11: the
    /// shipped file) or `paper` (the paper's 9); docs/loads.md compares them.
    #[arg(long, value_enum, default_value_t = SurrogateInputs::Ambient)]
    inputs: SurrogateInputs,
    /// Also feed the spreads of the left-right and top-bottom sector differences (13
    /// inputs, after the ambient ones; docs/loads.md compares them).
    #[arg(long)]
    sector_asymmetry: bool,
    /// Networks in the ensemble (their mean is the estimate; each costs about 0.8 us per
    /// turbine in the loop).
    #[arg(long, default_value_t = 1)]
    ensemble: usize,
    /// Rows recorded by `sim surrogate-check --rows-out`: also report the new network's
    /// Delta agreement where the reward uses it (no simulation).
    #[arg(long)]
    check_rows: Option<PathBuf>,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

impl FitArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let FitArgs {
            data,
            out,
            holdout_out,
            epochs,
            hidden,
            lr,
            seed,
            check_rows,
            relative_loss,
            weight_decay,
            paper_weight,
            inputs,
            sector_asymmetry,
            ensemble,
        } = self;
        let cfg = surrogate::FitConfig {
            epochs,
            hidden,
            lr,
            seed,
            relative_loss,
            weight_decay,
            paper_weight,
            ambient: inputs == SurrogateInputs::Ambient,
            sector_asymmetry,
            ensemble,
            ..Default::default()
        };
        let r = surrogate::fit(&data, &out, holdout_out.as_deref(), &cfg)?;
        println!(
            "wrote {} ({} x {}-{}-{}-1, {} training / {} held-out rows; held-out boxes {:?})",
            out.display(),
            cfg.ensemble.max(1),
            cfg.n_inputs(),
            cfg.hidden,
            cfg.hidden,
            r.n_train,
            r.n_holdout,
            r.holdout_boxes
        );
        println!(
            "R^2 train {:.3}, held-out {:.3}; held-out mean |error| {:.1} %",
            r.r2_train,
            r.r2_holdout,
            100.0 * r.mare_holdout
        );
        for (g, n, r2, e) in &r.by_group {
            println!(
                "  held-out {g:<14} {n:>5} rows: R^2 {r2:.3}, mean |error| {:.1} %",
                100.0 * e
            );
        }
        if let Some(rows) = check_rows {
            let text =
                std::fs::read_to_string(&rows).with_context(|| rows.display().to_string())?;
            let sur = wakesteer_sim::loads::surrogate::DelSurrogate::open(&out)?;
            let (stats, detail, _) =
                wakesteer_sim::loads::check::agreement_detail_from_rows(&text, &sur)?;
            for ((ws, ti), setting, d_rf, d_su, del_rf, del_su) in detail {
                let dels: Vec<String> = del_rf
                    .iter()
                    .zip(&del_su)
                    .map(|(a, b)| format!("{a:.0}/{b:.0} ({:+.1} %)", 100.0 * (b / a - 1.0)))
                    .collect();
                println!(
                    "  {ws} m/s TI {ti} setting {setting:>2}: Delta rainflow {d_rf:+6.1} surrogate {d_su:+6.1} pp; DEL {}",
                    dels.join("  ")
                );
            }
            for ((ws, ti), s) in stats {
                println!(
                    "  check rows {ws} m/s TI {ti}: Delta |surrogate - rainflow| mean {:.2} pp, worst {:.2} pp; per-turbine DEL worst {:.1} %",
                    s.mean_abs_diff_pp, s.worst_abs_diff_pp, s.worst_del_pct
                );
            }
        }
        Ok(())
    }
}
