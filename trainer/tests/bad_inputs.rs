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

/// The library's errors are typed: a caller tells a TOML mistake, a meaningless value, a
/// missing file and a malformed checkpoint apart without reading the message.
#[test]
fn library_errors_say_what_kind_of_failure_they_are() {
    use wakesteer_trainer::config::Config;
    use wakesteer_trainer::Error;
    // The config is the environment crate's (wakesteer_env::Error); the trainer's error
    // keeps the kind when it passes one on (Error::from).
    use wakesteer_env::Error as EnvCrateError;
    assert!(matches!(
        Config::from_toml("[env]\ntii = 0.05"),
        Err(EnvCrateError::Toml { path: None, .. })
    ));
    assert!(matches!(
        Config::from_toml("[env]\nti = 5"),
        Err(EnvCrateError::Input(ref x)) if x.input == "env.ti"
    ));
    assert!(matches!(
        Config::from_toml("[env]\nyaw_limit_deg = 120").map_err(Error::from),
        Err(Error::Config(ref m)) if m.contains("env.yaw_limit_deg")
    ));
    let missing = std::path::Path::new("/nonexistent/wakesteer.toml");
    match Config::load(missing).map_err(Error::from) {
        Err(Error::Io { path, .. }) => assert_eq!(path, missing),
        other => panic!("expected Error::Io, got {other:?}"),
    }
    let dir = std::env::temp_dir().join(format!("wakesteer-bad-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("state.toml"), "global_step = 3\n").unwrap();
    let cfg = Config::from_toml("").unwrap();
    let mut learning = wakesteer_trainer::train::Learning {
        agents: wakesteer_trainer::sac::Agents::new(&cfg.sac, 1, 4, false).unwrap(),
        buffers: vec![wakesteer_trainer::replay::ReplayBuffer::new(16, 4)],
        rng: rand::SeedableRng::seed_from_u64(0),
        global_step: 0,
        vector_step: 0,
        multiplier: wakesteer_trainer::lagrangian::Multiplier::new(&cfg.lagrangian),
        probe: Default::default(),
    };
    match wakesteer_trainer::checkpoint::load(&dir, &mut learning) {
        Err(Error::Malformed { path, reason }) => {
            assert_eq!(path, dir.join("state.toml"));
            assert!(reason.contains("rng_seed"), "{reason}");
        }
        other => panic!("expected Error::Malformed, got {:?}", other.map(|_| ())),
    }
    assert!(matches!(
        wakesteer_trainer::reproduce::parse_seeds("3-1"),
        Err(Error::Usage(ref m)) if m.contains("--seeds")
    ));
    let _ = std::fs::remove_dir_all(&dir);
}
