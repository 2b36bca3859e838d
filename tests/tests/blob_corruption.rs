//! Every truncation and every single-bit flip of a valid blob is rejected with an error value
//! (exhaustive for small v2 and v1 blobs, proptest for the paper-sized one); each
//! malformed-but-CRC-valid blob gets its own typed error; and every rewrite of a v2 header
//! byte with a recomputed CRC is refused or gives a controller whose commands stay safe.

use proptest::prelude::*;
use wakesteer_export::{
    build_blob, encode_unchecked, encode_v1_unchecked, synthetic, AlignedBytes, BlobKind,
    PolicySpec,
};
use wakesteer_runtime::blob::{CRC32, PREAMBLE_LEN};
use wakesteer_runtime::{BlobError, Controller, Policy, ScadaSample, FORMAT_V1, FORMAT_V2};
use wakesteer_tests::small_policy_spec;

fn parse(bytes: &[u8]) -> Result<(), BlobError> {
    let a = AlignedBytes::new(bytes);
    Policy::from_bytes(a.as_bytes()).map(|_| ())
}

/// The small policy as v2 with a dead band, and as v1 (the old writer).
fn small_v2_with_band() -> Vec<u8> {
    let mut s = small_policy_spec(3);
    s.header.yaw_deadband_deg = 1.25;
    build_blob(&s).unwrap()
}

fn small_v1() -> Vec<u8> {
    encode_v1_unchecked(&small_policy_spec(3)).unwrap()
}

/// Recompute the CRC trailer after editing (the total length field as it now says, if it
/// still fits the buffer; otherwise the edit is left for the parser to refuse).
fn fix_crc(b: &mut [u8]) {
    let total = u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize;
    if total == b.len() && total >= 16 {
        let crc = CRC32.checksum(&b[..total - 4]);
        b[total - 4..].copy_from_slice(&crc.to_le_bytes());
    }
}

#[test]
fn every_truncation_of_a_small_blob_is_rejected() {
    for (name, blob, version) in [
        ("v2", build_blob(&small_policy_spec(3)).unwrap(), FORMAT_V2),
        ("v2 dead band", small_v2_with_band(), FORMAT_V2),
        ("v1", small_v1(), FORMAT_V1),
    ] {
        let a = AlignedBytes::new(&blob);
        assert_eq!(
            Policy::from_bytes(a.as_bytes()).unwrap().format_version(),
            version
        );
        for len in 0..blob.len() {
            let e = parse(&blob[..len]).expect_err("truncated blob accepted");
            assert!(
                matches!(e, BlobError::Truncated { .. }),
                "{name} len {len}: {e:?}"
            );
        }
    }
}

#[test]
fn every_bit_flip_of_a_small_blob_is_rejected() {
    for (name, blob) in [
        ("v2", build_blob(&small_policy_spec(3)).unwrap()),
        ("v2 dead band", small_v2_with_band()),
        ("v1", small_v1()),
    ] {
        let mut copy = blob.clone();
        for bit in 0..blob.len() * 8 {
            copy[bit / 8] ^= 1 << (bit % 8);
            assert!(parse(&copy).is_err(), "{name}: flip of bit {bit} accepted");
            copy[bit / 8] ^= 1 << (bit % 8);
        }
        eprintln!(
            "{name}: {} single-bit flips of a {}-byte blob rejected",
            blob.len() * 8,
            blob.len()
        );
    }
}

/// Past the CRC: every preamble and header byte of a v2 blob with a dead band, set to each
/// of several values with the CRC recomputed, is refused with an error or gives a blob whose
/// controllers keep every command finite, in range and rate-limited on the fault trace.
#[test]
fn every_v2_header_byte_rewritten_behind_a_valid_crc_is_refused_or_safe() {
    let blob = small_v2_with_band();
    let tr = wakesteer_export::trace::synthetic_trace(7, 120, 2);
    // Preamble, the fixed-width header fields, window_len and the observation ranges.
    let header_end = PREAMBLE_LEN + 60;
    let (mut refused, mut accepted) = (0usize, 0usize);
    for at in 0..header_end {
        let orig = blob[at];
        for v in [
            0x00,
            0x01,
            0x02,
            0x03,
            0x7f,
            0x80,
            0xff,
            orig ^ 0x01,
            orig ^ 0x40,
        ] {
            if v == orig {
                continue;
            }
            let mut b = blob.clone();
            b[at] = v;
            fix_crc(&mut b);
            let a = AlignedBytes::new(&b);
            let Ok(p) = Policy::from_bytes(a.as_bytes()) else {
                refused += 1;
                continue;
            };
            accepted += 1;
            let h = *p.header();
            let max_step = h.yaw_rate_deg_s * h.control_interval_s;
            for t in 0..2u8 {
                let Ok(mut c) = Controller::new(&p, t) else {
                    continue;
                };
                let mut prev = c.command_deg();
                for k in 0..tr.len() {
                    let (ws, wd, yaw) = tr.sample(k, t as usize);
                    let s = ScadaSample {
                        wind_speed_ms: ws,
                        wind_direction_deg: wd,
                        yaw_offset_deg: yaw,
                    };
                    let y = c.step(&s).yaw_offset_deg;
                    assert!(
                        y.is_finite()
                            && y >= h.yaw_min_deg
                            && y <= h.yaw_max_deg
                            && (y - prev).abs() <= max_step * (1.0 + 1e-6) + 1e-5,
                        "byte {at} = {v:#04x}: step {k}: {prev} -> {y} ({h:?})"
                    );
                    prev = y;
                }
            }
        }
    }
    assert!(refused > 0 && accepted > 0);
    eprintln!(
        "header rewrites behind a valid CRC: {refused} refused, {accepted} accepted and safe"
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
    for v in [0u8, 3, 0xff] {
        let mut b = blob.clone();
        b[4] = v;
        fix_crc(&mut b);
        assert_eq!(parse(&b), Err(BlobError::UnsupportedVersion(v as u16)));
    }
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
    // v2 header: kind code at blob offset 12, provenance source, dead band.
    for code in [0u8, 3, 0xff] {
        let mut b = blob.clone();
        assert_eq!(b[PREAMBLE_LEN], BlobKind::YawPolicy as u8);
        b[PREAMBLE_LEN] = code;
        fix_crc(&mut b);
        assert_eq!(parse(&b), Err(BlobError::UnknownKind(code)));
    }
    for code in [4u8, 9, 0xff] {
        let s = small_policy_spec(5);
        let mut b = build_blob(&s).unwrap();
        // The source byte follows the header's fixed part: find it by re-encoding with a
        // different source and comparing.
        let mut s2 = s.clone();
        s2.header.provenance.source = wakesteer_export::Source::External;
        let b2 = build_blob(&s2).unwrap();
        let at = (0..b.len()).find(|&i| b[i] != b2[i]).unwrap();
        assert_eq!((b[at], b2[at]), (0, 3), "source byte at {at}");
        b[at] = code;
        fix_crc(&mut b);
        assert_eq!(parse(&b), Err(BlobError::UnknownSource(code)));
        let mut v1 = encode_v1_unchecked(&s).unwrap();
        // v1 has no kind byte and no dead band: the source sits five bytes earlier.
        assert_eq!(v1[at - 5], 0);
        v1[at - 5] = code;
        fix_crc(&mut v1);
        assert_eq!(parse(&v1), Err(BlobError::UnknownSource(code)));
    }
    for band in [-0.5f32, f32::NAN, f32::INFINITY, 60.0, 61.0] {
        let b = spec_with(|s| s.header.yaw_deadband_deg = band);
        assert!(
            matches!(parse(&b), Err(BlobError::BadHeader(_))),
            "dead band {band}"
        );
    }
    let b = spec_with(|s| {
        s.header.action_mode = wakesteer_export::ActionMode::YawChange as u8;
        s.header.yaw_deadband_deg = 2.5; // one whole rate step: the drive could never move
    });
    assert!(matches!(parse(&b), Err(BlobError::BadHeader(_))));
    // A yaw policy must read the 6-feature observation.
    let b = spec_with(|s| {
        s.header.input_dim = 9;
        for a in &mut s.actors {
            a.layers[0] = synthetic::random_layer(
                &mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1),
                9,
                8,
                wakesteer_export::Activation::Relu,
            );
        }
    });
    assert!(matches!(parse(&b), Err(BlobError::BadHeader(_))));
    let b = spec_with(|s| {
        s.header.input_dim = 9;
        s.header.kind = BlobKind::DelSurrogate;
        for a in &mut s.actors {
            a.layers[0] = synthetic::random_layer(
                &mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1),
                9,
                8,
                wakesteer_export::Activation::Relu,
            );
        }
    });
    assert_eq!(parse(&b), Ok(()), "the same networks as a DEL surrogate");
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
