//! `G` small MLPs side by side (one per agent, or per critic of every agent), their
//! forward pass and their backward pass written out: the hidden products are libtorch's
//! batched matrix products (`baddbmm` / `bmm` over `[G, B, in] x [G, in, out]`), the rest
//! (the narrow heads, the ReLU backward fused with the bias gradients) one Rust pass each
//! (`group_kernels.rs`). Written out rather than left to autograd because autograd's
//! graph, its separate element-wise passes and its gradient accumulation cost a third of
//! an update beside the products (`docs/trainer.md`, *Where the time goes*); the gradients
//! are the same quantities (checked against autograd in this file's tests).
//!
//! Layers: weights `[G, in, out]` (the transpose of `nn.Linear`'s `[out, in]`), bias
//! `[G, 1, out]`, ReLU between layers, none after the last.

use crate::group_kernels as k;
use tch::{Kind, Tensor};

/// Which code computes the wide layers' products: 0 not chosen yet, 1 Rust, 2 MKL.
static PRODUCTS: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Whether the wide layers' products run in Rust (`fma_gemm.rs`, the default) rather than
/// through libtorch's `bmm` (MKL). `WAKESTEER_PRODUCTS=mkl` picks MKL for the process, and
/// [`set_rust_products`] for what follows (`trainer bench` times both); the bits differ.
pub fn rust_products() -> bool {
    use std::sync::atomic::Ordering;
    match PRODUCTS.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let rust = std::env::var("WAKESTEER_PRODUCTS").map_or(true, |v| v != "mkl");
            PRODUCTS.store(if rust { 1 } else { 2 }, Ordering::Relaxed);
            rust
        }
    }
}

/// Choose the Rust products (`true`) or MKL's for the updates that follow.
pub fn set_rust_products(rust: bool) {
    PRODUCTS.store(
        if rust { 1 } else { 2 },
        std::sync::atomic::Ordering::Relaxed,
    );
}

/// `G` linear layers side by side, each slice initialised as PyTorch's `nn.Linear` (and so
/// CleanRL): uniform in +-1/sqrt(fan_in).
pub struct GroupLinear {
    /// Weights, `[G, in, out]`.
    pub w: Tensor,
    /// Bias, `[G, 1, out]`.
    pub b: Tensor,
}

/// Widest layer computed by the Rust head kernels instead of a matrix product: MKL's
/// batched product with N <= 2 (and its backward, an outer product with K <= 2) runs at
/// 2-5 GFLOP/s here, 6-10 times slower than the same sums done element-wise.
const NARROW: i64 = 2;

impl GroupLinear {
    fn new(groups: i64, inputs: i64, outputs: i64) -> Self {
        let bound = 1.0 / (inputs as f64).sqrt();
        let uniform = |shape: &[i64]| {
            let mut t = Tensor::empty(shape, (Kind::Float, tch::Device::Cpu));
            let _ = t.uniform_(-bound, bound);
            t.set_requires_grad(true)
        };
        let w = uniform(&[groups, inputs, outputs]);
        let b = uniform(&[groups, 1, outputs]);
        GroupLinear { w, b }
    }

    fn narrow(&self) -> bool {
        self.w.size()[2] <= NARROW
    }

    /// `b + x w` per group, `x [G, B, in] -> [G, B, out]`, and the ReLU after it when
    /// `relu`, without autograd.
    fn forward(&self, x: &Tensor, relu: bool) -> Tensor {
        if self.narrow() {
            let mut y = k::head_forward(x, &self.w, &self.b);
            if relu {
                let _ = y.relu_();
            }
            y
        } else if rust_products() {
            k::linear_forward(x, &self.w, &self.b, relu)
        } else {
            let mut z = x.bmm(&self.w.detach());
            k::add_bias_relu(&mut z, &self.b, relu);
            z
        }
    }

    /// The same through autograd's operators (the reference the tests check the written
    /// out backward against).
    #[cfg(test)]
    fn forward_autograd(&self, x: &Tensor) -> Tensor {
        self.b.baddbmm(x, &self.w, 1.0, 1.0)
    }
}

/// What a forward pass keeps for the backward pass: every layer's input.
pub struct Trace {
    inputs: Vec<Tensor>,
}

/// What the backward pass returns.
pub struct Grads {
    /// Per layer, input first: the weight and bias gradients (empty when not asked for).
    pub params: Vec<(Tensor, Tensor)>,
    /// One column of the network's input gradient `[G, B, 1]`, when asked for.
    pub input_column: Option<Tensor>,
}

/// A stack of group-linear layers with ReLU between them (none after the last).
pub struct GroupMlp {
    /// The layers, input first.
    pub layers: Vec<GroupLinear>,
}

impl GroupMlp {
    /// Layers of the given widths (input first) for `groups` networks.
    pub fn new(groups: i64, widths: &[i64]) -> Self {
        GroupMlp {
            layers: widths
                .windows(2)
                .map(|w| GroupLinear::new(groups, w[0], w[1]))
                .collect(),
        }
    }

    /// The output `[G, B, out]` for `x [G, B, in]`, and what [`GroupMlp::backward`] needs.
    pub fn run_traced(&self, x: &Tensor) -> (Tensor, Trace) {
        let _guard = tch::no_grad_guard();
        let last = self.layers.len() - 1;
        let mut inputs = Vec::with_capacity(self.layers.len());
        let mut h = x.shallow_clone();
        for (i, l) in self.layers.iter().enumerate() {
            let z = l.forward(&h, i < last);
            inputs.push(h);
            h = z;
        }
        (h, Trace { inputs })
    }

    /// The same output through autograd (for the tests' reference).
    #[cfg(test)]
    pub(crate) fn run_autograd(&self, x: &Tensor) -> Tensor {
        let last = self.layers.len() - 1;
        let mut h = x.shallow_clone();
        for (i, l) in self.layers.iter().enumerate() {
            h = l.forward_autograd(&h);
            if i < last {
                h = h.relu();
            }
        }
        h
    }

    /// Back-propagate `d_out [G, B, out]` (the loss's gradient at the output) through the
    /// pass `trace` recorded: every layer's weight and bias gradients with `weight_grads`,
    /// and with `input_column = Some(c)` the gradient at input column `c`.
    pub fn backward(
        &self,
        trace: &Trace,
        d_out: &Tensor,
        weight_grads: bool,
        input_column: Option<usize>,
    ) -> Grads {
        let _guard = tch::no_grad_guard();
        let n = self.layers.len();
        let mut params: Vec<(Tensor, Tensor)> = Vec::with_capacity(n);
        // `dz`: the gradient at layer i's output (before the ReLU above it is applied when
        // i < n - 1, i.e. already masked); `db`: its batch sums when already computed.
        let mut dz = d_out.contiguous();
        let mut db: Option<Tensor> = None;
        let mut input_col = None;
        for i in (0..n).rev() {
            let l = &self.layers[i];
            let a = &trace.inputs[i];
            let w = l.w.detach();
            if l.narrow() && i > 0 {
                let g = k::head_backward(a, &w, &dz, weight_grads);
                if let Some(p) = g.weights {
                    params.push(p);
                }
                dz = g.below;
                db = g.below_bias;
                continue;
            }
            let rust = rust_products();
            if weight_grads {
                let dw = if rust {
                    k::weight_grad(a, &dz)
                } else {
                    a.transpose(1, 2).bmm(&dz)
                };
                let bias = match db.take() {
                    Some(b) => b,
                    None => k::batch_sums(&dz),
                };
                params.push((dw, bias));
            }
            if i > 0 && rust {
                let below = k::input_grad_masked(&dz, &w, a);
                db = weight_grads.then(|| k::batch_sums(&below));
                dz = below;
            } else if i > 0 {
                let mut below = dz.bmm(&w.transpose(1, 2));
                db = k::relu_backward(&mut below, a, weight_grads);
                dz = below;
            } else if let Some(c) = input_column {
                input_col = Some(k::input_column_grad(&dz, &w, c));
            }
        }
        params.reverse();
        Grads {
            params,
            input_column: input_col,
        }
    }

    /// Every parameter tensor, named `<prefix>.fc<k>.{w,b}`, in layer order.
    pub fn named(&self, prefix: &str) -> Vec<(String, Tensor)> {
        let mut out = Vec::new();
        for (k, l) in self.layers.iter().enumerate() {
            out.push((format!("{prefix}.fc{}.w", k + 1), l.w.shallow_clone()));
            out.push((format!("{prefix}.fc{}.b", k + 1), l.b.shallow_clone()));
        }
        out
    }

    /// Overwrite every parameter with `src`'s (same shapes), without gradient tracking.
    pub fn copy_from(&mut self, src: &GroupMlp) {
        tch::no_grad(|| {
            for (d, s) in self.layers.iter_mut().zip(&src.layers) {
                d.w.copy_(&s.w);
                d.b.copy_(&s.b);
            }
        });
    }
}

/// `[(w, b), ...]` flattened in the order of [`GroupMlp::named`].
pub fn flatten(params: Vec<(Tensor, Tensor)>) -> Vec<Tensor> {
    params.into_iter().flat_map(|(w, b)| [w, b]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Tensor, b: &Tensor, what: &str) {
        let err = (a - b).abs().max().double_value(&[]);
        let size = b.abs().max().double_value(&[]).max(1e-6);
        assert!(
            err <= 2e-5 * size,
            "{what}: largest difference {err:e} at size {size:e}"
        );
    }

    /// The written-out backward gives autograd's gradients (weights, biases and an input
    /// column), for a wide and a narrow head, on one and two libtorch threads, and the same bits on
    /// both.
    #[test]
    fn the_written_out_backward_is_autograds() {
        for outputs in [1i64, 2, 5] {
            tch::manual_seed(3);
            let net = GroupMlp::new(3, &[7, 32, 32, outputs]);
            let x = Tensor::randn([3, 16, 7], (Kind::Float, tch::Device::Cpu));
            let d_out = Tensor::randn([3, 16, outputs], (Kind::Float, tch::Device::Cpu));
            let xg = x.copy().set_requires_grad(true);
            let y = net.run_autograd(&xg);
            let mut vars: Vec<Tensor> = net.named("n").into_iter().map(|(_, t)| t).collect();
            vars.push(xg.shallow_clone());
            let reference =
                Tensor::run_backward(&[(&y * &d_out).sum(Kind::Float)], &vars, false, false);
            let mut bits = Vec::new();
            for threads in [1, 2] {
                tch::set_num_threads(threads);
                let (out, trace) = net.run_traced(&x);
                close(&out, &y.detach(), "forward");
                let g = net.backward(&trace, &d_out, true, Some(6));
                let flat = flatten(g.params);
                for (i, (m, r)) in flat.iter().zip(&reference).enumerate() {
                    close(m, r, &format!("outputs {outputs}, parameter {i}"));
                }
                let col = g.input_column.expect("asked for");
                close(&col, &reference[6].narrow(2, 6, 1), "input column");
                let pieces: Vec<Tensor> =
                    flat.iter().chain([&col]).map(|t| t.reshape([-1])).collect();
                let all = Tensor::cat(&pieces, 0);
                let mut v = vec![0f32; all.numel()];
                let len = v.len();
                all.copy_data(&mut v, len);
                bits.push(v.into_iter().map(f32::to_bits).collect::<Vec<_>>());
            }
            assert!(
                bits[0] == bits[1],
                "outputs {outputs}: thread count changed bits"
            );
            // Without weight gradients: only the input column.
            let (_, trace) = net.run_traced(&x);
            let g = net.backward(&trace, &d_out, false, Some(6));
            assert!(g.params.is_empty());
            close(
                &g.input_column.unwrap(),
                &reference[6].narrow(2, 6, 1),
                "input column alone",
            );
        }
    }
}
