//! `trainer reproduce` end to end on a tiny config: every run trained in child processes and
//! evaluated, a second invocation skips them all, a study interrupted mid-run and restarted
//! ends with the same results as an uninterrupted one, the report regenerates from run
//! folders copied elsewhere, the report's yaw activity per turbine comes from the
//! evaluations' summaries, the Lagrange section plots a multiplier when `metrics.csv` has
//! one, the commissioning dead band re-exports and evaluates each representative,
//! `--ablation` tabulates run folders with their method labels, and the Slurm script names
//! every run.

mod common;

use common::tiny;
use std::path::{Path, PathBuf};
use wakesteer_export::runtime::Policy;
use wakesteer_export::AlignedBytes;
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

/// The column of `name` in runs.csv.
fn runs_csv_column(name: &str) -> usize {
    reproduce::render::RUNS_CSV_HEADER
        .split(',')
        .position(|c| c == name)
        .unwrap()
}

/// runs.csv without the wall-time column.
fn results(out: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let wall = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "train_wall_s")
        .unwrap();
    text.lines()
        .map(|l| {
            let mut v: Vec<&str> = l.split(',').collect();
            v.remove(wall);
            v.join(",")
        })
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
    // Every run exports the snapshot chosen on one validation box (the report's section).
    cfg.validation.boxes = 1;
    cfg.validation.box_seed = 50;
    cfg.validation.snapshot_every = 10;
    cfg.validation.duration_s = 200.0;
    cfg.validation.analysis_from_s = 100.0;
    let cfg_path = root.join("tiny.toml");
    std::fs::write(&cfg_path, toml::to_string(&cfg).unwrap()).unwrap();
    let exe = Path::new(env!("CARGO_BIN_EXE_trainer"));

    // Uninterrupted study, two runs at a time.
    let a = root.join("a");
    study(&cfg_path).save_or_check(&a).unwrap();
    assert_eq!(run_all(&a, exe, 2, 2).unwrap(), (4, 0));
    let pts = static_reference(&a, 2, true).unwrap();
    assert!(pts.len() >= 25, "coarse grid of 5 x 5 plus refinements");
    // The deployable reference: chosen on the (two) training boxes, run on the evaluation
    // box with the same protocol, so a setting both searches simulated reads the same there.
    let deployed = reproduce::deployable_static(&a, 2, true).unwrap();
    assert_eq!(deployed.len(), 2, "none and 20 pp");
    let train_pts = reproduce::orchestrate::read_static_csv(&a.join("static_training_boxes.csv"));
    assert!(train_pts.len() >= 25);
    for d in &deployed {
        let best = wakesteer_trainer::static_yaw::best_under(&train_pts, d.limit).unwrap();
        assert_eq!(
            (best.yaw0_deg, best.yaw1_deg),
            (d.on_training.yaw0_deg, d.on_training.yaw1_deg)
        );
        if let Some(p) = pts
            .iter()
            .find(|p| (p.yaw0_deg, p.yaw1_deg) == (d.on_eval.yaw0_deg, d.on_eval.yaw1_deg))
        {
            assert!(
                (p.power_gain - d.on_eval.power_gain).abs() < 1e-5,
                "{p:?} {d:?}"
            );
        }
    }
    // Read back from static_deployed.csv (no search without `compute`).
    let back = reproduce::deployable_static(&a, 2, false).unwrap();
    assert_eq!(back.len(), deployed.len());
    for (x, y) in back.iter().zip(&deployed) {
        assert_eq!(
            (x.limit, x.on_eval.yaw0_deg, x.on_eval.yaw1_deg),
            (y.limit, y.on_eval.yaw0_deg, y.on_eval.yaw1_deg)
        );
        assert!((x.on_eval.power_gain - y.on_eval.power_gain).abs() < 1e-6);
        assert!((x.on_training.delta_rainflow_pct - y.on_training.delta_rainflow_pct).abs() < 1e-4);
    }
    // The grid under the within-95 % criterion: the best candidate that meets it, every
    // better one (higher gain, mean Delta within) simulated again here misses it.
    let found = reproduce::attainable_static(&a, &pts, 2, true).unwrap();
    assert_eq!(found.len(), 1, "20 pp only");
    let hit = found[0];
    assert!(hit.within >= reproduce::attainable::WITHIN_MIN);
    assert!(hit.point.delta_rainflow_pct <= 20.0);
    let candidates = reproduce::attainable::candidates(&pts, 20.0);
    assert_eq!(candidates[hit.tried - 1], hit.point);
    {
        let s = Study::load(&a).unwrap();
        let cfg = s.base().unwrap();
        let env = wakesteer_trainer::eval::evaluation_env(
            &cfg,
            wakesteer_trainer::train::pool_box(&cfg, s.eval_box_seed).unwrap(),
        )
        .unwrap();
        for c in &candidates[..hit.tried - 1] {
            let (_, series) = wakesteer_trainer::static_yaw::evaluate_point_series(
                &env,
                [c.yaw0_deg, c.yaw1_deg],
                cfg.env.control_interval_s,
                &s.static_search(1),
            )
            .unwrap();
            let w = wakesteer_trainer::eval::within_fraction(&series, Some(20.0));
            assert!(
                w < reproduce::attainable::WITHIN_MIN,
                "{c:?} is within over {w}"
            );
        }
    }
    // Read back from static_attainable.csv (six decimals), no search.
    let back = reproduce::attainable_static(&a, &pts, 2, false).unwrap();
    assert_eq!(back.len(), 1);
    assert_eq!(
        (
            back[0].point.yaw0_deg,
            back[0].point.yaw1_deg,
            back[0].tried
        ),
        (hit.point.yaw0_deg, hit.point.yaw1_deg, hit.tried)
    );
    assert!((back[0].point.power_gain - hit.point.power_gain).abs() < 1e-6);
    // The representatives on the further unseen boxes: none before they are evaluated, then
    // two per Delta_max, into the representatives' run folders; once only.
    let before = write_report(&a, &pts).unwrap();
    let before = std::fs::read_to_string(&before).unwrap();
    assert!(before.contains("Not evaluated yet"), "{before}");
    assert_eq!(reproduce::evaluate_representatives(&a, false).unwrap(), 0);
    assert_eq!(reproduce::evaluate_representatives(&a, true).unwrap(), 4);
    assert_eq!(
        reproduce::evaluate_representatives(&a, true).unwrap(),
        0,
        "cached"
    );
    let report = write_report(&a, &pts).unwrap();
    let text = std::fs::read_to_string(&report).unwrap();
    assert!(
        text.contains("## The representatives on other unseen boxes"),
        "{text}"
    );
    let evaluated: Vec<_> = std::fs::read_dir(a.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|r| r.join("eval-box1001/summary.toml").exists())
        .collect();
    assert_eq!(evaluated.len(), 2, "one representative per Delta_max");
    for r in &evaluated {
        assert!(r.join("eval-box1002/summary.toml").exists());
        let name = r.file_name().unwrap().to_string_lossy().to_string();
        assert!(text.contains(&format!("| {name} | 1001 |")), "{text}");
        assert!(
            text.contains(&format!("| {name} | 1000 (the study's) |")),
            "{text}"
        );
    }
    // `trainer eval --box-seeds` evaluates each box as the study did (same summary), and
    // tabulates them.
    {
        let r = &evaluated[0];
        let before = std::fs::read_to_string(r.join("eval-box1001/summary.toml")).unwrap();
        let out = std::process::Command::new(exe)
            .args(["eval", "--run"])
            .arg(r)
            .args([
                "--box-seeds",
                "1001-1002",
                "--duration",
                "300",
                "--analysis-from",
                "100",
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let after = std::fs::read_to_string(r.join("eval-box1001/summary.toml")).unwrap();
        assert_eq!(before, after, "the same evaluation as the study's");
        let table = std::fs::read_to_string(r.join("eval-boxes.md")).unwrap();
        assert!(
            table.contains("| 1001 |") && table.contains("| 1002 |"),
            "{table}"
        );
        assert!(table.contains("over the 2 boxes"), "{table}");
        let bad = std::process::Command::new(exe)
            .args(["eval", "--run"])
            .arg(r)
            .args(["--box-seeds", &format!("1001,{}", cfg.env.box_seed)])
            .output()
            .unwrap();
        assert!(!bad.status.success(), "a training box is refused");
    }
    assert!(!text.contains("Not evaluated yet"), "{text}");
    // The commissioning dead band: no section before a band is evaluated; then each
    // representative re-exported with the band (the same actors, the header's band) and
    // evaluated on the three boxes, once only.
    assert!(!text.contains("## The commissioning dead band"), "{text}");
    let bands = reproduce::parse_bands("2").unwrap();
    assert_eq!(reproduce::evaluate_bands(&a, &bands, false).unwrap(), 0);
    assert_eq!(reproduce::evaluate_bands(&a, &bands, true).unwrap(), 6);
    assert_eq!(
        reproduce::evaluate_bands(&a, &bands, true).unwrap(),
        0,
        "cached"
    );
    for r in &evaluated {
        let banded = std::fs::read(r.join("band-2/policy.bin")).unwrap();
        let own = std::fs::read(r.join("policy.bin")).unwrap();
        let (b, o) = (AlignedBytes::new(&banded), AlignedBytes::new(&own));
        let (pb, po) = (
            Policy::from_bytes(b.as_bytes()).unwrap(),
            Policy::from_bytes(o.as_bytes()).unwrap(),
        );
        assert_eq!(pb.header().yaw_deadband_deg, 2.0);
        assert_eq!(pb.actors().len(), po.actors().len());
        for s in [1000, 1001, 1002] {
            assert!(r.join(format!("band-2/eval-box{s}/summary.toml")).exists());
        }
    }
    let text = std::fs::read_to_string(write_report(&a, &pts).unwrap()).unwrap();
    assert!(text.contains("## The commissioning dead band"), "{text}");
    for r in &evaluated {
        let name = r.file_name().unwrap().to_string_lossy().to_string();
        assert!(text.contains(&format!("| {name} | 2 deg |")), "{text}");
        assert!(
            text.contains(&format!("| {name} | 0 deg (trained) |")),
            "{text}"
        );
    }
    assert!(text.contains("Deployable reference"), "{text}");
    assert!(
        text.contains("under the learned policies' criterion"),
        "{text}"
    );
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

    // Yaw activity per turbine, from the evaluations' own summaries.
    assert!(text.contains("## Yaw activity per turbine"), "{text}");
    let s11: wakesteer_trainer::eval::EvalSummary = toml::from_str(
        &std::fs::read_to_string(a.join("runs/dmax-20_seed-1/eval-box1000/summary.toml")).unwrap(),
    )
    .unwrap();
    assert_eq!(s11.yaw.turbines.len(), 3);
    let t0 = &s11.yaw.turbines[0];
    let row = format!(
        "| dmax-20_seed-1{} | 0 | ",
        if text.contains("| dmax-20_seed-1 (R) |") {
            " (R)"
        } else {
            ""
        }
    );
    let line = text
        .lines()
        .find(|l| l.starts_with(&row))
        .unwrap_or_else(|| panic!("no {row} in {text}"));
    // Agents / baseline (the baseline holds zero offset); a value over its limit is bold.
    let cell = |v: f64, lim: f64| {
        if v > lim {
            format!("**{v:.1}**")
        } else {
            format!("{v:.1}")
        }
    };
    let a0 = &t0.agents;
    assert!(
        line.contains(&format!("{} / 0.0 deg/h", cell(a0.travel_deg_per_h, 90.0)))
            && line.contains(&format!("{} / 0.0 /h", cell(a0.reversals_per_h, 12.0)))
            && line.contains(&format!("{:.1} / 0.0 %", 100.0 * a0.duty))
            && line.ends_with(if t0.agents_within_limits {
                "| yes |"
            } else {
                "| **no** |"
            }),
        "{line} against {t0:?}"
    );
    assert!(text.contains("evaluated runs keep every turbine within both limits"));
    let runs_csv = std::fs::read_to_string(a.join("runs.csv")).unwrap();
    assert!(runs_csv.starts_with(reproduce::render::RUNS_CSV_HEADER));
    // The validated choice: named in runs.csv and in the report, one row per run.
    let exported = runs_csv_column("exported");
    assert!(text.contains("## The exported snapshot, chosen on validation boxes"));
    for line in runs_csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (run, name) = (f[0], f[exported]);
        assert!(
            name == "last" || name.starts_with("step-"),
            "{line}: exported {name:?}"
        );
        assert!(text.contains(&format!("| {run} | {name} | ")), "{text}");
    }
    // Penalty runs: no multiplier.
    assert!(text.contains("## Lagrange multiplier") && text.contains("used the paper's penalty"));
    assert!(!a.join("figures/lambda_dmax-20.png").exists());

    // A copy whose Delta_max 20 runs logged a multiplier (the columns a Lagrangian run adds).
    let d = root.join("lagrange");
    copy_dir(&a, &d);
    for seed in [1, 2] {
        let m = d.join(format!("runs/dmax-20_seed-{seed}/metrics.csv"));
        let old = std::fs::read_to_string(&m).unwrap();
        let mut lines = old.lines();
        let mut new = format!("{},lambda,cost,cost_q\n", lines.next().unwrap());
        for (k, l) in lines.enumerate() {
            new.push_str(&format!(
                "{l},{},{},{}\n",
                0.1 * (k + 1) as f64 * seed as f64,
                2.0,
                1.5
            ));
        }
        std::fs::write(&m, new).unwrap();
    }
    let rd = std::fs::read_to_string(
        write_report(&d, &static_reference(&d, 1, false).unwrap()).unwrap(),
    )
    .unwrap();
    assert!(
        d.join("figures/lambda_dmax-20.png")
            .metadata()
            .unwrap()
            .len()
            > 1000
    );
    assert!(!d.join("figures/lambda_dmax-none.png").exists());
    let n_rows = std::fs::read_to_string(d.join("runs/dmax-20_seed-2/metrics.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(
        rd.contains(&format!(
            "| dmax-20_seed-2 | {:.4} | 2.0000 | 1.5000 |",
            0.2 * n_rows as f64
        )),
        "{rd}"
    );
    assert!(
        rd.contains("| dmax-none_seed-1 | - (unconstrained) |"),
        "{rd}"
    );
    assert!(rd.contains("![lambda Delta_max 20](figures/lambda_dmax-20.png)"));

    // The ablation table: a run folder (its config marked Lagrangian with a yaw cost, keys
    // this build's config parser does not know) and a whole study folder.
    let cfg_p = d.join("runs/dmax-20_seed-1/config.toml");
    let ctext = std::fs::read_to_string(&cfg_p).unwrap();
    let ctext = ctext.replacen(
        "[train]\n",
        "[train]\nconstraint = \"lagrangian\"\nyaw_travel_cost = 0.05\n",
        1,
    );
    std::fs::write(&cfg_p, ctext).unwrap();
    let ab = root.join("ablation");
    let p = reproduce::write_ablation(&[d.join("runs/dmax-20_seed-1"), a.clone()], &ab).unwrap();
    let md = std::fs::read_to_string(p).unwrap();
    let table: Vec<&str> = md.lines().filter(|l| l.starts_with("| dmax-")).collect();
    assert_eq!(table.len(), 5, "one run plus the study's four: {md}");
    assert!(
        table[0].starts_with("| dmax-20_seed-1 | lagrangian, yaw travel cost 0.05 | 20 | 1 |"),
        "{md}"
    );
    assert!(
        table[1].starts_with("| dmax-20_seed-1 | penalty (paper) | 20 | 1 |"),
        "{md}"
    );
    assert!(
        table[0].contains(&format!("{:.4} |", 0.1 * n_rows as f64)),
        "final lambda: {md}"
    );
    assert!(table[0].contains(&format!("{:+.2} %", 100.0 * s11.power_gain)));
    let (tmax, rmax) = s11.yaw.agents_max().unwrap();
    assert!(
        table[1].contains(&format!("{tmax:.1} deg/h"))
            && table[1].contains(&format!("{rmax:.1} /h")),
        "{md}"
    );
    // learned / best static from the study's static_yaw.csv.
    let ratio = reproduce::render::of_static(s11.power_gain, &pts, Some(20.0));
    assert!(
        ratio != "-" && table[1].contains(&format!("| {ratio} |")),
        "{ratio}: {md}"
    );
    let csv = std::fs::read_to_string(ab.join("ablation.csv")).unwrap();
    assert_eq!(csv.lines().count(), 6);
    assert!(reproduce::write_ablation(&[root.join("boxes")], &ab).is_err());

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
