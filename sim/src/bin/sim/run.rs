//! `sim run`: one farm with given yaw offsets, one CSV row per step (and optional power/yaw
//! and flow figures).

use crate::inflow::{grid_from, load_inflow, InflowArgs};
use crate::wake::WakeArgs;
use anyhow::{anyhow, Context};
use std::path::PathBuf;
use std::sync::Arc;
use wakesteer_plot::progress::bar;
use wakesteer_sim::farm::spec::ROW_LAYOUT;
use wakesteer_sim::validate;
use wakesteer_sim::{box_width_warning, Farm, FarmModels, FarmSpec};

/// Run the farm and write one CSV row per step.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Yaw offsets per turbine, deg, or one for all (without --layout it also sets the number
    /// of turbines of the row). Default: 0 for every turbine (three in a row without --layout).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    yaw: Option<Vec<f64>>,
    /// Simulated time, s.
    #[arg(long, default_value_t = 900.0)]
    duration: f64,
    /// Spacing between turbines, rotor diameters.
    #[arg(long, default_value_t = 6.0)]
    spacing_d: f64,
    /// Simulator step, s.
    #[arg(long, default_value_t = 1.0)]
    dt: f64,
    /// Layout: a preset (row3, lillgrund, grid<C>x<R> at 5 D) or a CSV of x_m,y_m in any fixed frame (x east,
    /// y north, e.g. UTM). Default: an inline row of --yaw's length at --spacing-d.
    #[arg(long)]
    layout: Option<String>,
    /// Meteorological wind direction, deg (the layout is turned into the wind frame; 270
    /// keeps a west-east row as it is).
    #[arg(long, default_value_t = 270.0)]
    wd: f64,
    /// The wake model's parts (each a flag; defaults: the paper's set-up).
    #[command(flatten)]
    wake: WakeArgs,
    /// Start with the yaw offsets already at --yaw (default: start at 0 and yaw at the rate limit).
    #[arg(long)]
    start_yawed: bool,
    /// DEL surrogate file: adds `del_est_<i>` columns (kNm, 10-minute sliding window).
    #[arg(long)]
    surrogate: Option<PathBuf>,
    /// Simulate blade-root flapwise moments and report each turbine's rainflow DEL over
    /// the last 600 s.
    #[arg(long)]
    loads: bool,
    #[command(flatten)]
    inflow: InflowArgs,
    /// Output CSV.
    #[arg(long, default_value = "run.csv")]
    out: PathBuf,
    /// Optional PNG plot of power and yaw.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Optional PNG of the hub-height wind over the farm at the end of the run (wakes at
    /// one instant).
    #[arg(long)]
    flow: Option<PathBuf>,
}

impl RunArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let RunArgs {
            yaw,
            duration,
            spacing_d,
            layout,
            wd,
            dt,
            wake,
            start_yawed,
            surrogate,
            loads,
            inflow,
            out,
            plot,
            flow,
        } = self;
        let surrogate = surrogate
            .map(|p| wakesteer_sim::loads::surrogate::DelSurrogate::open(&p))
            .transpose()?;
        // The same farm spec as the trainer's `[env]` table: without --layout, a row of
        // --yaw's length (three by default) at --spacing-d.
        let spec = FarmSpec {
            layout: layout.unwrap_or_else(|| ROW_LAYOUT.into()),
            n_turbines: yaw.as_ref().map_or(3, Vec::len),
            spacing_d,
            wd_deg: wd,
            ws_ms: inflow.ws,
            ti: inflow.ti,
            dt_s: dt,
            wake: wake.models(),
            box_grid: grid_from(&inflow.grid.grid, &inflow.grid.spacing)?,
            ..FarmSpec::paper()
        };
        let mut cfg = spec.farm_config("--layout")?;
        let n = cfg.turbines_xy_m.len();
        let mut yaw = yaw.unwrap_or_else(|| vec![0.0; n]);
        if yaw.len() == 1 && n > 1 {
            yaw = vec![yaw[0]; n];
        } else if yaw.len() != n {
            return Err(anyhow!(
                "--yaw: {} offsets for {n} turbines (give one per turbine, or one for all)",
                yaw.len()
            ));
        }
        validate::wind_direction("--wd", wd)?;
        // The sector sensors feed only the surrogate's estimate.
        cfg.sector_sensors = surrogate.is_some();
        let check = || -> Result<(), validate::InvalidInput> {
            validate::positive_time("--dt", dt)?;
            validate::positive_time("--duration", duration)?;
            validate::step_within("--dt", dt, "--duration", duration)?;
            validate::spacing_d("--spacing-d", spacing_d)?;
            validate::yaw_offsets("--yaw", &yaw, cfg.yaw_limit_deg)
        };
        check()?;
        let turb = load_inflow(&inflow)?.shared();
        if let Some(w) = box_width_warning(&cfg.turbines_xy_m, turb.grid().ly()) {
            eprintln!("warning: {w}");
        }
        let models = Arc::new(FarmModels::new(&cfg, inflow.seed));
        let mut farm = Farm::new(cfg, turb, models);
        if start_yawed {
            farm.reset_yaw_to(&yaw);
        }
        farm.set_yaw_setpoints(&yaw);
        let mut w = std::io::BufWriter::new(
            std::fs::File::create(&out).with_context(|| out.display().to_string())?,
        );
        let steps = (duration / dt).round() as u64;
        let pb = bar(steps, "simulating");
        let outputs = wakesteer_sim::run::RunOutputs {
            surrogate: surrogate.as_ref(),
            loads,
        };
        let summary =
            wakesteer_sim::run::run_farm(&mut farm, steps, &outputs, &mut w, || pb.inc(1))
                .with_context(|| out.display().to_string())?;
        pb.finish_and_clear();
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.1}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "wrote {} ({} steps); mean power per turbine [kW]: {}",
            out.display(),
            steps,
            list(&summary.mean_power_kw)
        );
        if let Some(d) = &summary.mean_del_estimate_knm {
            println!(
                "mean surrogate DEL estimate from t = 600 s [kNm]: {}",
                list(d)
            );
        }
        if let Some(d) = &summary.del_rainflow_last_600s_knm {
            println!(
                "rainflow DEL of the blade-root flapwise moment, last 600 s [kNm]: {}",
                list(d)
            );
        }
        let series = summary.series;
        if let Some(p) = plot {
            wakesteer_plot::power_yaw_png(&p, &series).context("plot")?;
            println!("wrote {}", p.display());
        }
        if let Some(p) = flow {
            let title = format!(
                "{} turbines, wind from {wd} deg, {} m/s, t = {:.0} s",
                farm.turbines().len(),
                farm.config().ws_ms,
                farm.time_s()
            );
            wakesteer_sim::run::flow_png(&farm, 10.0, &title, &p).context("flow figure")?;
            println!("wrote {}", p.display());
        }
        Ok(())
    }
}
