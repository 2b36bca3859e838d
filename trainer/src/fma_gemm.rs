//! The agents' matrix products in Rust, each output element one chain of fused
//! multiply-adds over `k` in increasing order: `c = fma(a[i, k], b[k, j], c)` from `k = 0`,
//! starting at zero, at the bias or at the element's current value. A chain's rounding does
//! not depend on how many elements are computed side by side, so the bits are the same with
//! AVX-512 (8 x 32 tiles), with AVX2 + FMA (6 x 16 tiles) and in plain scalar code
//! (`f32::mul_add`, correctly rounded on any machine), for any blocking and any split over
//! threads: reproducible across x86-64 machines without MKL's `MKL_CBWR` (`docs/trainer.md`,
//! *The products in Rust*).
//!
//! Written rather than called from MKL for what MKL's interface cannot do: the layer's
//! epilogue (bias as the chain's start, the ReLU or the ReLU backward's mask as the store)
//! inside the product, so no element-wise pass reads the output again; and the wider
//! AVX-512 kernels, which MKL only uses without reproducible results.
//!
//! Operands are strided views ([`View`]); the `B` operand is packed into column panels
//! (`k` rows of `NR` values, contiguous) per call, the `A` operand read in place when it is
//! row-major and packed into `k x MR` blocks when it is stored transposed.

use crate::omp_team::{on_team, share, torch_threads};

/// A read-only matrix: element `(i, j)` at `data[i * rs + j * cs]`.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    /// The elements.
    pub data: &'a [f32],
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Step between rows.
    pub rs: usize,
    /// Step between columns.
    pub cs: usize,
}

impl<'a> View<'a> {
    /// A row-major `rows x cols` matrix.
    pub fn row_major(data: &'a [f32], rows: usize, cols: usize) -> Self {
        View {
            data,
            rows,
            cols,
            rs: cols,
            cs: 1,
        }
    }

    /// The transpose of the row-major `cols x rows` matrix `data`, as a `rows x cols` one.
    pub fn transposed(data: &'a [f32], rows: usize, cols: usize) -> Self {
        View {
            data,
            rows,
            cols,
            rs: 1,
            cs: rows,
        }
    }

    fn check(&self) {
        let last = if self.rows == 0 || self.cols == 0 {
            0
        } else {
            (self.rows - 1) * self.rs + (self.cols - 1) * self.cs + 1
        };
        assert!(last <= self.data.len(), "view past its data");
    }
}

/// Where each output element's chain starts.
#[derive(Clone, Copy, Debug)]
pub enum Start<'a> {
    /// At zero.
    Zero,
    /// At the bias of its column (`n` values).
    Bias(&'a [f32]),
    /// At the element's current value (accumulate).
    Current,
}

/// What is stored at the end of each chain `v`.
#[derive(Clone, Copy, Debug)]
pub enum Finish<'a> {
    /// `v`.
    Plain,
    /// The ReLU, `0` where `v <= 0`, else `v` (NaN stays NaN, as `relu` in libtorch).
    Relu,
    /// The ReLU backward: `v` where the same element of `mask` (laid out as the output) is
    /// `> 0`, else `0`.
    MaskPositive(&'a [f32]),
}

/// The same as [`Start`] for a microkernel, at its tile.
#[derive(Clone, Copy)]
enum StartP {
    Zero,
    Bias(*const f32),
    Current,
}

/// The same as [`Finish`] for a microkernel, at its tile (`ld`: its row step).
#[derive(Clone, Copy)]
enum FinishP {
    Plain,
    Relu,
    Mask(*const f32, usize),
}

#[inline(always)]
fn relu(v: f32) -> f32 {
    if v <= 0.0 {
        0.0
    } else {
        v
    }
}

#[inline(always)]
fn masked(v: f32, m: f32) -> f32 {
    if m > 0.0 {
        v
    } else {
        0.0
    }
}

/// Which code computes the products on this CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// 8 x 32 tiles in AVX-512 registers.
    Avx512,
    /// 6 x 16 tiles in AVX2 registers, FMA instructions.
    Avx2Fma,
    /// One element at a time, `f32::mul_add`.
    Scalar,
}

/// The fastest path this CPU runs.
pub fn best_path() -> Path {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return Path::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return Path::Avx2Fma;
        }
    }
    Path::Scalar
}

/// Whether `path` runs on this CPU.
pub fn available(path: Path) -> bool {
    match path {
        Path::Scalar => true,
        #[cfg(target_arch = "x86_64")]
        Path::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
        #[cfg(target_arch = "x86_64")]
        Path::Avx2Fma => {
            std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
        }
        #[cfg(not(target_arch = "x86_64"))]
        _ => false,
    }
}

/// Output columns `cols` of `c = start + a b` (then `finish`), `c` row-major with row step
/// `ldc`, single-threaded, with `path`.
///
/// # Panics
/// If the shapes disagree, a view or `c` is too short, `cols` is outside `b`'s columns,
/// or `path` does not run on this CPU.
#[allow(clippy::too_many_arguments)]
pub fn gemm_cols(
    path: Path,
    c: &mut [f32],
    ldc: usize,
    a: View,
    b: View,
    start: Start,
    finish: Finish,
    cols: std::ops::Range<usize>,
) {
    if a.rows > 0 && !cols.is_empty() {
        assert!(c.len() >= (a.rows - 1) * ldc + b.cols, "output too short");
    }
    // SAFETY: `c` covers the output (checked) and is borrowed mutably for the call.
    unsafe { gemm_cols_at(path, c.as_mut_ptr(), ldc, a, b, start, finish, cols) }
}

/// [`gemm_cols`] on an output given by its pointer, for threads that write different
/// columns of one output at the same time.
///
/// # Safety
/// `c` covers `(a.rows - 1) * ldc + b.cols` elements; while the call runs nothing else
/// reads or writes the elements of columns `cols` of its rows.
///
/// # Panics
/// As [`gemm_cols`], but for the output's length.
#[allow(clippy::too_many_arguments)]
unsafe fn gemm_cols_at(
    path: Path,
    c: *mut f32,
    ldc: usize,
    a: View,
    b: View,
    start: Start,
    finish: Finish,
    cols: std::ops::Range<usize>,
) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert_eq!(b.rows, k, "inner dimensions");
    assert!(cols.start <= cols.end && cols.end <= n && ldc >= n);
    a.check();
    b.check();
    if m == 0 || cols.is_empty() {
        return;
    }
    if let Start::Bias(bias) = start {
        assert!(bias.len() >= n, "bias too short");
    }
    if let Finish::MaskPositive(mask) = finish {
        assert!(mask.len() >= (m - 1) * ldc + n, "mask too short");
    }
    assert!(available(path), "{path:?} does not run on this CPU");
    match path {
        // SAFETY: the caller's contract on `c`; shapes and lengths checked.
        Path::Scalar => unsafe { scalar(c, ldc, a, b, start, finish, cols) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the CPU has AVX-512F (asserted above); the caller's contract on `c`;
        // shapes and lengths checked.
        Path::Avx512 => unsafe { drive::<avx512::K8x32>(c, ldc, a, b, start, finish, cols) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the CPU has AVX2 and FMA (asserted above); as above.
        Path::Avx2Fma => unsafe { drive::<avx2::K6x16>(c, ldc, a, b, start, finish, cols) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!(),
    }
}

/// The definition: every element's chain, one at a time.
///
/// # Safety
/// [`gemm_cols_at`]'s contract on `c`.
unsafe fn scalar(
    c: *mut f32,
    ldc: usize,
    a: View,
    b: View,
    start: Start,
    finish: Finish,
    cols: std::ops::Range<usize>,
) {
    for i in 0..a.rows {
        for j in cols.clone() {
            let at = c.add(i * ldc + j);
            let mut v = match start {
                Start::Zero => 0.0,
                Start::Bias(bias) => bias[j],
                Start::Current => *at,
            };
            for kk in 0..a.cols {
                v = a.data[i * a.rs + kk * a.cs].mul_add(b.data[kk * b.rs + j * b.cs], v);
            }
            *at = match finish {
                Finish::Plain => v,
                Finish::Relu => relu(v),
                Finish::MaskPositive(mask) => masked(v, mask[i * ldc + j]),
            };
        }
    }
}

/// A register-tile kernel: `MR x NR` outputs over the whole `k`.
trait Micro {
    const MR: usize;
    const NR: usize;
    /// One full tile at `c` (row step `ldc`): `a` element `(r, kk)` at `a[r * ars + kk *
    /// aks]`, `b` element `(kk, q)` at `b[kk * bks + q]` (a packed panel, or B itself when it
    /// is row-major).
    ///
    /// # Safety
    /// The CPU has the kernel's features; every pointer covers the tile.
    #[allow(clippy::too_many_arguments)]
    unsafe fn tile(
        k: usize,
        a: *const f32,
        ars: usize,
        aks: usize,
        bp: *const f32,
        bks: usize,
        c: *mut f32,
        ldc: usize,
        start: StartP,
        finish: FinishP,
    );
}

thread_local! {
    /// Packing buffers of this thread (B panels, A block, an edge tile), kept between calls.
    static SCRATCH: std::cell::RefCell<[Vec<f32>; 3]> =
        const { std::cell::RefCell::new([Vec::new(), Vec::new(), Vec::new()]) };
}

/// `len` floats of `v` starting at a 64-byte boundary (grown as needed).
pub(crate) fn aligned(v: &mut Vec<f32>, len: usize) -> &mut [f32] {
    if v.len() < len + 16 {
        v.resize(len + 16, 0.0);
    }
    let off = v.as_ptr().align_offset(64).min(16);
    &mut v[off..off + len]
}

/// The blocked product with kernel `K`: B's panels packed once, then row block by row block.
///
/// # Safety
/// The CPU has `K`'s features; [`gemm_cols_at`]'s contract and checks hold.
unsafe fn drive<K: Micro>(
    c: *mut f32,
    ldc: usize,
    a: View,
    b: View,
    start: Start,
    finish: Finish,
    cols: std::ops::Range<usize>,
) {
    let (m, k) = (a.rows, a.cols);
    let (mr, nr) = (K::MR, K::NR);
    let width = cols.end - cols.start;
    let panels = width.div_ceil(nr);
    SCRATCH.with(|s| {
        let mut s = s.borrow_mut();
        let [bs, as_, es] = &mut *s;
        // Row-major B is read in place (its rows are contiguous runs of `nr`), but for a
        // last panel narrower than `nr`; stored transposed, it is packed.
        let direct = b.cs == 1;
        let bpack = aligned(bs, panels * k * nr);
        if !direct {
            pack_b(bpack, &b, cols.start, cols.end, nr);
        } else if !width.is_multiple_of(nr) {
            let j = cols.end - width % nr;
            pack_b(&mut bpack[(panels - 1) * k * nr..], &b, j, cols.end, nr);
        }
        let apack = aligned(as_, k * mr);
        let edge = aligned(es, 2 * mr * nr);
        let (etile, emask) = edge.split_at_mut(mr * nr);
        let cp = c;
        for i0 in (0..m).step_by(mr) {
            let rows = mr.min(m - i0);
            let (ap, ars, aks) = if a.cs == 1 && rows == mr {
                (a.data.as_ptr().add(i0 * a.rs), a.rs, 1)
            } else {
                pack_a(apack, &a, i0, rows, mr);
                (apack.as_ptr(), 1, mr)
            };
            for p in 0..panels {
                let j0 = cols.start + p * nr;
                let w = nr.min(cols.end - j0);
                let (bp, bks) = if direct && w == nr {
                    (b.data.as_ptr().add(j0), b.rs)
                } else {
                    (bpack.as_ptr().add(p * k * nr), nr)
                };
                let sp = match start {
                    Start::Zero => StartP::Zero,
                    Start::Bias(bias) => StartP::Bias(bias.as_ptr().add(j0)),
                    Start::Current => StartP::Current,
                };
                if rows == mr && w == nr {
                    let fp = match finish {
                        Finish::Plain => FinishP::Plain,
                        Finish::Relu => FinishP::Relu,
                        Finish::MaskPositive(mask) => {
                            FinishP::Mask(mask.as_ptr().add(i0 * ldc + j0), ldc)
                        }
                    };
                    K::tile(k, ap, ars, aks, bp, bks, cp.add(i0 * ldc + j0), ldc, sp, fp);
                } else {
                    // An edge tile: through a full local tile, then its valid part back.
                    // Only the valid part of the local tile and mask is read in (what lies
                    // past it is computed and dropped, so any values there do).
                    let mut ebias = [0f32; 32];
                    for r in 0..rows {
                        let at = (i0 + r) * ldc + j0;
                        if let Start::Current = start {
                            let row = std::slice::from_raw_parts(cp.add(at), w);
                            etile[r * nr..r * nr + w].copy_from_slice(row);
                        }
                        if let Finish::MaskPositive(mask) = finish {
                            emask[r * nr..r * nr + w].copy_from_slice(&mask[at..at + w]);
                        }
                    }
                    let sp = match start {
                        Start::Bias(bias) => {
                            ebias[..w].copy_from_slice(&bias[j0..j0 + w]);
                            StartP::Bias(ebias.as_ptr())
                        }
                        _ => sp,
                    };
                    let fp = match finish {
                        Finish::Plain => FinishP::Plain,
                        Finish::Relu => FinishP::Relu,
                        Finish::MaskPositive(_) => FinishP::Mask(emask.as_ptr(), nr),
                    };
                    // The row block's A as the whole tiles read it (packed above when
                    // `rows < mr`, zero past `rows`).
                    K::tile(k, ap, ars, aks, bp, bks, etile.as_mut_ptr(), nr, sp, fp);
                    for r in 0..rows {
                        let row = std::slice::from_raw_parts_mut(cp.add((i0 + r) * ldc + j0), w);
                        row.copy_from_slice(&etile[r * nr..r * nr + w]);
                    }
                }
            }
        }
    });
}

/// B's columns `j0..j1` as panels of `nr`: `k` rows of `nr` values each, zero past `j1`.
fn pack_b(out: &mut [f32], b: &View, j0: usize, j1: usize, nr: usize) {
    let k = b.rows;
    for (p, panel) in out.chunks_exact_mut(k * nr).enumerate() {
        let c0 = j0 + p * nr;
        let w = nr.min(j1 - c0);
        if b.cs == 1 && w == nr {
            // Whole rows of the panel (`nr` is 16 or 32): a `copy_from_slice` of a run
            // whose length the compiler does not know is a call to memcpy each.
            for (kk, row) in panel.chunks_exact_mut(nr).enumerate() {
                let src = &b.data[kk * b.rs + c0..kk * b.rs + c0 + nr];
                // Whole 16-value pieces, each a fixed-size copy the compiler inlines.
                for (d, v) in row.chunks_exact_mut(16).zip(src.chunks_exact(16)) {
                    let d: &mut [f32; 16] = d.try_into().expect("16 values");
                    *d = v.try_into().expect("16 values");
                }
            }
        } else if b.cs == 1 {
            for (kk, row) in panel.chunks_exact_mut(nr).enumerate() {
                let src = &b.data[kk * b.rs + c0..kk * b.rs + c0 + w];
                row[..w].copy_from_slice(src);
                row[w..].fill(0.0);
            }
        } else {
            // Stored transposed: column q of the panel is a contiguous run of `b.data`.
            if w < nr {
                panel.fill(0.0);
            }
            #[cfg(target_arch = "x86_64")]
            if b.rs == 1 && w == nr && std::arch::is_x86_feature_detected!("avx") {
                // SAFETY: AVX checked; the panel's columns c0..c0 + nr are inside B.
                unsafe { transpose_into_panel(panel, nr, b, c0) };
                continue;
            }
            for q in 0..w {
                let col = &b.data[(c0 + q) * b.cs..];
                for kk in 0..k {
                    panel[kk * nr + q] = col[kk * b.rs];
                }
            }
        }
    }
}

/// A whole panel of a B stored transposed (`b.rs == 1`: column `c0 + q` is a run of `k`
/// values), eight columns by eight rows of k at a time through an 8 x 8 register transpose
/// (element by element, every store touched a new cache line of the panel); the last `k % 8`
/// rows one by one. The same values in the same places as the loop it replaces.
///
/// # Safety
/// The CPU has AVX; columns `c0..c0 + nr` are inside `b`, `nr` is a multiple of 8 and
/// `panel` holds `b.rows * nr` values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn transpose_into_panel(panel: &mut [f32], nr: usize, b: &View, c0: usize) {
    use std::arch::x86_64::*;
    let k = b.rows;
    assert!(
        panel.len() >= k * nr && nr.is_multiple_of(8) && (c0 + nr - 1) * b.cs + k <= b.data.len()
    );
    let (src, dst) = (b.data.as_ptr(), panel.as_mut_ptr());
    let whole = k - k % 8;
    for q0 in (0..nr).step_by(8) {
        let col = |i: usize| src.add((c0 + q0 + i) * b.cs);
        for kk in (0..whole).step_by(8) {
            let r: [__m256; 8] = std::array::from_fn(|i| _mm256_loadu_ps(col(i).add(kk)));
            let t0 = _mm256_unpacklo_ps(r[0], r[1]);
            let t1 = _mm256_unpackhi_ps(r[0], r[1]);
            let t2 = _mm256_unpacklo_ps(r[2], r[3]);
            let t3 = _mm256_unpackhi_ps(r[2], r[3]);
            let t4 = _mm256_unpacklo_ps(r[4], r[5]);
            let t5 = _mm256_unpackhi_ps(r[4], r[5]);
            let t6 = _mm256_unpacklo_ps(r[6], r[7]);
            let t7 = _mm256_unpackhi_ps(r[6], r[7]);
            let s0 = _mm256_shuffle_ps::<0x44>(t0, t2);
            let s1 = _mm256_shuffle_ps::<0xEE>(t0, t2);
            let s2 = _mm256_shuffle_ps::<0x44>(t1, t3);
            let s3 = _mm256_shuffle_ps::<0xEE>(t1, t3);
            let s4 = _mm256_shuffle_ps::<0x44>(t4, t6);
            let s5 = _mm256_shuffle_ps::<0xEE>(t4, t6);
            let s6 = _mm256_shuffle_ps::<0x44>(t5, t7);
            let s7 = _mm256_shuffle_ps::<0xEE>(t5, t7);
            let rows = [
                _mm256_permute2f128_ps::<0x20>(s0, s4),
                _mm256_permute2f128_ps::<0x20>(s1, s5),
                _mm256_permute2f128_ps::<0x20>(s2, s6),
                _mm256_permute2f128_ps::<0x20>(s3, s7),
                _mm256_permute2f128_ps::<0x31>(s0, s4),
                _mm256_permute2f128_ps::<0x31>(s1, s5),
                _mm256_permute2f128_ps::<0x31>(s2, s6),
                _mm256_permute2f128_ps::<0x31>(s3, s7),
            ];
            for (j, v) in rows.into_iter().enumerate() {
                _mm256_storeu_ps(dst.add((kk + j) * nr + q0), v);
            }
        }
        for kk in whole..k {
            for i in 0..8 {
                *dst.add(kk * nr + q0 + i) = *col(i).add(kk);
            }
        }
    }
}

/// Rows `i0..i0 + rows` of A as a `k x mr` block (element `(r, kk)` at `kk * mr + r`), zero
/// past `rows`.
fn pack_a(out: &mut [f32], a: &View, i0: usize, rows: usize, mr: usize) {
    let k = a.cols;
    let out = &mut out[..k * mr];
    if rows < mr {
        out.fill(0.0);
    }
    if a.rs == 1 && rows == mr && mr == 8 {
        // Whole blocks of the AVX-512 kernel: fixed-size copies the compiler inlines (a
        // `copy_from_slice` of a length it does not know is a call to memcpy each).
        for (kk, d) in out.chunks_exact_mut(8).enumerate() {
            let src = &a.data[i0 + kk * a.cs..i0 + kk * a.cs + 8];
            let d: &mut [f32; 8] = d.try_into().expect("8 values");
            *d = src.try_into().expect("8 values");
        }
    } else if a.rs == 1 {
        for kk in 0..k {
            let src = &a.data[i0 + kk * a.cs..i0 + kk * a.cs + rows];
            out[kk * mr..kk * mr + rows].copy_from_slice(src);
        }
    } else {
        for r in 0..rows {
            let row = &a.data[(i0 + r) * a.rs..];
            for kk in 0..k {
                out[kk * mr + r] = row[kk * a.cs];
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{FinishP, Micro, StartP};
    use std::arch::x86_64::*;

    /// 8 rows x 32 columns: 16 accumulators of 16 lanes.
    pub(super) struct K8x32;

    /// How many steps of k ahead B's rows are prefetched.
    const PREFETCH: usize = 16;

    impl Micro for K8x32 {
        const MR: usize = 8;
        const NR: usize = 32;

        #[inline(always)]
        unsafe fn tile(
            k: usize,
            a: *const f32,
            ars: usize,
            aks: usize,
            bp: *const f32,
            bks: usize,
            c: *mut f32,
            ldc: usize,
            start: StartP,
            finish: FinishP,
        ) {
            tile(k, a, ars, aks, bp, bks, c, ldc, start, finish)
        }
    }

    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn tile(
        k: usize,
        a: *const f32,
        ars: usize,
        aks: usize,
        bp: *const f32,
        bks: usize,
        c: *mut f32,
        ldc: usize,
        start: StartP,
        finish: FinishP,
    ) {
        let mut acc = [[_mm512_setzero_ps(); 2]; 8];
        match start {
            StartP::Zero => {}
            StartP::Bias(b) => {
                let (b0, b1) = (_mm512_loadu_ps(b), _mm512_loadu_ps(b.add(16)));
                for row in acc.iter_mut() {
                    *row = [b0, b1];
                }
            }
            StartP::Current => {
                for (r, row) in acc.iter_mut().enumerate() {
                    let p = c.add(r * ldc);
                    *row = [_mm512_loadu_ps(p), _mm512_loadu_ps(p.add(16))];
                }
            }
        }
        for kk in 0..k {
            let b = bp.add(kk * bks);
            // B's row `PREFETCH` steps ahead (in place, its rows are a row of B apart, from
            // L2), into L1 before the loads need it; past the end it only names an address.
            let ahead = bp.wrapping_add((kk + PREFETCH) * bks);
            _mm_prefetch::<_MM_HINT_T0>(ahead as *const i8);
            _mm_prefetch::<_MM_HINT_T0>(ahead.wrapping_add(16) as *const i8);
            let (b0, b1) = (_mm512_loadu_ps(b), _mm512_loadu_ps(b.add(16)));
            let ak = a.add(kk * aks);
            for (r, row) in acc.iter_mut().enumerate() {
                let x = _mm512_set1_ps(*ak.add(r * ars));
                row[0] = _mm512_fmadd_ps(x, b0, row[0]);
                row[1] = _mm512_fmadd_ps(x, b1, row[1]);
            }
        }
        let zero = _mm512_setzero_ps();
        for (r, row) in acc.iter().enumerate() {
            let p = c.add(r * ldc);
            for (h, &v) in row.iter().enumerate() {
                let v = match finish {
                    FinishP::Plain => v,
                    // Keep v where it is > 0 or NaN (not <= 0), as `super::relu`.
                    FinishP::Relu => {
                        _mm512_mask_mov_ps(zero, _mm512_cmp_ps_mask::<_CMP_NLE_UQ>(v, zero), v)
                    }
                    FinishP::Mask(m, ld) => {
                        let mv = _mm512_loadu_ps(m.add(r * ld + 16 * h));
                        _mm512_mask_mov_ps(zero, _mm512_cmp_ps_mask::<_CMP_GT_OQ>(mv, zero), v)
                    }
                };
                _mm512_storeu_ps(p.add(16 * h), v);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{FinishP, Micro, StartP};
    use std::arch::x86_64::*;

    /// 6 rows x 16 columns: 12 accumulators of 8 lanes.
    pub(super) struct K6x16;

    /// How many steps of k ahead B's rows are prefetched.
    const PREFETCH: usize = 16;

    impl Micro for K6x16 {
        const MR: usize = 6;
        const NR: usize = 16;

        #[inline(always)]
        unsafe fn tile(
            k: usize,
            a: *const f32,
            ars: usize,
            aks: usize,
            bp: *const f32,
            bks: usize,
            c: *mut f32,
            ldc: usize,
            start: StartP,
            finish: FinishP,
        ) {
            tile(k, a, ars, aks, bp, bks, c, ldc, start, finish)
        }
    }

    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn tile(
        k: usize,
        a: *const f32,
        ars: usize,
        aks: usize,
        bp: *const f32,
        bks: usize,
        c: *mut f32,
        ldc: usize,
        start: StartP,
        finish: FinishP,
    ) {
        let mut acc = [[_mm256_setzero_ps(); 2]; 6];
        match start {
            StartP::Zero => {}
            StartP::Bias(b) => {
                let (b0, b1) = (_mm256_loadu_ps(b), _mm256_loadu_ps(b.add(8)));
                for row in acc.iter_mut() {
                    *row = [b0, b1];
                }
            }
            StartP::Current => {
                for (r, row) in acc.iter_mut().enumerate() {
                    let p = c.add(r * ldc);
                    *row = [_mm256_loadu_ps(p), _mm256_loadu_ps(p.add(8))];
                }
            }
        }
        for kk in 0..k {
            let b = bp.add(kk * bks);
            // As in the AVX-512 kernel: B's row `PREFETCH` steps ahead (one cache line).
            _mm_prefetch::<_MM_HINT_T0>(bp.wrapping_add((kk + PREFETCH) * bks) as *const i8);
            let (b0, b1) = (_mm256_loadu_ps(b), _mm256_loadu_ps(b.add(8)));
            let ak = a.add(kk * aks);
            for (r, row) in acc.iter_mut().enumerate() {
                let x = _mm256_broadcast_ss(&*ak.add(r * ars));
                row[0] = _mm256_fmadd_ps(x, b0, row[0]);
                row[1] = _mm256_fmadd_ps(x, b1, row[1]);
            }
        }
        let zero = _mm256_setzero_ps();
        for (r, row) in acc.iter().enumerate() {
            let p = c.add(r * ldc);
            for (h, &v) in row.iter().enumerate() {
                let v = match finish {
                    FinishP::Plain => v,
                    FinishP::Relu => _mm256_and_ps(v, _mm256_cmp_ps::<_CMP_NLE_UQ>(v, zero)),
                    FinishP::Mask(m, ld) => {
                        let mv = _mm256_loadu_ps(m.add(r * ld + 8 * h));
                        _mm256_and_ps(v, _mm256_cmp_ps::<_CMP_GT_OQ>(mv, zero))
                    }
                };
                _mm256_storeu_ps(p.add(8 * h), v);
            }
        }
    }
}

/// How a group's operand is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Row-major as the product reads it.
    RowMajor,
    /// The row-major transpose of what the product reads.
    Transposed,
}

/// `c[g] = start[g] + a[g] b[g]` (then `finish`) for `groups` products `m x k` by `k x n`,
/// stored group after group (`c`, and a [`Finish::MaskPositive`] mask, `m x n` row-major per
/// group; a [`Start::Bias`] `n` per group), shared out over libtorch's threads by column
/// panels, with [`best_path`]. The bits do not depend on the thread count.
///
/// # Panics
/// If a slice's length is not its shape's.
#[allow(clippy::too_many_arguments)]
pub fn group_gemm(
    c: &mut [f32],
    a: &[f32],
    a_layout: Layout,
    b: &[f32],
    b_layout: Layout,
    (groups, m, n, k): (usize, usize, usize, usize),
    start: Start,
    finish: Finish,
) {
    assert_eq!(c.len(), groups * m * n, "output");
    assert_eq!(a.len(), groups * m * k, "A");
    assert_eq!(b.len(), groups * k * n, "B");
    if let Start::Bias(bias) = start {
        assert_eq!(bias.len(), groups * n, "bias");
    }
    if let Finish::MaskPositive(mask) = finish {
        assert_eq!(mask.len(), groups * m * n, "mask");
    }
    let timed = crate::product_timing::enabled().then(std::time::Instant::now);
    let path = best_path();
    fn view(d: &[f32], layout: Layout, g: usize, rows: usize, cols: usize) -> View<'_> {
        let d = &d[g * rows * cols..(g + 1) * rows * cols];
        match layout {
            Layout::RowMajor => View::row_major(d, rows, cols),
            Layout::Transposed => View::transposed(d, rows, cols),
        }
    }
    // Work items: (group, 32-column panel), shared out in order; a thread's items of one
    // group form one column range.
    let per_group = n.div_ceil(32);
    let items = groups * per_group;
    let threads = torch_threads().min(items.max(1));
    let out = OutPtr(c.as_mut_ptr());
    on_team(threads, &|t, nt| {
        let r = share(items, t, nt);
        let mut item = r.start;
        while item < r.end {
            let g = item / per_group;
            let last = r.end.min((g + 1) * per_group);
            let cols = (item - g * per_group) * 32..((last - g * per_group) * 32).min(n);
            // The group's output, by pointer: other threads may be writing its other columns.
            let cg = out.get().wrapping_add(g * m * n);
            let s = match start {
                Start::Bias(bias) => Start::Bias(&bias[g * n..(g + 1) * n]),
                s => s,
            };
            let f = match finish {
                Finish::MaskPositive(mask) => {
                    Finish::MaskPositive(&mask[g * m * n..(g + 1) * m * n])
                }
                f => f,
            };
            // SAFETY: `cg` covers the group's `m x n` output (its length checked above);
            // the threads' items are disjoint, so no other thread touches columns `cols`.
            unsafe {
                gemm_cols_at(
                    path,
                    cg,
                    n,
                    view(a, a_layout, g, m, k),
                    view(b, b_layout, g, k, n),
                    s,
                    f,
                    cols,
                );
            }
            item = last;
        }
    });
    if let Some(t0) = timed {
        let layout = |l: Layout| match l {
            Layout::RowMajor => "row-major",
            Layout::Transposed => "transposed",
        };
        let start = match start {
            Start::Zero => "zero",
            Start::Bias(_) => "bias",
            Start::Current => "current",
        };
        let finish = match finish {
            Finish::Plain => "plain",
            Finish::Relu => "relu",
            Finish::MaskPositive(_) => "relu mask",
        };
        crate::product_timing::record(
            format!(
                "g{groups} {m}x{n}x{k}, A {}, B {}, {start}, {finish}",
                layout(a_layout),
                layout(b_layout)
            ),
            t0.elapsed().as_secs_f64(),
            2.0 * (groups * m * n * k) as f64,
        );
    }
}

/// The output's pointer, shared with the team (each thread writes its own columns).
#[derive(Clone, Copy)]
struct OutPtr(*mut f32);
// SAFETY: see `group_gemm`: disjoint columns per thread.
unsafe impl Sync for OutPtr {}
unsafe impl Send for OutPtr {}
impl OutPtr {
    fn get(&self) -> *mut f32 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(len: usize, seed: u64) -> Vec<f32> {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        (0..len)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                ((x >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
            })
            .collect()
    }

    /// Every path gives the scalar definition's bits, for edge shapes, both layouts of
    /// both operands, every start and finish, and any column split.
    #[test]
    fn every_path_gives_the_definitions_bits() {
        let paths: Vec<Path> = [Path::Avx512, Path::Avx2Fma]
            .into_iter()
            .filter(|&p| available(p))
            .collect();
        for &(m, n, k) in &[
            (1, 1, 1),
            (7, 5, 3),
            (8, 32, 17),
            (13, 45, 9),
            (256, 64, 8),
            (30, 70, 64),
        ] {
            let (a, b) = (data(m * k, 1), data(k * n, 2));
            let (bias, mask, init) = (data(n, 3), data(m * n, 4), data(m * n, 5));
            for (al, bl) in [(false, false), (true, false), (false, true), (true, true)] {
                let av = if al {
                    View::transposed(&a, m, k)
                } else {
                    View::row_major(&a, m, k)
                };
                let bv = if bl {
                    View::transposed(&b, k, n)
                } else {
                    View::row_major(&b, k, n)
                };
                for s in [Start::Zero, Start::Bias(&bias), Start::Current] {
                    for f in [Finish::Plain, Finish::Relu, Finish::MaskPositive(&mask)] {
                        let mut want = init.clone();
                        gemm_cols(Path::Scalar, &mut want, n, av, bv, s, f, 0..n);
                        for &p in &paths {
                            let mut got = init.clone();
                            let split = n / 3;
                            gemm_cols(p, &mut got, n, av, bv, s, f, split..n);
                            gemm_cols(p, &mut got, n, av, bv, s, f, 0..split);
                            let same = want
                                .iter()
                                .zip(&got)
                                .all(|(x, y)| x.to_bits() == y.to_bits());
                            assert!(
                                same,
                                "{p:?} differs at {m}x{n}x{k}, {al}/{bl}, {s:?}, {f:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// The chain is the product: close to a sum in f64.
    #[test]
    fn the_chain_is_the_product() {
        let (m, n, k) = (5, 6, 40);
        let (a, b) = (data(m * k, 7), data(k * n, 8));
        let mut c = vec![0f32; m * n];
        gemm_cols(
            best_path(),
            &mut c,
            n,
            View::row_major(&a, m, k),
            View::row_major(&b, k, n),
            Start::Zero,
            Finish::Plain,
            0..n,
        );
        for i in 0..m {
            for j in 0..n {
                let exact: f64 = (0..k)
                    .map(|kk| a[i * k + kk] as f64 * b[kk * n + j] as f64)
                    .sum();
                assert!((c[i * n + j] as f64 - exact).abs() < 1e-5, "{i},{j}");
            }
        }
    }

    /// NaN passes the ReLU; -0 and negatives become +0.
    #[test]
    fn relu_keeps_nan_and_zeroes_the_rest() {
        for p in [Path::Avx512, Path::Avx2Fma, Path::Scalar]
            .into_iter()
            .filter(|&p| available(p))
        {
            let bias = [f32::NAN, -0.0, -1.0, 2.0];
            let mut c = vec![9f32; 4];
            let a = [0f32];
            let b = [0f32; 4];
            gemm_cols(
                p,
                &mut c,
                4,
                View::row_major(&a, 1, 1),
                View::row_major(&b, 1, 4),
                Start::Bias(&bias),
                Finish::Relu,
                0..4,
            );
            assert!(c[0].is_nan(), "{p:?}");
            assert_eq!(
                c[1..].iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                [0, 0, 2f32.to_bits()],
                "{p:?}"
            );
        }
    }
}
