//! Controller invariants under arbitrary SCADA input, fault handling, and the wrap-safe mean.

use proptest::prelude::*;
use wakesteer_export::{build_blob, synthetic, AlignedBytes, PolicySpec};
use wakesteer_runtime::blob::ActionMode;
use wakesteer_runtime::{Controller, Policy, ScadaSample, Status};
use wakesteer_tests::small_policy_spec;

fn value() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => -40.0f32..400.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => any::<f32>(),
        1 => prop_oneof![Just(1e30f32), Just(-1e30f32), Just(f32::MIN_POSITIVE / 2.0), Just(-0.0f32)],
    ]
}

fn sample() -> impl Strategy<Value = ScadaSample> {
    (value(), value(), value()).prop_map(|(a, b, c)| ScadaSample {
        wind_speed_ms: a / 10.0,
        wind_direction_deg: b,
        yaw_offset_deg: c / 4.0,
    })
}

fn check_invariants(spec: &PolicySpec, samples: &[ScadaSample]) -> Result<(), TestCaseError> {
    let blob = build_blob(spec).unwrap();
    let a = AlignedBytes::new(&blob);
    let p = Policy::from_bytes(a.as_bytes()).unwrap();
    let h = *p.header();
    let max_step = h.yaw_rate_deg_s * h.control_interval_s;
    let mut c = Controller::new(&p, 0).unwrap();
    let mut prev = c.command_deg();
    for s in samples {
        let cmd = c.step(s);
        let y = cmd.yaw_offset_deg;
        prop_assert!(y.is_finite());
        prop_assert!(
            y >= h.yaw_min_deg && y <= h.yaw_max_deg,
            "yaw {} outside range",
            y
        );
        // One f32 rounding of `prev + delta` may exceed max_step by half an ulp of the sum.
        prop_assert!(
            (y - prev).abs() <= max_step * (1.0 + 1e-6) + 1e-5,
            "step {} -> {}",
            prev,
            y
        );
        prop_assert!(cmd.action.is_finite() && cmd.action.abs() <= 1.0);
        let valid = s.wind_speed_ms.is_finite()
            && s.wind_direction_deg.is_finite()
            && s.yaw_offset_deg.is_finite()
            && (0.0..=60.0).contains(&s.wind_speed_ms)
            && (0.0..=360.0).contains(&s.wind_direction_deg)
            && s.yaw_offset_deg.abs() <= 90.0;
        prop_assert_eq!(cmd.status == Status::SensorFault, !valid);
        prev = y;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]
    #[test]
    fn setpoint_mode_commands_stay_finite_in_range_and_rate_limited(samples in prop::collection::vec(sample(), 1..120)) {
        check_invariants(&small_policy_spec(9), &samples)?;
    }

    #[test]
    fn yaw_change_mode_commands_stay_finite_in_range_and_rate_limited(samples in prop::collection::vec(sample(), 1..120)) {
        let mut spec = small_policy_spec(9);
        spec.header.action_mode = ActionMode::YawChange as u8;
        spec.header.yaw_min_deg = -12.0;
        spec.header.yaw_max_deg = 25.0;
        check_invariants(&spec, &samples)?;
    }
}

#[test]
fn paper_sized_policy_keeps_the_invariants_on_the_fault_trace() {
    let tr = wakesteer_export::trace::synthetic_trace(7, 600, 3);
    let samples: Vec<ScadaSample> = (0..tr.len())
        .map(|k| wakesteer_tests::trace_sample(&tr, k, 1))
        .collect();
    let mut spec = synthetic::paper_synthetic_policy(4);
    spec.actors.rotate_left(1); // actor for turbine 1 first: exercises lookup by turbine
    spec.actors[0].turbine = 0;
    spec.actors[2].turbine = 1;
    check_invariants(&spec, &samples).unwrap();
}

/// Faults never reach the network: with faults interleaved, the actions at valid steps equal
/// those of the same controller fed only the valid samples, bit for bit.
#[test]
fn invalid_samples_never_reach_the_network_and_control_recovers() {
    let blob = build_blob(&small_policy_spec(21)).unwrap();
    let a = AlignedBytes::new(&blob);
    let p = Policy::from_bytes(a.as_bytes()).unwrap();
    let valid: Vec<ScadaSample> = (0..80)
        .map(|k| ScadaSample {
            wind_speed_ms: 8.0 + (k % 7) as f32 * 0.5,
            wind_direction_deg: (355.0 + k as f32 * 0.3) % 360.0,
            yaw_offset_deg: (k % 11) as f32 - 5.0,
        })
        .collect();
    let bad = [f32::NAN, f32::INFINITY, -3.0, 1e9];
    let mut clean = Controller::new(&p, 1).unwrap();
    let mut faulty = Controller::new(&p, 1).unwrap();
    let mut faults = 0;
    for (k, s) in valid.iter().enumerate() {
        if k % 5 == 2 {
            for (j, &b) in bad.iter().enumerate() {
                let mut f = *s;
                match j % 3 {
                    0 => f.wind_speed_ms = b,
                    1 => f.wind_direction_deg = b * 400.0,
                    _ => f.yaw_offset_deg = b * 100.0,
                }
                let cmd = faulty.step(&f);
                assert_eq!(cmd.status, Status::SensorFault);
                assert_eq!(cmd.action, 0.0);
                faults += 1;
            }
        }
        let c1 = clean.step(s);
        let c2 = faulty.step(s);
        assert_ne!(
            c2.status,
            Status::SensorFault,
            "did not recover at step {k}"
        );
        assert_eq!(c1.action.to_bits(), c2.action.to_bits(), "step {k}");
        assert_eq!(c1.status, c2.status);
    }
    assert!(faults > 0);
    // While faulted, the command returns toward zero at the rate limit.
    let mut c = Controller::new(&p, 0).unwrap();
    for s in &valid {
        c.step(s);
    }
    let start = c.command_deg();
    let nan = ScadaSample {
        wind_speed_ms: f32::NAN,
        wind_direction_deg: 270.0,
        yaw_offset_deg: 0.0,
    };
    let next = c.step(&nan).yaw_offset_deg;
    assert!(next.abs() < start.abs() || start == 0.0);
    assert!((start - next).abs() <= 2.5 + 1e-6);
    for _ in 0..30 {
        c.step(&nan);
    }
    assert_eq!(c.command_deg(), 0.0);
}

#[test]
fn wind_direction_mean_is_wrap_safe() {
    use wakesteer_runtime::ObservationWindows;
    let mut w = ObservationWindows::new(4);
    w.push(10.0, 359.0, 0.0);
    let o = w.push(10.0, 1.0, 0.0);
    assert!(
        o[3] < 0.01 || o[3] > 359.99,
        "mean of 359 and 1 is {}",
        o[3]
    );
    let o = w.push(10.0, 3.0, 0.0);
    assert!((o[3] - 1.0).abs() < 1e-4, "mean of 359, 1, 3 is {}", o[3]);
    let mut w = ObservationWindows::new(3);
    for d in [268.0, 270.0, 272.0, 276.0] {
        w.push(10.0, d, 0.0);
    }
    let o = w.push(10.0, 270.0, 0.0);
    assert!((o[3] - (272.0 + 276.0 + 270.0) / 3.0).abs() < 1e-3);
}
