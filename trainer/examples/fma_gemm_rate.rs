//! The Rust products (`fma_gemm.rs`) beside libtorch's (MKL, with `MKL_CBWR=AVX2` as
//! training sets it) on the update's shapes, one thread:
//!
//! ```text
//! source scripts/libtorch-env.sh
//! cargo run --release -p wakesteer-trainer --example fma_gemm_rate
//! ```

use std::time::Instant;
use tch::{Kind, Tensor};
use wakesteer_trainer::fma_gemm::{self, Finish, Layout, Path, Start, View};

fn time(mut f: impl FnMut(), reps: usize) -> f64 {
    for _ in 0..reps / 10 + 2 {
        f();
    }
    let mut t: Vec<f64> = (0..5)
        .map(|_| {
            let s = Instant::now();
            for _ in 0..reps {
                f();
            }
            s.elapsed().as_secs_f64() / reps as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[2]
}

fn main() {
    wakesteer_trainer::portable_kernels();
    tch::set_num_threads(1);
    let n = 256usize;
    let flops = 2.0 * (n * n * n) as f64;
    let a = Tensor::rand([n as i64, n as i64], (Kind::Float, tch::Device::Cpu));
    let b = Tensor::rand([n as i64, n as i64], (Kind::Float, tch::Device::Cpu));
    let out = Tensor::empty([n as i64, n as i64], (Kind::Float, tch::Device::Cpu));
    let mkl = time(
        || {
            let _ = a.mm_out(&out, &b);
        },
        200,
    );
    let mkl_tn = time(
        || {
            let _ = a.tr().mm_out(&out, &b);
        },
        200,
    );
    let mkl_nt = time(
        || {
            let _ = a.mm_out(&out, &b.tr());
        },
        200,
    );
    let mut av = vec![0f32; n * n];
    let mut bv = vec![0f32; n * n];
    a.copy_data(&mut av, n * n);
    b.copy_data(&mut bv, n * n);
    let bias = vec![0.1f32; n];
    let mut c = vec![0f32; n * n];
    println!(
        "MKL (CBWR {:?}): NN {:.1}, TN {:.1}, NT {:.1} GFLOP/s",
        std::env::var("MKL_CBWR").ok(),
        flops / mkl / 1e9,
        flops / mkl_tn / 1e9,
        flops / mkl_nt / 1e9
    );
    for path in [Path::Avx512, Path::Avx2Fma] {
        if !fma_gemm::available(path) {
            continue;
        }
        let mut run = |al: bool, bl: bool, relu: bool| {
            let avw = if al {
                View::transposed(&av, n, n)
            } else {
                View::row_major(&av, n, n)
            };
            let bvw = if bl {
                View::transposed(&bv, n, n)
            } else {
                View::row_major(&bv, n, n)
            };
            let f = if relu { Finish::Relu } else { Finish::Plain };
            let s = if relu {
                Start::Bias(&bias)
            } else {
                Start::Zero
            };
            flops
                / time(
                    || fma_gemm::gemm_cols(path, &mut c, n, avw, bvw, s, f, 0..n),
                    200,
                )
                / 1e9
        };
        println!(
            "{path:?}: NN {:.1}, NN+bias+relu {:.1}, TN {:.1}, NT {:.1} GFLOP/s",
            run(false, false, false),
            run(false, false, true),
            run(true, false, false),
            run(false, true, false)
        );
    }
    let g = 6usize;
    let ga = Tensor::rand(
        [g as i64, n as i64, n as i64],
        (Kind::Float, tch::Device::Cpu),
    );
    let gb = Tensor::rand(
        [g as i64, n as i64, n as i64],
        (Kind::Float, tch::Device::Cpu),
    );
    let mkl_b = time(
        || {
            let _ = ga.bmm(&gb);
        },
        50,
    );
    let mut gav = vec![0f32; g * n * n];
    let mut gbv = vec![0f32; g * n * n];
    ga.copy_data(&mut gav, g * n * n);
    gb.copy_data(&mut gbv, g * n * n);
    let mut gc = vec![0f32; g * n * n];
    let ours = time(
        || {
            fma_gemm::group_gemm(
                &mut gc,
                &gav,
                Layout::RowMajor,
                &gbv,
                Layout::RowMajor,
                (g, n, n, n),
                Start::Zero,
                Finish::Plain,
            )
        },
        50,
    );
    println!(
        "G = {g}: MKL bmm {:.1}, ours {:.1} GFLOP/s",
        g as f64 * flops / mkl_b / 1e9,
        g as f64 * flops / ours / 1e9
    );
}
