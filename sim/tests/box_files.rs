//! Box files: round trips through the wakesteer format (memory-mapped) and HAWC2 files, and
//! typed errors for truncated or corrupted files; the cache reuses what is on disk.

use wakesteer_sim::pool::{self, BoxSpec};
use wakesteer_sim::turbulence_box::BoxError;
use wakesteer_sim::{BoxGrid, TurbulenceBox};

fn spec() -> BoxSpec {
    BoxSpec {
        grid: BoxGrid {
            nx: 64,
            ny: 16,
            nz: 8,
            dx: 3.0,
            dy: 4.0,
            dz: 5.0,
        },
        ..BoxSpec::paper(10.0, 0.05)
    }
}

fn bits(b: &TurbulenceBox) -> Vec<u32> {
    b.data().iter().map(|v| v.to_bits()).collect()
}

#[test]
fn wakesteer_box_file_round_trip_and_errors() {
    let dir = tempdir("wsbox");
    let b = spec().generate(4);
    let path = dir.join("a.wsbox");
    b.write(&path).unwrap();
    let r = TurbulenceBox::open(&path, true).unwrap();
    assert_eq!(bits(&b), bits(&r));
    assert_eq!(b.grid(), r.grid());
    assert_eq!(b.meta(), r.meta());
    // Sampling at grid points returns the stored values; between points it interpolates.
    let g = *r.grid();
    let v = r.sample(1, 5.0 * g.dx, 3.0 * g.dy, 2.0 * g.dz);
    assert_eq!(v as f32, r.component(1)[(5 * g.ny + 3) * g.nz + 2]);
    // Periodic in x.
    assert_eq!(
        r.sample(0, 1.5, 2.0, 3.0),
        r.sample(0, 1.5 + g.lx(), 2.0, 3.0)
    );

    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(dir.join("t.wsbox"), &bytes[..bytes.len() - 7]).unwrap();
    assert!(matches!(
        TurbulenceBox::open(&dir.join("t.wsbox"), false),
        Err(BoxError::Format(_))
    ));
    let mut bad = bytes.clone();
    let n = bad.len();
    bad[n - 10] ^= 0x40;
    std::fs::write(dir.join("c.wsbox"), &bad).unwrap();
    assert!(matches!(
        TurbulenceBox::open(&dir.join("c.wsbox"), true),
        Err(BoxError::Checksum { .. })
    ));
    std::fs::write(dir.join("m.wsbox"), b"not a box at all, definitely not").unwrap();
    assert!(TurbulenceBox::open(&dir.join("m.wsbox"), false).is_err());
}

#[test]
fn hawc2_round_trip() {
    let dir = tempdir("hawc2");
    let b = spec().generate(9);
    let paths = b.export_hawc2(&dir, "turb_").unwrap();
    assert_eq!(std::fs::metadata(&paths[0]).unwrap().len(), 4 * 64 * 16 * 8);
    let r = TurbulenceBox::import_hawc2([&paths[0], &paths[1], &paths[2]], *b.grid(), *b.meta())
        .unwrap();
    assert_eq!(bits(&b), bits(&r));
    // Wrong grid: a clear error, not a panic.
    let wrong = BoxGrid {
        nx: 65,
        ..*b.grid()
    };
    assert!(matches!(
        TurbulenceBox::import_hawc2([&paths[0], &paths[1], &paths[2]], wrong, *b.meta()),
        Err(BoxError::Format(_))
    ));
}

#[test]
fn pool_reuses_boxes_on_disk() {
    let dir = tempdir("pool");
    let (a, made_a) = pool::get_or_generate(&dir, &spec(), 1).unwrap();
    let (b, made_b) = pool::get_or_generate(&dir, &spec(), 1).unwrap();
    assert!(made_a && !made_b);
    assert_eq!(bits(&a), bits(&b));
}

/// Two writers generating the same missing box at once (two studies started together on an
/// empty cache) both succeed and leave one whole box and no temporary files.
#[test]
fn writers_of_the_same_box_at_once_both_succeed() {
    let dir = tempdir("pool-race");
    let _ = std::fs::remove_dir_all(&dir);
    let results: Vec<_> = std::thread::scope(|sc| {
        let hs: Vec<_> = (0..4)
            .map(|_| sc.spawn(|| pool::get_or_generate(&dir, &spec(), 3)))
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let first = bits(&results[0].as_ref().unwrap().0);
    for r in &results {
        assert_eq!(bits(&r.as_ref().expect("a writer failed").0), first);
    }
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

fn tempdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("wakesteer-sim-test-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Prefetching reads nothing: anywhere, even outside the box, across its periodic edges, in
/// windows larger than the box or at non-finite coordinates, it neither panics nor changes
/// a sample.
#[test]
fn prefetching_changes_no_sample_anywhere() {
    let b = spec().generate(3);
    let g = *b.grid();
    let points = [
        (0.0, 0.0, 0.0),
        (-1.5 * g.dx, -2.5 * g.dy, -0.5 * g.dz),
        (
            g.nx as f64 * g.dx - 0.1,
            g.ny as f64 * g.dy - 0.1,
            g.nz as f64 * g.dz - 0.1,
        ),
        (1e9, -1e9, 3e7),
    ];
    let before: Vec<[f64; 3]> = points
        .iter()
        .map(|&(x, y, z)| b.sample_uvw(x, y, z))
        .collect();
    for &(x, y, z) in &points {
        b.prefetch(x, y, z);
        b.prefetch_window(x, (y - 50.0, y + 50.0), (z - 50.0, z + 50.0));
        // Wraps through the top and bottom of the box in z, and through its sides in y.
        b.prefetch_window(x, (y - 9.0, y + 30.0), (z - 7.0, z + 12.0));
        b.prefetch_window(x, (y - 1e6, y + 1e6), (z - 1e6, z + 1e6));
        b.prefetch_window(x, (y + 5.0, y - 5.0), (z, z));
    }
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        b.prefetch(v, v, v);
        b.prefetch_window(v, (v, v), (0.0, v));
    }
    let after: Vec<[f64; 3]> = points
        .iter()
        .map(|&(x, y, z)| b.sample_uvw(x, y, z))
        .collect();
    assert_eq!(
        before
            .iter()
            .flatten()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>(),
        after
            .iter()
            .flatten()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    );
}
