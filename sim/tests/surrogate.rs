//! The shipped DEL surrogate (`sim/data/del_surrogate.bin`, made by `make surrogate`) loads in
//! pure Rust, reproduces the predictions recorded when it was fitted, and predicts the
//! held-out load cases within its stated error (held-out mean |error| 9.4 %, checked < 12 %).

use std::path::Path;
use wakesteer_sim::loads::surrogate::{DelSurrogate, SURROGATE_INPUTS};

#[test]
fn shipped_surrogate_predicts_held_out_cases_within_its_stated_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let s = DelSurrogate::open(&dir.join("del_surrogate.bin")).expect("surrogate loads");
    let text = std::fs::read_to_string(dir.join("del_surrogate_holdout.csv")).unwrap();
    let mut lines = text.lines();
    let cols: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |n: &str| cols.iter().position(|c| *c == n).unwrap();
    let feats = wakesteer_sim::loads::surrogate::FEATURE_NAMES;
    let (mut err_sum, mut n) = (0.0, 0);
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let x: [f32; SURROGATE_INPUTS] = std::array::from_fn(|k| v[at(feats[k])] as f32);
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
    assert!(mare < 0.12, "held-out mean |error| {mare}");
}

#[test]
fn surrogate_rejects_a_policy_blob_and_a_corrupt_file() {
    let dir = std::env::temp_dir().join(format!("wakesteer-sur-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let policy =
        wakesteer_export::build_blob(&wakesteer_export::synthetic::synthetic_policy(1, 1, &[4]))
            .unwrap();
    std::fs::write(dir.join("p.bin"), &policy).unwrap();
    assert!(DelSurrogate::open(&dir.join("p.bin"))
        .unwrap_err()
        .contains("not a DEL surrogate"));
    let mut bytes =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/del_surrogate.bin"))
            .unwrap();
    bytes[100] ^= 1;
    std::fs::write(dir.join("c.bin"), &bytes).unwrap();
    assert!(DelSurrogate::open(&dir.join("c.bin"))
        .unwrap_err()
        .contains("checksum"));
}
