//! The commissioning dead band: each Delta_max's representative re-exported with wider yaw
//! dead bands (the blob header's `yaw_deadband_deg` only, the same actors: what `trainer
//! export --yaw-deadband-deg` writes) and evaluated with the study's protocol on the study's
//! box and the further boxes ([`super::other_boxes`]), so the report says which band keeps
//! every turbine within an owner's yaw caps (90 deg/h, 12 reversals/h) and what it costs.
//!
//! Why: a policy's small corrections around its target (the sliding means drifting by a
//! degree) each cost a rate step and a reversal; a band a little wider than that drift
//! removes them on the turbine without retraining (`reports/pilots/README.md`, "Actors blind
//! to their own yaw"). The trained band is the run's own row.
//!
//! Files: `<run>/band-<deg>/policy.bin` and `<run>/band-<deg>/eval-box<seed>/` of each
//! representative, computed once and then read.

use super::other_boxes::other_box_seeds;
use super::plan::read_toml;
use super::results::{Group, Report, RunResult};
use crate::config::Config;
use crate::error::{Error, IoAt, Result};
use crate::eval::activity::{MAX_REVERSALS_PER_H, MAX_TRAVEL_DEG_PER_H};
use crate::eval::{self, EvalSummary};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use wakesteer_export::runtime::Policy;
use wakesteer_export::AlignedBytes;

/// The bands `trainer reproduce` tries by default, deg.
pub const DEFAULT_BANDS_DEG: [f64; 3] = [2.0, 3.0, 4.0];

/// `<run>/band-<deg>` for a band.
pub fn band_dir(run: &Path, band_deg: f64) -> PathBuf {
    run.join(format!("band-{band_deg}"))
}

/// Parse a comma-separated list of bands (deg, each finite and > 0; empty: none).
pub fn parse_bands(list: &str) -> Result<Vec<f64>> {
    list.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| match s.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 && v <= 30.0 => Ok(v),
            _ => Err(Error::Config(format!(
                "--deployment-bands: {s:?} is not a dead band in deg (0 < band <= 30)"
            ))),
        })
        .collect()
}

/// Export and evaluate every representative with every band of `bands` where that is not in
/// its run folder yet (`compute` false: nothing). Returns the evaluations made.
pub fn evaluate_bands(out: &Path, bands: &[f64], compute: bool) -> Result<usize> {
    if !compute || bands.is_empty() {
        return Ok(0);
    }
    let rep = Report::load(out, &[])?;
    let mut seeds = vec![rep.study.eval_box_seed];
    seeds.extend(other_box_seeds(rep.study.eval_box_seed));
    let mut made = 0;
    for g in &rep.groups {
        let r = rep.rep(g);
        let run = rep.run_dir(r);
        let (cfg, _) = Config::load(&run.join("config.toml"))?;
        for &band in bands {
            let dir = band_dir(&run, band);
            let blob = dir.join("policy.bin");
            if !blob.exists() {
                std::fs::create_dir_all(&dir).at(&dir)?;
                let src = run.join("policy.bin");
                let bytes = AlignedBytes::read(&src).at(&src)?;
                let policy =
                    Policy::from_bytes(bytes.as_bytes()).map_err(|source| Error::Blob {
                        path: src.clone(),
                        source,
                    })?;
                let banded = wakesteer_export::with_yaw_deadband(&policy, band as f32)
                    .map_err(|e| Error::Config(format!("{}: {e}", src.display())))?;
                std::fs::write(&blob, banded).at(&blob)?;
            }
            for &seed in &seeds {
                let ed = dir.join(eval::eval_dir_name(None, seed));
                if ed.join("summary.toml").exists() {
                    continue;
                }
                super::other_boxes::evaluate_on(&rep, &cfg, &blob, &dir, seed, &ed)?;
                made += 1;
            }
        }
    }
    Ok(made)
}

/// The bands evaluated for a representative (its `band-*` folders), ascending.
fn bands_of(run: &Path) -> Vec<f64> {
    let mut v: Vec<f64> = std::fs::read_dir(run)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter_map(|e| {
                    e.file_name()
                        .to_str()?
                        .strip_prefix("band-")?
                        .parse::<f64>()
                        .ok()
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort_by(f64::total_cmp);
    v
}

/// One band's evaluations of one representative, the study's box first (None: missing).
fn evals(
    rep: &Report,
    run: &Path,
    band: Option<f64>,
    own: &EvalSummary,
) -> Vec<Option<EvalSummary>> {
    let mut out = Vec::new();
    let dir = band.map_or(run.to_path_buf(), |b| band_dir(run, b));
    let mut seeds = vec![rep.study.eval_box_seed];
    seeds.extend(other_box_seeds(rep.study.eval_box_seed));
    for (k, seed) in seeds.into_iter().enumerate() {
        if k == 0 && band.is_none() {
            out.push(Some(own.clone()));
            continue;
        }
        let p = dir
            .join(eval::eval_dir_name(None, seed))
            .join("summary.toml");
        out.push(read_toml::<EvalSummary>(&p).ok());
    }
    out
}

/// The busiest agent turbine's (travel deg/h, reversals /h) of one evaluation.
fn busiest(e: &EvalSummary) -> (f64, f64) {
    e.yaw.turbines.iter().fold((0.0, 0.0), |(t, r), x| {
        (
            t.max(x.agents.travel_deg_per_h),
            r.max(x.agents.reversals_per_h),
        )
    })
}

fn row(g: &Group, r: &RunResult, band: String, evals: &[Option<EvalSummary>]) -> (String, bool) {
    let cell = |f: &dyn Fn(&EvalSummary) -> String| {
        evals
            .iter()
            .map(|e| e.as_ref().map_or("-".into(), f))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let all = evals.iter().all(|e| e.is_some());
    let caps = all
        && evals.iter().flatten().all(|e| {
            let (t, n) = busiest(e);
            t <= MAX_TRAVEL_DEG_PER_H && n <= MAX_REVERSALS_PER_H
        });
    let within = match g.limit {
        Some(_) => cell(&|e| format!("{:.0} %", 100.0 * e.rainflow.within_limit)),
        None => "-".into(),
    };
    let text = format!(
        "| {} | {} | {band} | {} | {within} | {} | {} | {} |",
        g.label,
        r.spec.name,
        cell(&|e| format!("{:+.2} %", 100.0 * e.power_gain)),
        cell(&|e| format!("{:.0}", busiest(e).0)),
        cell(&|e| format!("{:.0}", busiest(e).1)),
        if !all {
            "not evaluated"
        } else if caps {
            "yes"
        } else {
            "no"
        },
    );
    (text, caps)
}

/// The report's section (nothing when no band was evaluated).
pub fn section(rep: &Report, md: &mut String) {
    let mut rows = String::new();
    let mut any = false;
    let mut first_ok = Vec::new();
    for g in &rep.groups {
        let r = rep.rep(g);
        let run = rep.run_dir(r);
        let bands = bands_of(&run);
        any |= !bands.is_empty();
        let trained = Config::load(&run.join("config.toml"))
            .map(|(c, _)| c.env.effective_yaw_deadband_deg())
            .unwrap_or(0.0);
        let (text, caps) = row(
            g,
            r,
            format!("{trained} deg (trained)"),
            &evals(rep, &run, None, &r.eval),
        );
        let _ = writeln!(rows, "{text}");
        let mut ok = caps.then_some(trained);
        for b in bands {
            let (text, caps) = row(
                g,
                r,
                format!("{b} deg"),
                &evals(rep, &run, Some(b), &r.eval),
            );
            let _ = writeln!(rows, "{text}");
            if caps && ok.is_none() {
                ok = Some(b);
            }
        }
        first_ok.push((g.label.clone(), ok));
    }
    if !any {
        return;
    }
    let seeds = {
        let mut s = vec![rep.study.eval_box_seed];
        s.extend(other_box_seeds(rep.study.eval_box_seed));
        s.iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let summary = first_ok
        .iter()
        .map(|(l, b)| match b {
            Some(b) => format!("Delta_max {l}: {b} deg"),
            None => format!("Delta_max {l}: none of the bands tried"),
        })
        .collect::<Vec<_>>()
        .join("; ");
    let _ = writeln!(
        md,
        "## The commissioning dead band\n\n\
         Each representative re-exported with a wider yaw dead band (the blob header only, \
         the same actors: `trainer export --run runs/<run> --yaw-deadband-deg <band>`) and \
         evaluated on the boxes {seeds} (the study's first). Yaw: the busiest turbine's travel \
         (deg/h) and direction reversals (/h); within the caps: every turbine at most {:.0} \
         deg/h and {:.0} reversals/h on every box. The narrowest band within the caps: \
         {summary}.\n\n\
         | Delta_max | representative | dead band | power gain | within Delta_max | yaw travel, deg/h | reversals /h | within the caps |\n\
         |---|---|---|---|---|---|---|---|\n{rows}",
        MAX_TRAVEL_DEG_PER_H, MAX_REVERSALS_PER_H
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_parse_and_bad_ones_are_named() {
        assert_eq!(parse_bands("2, 3,4").unwrap(), vec![2.0, 3.0, 4.0]);
        assert!(parse_bands("").unwrap().is_empty());
        for bad in ["0", "-1", "x", "nan", "31"] {
            let e = parse_bands(bad).unwrap_err().to_string();
            assert!(e.contains("--deployment-bands"), "{bad}: {e}");
        }
        assert_eq!(
            band_dir(Path::new("runs/a"), 2.5),
            Path::new("runs/a/band-2.5")
        );
    }
}
