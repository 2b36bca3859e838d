//! `trainer reproduce --ablation <dir1>,<dir2>,... --out <folder>`: one table row per
//! finished run folder, for comparing training methods (penalty against Lagrangian, penalty
//! scales, a yaw-travel cost) on the same evaluation box. Writes `<out>/ablation.md` and
//! `<out>/ablation.csv`; needs no `study.toml`.
//!
//! A listed folder is a run (it holds `config.toml`, `metrics.csv` and an evaluation folder
//! with `summary.toml`) or a study (it holds `runs/`: every run folder in it with a
//! `config.toml`, in name order). The evaluation read is `eval-box1000` if it has a
//! `summary.toml`, else the first `eval-*` folder (in name order) that has one.
//!
//! The method label comes from the run's `config.toml`, read leniently (as TOML values, not
//! through the strict config parser, so keys this build does not know are fine): `constraint`
//! (absent: the paper's penalty), `penalty_scale` and `yaw_travel_cost`, looked up in
//! `[train]` first and then in any other table, plus `[env] delta_max` and `[train] seed`.
//! The learned / best static gain uses a `static_yaw.csv` of the same box: the study's
//! (`<run>/../../static_yaw.csv`) or `<out>/static_yaw.csv`; "-" without one.

use super::orchestrate::read_static_csv;
use super::plan::{delta_label, RunSpec};
use super::render::static_ratio;
use super::results::{read_run, LambdaTrace, RunResult};
use crate::config::{Config, DeltaMax};
use crate::error::{Error, IoAt, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The method keys of a run's `config.toml`, each optional.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodKeys {
    /// `constraint` ("penalty", "lagrangian", ...).
    pub constraint: Option<String>,
    /// `penalty_scale`.
    pub penalty_scale: Option<f64>,
    /// `yaw_travel_cost`.
    pub yaw_travel_cost: Option<f64>,
    /// `[env] delta_max` (absent: the config's default).
    pub delta_max: DeltaMax,
    /// `[train] seed` (absent: the default).
    pub seed: u64,
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

impl MethodKeys {
    /// Read the keys from a config's text; only a text that is not TOML is an error.
    pub fn from_config_text(text: &str, path: &Path) -> Result<Self> {
        let v: toml::Value = toml::from_str(text).map_err(crate::error::toml_at(path))?;
        let table = |name: &str| v.get(name).and_then(|t| t.as_table());
        // `[train]` first, then any other table.
        let find = |key: &str| -> Option<&toml::Value> {
            table("train").and_then(|t| t.get(key)).or_else(|| {
                v.as_table()?
                    .values()
                    .filter_map(|t| t.as_table())
                    .find_map(|t| t.get(key))
            })
        };
        let d = Config::default();
        let delta_max = match table("env").and_then(|t| t.get("delta_max")) {
            Some(toml::Value::String(s)) => DeltaMax::parse(s)?,
            Some(x) => number(x).map_or(d.env.delta_max, DeltaMax::Pct),
            None => d.env.delta_max,
        };
        Ok(MethodKeys {
            constraint: find("constraint").and_then(|x| x.as_str().map(String::from)),
            penalty_scale: find("penalty_scale").and_then(number),
            yaw_travel_cost: find("yaw_travel_cost").and_then(number),
            delta_max,
            seed: table("train")
                .and_then(|t| t.get("seed"))
                .and_then(|x| x.as_integer())
                .map_or(d.train.seed, |s| s.max(0) as u64),
        })
    }

    /// "penalty (paper)", "lagrangian", "penalty x0.01, yaw travel cost 0.1", ...
    pub fn label(&self) -> String {
        let mut s = self
            .constraint
            .clone()
            .unwrap_or_else(|| "penalty (paper)".into());
        if let Some(p) = self.penalty_scale {
            let _ = write!(s, " x{p}");
        }
        if let Some(c) = self.yaw_travel_cost {
            let _ = write!(s, ", yaw travel cost {c}");
        }
        s
    }
}

/// One row of the ablation table.
#[derive(Clone, Debug)]
pub struct AblationRow {
    /// The run folder.
    pub dir: PathBuf,
    /// Its evaluation folder.
    pub eval_dir: PathBuf,
    /// The method keys.
    pub method: MethodKeys,
    /// The run's results.
    pub result: RunResult,
    /// Learned / best static gain under the run's Delta_max (None without a reference).
    pub of_static: Option<f64>,
}

/// The run folders a listed folder stands for.
fn run_dirs(dir: &Path) -> Result<Vec<PathBuf>> {
    if dir.join("config.toml").exists() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let runs = dir.join("runs");
    if runs.is_dir() {
        let mut v: Vec<PathBuf> = std::fs::read_dir(&runs)
            .at(&runs)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.join("config.toml").exists())
            .collect();
        v.sort();
        return Ok(v);
    }
    Err(Error::Usage(format!(
        "--ablation: {} is neither a run folder (no config.toml) nor a study folder (no runs/)",
        dir.display()
    )))
}

/// The evaluation folder a run is reported with.
fn eval_dir_of(dir: &Path) -> Result<PathBuf> {
    let pref = dir.join("eval-box1000");
    if pref.join("summary.toml").exists() {
        return Ok(pref);
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .at(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("eval-"))
                && p.join("summary.toml").exists()
        })
        .collect();
    v.sort();
    v.into_iter().next().ok_or_else(|| {
        Error::Study(format!(
            "{}: no evaluation with a summary.toml (run `trainer eval --run {}` first)",
            dir.display(),
            dir.display()
        ))
    })
}

/// Every row, in the order the folders are listed.
pub fn ablation_rows(dirs: &[PathBuf], out: &Path) -> Result<Vec<AblationRow>> {
    let mut rows = Vec::new();
    for d in dirs {
        for dir in run_dirs(d)? {
            let cp = dir.join("config.toml");
            let text = std::fs::read_to_string(&cp).at(&cp)?;
            let method = MethodKeys::from_config_text(&text, &cp)?;
            let eval_dir = eval_dir_of(&dir)?;
            let name = dir
                .file_name()
                .map_or(dir.display().to_string(), |n| n.to_string_lossy().into());
            let spec = RunSpec {
                name,
                delta_max: method.delta_max,
                seed: method.seed,
            };
            let result = read_run(spec, &dir, &eval_dir)?;
            let mut pts = dir
                .parent()
                .and_then(Path::parent)
                .map(|s| read_static_csv(&s.join("static_yaw.csv")))
                .unwrap_or_default();
            if pts.is_empty() {
                pts = read_static_csv(&out.join("static_yaw.csv"));
            }
            rows.push(AblationRow {
                of_static: static_ratio(result.eval.power_gain, &pts, method.delta_max.pct()),
                dir,
                eval_dir,
                method,
                result,
            });
        }
    }
    if rows.is_empty() {
        return Err(Error::Usage("--ablation: no run folder found".into()));
    }
    Ok(rows)
}

fn opt(v: Option<f64>, prec: usize, unit: &str) -> String {
    v.filter(|x| x.is_finite())
        .map_or("-".into(), |x| format!("{x:.prec$}{unit}"))
}

/// The ablation table in Markdown.
pub fn ablation_markdown(rows: &[AblationRow]) -> String {
    let mut md = String::from(
        "# Ablation\n\n\
         Generated by `trainer reproduce --ablation`: one row per run folder, each run's own \
         evaluation (`summary.toml`; the folder is named in the last column). Power gain: mean \
         over the analysis region against the greedy baseline; Delta: mean max-to-max DEL \
         increase; within: fraction of the analysis region with Delta <= Delta_max; yaw \
         travel and reversals: the agents' largest turbine (limits 90 deg/h and 12 /h); final \
         lambda: the multiplier at the end of training (Lagrangian runs).\n\n\
         | run | method | Delta_max | seed | power gain | learned / best static gain | Delta rainflow | Delta surrogate | within (rainflow / surrogate) | yaw travel, max turbine | reversals, max turbine | final lambda | evaluation |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let e = &r.result.eval;
        let max = e.yaw.agents_max();
        let flag = |v: Option<f64>, lim: f64, prec: usize, unit: &str| {
            let s = opt(v, prec, unit);
            if v.is_some_and(|x| x > lim) {
                format!("**{s}**")
            } else {
                s
            }
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:+.2} % | {} | {:+.1} pp | {:+.1} pp | {:.0} / {:.0} % | {} | {} | {} | {} |",
            r.result.spec.name,
            r.method.label(),
            delta_label(&r.method.delta_max),
            r.method.seed,
            100.0 * e.power_gain,
            opt(r.of_static.map(|x| 100.0 * x), 0, " %"),
            e.rainflow.delta_pct_mean,
            e.surrogate.delta_pct_mean,
            100.0 * e.rainflow.within_limit,
            100.0 * e.surrogate.within_limit,
            flag(max.map(|m| m.0), e.yaw.max_travel_deg_per_h, 1, " deg/h"),
            flag(max.map(|m| m.1), e.yaw.max_reversals_per_h, 1, " /h"),
            opt(r.result.lambda.as_ref().map(LambdaTrace::final_lambda), 4, ""),
            r.eval_dir.display()
        );
    }
    md
}

/// `ablation.csv`'s header.
pub const ABLATION_CSV_HEADER: &str = "run,dir,method,constraint,penalty_scale,yaw_travel_cost,delta_max,seed,power_gain,of_static,delta_rainflow_pct,delta_surrogate_pct,within_rainflow,within_surrogate,yaw_travel_max_deg_per_h,yaw_reversals_max_per_h,final_lambda";

/// Write `<out>/ablation.md` and `<out>/ablation.csv`; returns the Markdown's path.
pub fn write_ablation(dirs: &[PathBuf], out: &Path) -> Result<PathBuf> {
    let rows = ablation_rows(dirs, out)?;
    std::fs::create_dir_all(out).at(out)?;
    let f = |v: Option<f64>| {
        v.filter(|x| x.is_finite())
            .map_or(String::new(), |x| format!("{x}"))
    };
    let mut csv = format!("{ABLATION_CSV_HEADER}\n");
    for r in &rows {
        let e = &r.result.eval;
        let max = e.yaw.agents_max();
        let _ = writeln!(
            csv,
            "{},{},\"{}\",{},{},{},{},{},{:.6},{},{:.3},{:.3},{:.4},{:.4},{},{},{}",
            r.result.spec.name,
            r.dir.display(),
            r.method.label(),
            r.method.constraint.clone().unwrap_or_default(),
            f(r.method.penalty_scale),
            f(r.method.yaw_travel_cost),
            delta_label(&r.method.delta_max),
            r.method.seed,
            e.power_gain,
            f(r.of_static),
            e.rainflow.delta_pct_mean,
            e.surrogate.delta_pct_mean,
            e.rainflow.within_limit,
            e.surrogate.within_limit,
            f(max.map(|m| m.0)),
            f(max.map(|m| m.1)),
            f(r.result.lambda.as_ref().map(LambdaTrace::final_lambda)),
        );
    }
    std::fs::write(out.join("ablation.csv"), csv).at(&out.join("ablation.csv"))?;
    let p = out.join("ablation.md");
    std::fs::write(&p, ablation_markdown(&rows)).at(&p)?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_keys_are_optional_and_found_in_any_table() {
        let p = Path::new("config.toml");
        let k = MethodKeys::from_config_text(
            "# header comment\n[env]\ndelta_max = 20\n[train]\nseed = 3\nconstraint = \"lagrangian\"\n\
             [reward]\nyaw_travel_cost = 0.5\nunknown_key = 1\n",
            p,
        )
        .unwrap();
        assert_eq!(k.constraint.as_deref(), Some("lagrangian"));
        assert_eq!(k.yaw_travel_cost, Some(0.5));
        assert_eq!(k.penalty_scale, None);
        assert_eq!((k.delta_max, k.seed), (DeltaMax::Pct(20.0), 3));
        assert_eq!(k.label(), "lagrangian, yaw travel cost 0.5");
        let p2 = MethodKeys::from_config_text(
            "[env]\ndelta_max = \"none\"\n[train]\npenalty_scale = 0.01\n",
            p,
        )
        .unwrap();
        assert_eq!(p2.label(), "penalty (paper) x0.01");
        assert_eq!(p2.delta_max.pct(), None);
        let empty = MethodKeys::from_config_text("", p).unwrap();
        assert_eq!(empty.label(), "penalty (paper)");
        assert_eq!(empty.seed, Config::default().train.seed);
        assert!(MethodKeys::from_config_text("[env", p).is_err());
    }
}
