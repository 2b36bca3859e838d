//! `sim`: run a farm with given yaw offsets, build a pool of turbulence boxes, make and check
//! the DEL surrogate's data, export boxes, or benchmark. Each subcommand is an `Args` struct
//! with a `run()`; the work is in the library (`wakesteer_sim`).

// The doc comments in this file are clap's `--help` text, which prints them as written:
// placeholders such as <out> must stay bare there, so rustdoc's HTML-tag check is off here.
#![allow(rustdoc::invalid_html_tags)]

use anyhow::{anyhow, Context};
use clap::{Parser, Subcommand};

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use wakesteer_sim::mann::MannParams;
use wakesteer_sim::pool::{self, BoxSpec};
use wakesteer_sim::turbine::ROTOR_DIAMETER_M;
use wakesteer_sim::validate;
use wakesteer_sim::{BoxGrid, BoxMeta, Farm, FarmConfig, FarmModels, TurbulenceBox};

#[derive(Parser)]
#[command(
    name = "sim",
    version,
    about = "wakesteer's Dynamic Wake Meandering farm simulator"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Box grid and spacing (the paper's box by default).
#[derive(clap::Args, Clone)]
struct GridArgs {
    /// Grid nx,ny,nz.
    #[arg(long, value_delimiter = ',', default_values_t = [4096usize, 64, 64])]
    grid: Vec<usize>,
    /// Spacing dx,dy,dz, m.
    #[arg(long, value_delimiter = ',', default_values_t = [12276.0 / 4096.0, 4.0, 4.0])]
    spacing: Vec<f64>,
}

impl GridArgs {
    /// The grid, checked (`--grid`, `--spacing`).
    fn box_grid(&self) -> anyhow::Result<BoxGrid> {
        let g = grid_from(&self.grid, &self.spacing)?;
        validate::box_grid("--grid", "--spacing", &g)?;
        Ok(g)
    }
}

impl InflowArgs {
    /// Check `--ws` and `--ti` (the grid is checked where a box is made from it).
    fn check(&self) -> anyhow::Result<()> {
        validate::wind_speed("--ws", self.ws)?;
        Ok(validate::turbulence_intensity("--ti", self.ti)?)
    }
}

#[derive(clap::Args, Clone)]
struct InflowArgs {
    /// Wakesteer box file (.wsbox).
    #[arg(long = "box")]
    box_file: Option<PathBuf>,
    /// Folder with HAWC2 binary files (u.bin, v.bin, w.bin or *u.bin ...).
    #[arg(long)]
    hawc2_box: Option<PathBuf>,
    /// Grid of the HAWC2 box, or of the box generated when none is given.
    #[command(flatten)]
    grid: GridArgs,
    /// Mean wind speed, m/s.
    #[arg(long, default_value_t = 10.0)]
    ws: f64,
    /// Turbulence intensity.
    #[arg(long, default_value_t = 0.05)]
    ti: f64,
    /// Seed of the generated box (when no box is given).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Box cache folder.
    #[arg(long)]
    cache: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the farm and write one CSV row per step.
    Run(RunArgs),
    /// Generate (or reuse) a pool of Mann boxes.
    Boxes(BoxesArgs),
    /// Generate surrogate training data from farm simulations: one row per turbine per
    /// 10-minute window (sector inputs, window-mean yaw, rainflow DEL).
    LoadsDataset(LoadsDatasetArgs),
    /// Simulate load cases and print one CSV row each (sector inputs and rainflow DEL).
    LoadsCase(LoadsCaseArgs),
    /// Check the DEL surrogate where the reward uses it: the paper's case on held-out boxes,
    /// yaw settings of the first two turbines against the greedy baseline, run-mean
    /// max-to-max Delta from the surrogate vs 10-minute sliding-window rainflow DEL.
    SurrogateCheck(SurrogateCheckArgs),
    /// Write a box (given or generated from --ws/--ti/--seed) as HAWC2 binary files u.bin, v.bin, w.bin.
    Hawc2Export(Hawc2ExportArgs),
    /// Benchmark: simulated seconds per CPU-second (one farm; agents' + baseline farm) and box generation.
    Bench(BenchArgs),
}

/// Run the farm and write one CSV row per step.
#[derive(clap::Args)]
struct RunArgs {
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
    wake: wakesteer_sim::wake::WakeModels,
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

/// Generate (or reuse) a pool of Mann boxes.
#[derive(clap::Args)]
struct BoxesArgs {
    /// Number of boxes.
    #[arg(long, default_value_t = 60)]
    count: usize,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "boxes")]
    out: PathBuf,
    #[command(flatten)]
    grid: GridArgs,
    /// Wind speed, m/s.
    #[arg(long, default_value_t = 10.0)]
    ws: f64,
    /// Turbulence intensity.
    #[arg(long, default_value_t = 0.05)]
    ti: f64,
}

/// Generate surrogate training data from farm simulations: one row per turbine per
/// 10-minute window (sector inputs, window-mean yaw, rainflow DEL).
#[derive(clap::Args)]
struct LoadsDatasetArgs {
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
struct LoadsCaseArgs {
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

/// Check the DEL surrogate where the reward uses it: the paper's case on held-out boxes,
/// yaw settings of the first two turbines against the greedy baseline, run-mean
/// max-to-max Delta from the surrogate vs 10-minute sliding-window rainflow DEL.
#[derive(clap::Args)]
struct SurrogateCheckArgs {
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

/// Write a box (given or generated from --ws/--ti/--seed) as HAWC2 binary files u.bin, v.bin, w.bin.
#[derive(clap::Args)]
struct Hawc2ExportArgs {
    #[command(flatten)]
    inflow: InflowArgs,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// Benchmark: simulated seconds per CPU-second (one farm; agents' + baseline farm) and box generation.
#[derive(clap::Args)]
struct BenchArgs {
    /// Simulated seconds per measurement.
    #[arg(long, default_value_t = 3000.0)]
    duration: f64,
    /// Skip timing the 4096x64x64 box generation (use a 1024x64x64 box).
    #[arg(long)]
    no_box_gen: bool,
    /// Also time the DEL surrogate in this file.
    #[arg(long)]
    surrogate: Option<PathBuf>,
    /// Instead, the cost of one farm per layout (comma-separated presets or CSV files, e.g.
    /// row3,grid3x3,grid5x5,lillgrund): CPU per simulated second, per turbine, and the
    /// ratio to the first layout, in one run.
    #[arg(long, value_delimiter = ',')]
    layout: Vec<String>,
    /// Wind direction for --layout, deg.
    #[arg(long, default_value_t = 270.0)]
    wd: f64,
    /// Box cache for --layout (the paper's 4096x64x64 box, seed 1).
    #[arg(long)]
    cache: Option<PathBuf>,
}

fn grid_from(g: &[usize], s: &[f64]) -> anyhow::Result<BoxGrid> {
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

fn load_inflow(a: &InflowArgs) -> anyhow::Result<TurbulenceBox> {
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
    let spec = BoxSpec {
        grid: a.grid.box_grid()?,
        ..BoxSpec::paper(a.ws, a.ti)
    };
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

use wakesteer_sim::progress::bar;

impl RunArgs {
    fn run(self) -> anyhow::Result<()> {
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
        let mut cfg = FarmConfig::paper(spacing_d);
        cfg.turbines_xy_m = match &layout {
            None => FarmConfig::inline_row(yaw.as_ref().map_or(3, Vec::len), spacing_d),
            Some(l) => {
                let fixed = wakesteer_sim::layout::load("--layout", l)?;
                wakesteer_sim::layout::to_wind_frame(&fixed, wd)
            }
        };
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
        cfg.wd_deg = wd;
        cfg.ws_ms = inflow.ws;
        cfg.ti = inflow.ti;
        cfg.dt_s = dt;
        cfg.wake = wake;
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
        let span = wakesteer_sim::layout::lateral_span_m(&cfg.turbines_xy_m);
        if span + ROTOR_DIAMETER_M > turb.grid().ly() {
            eprintln!(
                "warning: the farm spans {span:.0} m across the wind but the box is {:.0} m wide and periodic: \
                 turbines farther apart than half the box see copies of the same turbulence (issue 11)",
                turb.grid().ly()
            );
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
            wakesteer_sim::plot::power_yaw_png(&p, &series).context("plot")?;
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

impl BoxesArgs {
    fn run(self) -> anyhow::Result<()> {
        let BoxesArgs {
            count,
            seed,
            out,
            grid,
            ws,
            ti,
        } = self;
        validate::wind_speed("--ws", ws)?;
        validate::turbulence_intensity("--ti", ti)?;
        let spec = BoxSpec {
            grid: grid.box_grid()?,
            mann: MannParams::default(),
            ti,
            ws_ms: ws,
        };
        let pb = bar(count as u64, "boxes");
        let (mut made, mut reused) = (0, 0);
        for k in 0..count as u64 {
            let (_, generated) = pool::get_or_generate(&out, &spec, seed + k)?;
            if generated {
                made += 1
            } else {
                reused += 1
            }
            pb.inc(1);
        }
        pb.finish_and_clear();
        println!("{}: {made} generated, {reused} reused", out.display());
        Ok(())
    }
}

impl LoadsDatasetArgs {
    fn run(self) -> anyhow::Result<()> {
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
    fn run(self) -> anyhow::Result<()> {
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

impl SurrogateCheckArgs {
    fn run(self) -> anyhow::Result<()> {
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
            use wakesteer_sim::plot::{scatter_png, ScatterPanel};
            let label = |c: &CheckCondition| format!("{} m/s, TI {:.0} %", c.ws_ms, c.ti * 100.0);
            let deltas = report
                .conditions
                .iter()
                .map(|(c, _, r, _)| {
                    (
                        label(c),
                        r.iter()
                            .map(|x| (x.delta_rainflow, x.delta_surrogate))
                            .collect(),
                    )
                })
                .collect();
            let dels = report
                .conditions
                .iter()
                .map(|(c, b, r, _)| {
                    let mut pts: Vec<(f64, f64)> =
                        b.0.iter().copied().zip(b.1.iter().copied()).collect();
                    for x in r {
                        pts.extend(
                            x.del_rainflow
                                .iter()
                                .copied()
                                .zip(x.del_surrogate.iter().copied()),
                        );
                    }
                    (label(c), pts)
                })
                .collect();
            scatter_png(
                &p,
                &[
                    ScatterPanel {
                        title: "run-mean max-to-max Delta (band: +-4 pp)",
                        x_label: "Delta from sliding-window rainflow DEL [pp]",
                        y_label: "Delta from the surrogate [pp]",
                        series: deltas,
                        band: 4.0,
                        relative_band: false,
                        identity: true,
                        vlines: vec![],
                    },
                    ScatterPanel {
                        title: "per-turbine mean DEL (band: +-10 %)",
                        x_label: "rainflow DEL [kNm]",
                        y_label: "surrogate DEL [kNm]",
                        series: dels,
                        band: 0.10,
                        relative_band: true,
                        identity: true,
                        vlines: vec![],
                    },
                ],
            )?;
            println!("wrote {}", p.display());
        }
        println!("wrote {}", out.display());
        Ok(())
    }
}

impl Hawc2ExportArgs {
    fn run(self) -> anyhow::Result<()> {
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

impl BenchArgs {
    fn run(self) -> anyhow::Result<()> {
        let BenchArgs {
            duration,
            no_box_gen,
            surrogate,
            layout,
            wd,
            cache,
        } = self;
        if !layout.is_empty() {
            validate::wind_direction("--wd", wd)?;
            let dir = cache.unwrap_or_else(pool::default_cache_dir);
            let (b, _) = pool::get_or_generate(&dir, &BoxSpec::paper(10.0, 0.05), 1)?;
            let spin_up = 900.0;
            let b = b.shared();
            let with =
                wakesteer_sim::bench::scaling(&layout, wd, spin_up, duration, true, b.clone())?;
            let without = wakesteer_sim::bench::scaling(&layout, wd, spin_up, duration, false, b)?;
            println!(
                "sim bench --layout (one farm, 10 m/s, TI 5 %, yaw 10 deg everywhere, wd {wd} deg, \
                 {duration} s simulated after {spin_up} s spin-up, one thread)"
            );
            print!(
                "{}",
                wakesteer_sim::bench::scaling_markdown(&with, &without)
            );
            return Ok(());
        }
        let s = surrogate
            .map(|p| wakesteer_sim::loads::surrogate::DelSurrogate::open(&p))
            .transpose()?;
        wakesteer_sim::bench::run(duration, !no_box_gen, s.as_ref());
        Ok(())
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(a) => a.run(),
        Command::Boxes(a) => a.run(),
        Command::LoadsDataset(a) => a.run(),
        Command::LoadsCase(a) => a.run(),
        Command::SurrogateCheck(a) => a.run(),
        Command::Hawc2Export(a) => a.run(),
        Command::Bench(a) => a.run(),
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
