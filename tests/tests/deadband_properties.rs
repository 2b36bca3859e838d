//! The yaw dead band in the real controller, with any band >= 0 and any target sequence.
//!
//! The policy under test passes the measured yaw offset through (one identity layer with
//! weight 1 on the scaled yaw feature), so each sample's yaw reading sets the target and the
//! test knows every target exactly (computed with the runtime's own scaling, actor and
//! mapping). Checked per step: finite, inside the yaw range, at most one rate step; the
//! command is either held or the rate-limited chase of the target, bit for bit as the
//! dead band's rules (module doc of `yaw_deadband`) say; band 0 gives exactly the
//! no-dead-band formula; and a held command never moves, hence never reverses, while the
//! target stays inside the band around it.

use proptest::prelude::*;
use wakesteer_export::{
    build_blob, paper_header, ActionMode, ActorSpec, AlignedBytes, LayerSpec, PolicySpec,
    Provenance, Source,
};
use wakesteer_runtime::yaw_deadband::REACHED_TOL_DEG;
use wakesteer_runtime::{Activation, BlobHeader, Controller, Policy, ScadaSample, Status};

/// One turbine whose action is the scaled measured yaw offset.
fn passthrough(band: f32, mode: ActionMode) -> Vec<u8> {
    let prov = Provenance {
        source: Source::Synthetic,
        config_hash: 0,
        seed: 0,
        train_steps: 0,
        delta_max_pct: None,
    };
    let mut header = paper_header(1, 4, prov);
    header.yaw_deadband_deg = band;
    header.action_mode = mode as u8;
    let mut weights = vec![0.0; 6];
    weights[4] = 1.0;
    let spec = PolicySpec {
        header,
        actors: vec![ActorSpec {
            turbine: 0,
            layers: vec![LayerSpec {
                inputs: 6,
                outputs: 1,
                activation: Activation::Identity,
                weights,
                bias: vec![0.0],
            }],
        }],
    };
    build_blob(&spec).expect("valid passthrough blob")
}

fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x > hi {
        hi
    } else if x >= lo {
        x
    } else {
        lo
    }
}

/// The no-dead-band step: rate limit, then range.
fn chase(h: &BlobHeader, prev: f32, target: f32) -> f32 {
    let s = h.yaw_rate_deg_s * h.control_interval_s;
    clamp(
        prev + clamp(target - prev, -s, s),
        h.yaw_min_deg,
        h.yaw_max_deg,
    )
}

/// The target the controller derives from a valid sample with yaw reading `y`.
fn target_of(p: &Policy<'_>, y: f32, command: f32) -> f32 {
    let h = p.header();
    let mut obs = [0.0f32; 6];
    obs[4] = h.obs_ranges[4].scale(y);
    let a = p.actor(0).unwrap().forward(&obs);
    h.yaw_target_deg(clamp(a, -1.0, 1.0), command)
}

fn sample(y: f32, fault: bool) -> ScadaSample {
    ScadaSample {
        wind_speed_ms: if fault { f32::NAN } else { 9.0 },
        wind_direction_deg: 270.0,
        yaw_offset_deg: y,
    }
}

/// Runs the sequence, checking every step; returns the direction reversals of the command.
fn run_and_check(
    band: f32,
    mode: ActionMode,
    steps: &[(f32, bool)],
) -> Result<usize, TestCaseError> {
    let blob = passthrough(band, mode);
    let a = AlignedBytes::new(&blob);
    let p = Policy::from_bytes(a.as_bytes()).unwrap();
    let h = *p.header();
    prop_assert_eq!(h.yaw_deadband_deg.to_bits(), band.to_bits());
    let max_step = h.yaw_rate_deg_s * h.control_interval_s;
    let mut c = Controller::new(&p, 0).unwrap();
    let mut prev = c.command_deg();
    // Reference of the rules, independent of the implementation's code.
    let mut yawing = false;
    let (mut last_dir, mut reversals) = (0i8, 0usize);
    for (k, &(y, fault)) in steps.iter().enumerate() {
        let target = if fault { 0.0 } else { target_of(&p, y, prev) };
        let cmd = c.step(&sample(y, fault));
        let got = cmd.yaw_offset_deg;
        prop_assert_eq!(cmd.status == Status::SensorFault, fault);
        prop_assert!(got.is_finite(), "step {}: {}", k, got);
        prop_assert!(
            got >= h.yaw_min_deg && got <= h.yaw_max_deg,
            "step {}: {}",
            k,
            got
        );
        prop_assert!(
            (got - prev).abs() <= max_step * (1.0 + 1e-6) + 1e-5,
            "step {}: {} -> {}",
            k,
            prev,
            got
        );
        let moved = chase(&h, prev, target);
        let expect = if fault || band == 0.0 {
            yawing = false;
            moved
        } else if !yawing && (target - prev).abs() <= band {
            prev
        } else {
            yawing = (moved - target).abs() > REACHED_TOL_DEG;
            moved
        };
        prop_assert_eq!(
            got.to_bits(),
            expect.to_bits(),
            "step {}: band {}, target {}, prev {}: got {}, want {}",
            k,
            band,
            target,
            prev,
            got,
            expect
        );
        if band == 0.0 || fault || (target - prev).abs() > band {
            // The dead band never holds a target outside it, nor a fault's return to 0.
            prop_assert_eq!(got.to_bits(), moved.to_bits(), "step {}", k);
        }
        let dir = if got > prev {
            1
        } else if got < prev {
            -1
        } else {
            0
        };
        if dir != 0 {
            if last_dir != 0 && dir != last_dir {
                reversals += 1;
            }
            last_dir = dir;
        }
        prev = got;
    }
    Ok(reversals)
}

fn band() -> impl Strategy<Value = f32> {
    prop_oneof![Just(0.0f32), Just(1e-6f32), 0.0f32..1.0, 0.0f32..8.0]
}

fn steps() -> impl Strategy<Value = Vec<(f32, bool)>> {
    prop::collection::vec(
        prop_oneof![
            8 => (-40.0f32..40.0).prop_map(|y| (y, false)),
            1 => Just((0.0f32, true)),
        ],
        1..150,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn setpoint_mode_any_band_any_targets(band in band(), steps in steps()) {
        run_and_check(band, ActionMode::Setpoint, &steps)?;
    }

    #[test]
    fn yaw_change_mode_any_band_below_one_step_any_targets(band in 0.0f32..2.4, steps in steps()) {
        run_and_check(band, ActionMode::YawChange, &steps)?;
    }

    /// Drive the command to rest at a target, then jitter the target inside the band around
    /// the held command: the command must not move at all (so it cannot reverse).
    #[test]
    fn jitter_inside_the_band_never_moves_a_held_command(
        band in 0.05f32..6.0,
        start in -25.0f32..25.0,
        jitter in prop::collection::vec(-0.99f32..0.99, 1..100),
    ) {
        let mut steps: Vec<(f32, bool)> = vec![(start, false); 40];
        let blob = passthrough(band, ActionMode::Setpoint);
        let a = AlignedBytes::new(&blob);
        let p = Policy::from_bytes(a.as_bytes()).unwrap();
        let mut c = Controller::new(&p, 0).unwrap();
        for &(y, f) in &steps {
            c.step(&sample(y, f));
        }
        let held = c.command_deg();
        prop_assert!(!c.is_yawing(), "did not come to rest at {}", start);
        for &j in &jitter {
            let y = held + j * band;
            let t = target_of(&p, y, held);
            prop_assume!((t - held).abs() <= band);
            let cmd = c.step(&sample(y, false));
            prop_assert_eq!(cmd.yaw_offset_deg.to_bits(), held.to_bits(), "target {} moved the held {}", t, held);
            steps.push((y, false));
        }
        prop_assert_eq!(run_and_check(band, ActionMode::Setpoint, &steps)?, 0);
    }
}

/// The band does what it is for: on a target that steps between 0 and 10 deg every 200
/// intervals with +-0.8 deg of jitter, band 0 reverses at about every other step and a band
/// of 2 deg (wider than the jitter's spread) only at the ten steps (so the properties above
/// do not pass on a band that never acts).
#[test]
fn a_band_removes_reversals_of_a_jittery_target() {
    let mut x = 0x2545_f491u32;
    let mut noise = || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        (x as f32 / u32::MAX as f32) * 2.0 - 1.0
    };
    let steps: Vec<(f32, bool)> = (0..2000)
        .map(|k| (10.0 * ((k / 200) % 2) as f32 + 0.8 * noise(), false))
        .collect();
    let r0 = run_and_check(0.0, ActionMode::Setpoint, &steps).unwrap();
    let r2 = run_and_check(2.0, ActionMode::Setpoint, &steps).unwrap();
    eprintln!("reversals over 2000 intervals: band 0: {r0}, band 2 deg: {r2}");
    assert!(r0 > 500, "band 0 reversals {r0}");
    assert!(r2 <= 10, "band 2 deg: {r2} reversals");
}
