//! The deterministic actor: dense layers over weights borrowed from the blob.
//!
//! Every output is `sum_i w[o][i] * x[i]` accumulated in index order starting from 0.0, then
//! `+ bias[o]`, then the activation. Outputs are computed four at a time so that the four
//! accumulators stay in FPU registers and each input is loaded once; the blob stores each
//! block of four rows interleaved so that one pointer walks it. Neither changes the order of
//! additions within an output, nor, therefore, any bit of the result.

use crate::MAX_WIDTH;
use serde::{Deserialize, Serialize};

/// Element-wise function applied after a dense layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum Activation {
    /// y = x
    Identity = 0,
    /// y = max(x, 0)
    Relu = 1,
    /// y = tanh(x) (libm)
    Tanh = 2,
}

impl Activation {
    #[inline(always)]
    fn apply(self, x: f32) -> f32 {
        match self {
            Activation::Identity => x,
            // `x > 0` keeps NaN out of the comparison ordering question: NaN -> 0.
            Activation::Relu => {
                if x > 0.0 {
                    x
                } else {
                    0.0
                }
            }
            Activation::Tanh => libm::tanhf(x),
        }
    }
}

/// One dense layer: `weights` row-major `[outputs][inputs]`, `bias` `[outputs]`.
#[derive(Clone, Copy, Debug)]
pub struct LayerView<'a> {
    /// Number of inputs.
    pub inputs: usize,
    /// Number of outputs.
    pub outputs: usize,
    /// Activation after the affine map.
    pub activation: Activation,
    /// `outputs * inputs` weights in the blob's order: rows in blocks of four, each block
    /// interleaved by input (`w[4b][i], w[4b+1][i], w[4b+2][i], w[4b+3][i]` for i = 0..),
    /// then the `outputs % 4` remaining rows row-major. Use [`LayerView::weight`] to index.
    pub weights: &'a [f32],
    /// Biases, `outputs` values.
    pub bias: &'a [f32],
}

impl LayerView<'_> {
    /// Position of `w[o][i]` in [`LayerView::weights`] (see there for the order).
    pub fn weight_index(inputs: usize, outputs: usize, o: usize, i: usize) -> usize {
        let full = (outputs / 4) * 4;
        if o < full {
            (o / 4) * 4 * inputs + i * 4 + o % 4
        } else {
            o * inputs + i
        }
    }

    /// The weight from input `i` to output `o` (None if out of range).
    pub fn weight(&self, o: usize, i: usize) -> Option<f32> {
        if o >= self.outputs || i >= self.inputs {
            return None;
        }
        self.weights
            .get(Self::weight_index(self.inputs, self.outputs, o, i))
            .copied()
    }

    /// y = act(W x + b). `x.len() >= inputs`, `y.len() >= outputs` (checked by the parser's
    /// shape validation; extra entries are ignored, missing ones produce fewer outputs).
    pub fn forward(&self, x: &[f32], y: &mut [f32]) {
        // Bounding n lets the optimiser prove `4 * n` cannot wrap to 0 (chunk size 0 panics).
        let n = self.inputs.min(MAX_WIDTH);
        if n == 0 {
            return;
        }
        let x = x.get(..n).unwrap_or(x);
        let act = self.activation;
        // Blocks of 4 rows are stored interleaved: w[o0][i], w[o1][i], w[o2][i], w[o3][i], ...
        // so one pointer walks the block and each input is loaded once.
        let blocks = self.weights.chunks_exact(4 * n);
        let out = y.chunks_exact_mut(4);
        let bias4 = self.bias.chunks_exact(4);
        for ((block, ys), bs) in blocks.zip(out).zip(bias4) {
            let (mut a0, mut a1, mut a2, mut a3) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
            for (w, &xi) in block.chunks_exact(4).zip(x) {
                if let &[w0, w1, w2, w3] = w {
                    a0 += w0 * xi;
                    a1 += w1 * xi;
                    a2 += w2 * xi;
                    a3 += w3 * xi;
                }
            }
            let acc = [a0, a1, a2, a3];
            for ((yo, &a), &b) in ys.iter_mut().zip(acc.iter()).zip(bs) {
                *yo = act.apply(a + b);
            }
        }
        // Remaining rows (outputs not a multiple of 4), one at a time, same order.
        let done = (self.outputs / 4) * 4;
        let rest_w = self.weights.get(done * n..).unwrap_or(&[]);
        let rest_b = self.bias.get(done..).unwrap_or(&[]);
        let rest_y = y.get_mut(done..).unwrap_or(&mut []);
        for ((row, yo), &b) in rest_w.chunks_exact(n).zip(rest_y.iter_mut()).zip(rest_b) {
            let mut a = 0.0f32;
            for (&w, &xi) in row.iter().zip(x) {
                a += w * xi;
            }
            *yo = act.apply(a + b);
        }
    }
}

/// One turbine's actor network (mean head only: the deterministic policy).
#[derive(Clone, Debug)]
pub struct ActorView<'a> {
    /// Turbine index this actor controls (0-based, upstream first in the paper's layout).
    pub turbine: u8,
    /// Dense layers, input first.
    pub layers: heapless::Vec<LayerView<'a>, { crate::MAX_LAYERS }>,
}

impl ActorView<'_> {
    /// Evaluate the network on a scaled observation; returns the first output (the action in
    /// [-1, 1] when the last activation is tanh).
    pub fn forward(&self, obs: &[f32]) -> f32 {
        let mut a = [0.0f32; MAX_WIDTH];
        let mut b = [0.0f32; MAX_WIDTH];
        for (d, &s) in a.iter_mut().zip(obs) {
            *d = s;
        }
        let mut cur_is_a = true;
        for layer in self.layers.iter() {
            if cur_is_a {
                layer.forward(&a, &mut b);
            } else {
                layer.forward(&b, &mut a);
            }
            cur_is_a = !cur_is_a;
        }
        if cur_is_a {
            a[0]
        } else {
            b[0]
        }
    }

    /// Multiply-accumulate operations per evaluation.
    pub fn mac_count(&self) -> usize {
        self.layers.iter().map(|l| l.inputs * l.outputs).sum()
    }
}
