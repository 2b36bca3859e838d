//! The shipped DEL surrogate (`sim/data/del_surrogate.bin`, made by `make surrogate`) loads in
//! pure Rust, reproduces the predictions recorded when it was fitted, and predicts the
//! held-out rows (whole turbulence boxes never seen in the fit) within its stated error
//! (held-out mean |error| 5.0 %, checked < 6.5 %), and tracks the rainflow Delta on the
//! recorded rows of `sim surrogate-check`.

use std::path::Path;
use wakesteer_sim::loads::surrogate::{DelSurrogate, SurrogateError, SURROGATE_INPUTS};

#[test]
fn shipped_surrogate_predicts_held_out_cases_within_its_stated_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let s = DelSurrogate::open(&dir.join("del_surrogate.bin")).expect("surrogate loads");
    let text = std::fs::read_to_string(dir.join("del_surrogate_holdout.csv")).unwrap();
    let mut lines = text.lines();
    let cols: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |n: &str| cols.iter().position(|c| *c == n).unwrap();
    let feats = wakesteer_sim::loads::surrogate::FEATURE_NAMES;
    let at_feature =
        |n: &str| wakesteer_sim::loads::surrogate::feature_column_index(&cols, n).unwrap();
    let (mut err_sum, mut n) = (0.0, 0);
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        // The file reads the first input_dim() features; the rest stay 0.
        let x: [f32; SURROGATE_INPUTS] = std::array::from_fn(|k| {
            if k < s.input_dim() {
                v[at_feature(feats[k])] as f32
            } else {
                0.0
            }
        });
        let p = s.predict(&x);
        let recorded = v[at("pred_knm")];
        assert!(
            (p - recorded).abs() <= 0.01 + 1e-5 * recorded.abs(),
            "{p} vs recorded {recorded}"
        );
        err_sum += ((p - v[at("del_knm")]) / v[at("del_knm")]).abs();
        n += 1;
    }
    assert!(n >= 40);
    let mare = err_sum / n as f64;
    assert!(mare < 0.065, "held-out mean |error| {mare}");
}

#[test]
fn surrogate_rejects_a_policy_blob_and_a_corrupt_file() {
    let dir = std::env::temp_dir().join(format!("wakesteer-sur-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let policy =
        wakesteer_export::build_blob(&wakesteer_export::synthetic::synthetic_policy(1, 1, &[4]))
            .unwrap();
    std::fs::write(dir.join("p.bin"), &policy).unwrap();
    let e = DelSurrogate::open(&dir.join("p.bin")).unwrap_err();
    assert!(
        matches!(e, SurrogateError::NotASurrogate { path: Some(_), .. }),
        "{e}"
    );
    assert!(e.to_string().contains("not a DEL surrogate"), "{e}");
    let mut bytes =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/del_surrogate.bin"))
            .unwrap();
    bytes[100] ^= 1;
    std::fs::write(dir.join("c.bin"), &bytes).unwrap();
    let e = DelSurrogate::open(&dir.join("c.bin")).unwrap_err();
    assert!(matches!(e, SurrogateError::Blob { .. }), "{e}");
    assert!(e.to_string().contains("checksum"), "{e}");
}

/// The surrogate where the reward uses it: rows recorded by `sim surrogate-check` (the
/// paper's case on held-out boxes, `docs/loads.md`; every 20th control step of the first
/// three boxes, baseline and 16 yaw settings) hold the surrogate's inputs and the rainflow
/// DEL. The shipped file must reproduce the recorded estimates (the table was made with it)
/// and, on this subset, keep its max-to-max Delta close to the rainflow Delta.
#[test]
fn shipped_surrogate_tracks_the_rainflow_delta_on_recorded_check_rows() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let s = DelSurrogate::open(&dir.join("del_surrogate.bin")).expect("surrogate loads");
    let text = std::fs::read_to_string(dir.join("del_surrogate_check.csv")).unwrap();
    let (stats, worst_rel) =
        wakesteer_sim::loads::check::agreement_from_rows(&text, &s).expect("rows parse");
    assert!(
        worst_rel < 1e-3,
        "shipped surrogate differs from the recorded one by {worst_rel}"
    );
    assert_eq!(stats.len(), 2, "both conditions recorded");
    for ((ws, ti), st) in stats {
        assert!(
            st.mean_abs_diff_pp <= SUBSET_MEAN_PP && st.worst_abs_diff_pp <= SUBSET_WORST_PP,
            "{ws} m/s TI {ti}: {st:?}"
        );
        assert!(
            st.worst_del_pct <= SUBSET_DEL_PCT,
            "{ws} m/s TI {ti}: {st:?}"
        );
    }
}

// The recorded subset's own figures (`sim surrogate-check --surrogate
// sim/data/del_surrogate.bin --from-rows sim/data/del_surrogate_check.csv`) are
// 3.66 / 8.20 pp / 7.4 % at 8 m/s and 2.31 / 6.64 pp / 6.5 % at 10 m/s (the full table:
// 2.69 / 6.49 / 4.9 and 2.07 / 4.71 / 3.3); the bounds sit about 1 unit above the worse of
// the two, so a refit that moves the surrogate away from the rainflow DEL fails here (the
// paper-input surrogate shipped before scored 3.9 / 12.3 pp / 17.0 % on its subset at
// 10 m/s, the single-upstream-rotor one 30-40 pp on the full table).
const SUBSET_MEAN_PP: f64 = 4.7;
const SUBSET_WORST_PP: f64 = 9.2;
const SUBSET_DEL_PCT: f64 = 8.5;

/// A surrogate file of `members` one-layer networks on `inputs` features, member m returning
/// feature m (so the ensemble's estimate is the mean of the first `members` features).
fn picker_surrogate(inputs: usize, members: usize) -> DelSurrogate {
    use wakesteer_export::{
        paper_header, Activation, ActorSpec, LayerSpec, PolicySpec, Provenance,
    };
    let provenance = Provenance {
        source: wakesteer_export::Source::SurrogateFit,
        config_hash: 0,
        seed: 0,
        train_steps: 0,
        delta_max_pct: None,
    };
    let mut header = paper_header(members as u8, 1, provenance);
    header.input_dim = inputs as u8;
    header.kind = wakesteer_export::BlobKind::DelSurrogate;
    let actors = (0..members)
        .map(|m| ActorSpec {
            turbine: m as u8,
            layers: vec![LayerSpec {
                inputs,
                outputs: 1,
                activation: Activation::Identity,
                weights: (0..inputs)
                    .map(|k| if k == m { 1.0 } else { 0.0 })
                    .collect(),
                bias: vec![0.0],
            }],
        })
        .collect();
    let blob = wakesteer_export::build_blob(&PolicySpec { header, actors }).unwrap();
    DelSurrogate::from_aligned(wakesteer_export::AlignedBytes::new(&blob)).unwrap()
}

#[test]
fn ensembles_average_and_paper_input_files_read_the_first_nine_features() {
    let x: [f32; SURROGATE_INPUTS] = std::array::from_fn(|k| 100.0 * (k + 1) as f32);
    let three = picker_surrogate(SURROGATE_INPUTS, 3);
    assert_eq!(three.members(), 3);
    assert!(
        (three.predict(&x) - 200.0).abs() < 1e-9,
        "mean of 100, 200, 300"
    );
    // A 9-input file ignores the ambient and asymmetry features, an 11-input one the
    // asymmetry features.
    let nine = picker_surrogate(9, 1);
    assert_eq!(nine.input_dim(), 9);
    let eleven = picker_surrogate(11, 1);
    assert_eq!(eleven.input_dim(), 11);
    let mut y = x;
    y[9] = -5.0;
    y[10] = 7.0;
    assert_eq!(nine.predict(&x), nine.predict(&y));
    assert!((nine.predict(&x) - 100.0).abs() < 1e-9);
    let mut z = x;
    z[11] = -5.0;
    z[12] = 7.0;
    assert_eq!(eleven.predict(&x), eleven.predict(&z));
    // Load-case files name the ambient features ws_ms and ti.
    use wakesteer_sim::loads::surrogate::feature_column_index;
    let header = ["case", "ws_ms", "ti", "yaw_deg"];
    assert_eq!(feature_column_index(&header, "ambient_ws_ms"), Some(1));
    assert_eq!(feature_column_index(&header, "ambient_ti"), Some(2));
    assert_eq!(feature_column_index(&header, "yaw_deg"), Some(3));
    assert_eq!(feature_column_index(&header, "ws_left"), None);
    let rows_header = ["ws_ms", "ti", "ambient_ws_ms", "ambient_ti"];
    assert_eq!(feature_column_index(&rows_header, "ambient_ti"), Some(3));
}
