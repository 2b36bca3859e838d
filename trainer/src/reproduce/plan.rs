//! The plan of a study (`<out>/study.toml`): its runs, each run's config (Delta_max, seed
//! and the lengths scaled), and the small TOML helpers the study's markers share.

use crate::config::{Config, DeltaMax};
use crate::error::{toml_at, Error, IoAt, Result};
use crate::eval;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The plan of a study, stored as `<out>/study.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Where the base config came from (for the report).
    pub config_path: String,
    /// The base config's text (the runs override Delta_max, seed and the scaled lengths).
    pub base_config: String,
    /// Delta_max values, pp or "none".
    pub delta_max: Vec<DeltaMax>,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// Length scale: total steps, reset interval, learning start and box pool are
    /// multiplied by it (1 = the paper's study).
    pub scale: f64,
    /// Seed of the evaluation box (outside every training pool).
    pub eval_box_seed: u64,
    /// Evaluation: simulated time after the developed-flow spin-up, s.
    pub duration_s: f64,
    /// Evaluation: start of the analysis region, s.
    pub analysis_from_s: f64,
    /// Static-yaw search: coarse grid step, deg (0 skips the reference).
    pub static_coarse_deg: f64,
    /// Static-yaw search: refinement step, deg.
    pub static_fine_deg: f64,
}

/// One run of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Folder name under `runs/`, e.g. `dmax-20_seed-1`.
    pub name: String,
    /// Its Delta_max.
    pub delta_max: DeltaMax,
    /// Its seed.
    pub seed: u64,
}

/// A Delta_max as a short label: "20" or "none".
pub fn delta_label(d: &DeltaMax) -> String {
    d.pct().map_or("none".into(), |p| format!("{p}"))
}

/// Parse "1-6", "1,3,5" or "1-3,7" into seeds.
pub fn parse_seeds(s: &str) -> Result<Vec<u64>> {
    parse_seed_list("--seeds", s)
}

/// [`parse_seeds`] for the command-line flag `flag` (named in the error).
pub fn parse_seed_list(flag: &str, s: &str) -> Result<Vec<u64>> {
    Ok(wakesteer_env::eval::many_boxes::parse_seed_list(flag, s)?)
}

/// Parse "10,20,30,none".
pub fn parse_delta_max_list(s: &str) -> Result<Vec<DeltaMax>> {
    let v: Vec<DeltaMax> = s
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .map(DeltaMax::parse)
        .collect::<Result<_, _>>()?;
    if v.is_empty() {
        return Err(Error::Usage("--delta-max: no value given".into()));
    }
    Ok(v)
}

impl Study {
    /// The static-yaw search settings of this study's protocol, on `threads` threads.
    pub fn static_search(&self, threads: usize) -> crate::static_yaw::StaticSearch {
        crate::static_yaw::StaticSearch {
            coarse_deg: self.static_coarse_deg,
            fine_deg: self.static_fine_deg,
            duration_s: self.duration_s,
            analysis_from_s: self.analysis_from_s,
            threads,
        }
    }

    /// A study of the config at `config_path` (read now; the plan keeps its text).
    pub fn new(
        config_path: &Path,
        delta_max: Vec<DeltaMax>,
        seeds: Vec<u64>,
        scale: f64,
    ) -> Result<Self> {
        let (cfg, text) = Config::load(config_path)?;
        if !(scale > 0.0 && scale <= 1.0) {
            return Err(Error::Usage(format!("--scale {scale}: must be in (0, 1]")));
        }
        let s = Study {
            config_path: config_path.display().to_string(),
            base_config: text,
            delta_max,
            seeds,
            scale,
            eval_box_seed: 1000,
            duration_s: 3000.0,
            analysis_from_s: 1000.0,
            static_coarse_deg: if scale < 0.5 { 10.0 } else { 5.0 },
            static_fine_deg: if scale < 0.5 { 5.0 } else { 1.0 },
        };
        eval::check_unseen_box(&cfg, s.eval_box_seed)?;
        Ok(s)
    }

    /// The base config.
    pub fn base(&self) -> Result<Config> {
        Config::from_toml(&self.base_config).map_err(|e| {
            e.in_config_source(Path::new("study.toml base_config"))
                .into()
        })
    }

    /// Every run, seed-major (a study stopped part-way has every Delta_max for its first
    /// seeds).
    pub fn runs(&self) -> Vec<RunSpec> {
        self.seeds
            .iter()
            .flat_map(|&seed| {
                self.delta_max.iter().map(move |d| RunSpec {
                    name: format!("dmax-{}_seed-{seed}", delta_label(d)),
                    delta_max: *d,
                    seed,
                })
            })
            .collect()
    }

    /// The run's config: the base with its Delta_max and seed, lengths scaled, and `threads`
    /// worker threads (a speed setting only).
    pub fn run_config(&self, run: &RunSpec, threads: usize) -> Result<Config> {
        let mut c = self.base()?;
        c.env.delta_max = run.delta_max;
        c.train.seed = run.seed;
        c.train.threads = threads.max(1);
        // libtorch's threads follow the task's share of the cores: two runs side by side
        // with two OpenMP threads each spin against each other (speed only: same bits).
        c.train.torch_threads = c.train.torch_threads.min(threads.max(1) as i32);
        if self.scale < 1.0 {
            let f = self.scale;
            let sc = |x: usize| ((x as f64 * f).round() as usize).max(1);
            c.train.total_steps = sc(c.train.total_steps).max(c.env.n_env);
            c.env.reset_interval = sc(c.env.reset_interval);
            c.sac.learning_starts = sc(c.sac.learning_starts).max(c.sac.batch_size);
            c.env.box_pool = sc(c.env.box_pool).max(2);
        }
        c.validate()?;
        Ok(c)
    }

    /// Read `<out>/study.toml`.
    pub fn load(out: &Path) -> Result<Self> {
        let p = out.join("study.toml");
        let text = std::fs::read_to_string(&p).at(&p)?;
        toml::from_str(&text).map_err(toml_at(&p))
    }

    /// Write `<out>/study.toml`, or check that an existing plan there is this one (a study
    /// folder holds one study: resuming with other settings would mix two).
    pub fn save_or_check(&self, out: &Path) -> Result<()> {
        std::fs::create_dir_all(out).at(out)?;
        let p = out.join("study.toml");
        if p.exists() {
            let old = Self::load(out)?;
            if !old.same_plan(self)? {
                return Err(Error::Study(format!(
                    "{} holds a different study (config, Delta_max, seeds or scale differ); \
                     use another --out or delete it",
                    p.display()
                )));
            }
            return Ok(());
        }
        let text = toml::to_string(self)?;
        std::fs::write(&p, text).at(&p)
    }

    /// The same study: the same parsed base config (comments, key order and keys spelled
    /// at their defaults do not matter) and the same runs, scale and protocol.
    pub fn same_plan(&self, other: &Study) -> Result<bool> {
        let strip = |s: &Study| Study {
            config_path: String::new(),
            base_config: String::new(),
            ..s.clone()
        };
        Ok(self.base()? == other.base()? && strip(self) == strip(other))
    }

    /// The run with this folder name.
    pub fn run_named(&self, name: &str) -> Result<RunSpec> {
        self.runs()
            .into_iter()
            .find(|r| r.name == name)
            .ok_or_else(|| Error::Study(format!("no run named {name} in this study")))
    }

    /// The run's evaluation folder, `<run>/eval-box<seed>`.
    pub fn eval_dir(&self, run_dir: &Path) -> PathBuf {
        run_dir.join(eval::eval_dir_name(None, self.eval_box_seed))
    }
}

pub(crate) fn read_toml<T: for<'de> Deserialize<'de>>(p: &Path) -> Result<T> {
    let text = std::fs::read_to_string(p).at(p)?;
    toml::from_str(&text).map_err(toml_at(p))
}

pub(crate) fn write_toml<T: Serialize>(p: &Path, v: &T) -> Result<()> {
    let text = toml::to_string(v)?;
    // Write then rename, so a kill never leaves a half-written marker.
    let tmp = p.with_extension("toml.tmp");
    std::fs::write(&tmp, text).at(&tmp)?;
    std::fs::rename(&tmp, p).at(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_as_lists_and_ranges() {
        assert_eq!(parse_seeds("1-3,7").unwrap(), vec![1, 2, 3, 7]);
        assert_eq!(parse_seeds("5").unwrap(), vec![5]);
        assert!(parse_seeds("3-1").is_err());
        assert!(parse_seeds("a").is_err());
        assert!(parse_seeds("").is_err());
        let d = parse_delta_max_list("10, none").unwrap();
        assert_eq!(d[0], DeltaMax::Pct(10.0));
        assert_eq!(delta_label(&d[1]), "none");
    }
}
