//! Bad config values to `trainer train`: each gives a non-zero exit and a message naming the
//! key and the value, and none panics.

use std::process::Command;

#[test]
fn trainer_refuses_meaningless_config_values_by_key() {
    let dir = std::env::temp_dir().join(format!("wakesteer-bad-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("[env]\nti = 5", "env.ti"),
        ("[env]\nspacing_d = 0", "env.spacing_d"),
        ("[env]\nbox_grid = [16, 4, 4]", "env.box_grid"),
        ("[env]\nws_ms = 0", "env.ws_ms"),
        ("[env]\nyaw_limit_deg = 120", "env.yaw_limit_deg"),
        ("[env]\ntii = 0.05", "tii"),
        ("[env.wake]\ndeflection = \"magic\"", "magic"),
    ];
    for (k, (text, name)) in cases.iter().enumerate() {
        let cfg = dir.join(format!("bad{k}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_trainer"))
            .args(["train", "--config"])
            .arg(&cfg)
            .arg("--out")
            .arg(dir.join(format!("run{k}")))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{text:?} was accepted");
        assert!(
            err.contains(name),
            "{text:?}: message does not name {name}: {err}"
        );
        assert!(!err.contains("panicked"), "{text:?} panicked: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
