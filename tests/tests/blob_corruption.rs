//! Every truncation and every single-bit flip of a valid blob is rejected with an error value
//! (exhaustive for a small blob, proptest for the paper-sized one); each malformed-but-CRC-valid
//! blob gets its own typed error.

use proptest::prelude::*;
use wakesteer_export::{build_blob, encode_unchecked, synthetic, AlignedBytes, PolicySpec};
use wakesteer_runtime::{BlobError, Policy};
use wakesteer_tests::small_policy_spec;

fn parse(bytes: &[u8]) -> Result<(), BlobError> {
    let a = AlignedBytes::new(bytes);
    Policy::from_bytes(a.as_bytes()).map(|_| ())
}

#[test]
fn every_truncation_of_a_small_blob_is_rejected() {
    let blob = build_blob(&small_policy_spec(3)).unwrap();
    assert!(parse(&blob).is_ok());
    for len in 0..blob.len() {
        let e = parse(&blob[..len]).expect_err("truncated blob accepted");
        assert!(matches!(e, BlobError::Truncated { .. }), "len {len}: {e:?}");
    }
}

#[test]
fn every_bit_flip_of_a_small_blob_is_rejected() {
    let blob = build_blob(&small_policy_spec(3)).unwrap();
    let mut copy = blob.clone();
    for bit in 0..blob.len() * 8 {
        copy[bit / 8] ^= 1 << (bit % 8);
        assert!(parse(&copy).is_err(), "flip of bit {bit} accepted");
        copy[bit / 8] ^= 1 << (bit % 8);
    }
    eprintln!(
        "{} single-bit flips of a {}-byte blob rejected",
        blob.len() * 8,
        blob.len()
    );
}

#[test]
fn appended_bytes_are_rejected() {
    let mut blob = build_blob(&small_policy_spec(3)).unwrap();
    blob.push(0);
    assert_eq!(parse(&blob), Err(BlobError::TrailingBytes { extra: 1 }));
}

fn spec_with(f: impl FnOnce(&mut PolicySpec)) -> Vec<u8> {
    let mut s = small_policy_spec(5);
    f(&mut s);
    encode_unchecked(&s).unwrap()
}

#[test]
fn malformed_contents_get_typed_errors() {
    let blob = build_blob(&small_policy_spec(5)).unwrap();
    let mut b = blob.clone();
    b[0] = b'X';
    assert!(matches!(parse(&b), Err(BlobError::BadMagic(_))));
    let mut b = blob.clone();
    b[4] = 2;
    assert_eq!(parse(&b), Err(BlobError::UnsupportedVersion(2)));
    let mut b = blob.clone();
    let n = b.len();
    b[n - 1] ^= 0xff;
    assert!(matches!(parse(&b), Err(BlobError::ChecksumMismatch { .. })));

    // w[0][3] of a 6-input layer sits at index 12 (4-row blocks interleaved by input).
    let b = spec_with(|s| s.actors[1].layers[0].weights[3] = f32::NAN);
    assert_eq!(
        parse(&b),
        Err(BlobError::NonFiniteWeight {
            actor: 1,
            layer: 0,
            index: 12
        })
    );
    let b = spec_with(|s| s.actors[0].layers[1].bias[0] = f32::INFINITY);
    assert_eq!(
        parse(&b),
        Err(BlobError::NonFiniteWeight {
            actor: 0,
            layer: 1,
            index: 32
        })
    );
    let b = spec_with(|s| s.actors[1].turbine = 7);
    assert_eq!(
        parse(&b),
        Err(BlobError::UnknownTurbine {
            turbine: 7,
            n_turbines: 2
        })
    );
    let b = spec_with(|s| s.actors[1].turbine = 0);
    assert_eq!(parse(&b), Err(BlobError::DuplicateTurbine(0)));
    let b = spec_with(|s| s.header.yaw_min_deg = 40.0);
    assert!(matches!(parse(&b), Err(BlobError::BadHeader(_))));
    let b = spec_with(|s| s.header.action_mode = 9);
    assert_eq!(parse(&b), Err(BlobError::UnknownActionMode(9)));
    let b = spec_with(|s| s.header.window_len = 1000);
    assert!(matches!(
        parse(&b),
        Err(BlobError::CapacityExceeded {
            what: "window_len",
            ..
        })
    ));
    // Layers that do not chain: drop the middle layer.
    let b = spec_with(|s| {
        s.actors[0].layers.remove(1);
    });
    assert!(matches!(
        parse(&b),
        Err(BlobError::InconsistentShape {
            actor: 0,
            layer: 1,
            ..
        })
    ));
    // Too wide for the compiled capacity.
    let wide = synthetic::synthetic_policy(1, 1, &[300]);
    assert!(matches!(
        parse(&encode_unchecked(&wide).unwrap()),
        Err(BlobError::CapacityExceeded {
            what: "layer width",
            value: 300,
            ..
        })
    ));
    // Too many layers.
    let deep = synthetic::synthetic_policy(1, 1, &[4, 4, 4, 4]);
    assert!(matches!(
        parse(&encode_unchecked(&deep).unwrap()),
        Err(BlobError::CapacityExceeded { what: "layers", .. })
    ));
    // Unaligned in memory: the same bytes one byte into a buffer.
    let a = AlignedBytes::new(&[&[0u8][..], &blob].concat());
    assert!(matches!(
        Policy::from_bytes(&a.as_bytes()[1..]),
        Err(BlobError::Misaligned { .. })
    ));
}

#[test]
fn stored_weights_equal_the_given_ones_bit_for_bit() {
    let spec = synthetic::paper_synthetic_policy(11);
    let blob = build_blob(&spec).unwrap();
    let a = AlignedBytes::new(&blob);
    let p = Policy::from_bytes(a.as_bytes()).unwrap();
    assert_eq!(p.header(), &spec.header);
    for (view, given) in p.actors().iter().zip(&spec.actors) {
        assert_eq!(view.turbine, given.turbine);
        for (l, g) in view.layers.iter().zip(&given.layers) {
            for o in 0..g.outputs {
                for i in 0..g.inputs {
                    assert_eq!(
                        l.weight(o, i).unwrap().to_bits(),
                        g.weights[o * g.inputs + i].to_bits()
                    );
                }
            }
            assert_eq!(l.weights.len(), g.weights.len());
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(l.bias), bits(&g.bias));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn paper_sized_blob_rejects_random_truncations_and_bit_flips(cut in 0.0f64..1.0, flip in 0.0f64..1.0) {
        thread_local! {
            static BLOB: Vec<u8> = build_blob(&synthetic::paper_synthetic_policy(2)).unwrap();
        }
        BLOB.with(|blob| {
            let len = (cut * blob.len() as f64) as usize;
            prop_assert!(parse(&blob[..len]).is_err());
            let bit = (flip * (blob.len() * 8) as f64) as usize;
            let mut c = blob.clone();
            c[bit / 8] ^= 1 << (bit % 8);
            prop_assert!(parse(&c).is_err());
            Ok(())
        })?;
    }
}
