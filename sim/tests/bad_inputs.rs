//! Bad inputs to `sim run`: each gives a non-zero exit and a message naming the flag and the
//! value, and none panics (and none generates a box before it is refused).

use std::process::Command;

#[test]
fn sim_run_refuses_meaningless_inputs_by_name() {
    let dir = std::env::temp_dir().join(format!("wakesteer-bad-sim-{}", std::process::id()));
    let cache = dir.join("boxes");
    let cases: [(&[&str], &str); 8] = [
        (&["--grid", "0,0,0"], "--grid"),
        (&["--grid", "16,4,4"], "--grid"),
        (&["--spacing", "3,0,4"], "--spacing"),
        (&["--spacing-d", "0"], "--spacing-d"),
        (&["--ti", "5"], "--ti"),
        (&["--yaw", "95,0,0"], "--yaw"),
        (&["--ws=-3"], "--ws"),
        (&["--duration", "0"], "--duration"),
    ];
    for (args, name) in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_sim"))
            .arg("run")
            .args(args)
            .args(["--out", dir.join("run.csv").to_str().unwrap()])
            .arg("--cache")
            .arg(&cache)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} was accepted");
        assert!(
            err.contains(name),
            "{args:?}: message does not name {name}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
    assert!(
        std::fs::read_dir(&cache).map_or(true, |d| d.count() == 0),
        "a refused run generated a box"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A layout without `--yaw` runs with every turbine at zero yaw (the acceptance command of
/// issue 11, on a small box): one `power_kw_<i>` column per turbine, a plot and a flow figure.
#[test]
fn sim_run_takes_a_layout_without_yaw_offsets() {
    let dir = std::env::temp_dir().join(format!("wakesteer-layout-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sim"))
        .args([
            "run",
            "--layout",
            "lillgrund",
            "--wd",
            "222",
            "--duration",
            "30",
        ])
        .args(["--grid", "256,32,32", "--spacing", "8,8,8"])
        .arg("--out")
        .arg(dir.join("run.csv"))
        .arg("--plot")
        .arg(dir.join("run.png"))
        .arg("--flow")
        .arg(dir.join("flow.png"))
        .arg("--cache")
        .arg(dir.join("boxes"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(header.matches("power_kw_").count(), 48);
    assert!(dir.join("run.png").exists() && dir.join("flow.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
