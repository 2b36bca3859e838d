//! Time each layer shape of the batched SAC update on its own, and the alternatives for the
//! narrow heads, with `G` groups (3 actors, 6 twin critics) of batch 256 and 256 hidden units.
//! This is what showed that MKL's batched products with one or two output columns (the
//! heads) and their backward run 6-10 times slower than the same sums done element-wise,
//! which the Rust head kernels of `group_kernels.rs` now do:
//!
//! ```text
//! source scripts/libtorch-env.sh
//! cargo build --release -p wakesteer-trainer --example layer_shapes
//! GOMP_SPINCOUNT=20000 target/release/examples/layer_shapes --threads 1
//! ```

use clap::Parser;
use tch::{Kind, Tensor};

#[derive(Parser)]
struct Args {
    /// libtorch threads.
    #[arg(long, default_value_t = 1)]
    threads: i32,
    /// Timed repetitions per shape (after 20 untimed).
    #[arg(long, default_value_t = 300)]
    repeats: u32,
}

fn rand(shape: &[i64]) -> Tensor {
    Tensor::rand(shape, (Kind::Float, tch::Device::Cpu))
}

/// Mean wall time of `f` in microseconds, printed with the rate its `flops` give.
fn time(name: &str, flops: f64, repeats: u32, mut f: impl FnMut() -> Tensor) {
    for _ in 0..20 {
        let _ = f();
    }
    let start = std::time::Instant::now();
    for _ in 0..repeats {
        let _ = f();
    }
    let secs = start.elapsed().as_secs_f64() / f64::from(repeats.max(1));
    println!(
        "  {name:44} {:8.1} us {:7.1} GFLOP/s",
        secs * 1e6,
        flops / secs / 1e9
    );
}

fn main() {
    wakesteer_trainer::portable_kernels();
    wakesteer_trainer::keep_freed_tensors_in_the_heap();
    let args = Args::parse();
    tch::set_num_threads(args.threads);
    let r = args.repeats;
    let (batch, hidden) = (256i64, 256i64);
    let (a, c) = (rand(&[batch, hidden]), rand(&[hidden, hidden]));
    println!("{} libtorch thread(s)", args.threads);
    time(
        "mm 256^3 (the bench's GEMM rate)",
        2.0 * (batch * hidden * hidden) as f64,
        r,
        || a.mm(&c),
    );
    for groups in [3i64, 6] {
        let x = rand(&[groups, batch, hidden]);
        let w = rand(&[groups, hidden, hidden]);
        let bias = rand(&[groups, 1, hidden]);
        let x7 = rand(&[groups, batch, 7]);
        let w7 = rand(&[groups, 7, hidden]);
        let w1 = rand(&[groups, hidden, 1]);
        let b1 = rand(&[groups, 1, 1]);
        let dy1 = rand(&[groups, batch, 1]);
        let flops = |m: i64, k: i64, n: i64| 2.0 * (groups * m * k * n) as f64;
        let sum_dim = |t: Tensor, d: i64| t.sum_dim_intlist([d].as_slice(), true, Kind::Float);
        println!("G = {groups}");
        time("hidden: baddbmm", flops(batch, hidden, hidden), r, || {
            bias.baddbmm(&x, &w, 1.0, 1.0)
        });
        time(
            "hidden backward: dX = dY W^T",
            flops(batch, hidden, hidden),
            r,
            || x.bmm(&w.transpose(1, 2)),
        );
        time(
            "hidden backward: dW = X^T dY",
            flops(hidden, batch, hidden),
            r,
            || x.transpose(1, 2).bmm(&x),
        );
        time(
            "first layer (7 inputs): baddbmm",
            flops(batch, 7, hidden),
            r,
            || bias.baddbmm(&x7, &w7, 1.0, 1.0),
        );
        time(
            "first layer backward: dW",
            flops(7, batch, hidden),
            r,
            || x7.transpose(1, 2).bmm(&x),
        );
        time(
            "head (1 output): baddbmm",
            flops(batch, hidden, 1),
            r,
            || b1.baddbmm(&x, &w1, 1.0, 1.0),
        );
        time(
            "head: element-wise (x * w) summed",
            flops(batch, hidden, 1),
            r,
            || sum_dim(&x * w1.transpose(1, 2), 2) + &b1,
        );
        time(
            "head backward dX: bmm (K = 1)",
            flops(batch, 1, hidden),
            r,
            || dy1.bmm(&w1.transpose(1, 2)),
        );
        time(
            "head backward dX: element-wise",
            flops(batch, 1, hidden),
            r,
            || &dy1 * w1.transpose(1, 2),
        );
        time(
            "head backward dW: bmm (N = 1)",
            flops(hidden, batch, 1),
            r,
            || x.transpose(1, 2).bmm(&dy1),
        );
        time(
            "head backward dW: element-wise",
            flops(hidden, batch, 1),
            r,
            || sum_dim(&x * &dy1, 1),
        );
    }
}
