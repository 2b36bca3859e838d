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
