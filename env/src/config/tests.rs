//! The run file's schema: defaults, refused keys and values, saved configs.

use super::*;

#[test]
fn defaults_are_the_paper_and_unknown_keys_are_rejected_by_name() {
    let c = Config::from_toml("").unwrap();
    assert_eq!(c.env.n_env, 15);
    assert_eq!(c.env.yaw_rate_deg_s, 0.25);
    assert_eq!(c.sac.batch_size, 256);
    let c = Config::from_toml("[env]\ndelta_max = \"none\"\n[train]\ntotal_steps = 10").unwrap();
    assert_eq!(c.env.delta_max.pct(), None);
    assert_eq!(c.train.total_steps, 10);
    let e = Config::from_toml("[env]\nyaw_rte_deg_s = 0.5")
        .unwrap_err()
        .to_string();
    assert!(e.contains("yaw_rte_deg_s"), "{e}");
    let e = Config::from_toml("[sacc]\ngamma = 0.9")
        .unwrap_err()
        .to_string();
    assert!(e.contains("sacc"), "{e}");
    assert!(Config::from_toml("[env]\ncontrol_interval_s = 2.5").is_err());
    assert_eq!(DeltaMax::parse("10").unwrap().pct(), Some(10.0));
    assert!(DeltaMax::parse("ten").is_err());
    assert_eq!(c.env.del_estimator, DelEstimator::Surrogate);
    let c = Config::from_toml("[env]\ndel_estimator = \"rainflow\"").unwrap();
    assert_eq!(c.env.del_estimator, DelEstimator::Rainflow);
    let e = Config::from_toml("[env]\ndel_estimator = \"hawc2\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("hawc2") || e.contains("del_estimator"), "{e}");
}

#[test]
fn a_farm_wider_than_the_box_is_warned_about_and_grid9_is_not() {
    assert!(Config::from_toml("").unwrap().warnings().is_empty());
    let wide = Config::from_toml("[env]\nn_turbines = 9\nlayout = \"grid3x3\"").unwrap();
    assert!(
        wide.warnings()[0].contains("env.box_grid"),
        "{:?}",
        wide.warnings()
    );
    let grid9 = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/grid9.toml");
    let (g, _) = Config::load(std::path::Path::new(grid9)).unwrap();
    assert_eq!(g.env.n_turbines, 9);
    assert!(g.warnings().is_empty(), "{:?}", g.warnings());
}

#[test]
fn the_wake_model_is_chosen_in_env_wake_and_saved_with_the_run() {
    use wakesteer_sim::wake::{DeflectionKind, SuperpositionKind};
    let c = Config::from_toml("[env.wake]\ndeflection = \"jimenez\"\nsuperposition = \"squared\"")
        .unwrap();
    assert_eq!(c.env.wake.deflection, DeflectionKind::Jimenez);
    let farm = crate::env::farm_config(&c.env).unwrap();
    assert_eq!(farm.wake.superposition, SuperpositionKind::Squared);
    // The saved config (what `trainer train` writes) names it and reads back the same.
    let saved = toml::to_string(&c).unwrap();
    assert!(saved.contains("[env.wake]") && saved.contains("deflection = \"jimenez\""));
    assert_eq!(Config::from_toml(&saved).unwrap(), c);
    let e = Config::from_toml("[env.wake]\ndeflection = \"magic\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("magic") || e.contains("deflection"), "{e}");
    let e = Config::from_toml("[env.wake]\ndeflexion = \"jimenez\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("deflexion"), "{e}");
    // A layout preset in the wind frame: row3 at 270 deg is the default row bit for bit.
    let r = Config::from_toml("[env]\nlayout = \"row3\"\nwd_deg = 270.0").unwrap();
    assert_eq!(
        crate::env::farm_config(&r.env).unwrap().turbines_xy_m,
        crate::env::farm_config(&Config::default().env)
            .unwrap()
            .turbines_xy_m
    );
    let turned = Config::from_toml("[env]\nlayout = \"row3\"\nwd_deg = 0.0").unwrap();
    let f = crate::env::farm_config(&turned.env).unwrap();
    assert_eq!(f.wd_deg, 0.0);
    assert!(
        f.turbines_xy_m.iter().all(|p| p.0 == 0.0),
        "a west-east row across a north wind"
    );
    assert!(Config::from_toml("[env]\nwd_deg = 400")
        .unwrap_err()
        .to_string()
        .contains("env.wd_deg"));
    // The paper config spells out the defaults.
    let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/paper.toml");
    let (p, _) = Config::load(std::path::Path::new(paper)).unwrap();
    assert_eq!(p.env.wake, wakesteer_sim::WakeModels::default());
}

#[test]
fn values_that_mean_nothing_are_refused_by_key() {
    for (toml, key) in [
        ("[env]\ndelta_max = nan", "env.delta_max"),
        ("[env]\ndelta_max = -5.0", "env.delta_max"),
        ("[env]\ndelta_max = inf", "env.delta_max"),
        ("[env]\nreset_interval = 0", "env.reset_interval"),
        ("[env]\ncontrol_interval_s = inf", "env.control_interval_s"),
        ("[sac]\ngamma = 1.0", "sac.gamma"),
        ("[sac]\ntau = 0.0", "sac.tau"),
        ("[sac]\nq_lr = nan", "sac.q_lr"),
        ("[sac]\nhidden = 0", "sac.hidden"),
        ("[sac]\nalpha = -0.1", "sac.alpha"),
        ("[sac]\npolicy_frequency = 0", "sac.policy_frequency"),
        ("[train]\ntotal_steps = 0", "train.total_steps"),
        ("[train]\nthreads = 0", "train.threads"),
        ("[train]\ntorch_threads = 0", "train.torch_threads"),
        ("[train]\nupdates_per_step = 0", "train.updates_per_step"),
        (
            "[env]\nn_env = 4\n[lagrangian]\nprobe_envs = 4",
            "lagrangian.probe_envs",
        ),
        ("[lagrangian]\nexport = \"best_probe\"", "lagrangian.export"),
        ("[lagrangian]\nexcess_from = -0.1", "lagrangian.excess_from"),
        (
            "[lagrangian]\nki_below_target = -1.0",
            "lagrangian.ki_below_target",
        ),
        (
            "[train]\nwarm_start_static_margin = 0.0",
            "train.warm_start_static_margin",
        ),
        (
            "[env]\naction_mode = \"yaw_change\"\n[train]\nwarm_start_static_boxes = 2",
            "train.warm_start_static_boxes",
        ),
        (
            "[train]\nwarm_start_static_boxes = 2\nwarm_start_yaw_deg = [7.0, -21.0, 0.0]",
            "train.warm_start_static_boxes",
        ),
        (
            "[train]\nwarm_start_static_grid_deg = [1.0, 5.0]",
            "train.warm_start_static_grid_deg",
        ),
        (
            "[env]\nbox_pool = 4\n[train]\nwarm_start_static_boxes = 5",
            "train.warm_start_static_boxes",
        ),
        ("[lagrangian]\ncost = \"delta\"", "cost"),
        (
            "[train]\nwarm_start_yaw_deg = [7.0, -21.0]",
            "train.warm_start_yaw_deg",
        ),
        (
            "[train]\nwarm_start_yaw_deg = [7.0, -30.0, 0.0]",
            "train.warm_start_yaw_deg",
        ),
        (
            "[train]\nwarm_start_yaw_deg = [7.0, nan, 0.0]",
            "train.warm_start_yaw_deg",
        ),
        (
            "[env]\naction_mode = \"yaw_change\"\n[train]\nwarm_start_yaw_deg = [7.0, -21.0, 0.0]",
            "train.warm_start_yaw_deg",
        ),
        // Validation boxes must be unseen: 30..=33 overlap the pool 1..=60.
        ("[validation]\nboxes = 4\nbox_seed = 30", "validation boxes"),
        (
            "[validation]\nboxes = 2\nsnapshot_every = 0",
            "validation.snapshot_every",
        ),
        (
            "[validation]\nboxes = 2\nwithin_min = 1.5",
            "validation.within_min",
        ),
        (
            "[validation]\nboxes = 2\nduration_s = 500.0\nanalysis_from_s = 1000.0",
            "validation.duration_s",
        ),
        (
            "[validation]\nboxes = 2\ndelta_margin_pp = -1.0",
            "validation.delta_margin_pp",
        ),
        ("[validation]\nbox = 2", "box"),
    ] {
        let e = Config::from_toml(toml).expect_err(toml).to_string();
        assert!(e.contains(key), "{toml}: {e}");
    }
    assert_eq!(
        Config::from_toml("[env]\ndelta_max = 0.0")
            .unwrap()
            .env
            .delta_max
            .pct(),
        Some(0.0)
    );
    for p in [
        "paper.toml",
        "quick.toml",
        "grid9.toml",
        "paper-lagrangian.toml",
        "paper-lagrangian-blind-yaw.toml",
        "paper-lagrangian-validated.toml",
        "paper-lagrangian-quiet.toml",
        "ablation/lagrangian-no-yaw-term.toml",
        "ablation/lagrangian-quiet-no-yaw-term.toml",
        "ablation/penalty-power-units.toml",
    ] {
        let path = format!("{}/../configs/{p}", env!("CARGO_MANIFEST_DIR"));
        Config::load(std::path::Path::new(&path)).unwrap();
    }
}

#[test]
fn the_unconstrained_agents_can_have_their_own_dead_band() {
    let provenance = wakesteer_export::Provenance {
        source: wakesteer_export::Source::Trained,
        config_hash: 0,
        seed: 0,
        train_steps: 0,
        delta_max_pct: None,
    };
    let text = "[env]\nyaw_deadband_deg = 4.0\nyaw_deadband_unconstrained_deg = 8.0\n";
    let c = Config::from_toml(text).unwrap();
    assert_eq!(c.env.effective_yaw_deadband_deg(), 4.0);
    let header = crate::env::header_for(&c.env, provenance);
    assert_eq!(header.yaw_deadband_deg, 4.0);
    let mut free = c.clone();
    free.env.delta_max = DeltaMax::parse("none").unwrap();
    assert_eq!(free.env.effective_yaw_deadband_deg(), 8.0);
    let header = crate::env::header_for(&free.env, provenance);
    assert_eq!(header.yaw_deadband_deg, 8.0);
    // Unset, the unconstrained agents run with env.yaw_deadband_deg; the saved config reads
    // back the same either way.
    let mut plain =
        Config::from_toml("[env]\nyaw_deadband_deg = 4.0\ndelta_max = \"none\"").unwrap();
    assert_eq!(plain.env.effective_yaw_deadband_deg(), 4.0);
    assert!(!toml::to_string(&plain).unwrap().contains("unconstrained"));
    assert_eq!(
        Config::from_toml(&toml::to_string(&free).unwrap()).unwrap(),
        free
    );
    plain.env.yaw_deadband_unconstrained_deg = Some(-1.0);
    let e = plain.validate().unwrap_err().to_string();
    assert!(e.contains("yaw_deadband_unconstrained_deg"), "{e}");
}
