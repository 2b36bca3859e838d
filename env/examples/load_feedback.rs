//! A pilot for issue 18's first line: does feedback on the measured load reach what no fixed
//! yaw reaches on the study's box? A fixed direction of yaw (a base setting of turbines 0
//! and 1) is scaled by a factor `s` in [0, 1] that an integral rule moves every control
//! interval from the rainflow Delta measured so far (the sliding 10-minute window the
//! evaluation scores), toward a target `target_frac x Delta_max`:
//!
//! `s <- clamp(s - gain x (Delta - target_frac x Delta_max) / Delta_max, 0, 1)`.
//!
//! The rule runs from the developed flow on (the 1000 s before the analysis region
//! included, as a turbine's controller would) and through the environment's yaw path (rate
//! limit and the config's dead band). It knows nothing of the box but what it measures, so
//! its settings can be chosen on training boxes and scored on unseen ones. Prints one CSV
//! row per (box, base setting, Delta_max, target, gain): power gain, mean rainflow Delta and
//! the within-limit fraction over the analysis region, the mean scale there, and the
//! busiest turbine's yaw travel (deg/h) and direction reversals (/h), as the evaluation
//! counts them (`eval::activity::yaw_activity`).
//!
//! ```text
//! cargo build --release -p wakesteer-env --example load_feedback
//! target/release/examples/load_feedback --config configs/paper-lagrangian-quiet.toml \
//!     --boxes 1000-1002 --bases 30:-30,7:-21 --delta-max 20 --targets 0.7,0.8 \
//!     --gains 0.02,0.05 --threads 2 > feedback.csv
//! ```

use std::path::PathBuf;
use wakesteer_env::config::Config;
use wakesteer_env::episodes::pool_box;
use wakesteer_env::eval::activity::{yaw_activity, YawActivity};
use wakesteer_env::eval::many_boxes::parse_seed_list;
use wakesteer_env::eval::{evaluation_env, within_fraction};
use wakesteer_sim::parallel::map_in_order;

type Failure = Box<dyn std::error::Error + Send + Sync>;

/// Simulated time after the developed flow, s, and the analysis region's start (the study's
/// evaluation protocol).
const DURATION_S: f64 = 3000.0;
const ANALYSIS_FROM_S: f64 = 1000.0;

fn parse_list<T: std::str::FromStr>(s: &str) -> Result<Vec<T>, Failure>
where
    T::Err: std::error::Error + Send + Sync + 'static,
{
    s.split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .map(|p| p.parse::<T>().map_err(Into::into))
        .collect()
}

fn parse_bases(s: &str) -> Result<Vec<[f64; 2]>, Failure> {
    s.split(',')
        .map(|p| match p.split_once(':') {
            Some((a, b)) => Ok([a.trim().parse()?, b.trim().parse()?]),
            None => Err(format!("base {p:?} is not yaw0:yaw1").into()),
        })
        .collect()
}

/// One rule on one box.
#[derive(Clone, Copy)]
struct Case {
    box_seed: u64,
    base: [f64; 2],
    delta_max: f64,
    target_frac: f64,
    gain: f64,
}

/// What the rule gave over the analysis region.
struct Outcome {
    power_gain: f64,
    delta_mean: f64,
    within: f64,
    scale_mean: f64,
    travel_deg_h: f64,
    reversals_h: f64,
}

fn run(cfg: &Config, c: Case) -> Result<Outcome, Failure> {
    let dt = cfg.env.control_interval_s;
    let mut env = evaluation_env(cfg, pool_box(cfg, c.box_seed).map_err(|e| e.to_string())?)
        .map_err(|e| e.to_string())?;
    let n = cfg.env.n_turbines;
    let steps = (DURATION_S / dt).round() as usize;
    let mut scale = 0.5f64;
    let mut setpoints = vec![0.0; n];
    let (mut pa, mut pb, mut scale_sum) = (0.0, 0.0, 0.0);
    let mut series = Vec::new();
    // Each turbine's yaw over the analysis region, for the evaluation's activity measure.
    let mut yaw_series: Vec<Vec<f64>> = vec![Vec::new(); n];
    for k in 0..steps {
        setpoints[0] = scale * c.base[0];
        if n > 1 {
            setpoints[1] = scale * c.base[1];
        }
        let r = env
            .step_setpoints(&setpoints)
            .map_err(|e| format!("box {}, step {k}: {e:?}", c.box_seed))?;
        let delta = r
            .rainflow
            .as_ref()
            .ok_or("the load model is off")?
            .delta_pct;
        let t = (k + 1) as f64 * dt;
        if t >= ANALYSIS_FROM_S {
            pa += r.power_agent_kw;
            pb += r.power_baseline_kw;
            scale_sum += scale;
            series.push(delta);
            for (yaws, turbine) in yaw_series.iter_mut().zip(env.agents_farm().turbines()) {
                yaws.push(turbine.actuator.yaw_deg);
            }
        }
        scale =
            (scale - c.gain * (delta - c.target_frac * c.delta_max) / c.delta_max).clamp(0.0, 1.0);
    }
    let activity: Vec<YawActivity> = yaw_series
        .iter()
        .map(|y| yaw_activity(y, dt, cfg.env.yaw_rate_deg_s))
        .collect();
    Ok(Outcome {
        power_gain: if pb > 0.0 { pa / pb - 1.0 } else { 0.0 },
        delta_mean: series.iter().sum::<f64>() / series.len().max(1) as f64,
        within: within_fraction(&series, Some(c.delta_max)),
        scale_mean: scale_sum / series.len().max(1) as f64,
        travel_deg_h: activity
            .iter()
            .map(|a| a.travel_deg_per_h)
            .fold(0.0, f64::max),
        reversals_h: activity
            .iter()
            .map(|a| a.reversals_per_h)
            .fold(0.0, f64::max),
    })
}

fn main() -> Result<(), Failure> {
    let mut config = PathBuf::from("configs/paper-lagrangian-quiet.toml");
    let (mut boxes, mut bases) = (Vec::new(), Vec::new());
    let (mut dmaxes, mut targets, mut gains) = (vec![20.0], vec![0.8], vec![0.05]);
    let mut threads = 2usize;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--config" => config = value()?.into(),
            "--boxes" => boxes = parse_seed_list("--boxes", &value()?)?,
            "--bases" => bases = parse_bases(&value()?)?,
            "--delta-max" => dmaxes = parse_list(&value()?)?,
            "--targets" => targets = parse_list(&value()?)?,
            "--gains" => gains = parse_list(&value()?)?,
            "--threads" => threads = value()?.parse()?,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    if boxes.is_empty() || bases.is_empty() {
        return Err("--boxes and --bases each need at least one entry".into());
    }
    let (cfg, _) = Config::load(&config)?;
    let mut cases = Vec::new();
    for &box_seed in &boxes {
        for &base in &bases {
            for &delta_max in &dmaxes {
                for &target_frac in &targets {
                    for &gain in &gains {
                        cases.push(Case {
                            box_seed,
                            base,
                            delta_max,
                            target_frac,
                            gain,
                        });
                    }
                }
            }
        }
    }
    println!(
        "box,yaw0_deg,yaw1_deg,delta_max,target_frac,gain,power_gain,delta_rainflow_pct,\
         within,scale_mean,travel_max_deg_per_h,reversals_max_per_h"
    );
    let rows = map_in_order(&cases, threads, |c| {
        run(&cfg, *c).map(|o| {
            format!(
                "{},{},{},{},{},{},{:.6},{:.3},{:.4},{:.4},{:.1},{:.2}",
                c.box_seed,
                c.base[0],
                c.base[1],
                c.delta_max,
                c.target_frac,
                c.gain,
                o.power_gain,
                o.delta_mean,
                o.within,
                o.scale_mean,
                o.travel_deg_h,
                o.reversals_h
            )
        })
    });
    for r in rows {
        println!("{}", r.map_err(|e| e.to_string())?);
    }
    Ok(())
}
