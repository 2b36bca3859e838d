//! The element-wise parts of the group networks' forward and backward passes, in Rust on
//! the tensors' memory, each one pass that fuses what libtorch's operators would do in
//! several (`group_mlp.rs` calls them between its matrix products): the narrow heads
//! (one or two outputs: the critics' Q, the actor's mean and log-std) forward and backward,
//! and the ReLU backward with the bias gradient of the layer below.
//!
//! Every kernel works group by group (a group is one agent's, or one critic's, network),
//! on the calling thread, each sum in one fixed order; plain f32 arithmetic, no fused
//! multiply-add. So the bits do not depend on libtorch's thread count.
//!
//! Shapes follow `group_mlp.rs`: activations `[G, B, width]`, weights `[G, in, out]`, bias
//! `[G, 1, out]`, all contiguous f32 on the CPU.

use tch::{Kind, Tensor};

/// A contiguous f32 copy of `t` (itself when it is one already) and its elements.
pub(crate) struct Read {
    t: Tensor,
}

impl Read {
    /// `t`, made contiguous f32.
    pub(crate) fn new(t: &Tensor) -> Self {
        let t = if t.kind() == Kind::Float {
            t.contiguous()
        } else {
            t.to_kind(Kind::Float).contiguous()
        };
        Read { t }
    }

    /// The elements.
    pub(crate) fn data(&self) -> &[f32] {
        // SAFETY: `t` is a contiguous f32 CPU tensor this struct owns a handle to, and no
        // kernel writes to a tensor it reads.
        unsafe { std::slice::from_raw_parts(self.t.data_ptr() as *const f32, self.t.numel()) }
    }
}

/// A fresh `[dims]` f32 tensor of zeros and a way to write it.
pub(crate) struct Write {
    t: Tensor,
}

impl Write {
    /// Zeros of shape `dims`.
    pub(crate) fn zeros(dims: &[i64]) -> Self {
        Write {
            t: Tensor::zeros(dims, (Kind::Float, tch::Device::Cpu)),
        }
    }

    /// An uninitialised `[dims]` tensor, for a kernel that writes every element.
    pub(crate) fn uninit(dims: &[i64]) -> Self {
        Write {
            t: Tensor::empty(dims, (Kind::Float, tch::Device::Cpu)),
        }
    }

    /// The elements, for writing.
    fn data(&mut self) -> &mut [f32] {
        // SAFETY: a fresh contiguous f32 CPU tensor nobody else holds yet.
        unsafe { std::slice::from_raw_parts_mut(self.t.data_ptr() as *mut f32, self.t.numel()) }
    }

    /// The tensor.
    pub(crate) fn done(self) -> Tensor {
        self.t
    }
}

/// Run `f(g, pieces of g)` for every group `g` in order; `outs` are the output arrays,
/// each split into `G` equal pieces. On the calling thread: spreading these passes over
/// scoped threads made the two-thread update slower here (the threads start while
/// libgomp's threads still spin after the last product, `docs/trainer.md`).
fn per_group<F>(groups: usize, outs: Vec<&mut [f32]>, f: F)
where
    F: Fn(usize, &mut [&mut [f32]]),
{
    let mut pieces: Vec<Vec<&mut [f32]>> = (0..groups).map(|_| Vec::new()).collect();
    for out in outs {
        let len = out.len() / groups.max(1);
        for (g, piece) in out.chunks_mut(len.max(1)).enumerate().take(groups) {
            pieces[g].push(piece);
        }
    }
    for (g, p) in pieces.iter_mut().enumerate() {
        f(g, p);
    }
}

/// A narrow head's forward pass: `y[g, b, o] = bias[g, o] + sum_i a[g, b, i] w[g, i, o]`,
/// for `a [G, B, I]`, `w [G, I, O]`, `bias [G, 1, O]`: `[G, B, O]`. (MKL's batched product
/// with one or two output columns runs at 2-5 GFLOP/s, `docs/trainer.md`.)
pub(crate) fn head_forward(a: &Tensor, w: &Tensor, bias: &Tensor) -> Tensor {
    let (s, o) = (a.size(), w.size()[2] as usize);
    let (groups, batch, inputs) = (s[0] as usize, s[1] as usize, s[2] as usize);
    let (a, w, bias) = (Read::new(a), Read::new(w), Read::new(bias));
    let (a, w, bias) = (a.data(), w.data(), bias.data());
    let mut y = Write::uninit(&[groups as i64, batch as i64, o as i64]);
    per_group(groups, vec![y.data()], |g, out| {
        let a = &a[g * batch * inputs..(g + 1) * batch * inputs];
        let w = &w[g * inputs * o..(g + 1) * inputs * o];
        for col in 0..o {
            let wc: Vec<f32> = (0..inputs).map(|i| w[i * o + col]).collect();
            for (b, row) in a.chunks_exact(inputs).enumerate() {
                out[0][b * o + col] = bias[g * o + col] + dot(row, &wc);
            }
        }
    });
    y.done()
}

/// `sum_i x[i] y[i]` in eight interleaved partial sums (so the loop vectorises), added in
/// a fixed order at the end.
fn dot(x: &[f32], y: &[f32]) -> f32 {
    let mut acc = [0f32; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (x, y) in xc.zip(yc) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0f32;
    for (x, y) in xr.iter().zip(yr) {
        tail += x * y;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// What [`head_backward`] returns.
pub(crate) struct HeadGrads {
    /// `[G, I, O]` and `[G, 1, O]`, when asked for.
    pub(crate) weights: Option<(Tensor, Tensor)>,
    /// The gradient at the head's pre-ReLU input `[G, B, I]` (0 where `a` is 0).
    pub(crate) below: Tensor,
    /// The bias gradient of the layer below (the batch sums of `below`), when asked for.
    pub(crate) below_bias: Option<Tensor>,
}

/// A narrow head's backward pass, for `dy [G, B, O]` at its output and its input `a` (a
/// ReLU's output): the weight and bias gradients (if `weight_grads`), and the gradient
/// below the ReLU, `dy w^T` where `a > 0` and 0 elsewhere (PyTorch's `threshold_backward`),
/// with its batch sums, the bias gradient of the layer below (if `weight_grads`). One pass
/// over `a` for all of them.
pub(crate) fn head_backward(a: &Tensor, w: &Tensor, dy: &Tensor, weight_grads: bool) -> HeadGrads {
    let (s, o) = (a.size(), w.size()[2] as usize);
    let (groups, batch, inputs) = (s[0] as usize, s[1] as usize, s[2] as usize);
    let (ra, rw, rdy) = (Read::new(a), Read::new(w), Read::new(dy));
    let (a, w, dy) = (ra.data(), rw.data(), rdy.data());
    let (g_, b_, i_, o_) = (groups as i64, batch as i64, inputs as i64, o as i64);
    let mut below = Write::uninit(&[g_, b_, i_]);
    let mut dw = Write::uninit(&[g_, i_, o_]);
    let mut db = Write::zeros(&[g_, 1, o_]);
    let mut below_bias = Write::zeros(&[g_, 1, i_]);
    let outs = if weight_grads {
        vec![below.data(), dw.data(), db.data(), below_bias.data()]
    } else {
        vec![below.data()]
    };
    per_group(groups, outs, |g, out| {
        let a = &a[g * batch * inputs..(g + 1) * batch * inputs];
        let w = &w[g * inputs * o..(g + 1) * inputs * o];
        let dy = &dy[g * batch * o..(g + 1) * batch * o];
        let wc: Vec<Vec<f32>> = (0..o)
            .map(|col| (0..inputs).map(|i| w[i * o + col]).collect())
            .collect();
        // Column-major weight gradients while summing (each a contiguous, vectorisable
        // accumulation), interleaved into `[I, O]` at the end.
        let mut dwc = vec![vec![0f32; inputs]; if weight_grads { o } else { 0 }];
        let (below, rest) = out.split_at_mut(1);
        let below = &mut *below[0];
        let mut sums = rest.iter_mut();
        let (dw, db, below_bias) = (sums.next(), sums.next(), sums.next());
        let mut below_bias = below_bias.map(|s| &mut **s);
        let mut db = db.map(|s| &mut **s);
        for b in 0..batch {
            let (row, d) = (&a[b * inputs..(b + 1) * inputs], &dy[b * o..(b + 1) * o]);
            let below = &mut below[b * inputs..(b + 1) * inputs];
            match o {
                1 => {
                    let (d0, w0) = (d[0], &wc[0][..]);
                    for ((out, &x), &w0) in below.iter_mut().zip(row).zip(w0) {
                        let v = d0 * w0;
                        *out = if x > 0.0 { v } else { 0.0 };
                    }
                }
                2 => {
                    let (d0, d1, w0, w1) = (d[0], d[1], &wc[0][..], &wc[1][..]);
                    for (((out, &x), &w0), &w1) in below.iter_mut().zip(row).zip(w0).zip(w1) {
                        let v = d0 * w0 + d1 * w1;
                        *out = if x > 0.0 { v } else { 0.0 };
                    }
                }
                _ => {
                    for (i, out) in below.iter_mut().enumerate() {
                        let mut v = d[0] * wc[0][i];
                        for col in 1..o {
                            v += d[col] * wc[col][i];
                        }
                        *out = if row[i] > 0.0 { v } else { 0.0 };
                    }
                }
            }
            if let (Some(db), Some(below_bias)) = (db.as_deref_mut(), below_bias.as_deref_mut()) {
                for (col, dwc) in dwc.iter_mut().enumerate() {
                    db[col] += d[col];
                    for (s, &x) in dwc.iter_mut().zip(row) {
                        *s += x * d[col];
                    }
                }
                for (s, &v) in below_bias.iter_mut().zip(below.iter()) {
                    *s += v;
                }
            }
        }
        if let Some(dw) = dw {
            for (col, dwc) in dwc.iter().enumerate() {
                for (i, &v) in dwc.iter().enumerate() {
                    dw[i * o + col] = v;
                }
            }
        }
    });
    HeadGrads {
        weights: weight_grads.then(|| (dw.done(), db.done())),
        below: below.done(),
        below_bias: weight_grads.then(|| below_bias.done()),
    }
}

/// The ReLU backward below a wide layer: `d [G, B, H]` (the gradient at the ReLU's output,
/// `a` its output) becomes 0 where `a` is 0, in place; with `bias_grad`, also the batch
/// sums of the result `[G, 1, H]`, the bias gradient of the layer below.
pub(crate) fn relu_backward(d: &mut Tensor, a: &Tensor, bias_grad: bool) -> Option<Tensor> {
    let s = a.size();
    let (groups, batch, width) = (s[0] as usize, s[1] as usize, s[2] as usize);
    assert!(d.is_contiguous() && d.kind() == Kind::Float && d.size() == s);
    let ra = Read::new(a);
    let a = ra.data();
    // SAFETY: `d` is a contiguous f32 CPU tensor (checked above) that only this call
    // touches while the slice lives.
    let dd = unsafe { std::slice::from_raw_parts_mut(d.data_ptr() as *mut f32, d.numel()) };
    let mut sums = Write::zeros(&[s[0], 1, s[2]]);
    let outs = if bias_grad {
        vec![dd, sums.data()]
    } else {
        vec![dd]
    };
    per_group(groups, outs, |g, out| {
        let a = &a[g * batch * width..(g + 1) * batch * width];
        let (d, rest) = out.split_at_mut(1);
        let d = &mut *d[0];
        let mut sums = rest.first_mut().map(|s| &mut **s);
        for (d, a) in d.chunks_exact_mut(width).zip(a.chunks_exact(width)) {
            for (d, &a) in d.iter_mut().zip(a) {
                *d = if a > 0.0 { *d } else { 0.0 };
            }
            if let Some(sums) = sums.as_deref_mut() {
                for (s, &v) in sums.iter_mut().zip(d.iter()) {
                    *s += v;
                }
            }
        }
    });
    bias_grad.then(|| sums.done())
}

/// The batch sums of `d [G, B, H]`: `[G, 1, H]` (a bias gradient).
pub(crate) fn batch_sums(d: &Tensor) -> Tensor {
    let s = d.size();
    let (groups, batch, width) = (s[0] as usize, s[1] as usize, s[2] as usize);
    let rd = Read::new(d);
    let d = rd.data();
    let mut sums = Write::zeros(&[s[0], 1, s[2]]);
    per_group(groups, vec![sums.data()], |g, out| {
        for row in d[g * batch * width..(g + 1) * batch * width].chunks_exact(width) {
            for (s, &v) in out[0].iter_mut().zip(row) {
                *s += v;
            }
        }
    });
    sums.done()
}

/// One column of a first layer's input gradient: `sum_j dz[g, b, j] w[g, col, j]`, for
/// `dz [G, B, H]` and `w [G, I, H]`: `[G, B, 1]` (the actor loss needs dQ/da only, the
/// action being the critics' last input).
pub(crate) fn input_column_grad(dz: &Tensor, w: &Tensor, col: usize) -> Tensor {
    let (s, inputs) = (dz.size(), w.size()[1] as usize);
    let (groups, batch, width) = (s[0] as usize, s[1] as usize, s[2] as usize);
    let (rd, rw) = (Read::new(dz), Read::new(w));
    let (dz, w) = (rd.data(), rw.data());
    let mut out = Write::uninit(&[s[0], s[1], 1]);
    per_group(groups, vec![out.data()], |g, o| {
        let wc = &w[(g * inputs + col) * width..(g * inputs + col + 1) * width];
        for (b, row) in dz[g * batch * width..(g + 1) * batch * width]
            .chunks_exact(width)
            .enumerate()
        {
            o[0][b] = dot(row, wc);
        }
    });
    out.done()
}

/// A wide layer's epilogue, in place on the product `z = x w` (`[G, B, H]`): `z + bias`
/// (`bias [G, 1, H]`), then the ReLU when `relu`. One pass where `baddbmm` would first copy
/// the bias into its output and `relu_` take a second.
pub(crate) fn add_bias_relu(z: &mut Tensor, bias: &Tensor, relu: bool) {
    let s = z.size();
    let (groups, batch, width) = (s[0] as usize, s[1] as usize, s[2] as usize);
    assert!(z.is_contiguous() && z.kind() == Kind::Float);
    let rb = Read::new(bias);
    let bias = rb.data();
    // SAFETY: `z` is a contiguous f32 CPU tensor (checked above) that only this call
    // touches while the slice lives.
    let zz = unsafe { std::slice::from_raw_parts_mut(z.data_ptr() as *mut f32, z.numel()) };
    per_group(groups, vec![zz], |g, out| {
        let bias = &bias[g * width..(g + 1) * width];
        for row in out[0].chunks_exact_mut(width).take(batch) {
            if relu {
                for (z, &b) in row.iter_mut().zip(bias) {
                    let v = *z + b;
                    *z = if v > 0.0 { v } else { 0.0 };
                }
            } else {
                for (z, &b) in row.iter_mut().zip(bias) {
                    *z += b;
                }
            }
        }
    });
}
