//! Every blob the repository ships, fed to every reader: the yaw controller
//! (`Controller::new`) and the DEL surrogate reader (`DelSurrogate::from_aligned`). Each is
//! accepted by the reader of its kind and refused by the other with the named error, as
//! shipped (format v1, kind inferred) and re-encoded as v2 (kind stored).

use std::path::{Path, PathBuf};
use wakesteer_export::{build_blob, spec_of, AlignedBytes, BlobKind};
use wakesteer_runtime::{Controller, ControllerError, Policy};
use wakesteer_sim::loads::surrogate::{DelSurrogate, SurrogateError};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `*.bin` files under `dir`, recursively (skipping build output).
fn bins(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        let name = e.file_name();
        if p.is_dir() && name != "target" && name != "runs" {
            bins(&p, out);
        } else if p.extension().is_some_and(|x| x == "bin") {
            out.push(p);
        }
    }
}

/// Checks one blob against both readers; returns its kind.
fn check(name: &str, bytes: &[u8]) -> BlobKind {
    let a = AlignedBytes::new(bytes);
    let p = Policy::from_bytes(a.as_bytes()).unwrap_or_else(|e| panic!("{name}: {e}"));
    let sur = DelSurrogate::from_aligned(a.clone());
    let kind = p.kind();
    match kind {
        BlobKind::YawPolicy => {
            for actor in p.actors() {
                Controller::new(&p, actor.turbine)
                    .unwrap_or_else(|e| panic!("{name}: turbine {}: {e}", actor.turbine));
            }
            assert!(
                matches!(sur, Err(SurrogateError::NotASurrogate { .. })),
                "{name}: the surrogate reader took a policy: {sur:?}"
            );
        }
        BlobKind::DelSurrogate => {
            let s = sur.unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.members(), p.actors().len());
            for actor in p.actors() {
                assert_eq!(
                    Controller::new(&p, actor.turbine).err(),
                    Some(ControllerError::NotAPolicy {
                        kind: BlobKind::DelSurrogate,
                        input_dim: p.header().input_dim,
                    }),
                    "{name}: the controller took a surrogate"
                );
            }
        }
        other => panic!("{name}: unexpected kind {other:?}"),
    }
    kind
}

#[test]
fn every_shipped_blob_is_accepted_by_its_reader_and_refused_by_the_other() {
    let mut files = Vec::new();
    for dir in [
        "sim/data",
        "reports",
        "tests/fixtures",
        "firmware-example/data",
    ] {
        bins(&repo().join(dir), &mut files);
    }
    files.sort();
    let (mut policies, mut surrogates) = (0, 0);
    for f in &files {
        let name = f.strip_prefix(repo()).unwrap_or(f).display().to_string();
        let bytes = std::fs::read(f).unwrap();
        let kind = check(&name, &bytes);
        // The same contents as v2, where the kind is stored rather than inferred.
        let a = AlignedBytes::new(&bytes);
        let v2 = build_blob(&spec_of(&Policy::from_bytes(a.as_bytes()).unwrap())).unwrap();
        assert_eq!(check(&format!("{name} as v2"), &v2), kind);
        match kind {
            BlobKind::YawPolicy => policies += 1,
            _ => surrogates += 1,
        }
        eprintln!("{name}: {kind:?}");
    }
    // What the repository ships today: the DEL surrogate, five study policies, two v1
    // fixtures. Fewer files means the search above lost some.
    assert!(surrogates >= 1 && policies >= 7, "{files:?}");
    assert!(files
        .iter()
        .any(|f| f.ends_with("sim/data/del_surrogate.bin")));
}

/// The controller goes by the kind, not only the shape: a v2 DEL surrogate with six inputs
/// is refused as not a policy, and the surrogate reader refuses it by its input count.
#[test]
fn a_six_input_surrogate_is_refused_by_the_controller_by_its_kind() {
    let mut spec = wakesteer_tests::small_policy_spec(4);
    spec.header.kind = BlobKind::DelSurrogate;
    let blob = build_blob(&spec).unwrap();
    let a = AlignedBytes::new(&blob);
    let p = Policy::from_bytes(a.as_bytes()).unwrap();
    assert_eq!(
        Controller::new(&p, 0).err(),
        Some(ControllerError::NotAPolicy {
            kind: BlobKind::DelSurrogate,
            input_dim: 6
        })
    );
    assert!(matches!(
        DelSurrogate::from_aligned(a.clone()),
        Err(SurrogateError::NotASurrogate { .. })
    ));
}
