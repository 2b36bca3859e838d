//! How much of the Rust products' rate depends on finding their operands in L2: the
//! forward's 256^3 product (bias start, ReLU finish, A and B row-major and read in place)
//! run six times in turn, one per group as the critics' grouped products run, with every
//! group's A, B and C distinct (as in the update, where each comes from L3), or with some of
//! them shared by all six (shared ones stay in L2 after the first). "All shared" is the
//! reference product of `trainer bench`: one set of matrices, repeated.
//!
//! ```text
//! source scripts/libtorch-env.sh
//! cargo run --release -p wakesteer-trainer --example operand_warmth
//! ```

use std::time::Instant;
use wakesteer_trainer::fma_gemm::{group_gemm, Finish, Layout, Start};

/// `groups` matrices of `len` values each, the first at a 64-byte boundary (as libtorch
/// places tensors): the storage and the offset of the first value.
fn matrices(groups: usize, len: usize, seed: usize) -> (Vec<f32>, usize) {
    let v: Vec<f32> = (0..groups * len + 16)
        .map(|i| (((i + seed) * 7919) % 1000) as f32 / 1000.0 - 0.3)
        .collect();
    let off = v.as_ptr().align_offset(64);
    (v, off)
}

fn main() {
    wakesteer_trainer::portable_kernels();
    tch::set_num_threads(1);
    let (n, groups) = (256usize, 6usize);
    let len = n * n;
    let (a, oa) = matrices(groups, len, 1);
    let (b, ob) = matrices(groups, len, 2);
    let (mut c, oc) = matrices(groups, len, 3);
    let bias = vec![0.01f32; n];
    let modes: [(&str, bool, bool, bool); 5] = [
        (
            "every group's A, B, C distinct (the update)",
            false,
            false,
            false,
        ),
        ("A shared", true, false, false),
        ("B shared", false, true, false),
        ("A and B shared", true, true, false),
        ("all shared (the reference)", true, true, true),
    ];
    let mut rates = Vec::new();
    for (name, share_a, share_b, share_c) in modes {
        let mut secs: Vec<f64> = (0..7)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..40 {
                    for g in 0..groups {
                        let at = |shared: bool| if shared { 0 } else { g * len };
                        let (ia, ib, ic) = (oa + at(share_a), ob + at(share_b), oc + at(share_c));
                        group_gemm(
                            &mut c[ic..ic + len],
                            &a[ia..ia + len],
                            Layout::RowMajor,
                            &b[ib..ib + len],
                            Layout::RowMajor,
                            (1, n, n, n),
                            Start::Bias(&bias),
                            Finish::Relu,
                        );
                    }
                }
                t.elapsed().as_secs_f64() / (40 * groups) as f64
            })
            .collect();
        secs.sort_by(f64::total_cmp);
        let rate = 2.0 * (n * n * n) as f64 / secs[3] / 1e9;
        rates.push(rate);
        println!("{name:45} {rate:6.1} GFLOP/s (median of 7)");
    }
    println!(
        "distinct operands: {:.0} % of the reference's rate",
        100.0 * rates[0] / rates[4]
    );
}
