//! `trainer reproduce` end to end on a tiny config: every run trained in child processes and
//! evaluated, a second invocation skips them all, a study interrupted mid-run and restarted
//! ends with the same results as an uninterrupted one, the report regenerates from run
//! folders copied elsewhere, and the Slurm script names every run.

mod common;

use common::tiny;
use std::path::{Path, PathBuf};
use wakesteer_trainer::config::DeltaMax;
use wakesteer_trainer::reproduce::{
    self, run_all, run_task, static_reference, write_report, Study, TaskOutcome,
};

fn study(cfg_path: &Path) -> Study {
    let mut s = Study::new(
        cfg_path,
        vec![DeltaMax::Pct(20.0), DeltaMax::parse("none").unwrap()],
        vec![1, 2],
        1.0,
    )
    .unwrap();
    s.duration_s = 300.0;
    s.analysis_from_s = 100.0;
    s.static_coarse_deg = 15.0;
    s.static_fine_deg = 7.5;
    s
}

/// runs.csv without the wall-time column.
fn results(out: &Path) -> Vec<String> {
    std::fs::read_to_string(out.join("runs.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_string())
        .collect()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dst = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dst);
        } else {
            std::fs::copy(e.path(), dst).unwrap();
        }
    }
}

#[test]
fn study_runs_skips_resumes_and_reports() {
    // The child processes (the trainer binary) use the portable kernels; so must the part of
    // the study this process trains itself.
    wakesteer_trainer::portable_kernels();
    let root: PathBuf =
        std::env::temp_dir().join(format!("wakesteer-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let mut cfg = tiny(&root.join("boxes"));
    cfg.train.total_steps = 30;
    let cfg_path = root.join("tiny.toml");
    std::fs::write(&cfg_path, toml::to_string(&cfg).unwrap()).unwrap();
    let exe = Path::new(env!("CARGO_BIN_EXE_trainer"));

    // Uninterrupted study, two runs at a time.
    let a = root.join("a");
    study(&cfg_path).save_or_check(&a).unwrap();
    assert_eq!(run_all(&a, exe, 2, 2).unwrap(), (4, 0));
    let pts = static_reference(&a, 2, true).unwrap();
    assert!(pts.len() >= 25, "coarse grid of 5 x 5 plus refinements");
    let report = write_report(&a, &pts).unwrap();
    let text = std::fs::read_to_string(&report).unwrap();
    assert!(
        text.contains("| 20 | 2 |") && text.contains("| none | 2 |"),
        "{text}"
    );
    assert!(text.contains("best static yaw"), "{text}");
    for f in [
        "training.png",
        "power.png",
        "yaw.png",
        "static_vs_learned.png",
        "del_timeseries_dmax-20.png",
    ] {
        assert!(a.join("figures").join(f).exists(), "missing figure {f}");
    }
    assert!(a.join("policies/dmax-none.bin").exists());

    // A second invocation trains nothing.
    let policy = a.join("runs/dmax-20_seed-1/policy.bin");
    let before = std::fs::metadata(&policy).unwrap().modified().unwrap();
    assert_eq!(run_all(&a, exe, 2, 2).unwrap(), (0, 4));
    assert_eq!(
        std::fs::metadata(&policy).unwrap().modified().unwrap(),
        before
    );

    // Interrupted after the step-12 checkpoint (what a kill leaves), then restarted.
    let b = root.join("b");
    study(&cfg_path).save_or_check(&b).unwrap();
    assert_eq!(
        run_task(&b, "dmax-20_seed-1", 1, Some(16)).unwrap(),
        TaskOutcome::Interrupted
    );
    assert!(b.join("runs/dmax-20_seed-1/checkpoint/state.toml").exists());
    assert!(!b.join("runs/dmax-20_seed-1/trained.toml").exists());
    assert_eq!(run_all(&b, exe, 1, 2).unwrap(), (4, 0));
    write_report(&b, &static_reference(&b, 2, true).unwrap()).unwrap();
    assert_eq!(results(&a), results(&b), "interrupted study differs");
    for r in study(&cfg_path).runs() {
        let p = |o: &Path| std::fs::read(o.join("runs").join(&r.name).join("policy.bin")).unwrap();
        assert_eq!(p(&a), p(&b), "policy of {} differs", r.name);
    }
    let attempts = std::fs::read_to_string(b.join("runs/dmax-20_seed-1/trained.toml")).unwrap();
    assert!(attempts.contains("attempts = 2"), "{attempts}");

    // A second orchestrator on the same folder is refused while the first one lives (pid 1
    // stands for a live process on this host), and a stale lock is taken over.
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    std::fs::write(a.join("study.lock"), format!("{} 1\n", host.trim())).unwrap();
    let err = run_all(&a, exe, 1, 1).unwrap_err();
    assert!(
        matches!(&err, wakesteer_trainer::Error::Study(m) if m.contains("process 1")),
        "{err}"
    );
    std::fs::write(a.join("study.lock"), format!("{} 999999999\n", host.trim())).unwrap();
    assert_eq!(run_all(&a, exe, 1, 1).unwrap(), (0, 4));
    assert!(!a.join("study.lock").exists(), "the lock is released");

    // A different plan in the same folder is refused; the same config written differently
    // (a comment, a key spelled at its default) is the same plan.
    let mut other = study(&cfg_path);
    other.seeds = vec![3];
    assert!(other.save_or_check(&a).is_err());
    let mut respelled = study(&cfg_path);
    respelled.base_config = format!("# a comment\n{}", respelled.base_config);
    assert!(respelled.save_or_check(&a).is_ok());
    let mut changed = study(&cfg_path);
    changed.base_config = changed.base_config.replace("ti = 0.05", "ti = 0.06");
    assert!(changed.base_config != study(&cfg_path).base_config);
    assert!(changed.save_or_check(&a).is_err());

    // --report-only on runs produced elsewhere (copied): same results, same report tables.
    let c = root.join("copied");
    copy_dir(&a, &c);
    std::fs::remove_file(c.join("report.md")).unwrap();
    std::fs::remove_file(c.join("runs.csv")).unwrap();
    let rc = write_report(&c, &static_reference(&c, 1, false).unwrap()).unwrap();
    assert_eq!(results(&a), results(&c));
    let tc = std::fs::read_to_string(rc).unwrap();
    let body = |t: &str| t.lines().skip(3).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&text), body(&tc));

    // The Slurm script: one array task per run, the same task command.
    let script = reproduce::slurm_script(&a, "/opt/wakesteer/trainer", 2).unwrap();
    assert!(script.starts_with("#!/bin/bash\n"));
    assert!(script.contains("#SBATCH --array=0-3%2"), "{script}");
    assert!(
        script.contains("RUNS=(dmax-20_seed-1 dmax-none_seed-1 dmax-20_seed-2 dmax-none_seed-2)")
    );
    assert!(script.contains(&format!(
        "srun /opt/wakesteer/trainer reproduce --out {} --task \"${{RUNS[$SLURM_ARRAY_TASK_ID]}}\"",
        a.display()
    )));
    assert!(script.contains("--report-only"));
    let _ = std::fs::remove_dir_all(&root);
}
