//! Physics tests that can fail: table power in free stream, wake losses and their recovery
//! with spacing, the wake-steering gain for both yaw signs (both deflection models), the yaw
//! rate limit, determinism, and lock-step farms on one shared box.

use std::sync::{Arc, OnceLock};
use wakesteer_sim::pool::BoxSpec;
use wakesteer_sim::turbine::TurbineCurves;
use wakesteer_sim::wake::DeflectionKind;
use wakesteer_sim::{BoxGrid, Farm, FarmConfig, FarmModels, TurbulenceBox};

/// A small box (1024 x 32 x 32, 3 x 8 x 8 m: 3 km by 256 m by 256 m), TI 5 % at 10 m/s.
fn test_box() -> Arc<TurbulenceBox> {
    static B: OnceLock<Arc<TurbulenceBox>> = OnceLock::new();
    B.get_or_init(|| BoxSpec::small(10.0, 0.05).generate(3).shared())
        .clone()
}

/// Mean power per turbine over [t_from, duration].
fn mean_power(
    cfg: FarmConfig,
    turb: Arc<TurbulenceBox>,
    yaw: &[f64],
    duration: f64,
    t_from: f64,
) -> Vec<f64> {
    let models = Arc::new(FarmModels::new(&cfg, 1));
    let mut farm = Farm::new(cfg, turb, models);
    farm.reset_yaw_to(yaw);
    let n = farm.turbines().len();
    let (mut sum, mut k) = (vec![0.0; n], 0);
    while farm.time_s() < duration {
        farm.step();
        if farm.time_s() >= t_from {
            for (s, t) in sum.iter_mut().zip(farm.turbines()) {
                *s += t.power_kw;
            }
            k += 1;
        }
    }
    sum.iter().map(|s| s / k as f64).collect()
}

#[test]
fn free_stream_turbine_produces_the_table_power() {
    let grid = BoxGrid {
        nx: 256,
        ny: 32,
        nz: 32,
        dx: 8.0,
        dy: 8.0,
        dz: 8.0,
    };
    let laminar = TurbulenceBox::laminar(grid).shared();
    let p = mean_power(
        FarmConfig::paper(6.0),
        laminar,
        &[0.0, 0.0, 0.0],
        300.0,
        200.0,
    );
    assert!(
        (p[0] - 1767.0).abs() < 1e-6,
        "laminar free-stream power {}",
        p[0]
    );
    let table = TurbineCurves::swt23();
    let p20 = mean_power(
        FarmConfig::paper(6.0),
        TurbulenceBox::laminar(grid).shared(),
        &[20.0, 0.0, 0.0],
        300.0,
        200.0,
    );
    assert!(
        (p20[0] - table.power_kw(10.0, 20.0)).abs() < 1e-6,
        "yawed power {}",
        p20[0]
    );
    // In turbulence the mean stays close to the table value at the mean speed.
    let pt = mean_power(
        FarmConfig::paper(6.0),
        test_box(),
        &[0.0, 0.0, 0.0],
        900.0,
        100.0,
    );
    assert!(
        (pt[0] / 1767.0 - 1.0).abs() < 0.04,
        "turbulent free-stream power {}",
        pt[0]
    );
}

#[test]
fn waked_turbine_loses_power_and_recovers_with_spacing() {
    let p6 = mean_power(
        FarmConfig::paper(6.0),
        test_box(),
        &[0.0, 0.0, 0.0],
        900.0,
        200.0,
    );
    assert!(p6[1] < 0.6 * p6[0], "6D waked {} vs front {}", p6[1], p6[0]);
    let p4 = mean_power(
        FarmConfig::paper(4.0),
        test_box(),
        &[0.0, 0.0, 0.0],
        900.0,
        200.0,
    );
    let p10 = mean_power(
        FarmConfig::paper(10.0),
        test_box(),
        &[0.0, 0.0, 0.0],
        900.0,
        250.0,
    );
    assert!(
        p4[1] < p6[1] && p6[1] < p10[1],
        "recovery with spacing: 4D {} 6D {} 10D {}",
        p4[1],
        p6[1],
        p10[1]
    );
}

#[test]
fn yawing_the_front_turbine_raises_the_second_turbines_power() {
    for deflection in [DeflectionKind::HillVortex, DeflectionKind::Jimenez] {
        let mut cfg = FarmConfig::paper(6.0);
        cfg.wake.deflection = deflection;
        let p0 = mean_power(cfg.clone(), test_box(), &[0.0, 0.0, 0.0], 900.0, 200.0);
        for yaw in [20.0, -20.0] {
            let p = mean_power(cfg.clone(), test_box(), &[yaw, 0.0, 0.0], 900.0, 200.0);
            assert!(
                p[1] > 1.15 * p0[1],
                "{deflection:?} yaw {yaw}: WT1 {} vs {} at 0",
                p[1],
                p0[1]
            );
            assert!(p[0] < p0[0], "the yawed turbine itself loses power");
        }
    }
}

#[test]
fn yaw_actuator_never_exceeds_the_rate_limit_in_the_farm() {
    let cfg = FarmConfig::paper(6.0);
    let models = Arc::new(FarmModels::new(&cfg, 1));
    let mut farm = Farm::new(cfg, test_box(), models);
    let setpoints = [
        [30.0, -30.0, 12.0],
        [-30.0, 30.0, f64::NAN],
        [5.0, 1000.0, -1000.0],
    ];
    let mut prev: Vec<f64> = farm.turbines().iter().map(|t| t.actuator.yaw_deg).collect();
    for k in 0..600 {
        if k % 200 == 0 {
            farm.set_yaw_setpoints(&setpoints[k / 200]);
        }
        farm.step();
        for (t, p) in farm.turbines().iter().zip(prev.iter_mut()) {
            let y = t.actuator.yaw_deg;
            assert!((y - *p).abs() <= 0.25 + 1e-12, "rate {} -> {}", p, y);
            assert!(y.abs() <= 30.0);
            *p = y;
        }
    }
}

#[test]
fn same_seed_same_output_and_lock_step_farms_share_the_box() {
    let grid = BoxGrid {
        nx: 256,
        ny: 16,
        nz: 16,
        dx: 4.0,
        dy: 16.0,
        dz: 16.0,
    };
    let spec = BoxSpec {
        grid,
        ..BoxSpec::paper(10.0, 0.05)
    };
    let (a, b, c) = (spec.generate(5), spec.generate(5), spec.generate(6));
    assert_eq!(bytemuck_bits(a.data()), bytemuck_bits(b.data()));
    assert_ne!(bytemuck_bits(a.data()), bytemuck_bits(c.data()));

    let turb = test_box();
    let cfg = FarmConfig::paper(6.0);
    let models = Arc::new(FarmModels::new(&cfg, 1));
    let before = Arc::strong_count(&turb);
    let mut agents = Farm::new(cfg.clone(), turb.clone(), models.clone());
    let mut baseline = Farm::new(cfg.clone(), turb.clone(), models.clone());
    let mut again = Farm::new(cfg, turb.clone(), models);
    assert_eq!(
        Arc::strong_count(&turb),
        before + 3,
        "farms share the box, no copy"
    );
    agents.set_yaw_setpoints(&[20.0, 0.0, 0.0]);
    again.set_yaw_setpoints(&[20.0, 0.0, 0.0]);
    for _ in 0..400 {
        agents.step();
        baseline.step();
        again.step();
        let bits = |f: &Farm| {
            f.turbines()
                .iter()
                .map(|t| t.power_kw.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&agents), bits(&again));
    }
    assert_ne!(
        agents.turbines()[1].power_kw,
        baseline.turbines()[1].power_kw
    );
}

fn bytemuck_bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn spin_up_waits_for_the_wakes_at_the_last_rotor_and_one_window_more() {
    let cfg = FarmConfig::paper(6.0);
    let x_last = cfg.turbines_xy_m[2].0;
    let models = Arc::new(FarmModels::new(&cfg, 1));
    let mut farm = Farm::new(cfg.clone(), test_box(), models.clone());
    assert_eq!(farm.wakes_arrived_at_s(), None);
    let mut first_recorded = None;
    let steps = farm.spin_up(|f, arrived| {
        if arrived && first_recorded.is_none() {
            first_recorded = Some(f.time_s());
        }
    });
    let t_arr = farm.wakes_arrived_at_s().expect("wakes arrived");
    // Particles travel at about the mean speed (slowed a little by the deficit).
    let transit = x_last / cfg.ws_ms;
    assert!(
        t_arr >= 0.9 * transit && t_arr <= 1.5 * transit,
        "{t_arr} vs {transit}"
    );
    assert_eq!(first_recorded, Some(t_arr));
    assert!((farm.time_s() - (t_arr + cfg.sensor_window_s)).abs() < 1e-9);
    assert_eq!(steps as f64 * cfg.dt_s, farm.time_s());
    assert_eq!(farm.sensor_window_len(), 600);
    // A farm of one turbine has nothing to wait for; a clone continues identically.
    let mut one = FarmConfig::paper(6.0);
    one.turbines_xy_m.truncate(1);
    let single = Farm::new(one.clone(), test_box(), Arc::new(FarmModels::new(&one, 1)));
    assert_eq!(single.wakes_arrived_at_s(), Some(0.0));
    let mut copy = farm.clone();
    for _ in 0..50 {
        farm.step();
        copy.step();
    }
    assert_eq!(
        farm.farm_power_kw().to_bits(),
        copy.farm_power_kw().to_bits()
    );
}

#[test]
fn sector_sensors_off_changes_no_power_and_reports_nan_inputs() {
    let turb = test_box();
    let on_cfg = FarmConfig::paper(6.0);
    let mut off_cfg = on_cfg.clone();
    off_cfg.sector_sensors = false;
    let models = Arc::new(FarmModels::new(&on_cfg, 1));
    let mut on = Farm::new(on_cfg, turb.clone(), models.clone());
    let mut off = Farm::new(off_cfg, turb, models);
    for f in [&mut on, &mut off] {
        f.set_yaw_setpoints(&[20.0, -10.0, 0.0]);
    }
    for _ in 0..200 {
        on.step();
        off.step();
    }
    for (a, b) in on.turbines().iter().zip(off.turbines()) {
        assert_eq!(a.power_kw.to_bits(), b.power_kw.to_bits());
        assert_eq!(a.nacelle_wd_deg.to_bits(), b.nacelle_wd_deg.to_bits());
    }
    assert!(on.sector_inputs(1).ws_ms.iter().all(|v| v.is_finite()));
    assert!(off.sector_inputs(1).ws_ms.iter().all(|v| v.is_nan()));
}

#[test]
fn hub_height_field_shows_the_wake_and_the_flow_figure_is_written() {
    let cfg = FarmConfig::paper(6.0);
    let models = Arc::new(FarmModels::new(&cfg, 1));
    let grid = BoxGrid {
        nx: 512,
        ny: 32,
        nz: 32,
        dx: 8.0,
        dy: 8.0,
        dz: 8.0,
    };
    let mut farm = Farm::new(cfg, TurbulenceBox::laminar(grid).shared(), models);
    for _ in 0..200 {
        farm.step();
    }
    // Laminar inflow: 10 m/s upstream, a deficit 3 D behind the front rotor, none beside it.
    let d = 93.0;
    assert_eq!(farm.hub_height_u(-d, 0.0), 10.0);
    assert!(farm.hub_height_u(3.0 * d, 0.0) < 8.0);
    assert_eq!(farm.hub_height_u(3.0 * d, 4.0 * d), 10.0);
    let png = std::env::temp_dir().join(format!("wakesteer-flow-{}.png", std::process::id()));
    wakesteer_sim::run::flow_png(&farm, 20.0, "paper case", &png).unwrap();
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    let _ = std::fs::remove_file(&png);
}
