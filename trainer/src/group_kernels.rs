//! The element-wise parts of the group networks' forward and backward passes, in Rust on
//! the tensors' memory, each one pass that fuses what libtorch's operators would do in
//! several (`group_mlp.rs` calls them between its matrix products): the wide layers' bias
//! and ReLU epilogue, the narrow heads (one or two outputs: the critics' Q, the actor's
//! mean and log-std) forward and backward, and the ReLU backward with the bias gradient of the
//! layer below.
//!
//! Every kernel works group by group (a group is one agent's, or one critic's, network),
//! each sum in one order its code fixes, plain f32 arithmetic; the groups are shared out
//! over libtorch's threads on libgomp's team (`omp_team.rs`), so the bits do not depend on
//! the thread count.
//!
//! Shapes follow `group_mlp.rs`: activations `[G, B, width]`, weights `[G, in, out]`, bias
//! `[G, 1, out]`, all contiguous f32 on the CPU.

use crate::fma_gemm::{group_gemm, Finish, Layout, Start};
use crate::omp_team::{on_team, share, torch_threads, Pieces};
use std::ops::Range;
use tch::{Kind, Tensor};

/// Define a slice kernel twice, for baseline x86-64 (SSE2, what the build targets) and
/// with AVX2 enabled, and call the AVX2 one where the CPU has it: eight lanes instead of
/// four. The bits are the same either way: Rust never contracts a multiply and an add into
/// an FMA, every sum runs in the order the code spells, and IEEE arithmetic is the same at
/// any vector width.
macro_rules! kernel {
    ($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$doc])*
        #[allow(clippy::too_many_arguments)]
        fn $name($($arg: $ty),*) {
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn body($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn wide($($arg: $ty),*) {
                    body($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2 (checked on the line above).
                    return unsafe { wide($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}
pub(crate) use kernel;

/// A contiguous f32 copy of `t` (itself when it is one already), to read.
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
        if self.t.numel() == 0 {
            // An empty tensor's data pointer may be null, which no slice may hold.
            return &[];
        }
        // SAFETY: `t` is a contiguous f32 CPU tensor this struct holds, and no kernel
        // writes to a tensor it reads.
        unsafe { std::slice::from_raw_parts(self.t.data_ptr() as *const f32, self.t.numel()) }
    }
}

/// The elements of `t`, to write in place.
///
/// # Safety
/// `t` must be a contiguous f32 CPU tensor whose data nothing else reads or writes while
/// the slice lives.
pub(crate) unsafe fn data_mut(t: &mut Tensor) -> &mut [f32] {
    assert!(t.is_contiguous() && t.kind() == Kind::Float);
    if t.numel() == 0 {
        // An empty tensor's data pointer may be null, which no slice may hold.
        return &mut [];
    }
    std::slice::from_raw_parts_mut(t.data_ptr() as *mut f32, t.numel())
}

/// A fresh f32 tensor, zeros or uninitialised (for a kernel that writes every element).
fn fresh(dims: &[i64], zeroed: bool) -> Tensor {
    let opts = (Kind::Float, tch::Device::Cpu);
    if zeroed {
        Tensor::zeros(dims, opts)
    } else {
        Tensor::empty(dims, opts)
    }
}

/// Run `k(groups of this thread)` for shares of `0..groups` on libtorch's threads (the
/// team of its kernels, `omp_team.rs`); a thread with no group does nothing.
fn over_groups(groups: usize, k: &(dyn Fn(Range<usize>) + Sync)) {
    let threads = torch_threads().min(groups);
    on_team(threads, &|t, n| {
        let r = share(groups, t, n);
        if !r.is_empty() {
            k(r)
        }
    });
}

/// Elements `groups` of an array of `per` elements per group.
fn rows(r: &Range<usize>, per: usize) -> Range<usize> {
    r.start * per..r.end * per
}

/// `(G, B, width)` of a `[G, B, width]` tensor.
fn dims3(t: &Tensor) -> (usize, usize, usize) {
    let s = t.size();
    (s[0] as usize, s[1] as usize, s[2] as usize)
}

/// `sum_i x[i] y[i]` in eight interleaved partial sums (so the loop vectorises), added in
/// a fixed order at the end.
#[inline(always)]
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

/// Rows at a time in [`dot_rows`].
const ROWS: usize = 8;

/// [`dot`] of [`ROWS`] rows (`width` apart from `x`) with `y`, each row's sum in exactly
/// [`dot`]'s order (so the same bits: lane `k` of a row's vector is `dot`'s `acc[k]`), the
/// rows interleaved: one row's sum is a chain of dependent adds, eight of them keep the
/// adder busy (one row at a time ran at a quarter of its rate).
///
/// # Safety
/// The CPU has AVX; `x` covers `ROWS` rows of `width >= y.len()` values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn dots_avx(x: *const f32, width: usize, y: &[f32]) -> [f32; ROWS] {
    use std::arch::x86_64::*;
    let n = y.len();
    let whole = n - n % 8;
    let mut acc = [_mm256_setzero_ps(); ROWS];
    for c in (0..whole).step_by(8) {
        let yc = _mm256_loadu_ps(y.as_ptr().add(c));
        for (r, acc) in acc.iter_mut().enumerate() {
            let xc = _mm256_loadu_ps(x.add(r * width + c));
            *acc = _mm256_add_ps(*acc, _mm256_mul_ps(xc, yc));
        }
    }
    let mut out = [0f32; ROWS];
    for (r, (o, acc)) in out.iter_mut().zip(&acc).enumerate() {
        let mut l = [0f32; 8];
        _mm256_storeu_ps(l.as_mut_ptr(), *acc);
        let mut tail = 0f32;
        for (c, &y) in y.iter().enumerate().skip(whole) {
            tail += *x.add(r * width + c) * y;
        }
        *o = ((l[0] + l[4]) + (l[1] + l[5])) + ((l[2] + l[6]) + (l[3] + l[7])) + tail;
    }
    out
}

/// `out[r * stride] = dot(row r of a, y)` for the rows of `a` (rows of `y.len()` values),
/// [`ROWS`] at a time where the CPU has AVX.
#[inline(always)]
fn dot_rows(out: &mut [f32], stride: usize, a: &[f32], y: &[f32]) {
    let width = y.len();
    let rows = a.len() / width;
    let mut r = 0;
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        while r + ROWS <= rows {
            // SAFETY: AVX checked; rows r..r + ROWS are inside `a`.
            let v = unsafe { dots_avx(a.as_ptr().add(r * width), width, y) };
            for (i, v) in v.into_iter().enumerate() {
                out[(r + i) * stride] = v;
            }
            r += ROWS;
        }
    }
    while r < rows {
        out[r * stride] = dot(&a[r * width..(r + 1) * width], y);
        r += 1;
    }
}

/// `sums[j] += row[j]` for every row of `rows` (rows of `sums.len()` values), in row order,
/// a strip of 32 columns at a time held in registers over all rows (the same sums, without
/// a load and a store of `sums` per row).
#[inline(always)]
fn add_rows(sums: &mut [f32], rows: &[f32]) {
    const STRIP: usize = 32;
    let width = sums.len();
    let mut c0 = 0;
    while c0 + STRIP <= width {
        let mut acc: [f32; STRIP] = sums[c0..c0 + STRIP].try_into().expect("a strip");
        for row in rows.chunks_exact(width) {
            let r: &[f32; STRIP] = row[c0..c0 + STRIP].try_into().expect("a strip");
            for (s, &v) in acc.iter_mut().zip(r) {
                *s += v;
            }
        }
        sums[c0..c0 + STRIP].copy_from_slice(&acc);
        c0 += STRIP;
    }
    for row in rows.chunks_exact(width) {
        for (s, &v) in sums[c0..].iter_mut().zip(&row[c0..]) {
            *s += v;
        }
    }
}

kernel! {
    /// `z <- z + bias`, then the ReLU when `relu`, group by group.
    fn add_bias_relu_k(z: &mut [f32], bias: &[f32], groups: usize, width: usize, relu: bool) {
        let per = z.len() / groups;
        for (z, bias) in z.chunks_exact_mut(per).zip(bias.chunks_exact(width)) {
            for row in z.chunks_exact_mut(width) {
                for (z, &b) in row.iter_mut().zip(bias) {
                    let v = *z + b;
                    *z = if relu && v <= 0.0 { 0.0 } else { v };
                }
            }
        }
    }
}

/// A wide layer's epilogue, in place on the product `z = x w` (`[G, B, H]`): `z + bias`
/// (`bias [G, 1, H]`), then the ReLU when `relu`. One pass where `baddbmm` would first copy
/// the bias into its output and `relu_` take a second.
pub(crate) fn add_bias_relu(z: &mut Tensor, bias: &Tensor, relu: bool) {
    let (groups, _, width) = dims3(z);
    let rb = Read::new(bias);
    // SAFETY: `z` is the product this layer just made (contiguous f32, checked), held by
    // nobody else.
    let zz = unsafe { data_mut(z) };
    let (per, bias) = (zz.len() / groups, rb.data());
    let z = Pieces::new(zz);
    over_groups(groups, &|r| {
        // SAFETY: each thread writes its own groups.
        let z = unsafe { z.range(rows(&r, per)) };
        add_bias_relu_k(z, &bias[rows(&r, width)], r.len(), width, relu);
    });
}

kernel! {
    /// `y[g, b, o] = bias[g, o] + sum_i a[g, b, i] w[g, i, o]`, with `w`'s columns
    /// transposed into `wt [G, O, I]`; [`ROWS`] rows of `a` at a time.
    fn head_forward_k(y: &mut [f32], a: &[f32], wt: &[f32], bias: &[f32], groups: usize, o: usize) {
        let inputs = wt.len() / (groups * o);
        let per = a.len() / groups;
        let batch = per / inputs;
        for g in 0..groups {
            let a = &a[g * per..(g + 1) * per];
            let y = &mut y[g * batch * o..(g + 1) * batch * o];
            for col in 0..o {
                let w = &wt[(g * o + col) * inputs..(g * o + col + 1) * inputs];
                dot_rows(&mut y[col..], o, a, w);
                let bias = bias[g * o + col];
                for v in y[col..].iter_mut().step_by(o) {
                    *v += bias;
                }
            }
        }
    }
}

/// A narrow head's forward pass: `b + a w` for `a [G, B, I]`, `w [G, I, O]` (O <= 2),
/// `bias [G, 1, O]`: `[G, B, O]`. (MKL's batched product with one or two output columns
/// runs at 2-5 GFLOP/s, `docs/trainer.md`.)
pub(crate) fn head_forward(a: &Tensor, w: &Tensor, bias: &Tensor) -> Tensor {
    let (groups, batch, _) = dims3(a);
    let o = w.size()[2];
    let (ra, rwt, rb) = (Read::new(a), Read::new(&w.transpose(1, 2)), Read::new(bias));
    let mut y = fresh(&[groups as i64, batch as i64, o], false);
    // SAFETY: `y` is fresh.
    let yy = unsafe { data_mut(&mut y) };
    let (o, inputs) = (o as usize, a.size()[2] as usize);
    let (a, wt, bias) = (ra.data(), rwt.data(), rb.data());
    let y_parts = Pieces::new(yy);
    over_groups(groups, &|r| {
        // SAFETY: each thread writes its own groups.
        let y = unsafe { y_parts.range(rows(&r, batch * o)) };
        let (a, wt) = (&a[rows(&r, batch * inputs)], &wt[rows(&r, o * inputs)]);
        head_forward_k(y, a, wt, &bias[rows(&r, o)], r.len(), o);
    });
    y
}

/// Columns of `a` at a time in [`Strips::run`]: one row of a strip is a cache line.
const STRIP: usize = 16;
/// Rows of `a` at a time in [`Strips::run`]: a block (16 KB of 256-wide rows) stays
/// in L1 while its strips are passed over.
const ROW_BLOCK: usize = 16;

/// What [`Strips::run`] reads and writes for one group.
struct Strips<'a> {
    below: &'a mut [f32],
    dwt: &'a mut [f32],
    below_bias: &'a mut [f32],
    a: &'a [f32],
    wt: &'a [f32],
    dy: &'a [f32],
    inputs: usize,
    weight_grads: bool,
}

impl Strips<'_> {
    /// [`head_backward_k`] for this group and `O` (1 or 2) outputs, blocks of [`ROW_BLOCK`]
    /// rows, each in strips of [`STRIP`] input columns (the last ones one by one): `below`,
    /// and with `weight_grads` the weight gradients and `below`'s batch sums, held in
    /// registers over a block (`dwt` and `below_bias` start at zero). Every element is the
    /// same sum, in batch order, as one row at a time gives; only the loops are exchanged.
    #[inline(always)]
    fn run<const O: usize>(&mut self) {
        let inputs = self.inputs;
        let whole = inputs - inputs % STRIP;
        let batch = self.a.len() / inputs;
        for b0 in (0..batch).step_by(ROW_BLOCK) {
            let rows = b0..batch.min(b0 + ROW_BLOCK);
            for i0 in (0..whole).step_by(STRIP) {
                self.strip::<O, STRIP>(i0, rows.clone());
            }
            for i0 in whole..inputs {
                self.strip::<O, 1>(i0, rows.clone());
            }
        }
    }

    /// Input columns `i0..i0 + W` of batch rows `rows`.
    #[inline(always)]
    fn strip<const O: usize, const W: usize>(&mut self, i0: usize, rows: Range<usize>) {
        let inputs = self.inputs;
        let wv: [[f32; W]; O] = std::array::from_fn(|col| {
            let r = col * inputs + i0;
            self.wt[r..r + W].try_into().expect("a strip")
        });
        let (mut dw, mut bb) = ([[0f32; W]; O], [0f32; W]);
        if self.weight_grads {
            for (col, dw) in dw.iter_mut().enumerate() {
                let r = col * inputs + i0;
                *dw = self.dwt[r..r + W].try_into().expect("a strip");
            }
            bb = self.below_bias[i0..i0 + W].try_into().expect("a strip");
        }
        for b in rows {
            let r = b * inputs + i0;
            let d: [f32; O] = std::array::from_fn(|col| self.dy[b * O + col]);
            let x: &[f32; W] = self.a[r..r + W].try_into().expect("a strip");
            let mut v = [0f32; W];
            for j in 0..W {
                let mut s = d[0] * wv[0][j];
                for col in 1..O {
                    s += d[col] * wv[col][j];
                }
                v[j] = if x[j] > 0.0 { s } else { 0.0 };
            }
            self.below[r..r + W].copy_from_slice(&v);
            if self.weight_grads {
                for col in 0..O {
                    for j in 0..W {
                        dw[col][j] += x[j] * d[col];
                    }
                }
                for j in 0..W {
                    bb[j] += v[j];
                }
            }
        }
        if self.weight_grads {
            for (col, dw) in dw.iter().enumerate() {
                self.dwt[col * inputs + i0..col * inputs + i0 + W].copy_from_slice(dw);
            }
            self.below_bias[i0..i0 + W].copy_from_slice(&bb);
        }
    }
}

kernel! {
    /// The head backward's passes, group by group: `below = (dy w^T) * (a > 0)`, and with
    /// weight gradients `dwt [G, O, I] = sum_b dy^T a`, `db = sum_b dy`, `below_bias = sum_b
    /// below` (the slices are empty without them); every sum over the batch in batch order.
    fn head_backward_k(
        below: &mut [f32],
        dwt: &mut [f32],
        db: &mut [f32],
        below_bias: &mut [f32],
        a: &[f32],
        wt: &[f32],
        dy: &[f32],
        groups: usize,
        o: usize,
    ) {
        let inputs = wt.len() / (groups * o);
        let batch = a.len() / (groups * inputs);
        let weight_grads = !dwt.is_empty();
        for g in 0..groups {
            let per = batch * inputs;
            let (bl, aa) = (&mut below[g * per..(g + 1) * per], &a[g * per..(g + 1) * per]);
            let wt = &wt[g * o * inputs..(g + 1) * o * inputs];
            let dy = &dy[g * batch * o..(g + 1) * batch * o];
            let (dw, bb): (&mut [f32], &mut [f32]) = if weight_grads {
                (
                    &mut dwt[g * o * inputs..(g + 1) * o * inputs],
                    &mut below_bias[g * inputs..(g + 1) * inputs],
                )
            } else {
                (&mut [], &mut [])
            };
            match o {
                1 | 2 => {
                    let mut strips = Strips {
                        below: bl,
                        dwt: dw,
                        below_bias: bb,
                        a: aa,
                        wt,
                        dy,
                        inputs,
                        weight_grads,
                    };
                    if o == 1 {
                        strips.run::<1>()
                    } else {
                        strips.run::<2>()
                    }
                }
                _ => {
                    for b in 0..batch {
                        let r = b * inputs;
                        let (row, out) = (&aa[r..r + inputs], &mut bl[r..r + inputs]);
                        let d = &dy[b * o..(b + 1) * o];
                        for (i, (out, &x)) in out.iter_mut().zip(row).enumerate() {
                            let mut v = d[0] * wt[i];
                            for col in 1..o {
                                v += d[col] * wt[col * inputs + i];
                            }
                            *out = if x > 0.0 { v } else { 0.0 };
                        }
                        if weight_grads {
                            for col in 0..o {
                                let dw = &mut dw[col * inputs..(col + 1) * inputs];
                                for (s, &x) in dw.iter_mut().zip(row) {
                                    *s += x * d[col];
                                }
                            }
                            for (s, &v) in bb.iter_mut().zip(out.iter()) {
                                *s += v;
                            }
                        }
                    }
                }
            }
            if weight_grads {
                for b in 0..batch {
                    for col in 0..o {
                        db[g * o + col] += dy[b * o + col];
                    }
                }
            }
        }
    }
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
    let (groups, batch, inputs) = dims3(a);
    let o = w.size()[2];
    let (g_, i_) = (groups as i64, inputs as i64);
    let (ra, rwt, rdy) = (Read::new(a), Read::new(&w.transpose(1, 2)), Read::new(dy));
    let mut below = fresh(&[g_, batch as i64, i_], false);
    let sized = |dims: &[i64]| if weight_grads { dims.to_vec() } else { vec![0] };
    let mut dwt = fresh(&sized(&[g_, o, i_]), true);
    let mut db = fresh(&sized(&[g_, 1, o]), true);
    let mut below_bias = fresh(&sized(&[g_, 1, i_]), true);
    // SAFETY: four fresh tensors.
    let (bl, dw, dbb, bb) = unsafe {
        (
            data_mut(&mut below),
            data_mut(&mut dwt),
            data_mut(&mut db),
            data_mut(&mut below_bias),
        )
    };
    let o = o as usize;
    let (a, wt, dy) = (ra.data(), rwt.data(), rdy.data());
    let per = batch * inputs;
    let (wsz, bsz, bbsz) = (dw.len() / groups, dbb.len() / groups, bb.len() / groups);
    let (bl, dw, dbb, bb) = (
        Pieces::new(bl),
        Pieces::new(dw),
        Pieces::new(dbb),
        Pieces::new(bb),
    );
    over_groups(groups, &|r| {
        // SAFETY: each thread writes its own groups of the four outputs.
        let (bl, dw, dbb, bb) = unsafe {
            (
                bl.range(rows(&r, per)),
                dw.range(rows(&r, wsz)),
                dbb.range(rows(&r, bsz)),
                bb.range(rows(&r, bbsz)),
            )
        };
        head_backward_k(
            bl,
            dw,
            dbb,
            bb,
            &a[rows(&r, per)],
            &wt[rows(&r, o * inputs)],
            &dy[rows(&r, batch * o)],
            r.len(),
            o,
        );
    });
    HeadGrads {
        weights: weight_grads.then(|| (dwt.transpose(1, 2).contiguous(), db)),
        below,
        below_bias: weight_grads.then_some(below_bias),
    }
}

kernel! {
    /// `d <- d * (a > 0)`, and with `sums` non-empty its batch sums, group by group.
    fn relu_backward_k(d: &mut [f32], sums: &mut [f32], a: &[f32], groups: usize, width: usize) {
        let per = d.len() / groups;
        for g in 0..groups {
            let d = &mut d[g * per..(g + 1) * per];
            let a = &a[g * per..(g + 1) * per];
            for (d, a) in d.chunks_exact_mut(width).zip(a.chunks_exact(width)) {
                for (d, &a) in d.iter_mut().zip(a) {
                    *d = if a > 0.0 { *d } else { 0.0 };
                }
                if !sums.is_empty() {
                    for (s, &v) in sums[g * width..(g + 1) * width].iter_mut().zip(d.iter()) {
                        *s += v;
                    }
                }
            }
        }
    }
}

/// The ReLU backward below a wide layer: `d [G, B, H]` (the gradient at the ReLU's output,
/// `a` its output) becomes 0 where `a` is 0, in place; with `bias_grad`, also the batch
/// sums of the result `[G, 1, H]`, the bias gradient of the layer below.
pub(crate) fn relu_backward(d: &mut Tensor, a: &Tensor, bias_grad: bool) -> Option<Tensor> {
    let (groups, _, width) = dims3(a);
    assert_eq!(d.size(), a.size());
    let ra = Read::new(a);
    let dims = if bias_grad {
        vec![groups as i64, 1, width as i64]
    } else {
        vec![0]
    };
    let mut sums = fresh(&dims, true);
    // SAFETY: `d` is the product this backward step just made (contiguous f32, checked),
    // `sums` is fresh.
    let (dd, ss) = unsafe { (data_mut(d), data_mut(&mut sums)) };
    let (per, sums_per, a) = (dd.len() / groups, ss.len() / groups, ra.data());
    let (dd, ss) = (Pieces::new(dd), Pieces::new(ss));
    over_groups(groups, &|r| {
        // SAFETY: each thread writes its own groups.
        let (d, s) = unsafe { (dd.range(rows(&r, per)), ss.range(rows(&r, sums_per))) };
        relu_backward_k(d, s, &a[rows(&r, per)], r.len(), width);
    });
    bias_grad.then_some(sums)
}

kernel! {
    /// The batch sums of `d`, group by group.
    fn batch_sums_k(sums: &mut [f32], d: &[f32], groups: usize) {
        let (width, per) = (sums.len() / groups, d.len() / groups);
        for g in 0..groups {
            add_rows(&mut sums[g * width..(g + 1) * width], &d[g * per..(g + 1) * per]);
        }
    }
}

/// The batch sums of `d [G, B, H]`: `[G, 1, H]` (a bias gradient).
pub(crate) fn batch_sums(d: &Tensor) -> Tensor {
    let (groups, _, width) = dims3(d);
    let rd = Read::new(d);
    let mut sums = fresh(&[groups as i64, 1, width as i64], true);
    // SAFETY: `sums` is fresh.
    let (ss, d) = (unsafe { data_mut(&mut sums) }, rd.data());
    let per = d.len() / groups;
    let ss = Pieces::new(ss);
    over_groups(groups, &|r| {
        // SAFETY: each thread writes its own groups.
        let s = unsafe { ss.range(rows(&r, width)) };
        batch_sums_k(s, &d[rows(&r, per)], r.len());
    });
    sums
}

kernel! {
    /// `out[g, b] = sum_j dz[g, b, j] wrow[g, j]`, [`ROWS`] rows at a time.
    fn input_column_grad_k(out: &mut [f32], dz: &[f32], wrow: &[f32], groups: usize) {
        let width = wrow.len() / groups;
        let batch = out.len() / groups;
        for g in 0..groups {
            let w = &wrow[g * width..(g + 1) * width];
            let dz = &dz[g * batch * width..(g + 1) * batch * width];
            dot_rows(&mut out[g * batch..(g + 1) * batch], 1, dz, w);
        }
    }
}

/// One column of a first layer's input gradient: `sum_j dz[g, b, j] w[g, col, j]`, for
/// `dz [G, B, H]` and `w [G, I, H]`: `[G, B, 1]` (the actor loss needs dQ/da only, the
/// action being the critics' last input).
pub(crate) fn input_column_grad(dz: &Tensor, w: &Tensor, col: usize) -> Tensor {
    let (groups, batch, _) = dims3(dz);
    let (rd, rw) = (Read::new(dz), Read::new(&w.select(1, col as i64)));
    let mut out = fresh(&[groups as i64, batch as i64, 1], false);
    // SAFETY: `out` is fresh.
    let (oo, dz, wrow) = (unsafe { data_mut(&mut out) }, rd.data(), rw.data());
    let width = wrow.len() / groups;
    let oo = Pieces::new(oo);
    over_groups(groups, &|r| {
        // SAFETY: each thread writes its own groups.
        let o = unsafe { oo.range(rows(&r, batch)) };
        input_column_grad_k(
            o,
            &dz[rows(&r, batch * width)],
            &wrow[rows(&r, width)],
            r.len(),
        );
    });
    out
}

/// `[G, M, N]`: the Rust products `start + a b` (then `finish`) of `a` and `b` in the given
/// layouts, shapes `(G, M, N, K)` (`fma_gemm::group_gemm`).
fn rust_products(
    a: &Read,
    a_layout: Layout,
    b: &Read,
    b_layout: Layout,
    (groups, m, n, k): (usize, usize, usize, usize),
    start: Start,
    finish: Finish,
) -> Tensor {
    let mut c = fresh(&[groups as i64, m as i64, n as i64], false);
    // SAFETY: `c` is fresh.
    let out = unsafe { data_mut(&mut c) };
    group_gemm(
        out,
        a.data(),
        a_layout,
        b.data(),
        b_layout,
        (groups, m, n, k),
        start,
        finish,
    );
    c
}

/// A wide layer's forward pass with the Rust products: `relu?(b + x w)` for `x [G, B, in]`,
/// `w [G, in, out]`, `bias [G, 1, out]`, the bias as each chain's start and the ReLU in the
/// store (`fma_gemm.rs`).
pub(crate) fn linear_forward(x: &Tensor, w: &Tensor, bias: &Tensor, relu: bool) -> Tensor {
    let (groups, batch, inputs) = dims3(x);
    let outputs = w.size()[2] as usize;
    let (rx, rw, rb) = (Read::new(x), Read::new(w), Read::new(bias));
    let finish = if relu { Finish::Relu } else { Finish::Plain };
    let dims = (groups, batch, outputs, inputs);
    let start = Start::Bias(rb.data());
    rust_products(
        &rx,
        Layout::RowMajor,
        &rw,
        Layout::RowMajor,
        dims,
        start,
        finish,
    )
}

/// A wide layer's weight gradient with the Rust products: `a^T dz` per group, `a [G, B, in]`
/// (the layer's input), `dz [G, B, out]`: `[G, in, out]`.
pub(crate) fn weight_grad(a: &Tensor, dz: &Tensor) -> Tensor {
    let (groups, batch, inputs) = dims3(a);
    let outputs = dz.size()[2] as usize;
    let (ra, rd) = (Read::new(a), Read::new(dz));
    let dims = (groups, inputs, outputs, batch);
    rust_products(
        &ra,
        Layout::Transposed,
        &rd,
        Layout::RowMajor,
        dims,
        Start::Zero,
        Finish::Plain,
    )
}

/// The gradient below a wide layer with the Rust products: `(dz w^T) * (a > 0)` per group
/// (the ReLU backward's mask in the store), `dz [G, B, out]`, `w [G, in, out]`, `a [G, B,
/// in]` the layer's input (a ReLU's output): `[G, B, in]`.
pub(crate) fn input_grad_masked(dz: &Tensor, w: &Tensor, a: &Tensor) -> Tensor {
    let (groups, batch, outputs) = dims3(dz);
    let inputs = w.size()[1] as usize;
    let (rd, rw, ra) = (Read::new(dz), Read::new(w), Read::new(a));
    let dims = (groups, batch, inputs, outputs);
    let mask = Finish::MaskPositive(ra.data());
    rust_products(
        &rd,
        Layout::RowMajor,
        &rw,
        Layout::Transposed,
        dims,
        Start::Zero,
        mask,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values with ReLU zeros, negatives and a spread of magnitudes.
    fn data(len: usize, seed: u64) -> Vec<f32> {
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (0..len)
            .map(|i| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = ((s >> 40) as f32 / (1u64 << 24) as f32) - 0.5;
                if i % 7 == 3 {
                    0.0
                } else {
                    u * (1.0 + (i % 5) as f32)
                }
            })
            .collect()
    }

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The interleaved heads' forward and action column give `dot`'s bits row by row, for
    /// widths and batches that are and are not multiples of the interleave and lane counts.
    #[test]
    fn interleaved_dots_are_dot_row_by_row() {
        for (groups, batch, inputs, o) in
            [(2, 21, 37, 1), (3, 16, 32, 2), (1, 9, 8, 2), (2, 5, 3, 1)]
        {
            let a = data(groups * batch * inputs, 1);
            let wt = data(groups * o * inputs, 2);
            let bias = data(groups * o, 3);
            let mut y = vec![0f32; groups * batch * o];
            head_forward_k(&mut y, &a, &wt, &bias, groups, o);
            let mut want = vec![0f32; y.len()];
            for g in 0..groups {
                for b in 0..batch {
                    let row = &a[(g * batch + b) * inputs..(g * batch + b + 1) * inputs];
                    for col in 0..o {
                        let w = &wt[(g * o + col) * inputs..(g * o + col + 1) * inputs];
                        want[(g * batch + b) * o + col] = bias[g * o + col] + dot(row, w);
                    }
                }
            }
            assert_eq!(
                bits(&y),
                bits(&want),
                "head forward {groups} x {batch} x {inputs} x {o}"
            );
            let mut col = vec![0f32; groups * batch];
            let wrow = data(groups * inputs, 4);
            input_column_grad_k(&mut col, &a, &wrow, groups);
            for g in 0..groups {
                for b in 0..batch {
                    let row = &a[(g * batch + b) * inputs..(g * batch + b + 1) * inputs];
                    let w = &wrow[g * inputs..(g + 1) * inputs];
                    assert_eq!(col[g * batch + b].to_bits(), dot(row, w).to_bits());
                }
            }
        }
    }

    /// The head backward in row blocks and register strips gives the bits of the plain
    /// loop (one row at a time, every sum in batch order), with and without weight gradients,
    /// for shapes with a remainder of rows and of columns.
    #[test]
    fn head_backward_strips_are_the_row_loop() {
        for (groups, batch, inputs, o) in [(2, 37, 41, 1), (3, 16, 32, 2), (1, 7, 5, 2)] {
            let a = data(groups * batch * inputs, 5);
            let wt = data(groups * o * inputs, 6);
            let dy = data(groups * batch * o, 7);
            for weight_grads in [true, false] {
                let sized = |n: usize| if weight_grads { n } else { 0 };
                let mut below = vec![0f32; groups * batch * inputs];
                let mut dwt = vec![0f32; sized(groups * o * inputs)];
                let mut db = vec![0f32; sized(groups * o)];
                let mut bb = vec![0f32; sized(groups * inputs)];
                head_backward_k(
                    &mut below, &mut dwt, &mut db, &mut bb, &a, &wt, &dy, groups, o,
                );
                let mut w_below = vec![0f32; below.len()];
                let (mut w_dwt, mut w_db, mut w_bb) = (
                    vec![0f32; dwt.len()],
                    vec![0f32; db.len()],
                    vec![0f32; bb.len()],
                );
                for g in 0..groups {
                    for b in 0..batch {
                        let r = (g * batch + b) * inputs;
                        let d = &dy[(g * batch + b) * o..(g * batch + b + 1) * o];
                        for i in 0..inputs {
                            let mut v = d[0] * wt[g * o * inputs + i];
                            for c in 1..o {
                                v += d[c] * wt[(g * o + c) * inputs + i];
                            }
                            let v = if a[r + i] > 0.0 { v } else { 0.0 };
                            w_below[r + i] = v;
                            if weight_grads {
                                for c in 0..o {
                                    w_dwt[(g * o + c) * inputs + i] += a[r + i] * d[c];
                                }
                                w_bb[g * inputs + i] += v;
                            }
                        }
                        if weight_grads {
                            for c in 0..o {
                                w_db[g * o + c] += d[c];
                            }
                        }
                    }
                }
                let what =
                    format!("{groups} x {batch} x {inputs} x {o}, weight grads {weight_grads}");
                assert_eq!(bits(&below), bits(&w_below), "below, {what}");
                assert_eq!(bits(&dwt), bits(&w_dwt), "weights, {what}");
                assert_eq!(bits(&db), bits(&w_db), "bias, {what}");
                assert_eq!(bits(&bb), bits(&w_bb), "below's sums, {what}");
            }
        }
    }

    /// The batch sums in register strips are the row-order sums.
    #[test]
    fn strip_sums_are_row_order_sums() {
        for (rows, width) in [(9usize, 70usize), (4, 32), (3, 5)] {
            let d = data(rows * width, 8);
            let mut sums = vec![0f32; width];
            add_rows(&mut sums, &d);
            let mut want = vec![0f32; width];
            for r in 0..rows {
                for j in 0..width {
                    want[j] += d[r * width + j];
                }
            }
            assert_eq!(bits(&sums), bits(&want), "{rows} x {width}");
        }
    }
}
