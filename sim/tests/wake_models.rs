//! One set of physical checks per wake-model kind, run over every implementation of that
//! kind (as rustfft's `check_fft_algorithm` runs every FFT): a new model is tested by adding
//! it to its list. Then every combination [`WakeModels`] can name builds and runs a farm.

use std::sync::Arc;
use wakesteer_sim::pool::BoxSpec;
use wakesteer_sim::wake::*;
use wakesteer_sim::{Farm, FarmConfig, FarmModels};

fn deficit_models() -> Vec<(&'static str, Box<dyn DeficitModel>)> {
    vec![
        ("ainslie TI 5 %", Box::new(AinslieDeficit::new(0.05, 40.0))),
        ("ainslie TI 12 %", Box::new(AinslieDeficit::new(0.12, 40.0))),
    ]
}

fn deflection_models() -> Vec<(&'static str, Box<dyn DeflectionModel>)> {
    vec![
        ("hill vortex", Box::new(HillVortex)),
        ("jimenez", Box::new(Jimenez::default())),
        ("none", Box::new(NoDeflection)),
    ]
}

fn superpositions() -> Vec<(&'static str, Box<dyn Superposition>)> {
    vec![
        ("linear", Box::new(LinearSum)),
        ("squared", Box::new(SquaredSum)),
    ]
}

fn added_turbulence_models() -> Vec<(&'static str, Box<dyn AddedTurbulence>)> {
    vec![("madsen", Box::new(MadsenAddedTurbulence::default()))]
}

fn rotor_averages() -> Vec<(&'static str, Box<dyn RotorAverage>)> {
    vec![
        ("seven point", Box::new(SevenPoint::default())),
        ("centre", Box::new(CentrePoint::default())),
    ]
}

#[test]
fn every_deficit_model_is_bounded_and_decays_downstream_and_outward() {
    for (name, m) in deficit_models() {
        for ct in [0.2, 0.5, 0.8] {
            for x in [4.0, 8.0, 12.0, 20.0, 30.0] {
                for r in [0.0, 0.5, 1.0, 1.5, 2.5] {
                    let (d, dd) = m.deficit(x, ct, r);
                    assert!(d.is_finite() && dd.is_finite(), "{name}: ({x}, {ct}, {r})");
                    assert!(
                        (-1e-9..1.0).contains(&d),
                        "{name}: deficit {d} at ({x}, {ct}, {r})"
                    );
                }
                let centre = m.deficit(x, ct, 0.0).0;
                assert!(
                    m.deficit(x, ct, 2.5).0 < centre,
                    "{name}: no decay with r at x {x}"
                );
            }
            assert!(
                m.deficit(30.0, ct, 0.0).0 < m.deficit(6.0, ct, 0.0).0,
                "{name}: no decay downstream at Ct {ct}"
            );
            assert!(m.max_deficit(8.0, ct) >= m.deficit(8.0, ct, 0.0).0 - 1e-12);
        }
        assert!(
            m.deficit(8.0, 0.8, 0.0).0 > m.deficit(8.0, 0.2, 0.0).0,
            "{name}: more thrust must mean more deficit"
        );
    }
}

#[test]
fn every_deflection_model_is_finite_still_at_zero_yaw_and_antisymmetric() {
    let at = |yaw_deg: f64| ParticleMotionInput {
        max_deficit_ms: 3.0,
        yaw_release_rad: yaw_deg.to_radians(),
        ct: 0.75,
        downstream_m: 4.0 * 93.0,
        diameter_m: 93.0,
        transport_ms: 10.0,
    };
    for (name, m) in deflection_models() {
        let zero = m.self_induced(&at(0.0));
        assert!(zero.iter().all(|v| v.is_finite()), "{name}");
        assert!(
            zero[1].abs() < 1e-12 && zero[2].abs() < 1e-12,
            "{name}: moves sideways at zero yaw"
        );
        for yaw in [5.0, 20.0, 30.0] {
            let (p, n) = (m.self_induced(&at(yaw)), m.self_induced(&at(-yaw)));
            assert!(
                p.iter().chain(&n).all(|v| v.is_finite()),
                "{name}: yaw {yaw}"
            );
            assert!(
                (p[1] + n[1]).abs() < 1e-12,
                "{name}: lateral not antisymmetric at {yaw}"
            );
            assert!(
                (p[0] - n[0]).abs() < 1e-12 && (p[2] - n[2]).abs() < 1e-12,
                "{name}: {yaw}"
            );
            // Positive yaw (counter-clockwise seen from above) pushes the wake to -y, or not
            // at all.
            assert!(p[1] <= 0.0, "{name}: yaw {yaw} moves the wake to +y");
        }
    }
}

#[test]
fn every_superposition_keeps_one_wake_and_lies_between_max_and_sum() {
    for (name, s) in superpositions() {
        let fold = |ds: &[f64]| s.finish(ds.iter().fold(0.0, |a, &d| s.add(a, d)));
        assert_eq!(fold(&[]), 0.0, "{name}");
        assert!(
            (fold(&[1.7]) - 1.7).abs() < 1e-12,
            "{name}: one wake changed"
        );
        let ds = [0.4, 1.2, 0.9];
        let c = fold(&ds);
        assert!((1.2 - 1e-12..=2.5 + 1e-12).contains(&c), "{name}: {c}");
    }
}

#[test]
fn every_added_turbulence_model_is_non_negative_and_zero_outside_wakes() {
    for (name, m) in added_turbulence_models() {
        assert_eq!(m.sigma_ms(0.0, 0.0), 0.0, "{name}");
        for (d, dd) in [(0.3, 0.1), (0.3, -0.1), (0.05, 0.4)] {
            let s = m.sigma_ms(d, dd);
            assert!(s.is_finite() && s > 0.0, "{name}: {s}");
            assert_eq!(
                s,
                m.sigma_ms(-d, -dd),
                "{name}: sign of the deficit matters"
            );
        }
    }
}

#[test]
fn every_rotor_average_is_normalised_centred_and_on_the_rotor() {
    for (name, r) in rotor_averages() {
        let pts = r.points();
        assert!(!pts.is_empty(), "{name}");
        let w: f64 = pts.iter().map(|p| p.2).sum();
        assert!((w - 1.0).abs() < 1e-12, "{name}: weights sum to {w}");
        let (cy, cz): (f64, f64) = pts
            .iter()
            .fold((0.0, 0.0), |(a, b), p| (a + p.0 * p.2, b + p.1 * p.2));
        assert!(
            cy.abs() < 1e-3 && cz.abs() < 1e-3,
            "{name}: centroid ({cy}, {cz})"
        );
        assert!(
            pts.iter().all(|p| p.0.hypot(p.1) <= 1.0 && p.2 > 0.0),
            "{name}"
        );
    }
}

#[test]
fn every_named_combination_builds_a_farm_that_runs() {
    let turb = BoxSpec::small(10.0, 0.05).generate(11).shared();
    let mut n = 0;
    for deflection in DeflectionKind::ALL {
        for superposition in SuperpositionKind::ALL {
            for added_turbulence in AddedTurbulenceKind::ALL {
                for rotor_average in RotorAverageKind::ALL {
                    for deficit in DeficitKind::ALL {
                        let mut cfg = FarmConfig::paper(6.0);
                        cfg.wake = WakeModels {
                            deficit: *deficit,
                            deflection: *deflection,
                            superposition: *superposition,
                            added_turbulence: *added_turbulence,
                            rotor_average: *rotor_average,
                        };
                        let models = Arc::new(FarmModels::new(&cfg, 1));
                        let mut farm = Farm::new(cfg.clone(), turb.clone(), models);
                        farm.set_yaw_setpoints(&[20.0, 0.0, 0.0]);
                        for _ in 0..120 {
                            farm.step();
                        }
                        let p: Vec<f64> = farm.turbines().iter().map(|t| t.power_kw).collect();
                        assert!(
                            p.iter().all(|x| x.is_finite() && *x > 0.0),
                            "{:?}: {p:?}",
                            cfg.wake
                        );
                        n += 1;
                    }
                }
            }
        }
    }
    assert_eq!(n, 24);
}

#[test]
fn wake_models_read_and_write_by_name() {
    let w: WakeModels =
        toml::from_str("deflection = \"jimenez\"\nsuperposition = \"squared\"").unwrap();
    assert_eq!(w.deflection, DeflectionKind::Jimenez);
    assert_eq!(w.superposition, SuperpositionKind::Squared);
    assert_eq!(
        w.deficit,
        DeficitKind::Ainslie,
        "unnamed parts keep their defaults"
    );
    let back: WakeModels = toml::from_str(&toml::to_string(&w).unwrap()).unwrap();
    assert_eq!(back, w);
    assert!(toml::from_str::<WakeModels>("deflexion = \"jimenez\"").is_err());
    assert_eq!(WakeModels::default().deflection, DeflectionKind::HillVortex);
}
