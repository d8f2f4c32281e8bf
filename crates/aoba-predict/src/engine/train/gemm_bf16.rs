//! The training engine's BF16 matrix product ([`crate::TrainPrecision::Bf16`]): both
//! operands rounded to bf16 (round to nearest even, NaN stays NaN, subnormals flushed to
//! zero as the hardware's conversion does), the products summed in FP32 by AVX512_BF16's
//! `vdpbf16ps` (`_mm512_dpbf16_ps`), two products per lane and instruction, in `k` order.
//! There is no portable fallback: a CPU without AVX512_BF16 refuses the option
//! ([`bf16_supported`], [`crate::NativeError::Bf16Unsupported`]). Like the FP32 product it
//! runs on the calling thread, so every sum is taken in the same order on any number of
//! threads. The weights of a training step are rounded and packed once per step
//! ([`Bf16Weights`]); other operands are packed at each product.

use super::gemm::{Op, Out};
use std::sync::{Arc, Mutex};

/// Columns of `op(b)` per packed block: four 16-lane vectors.
const BLOCK: usize = 64;
/// Rows of `op(a)` per register tile.
const ROWS: usize = 4;

/// Whether this CPU runs the BF16 product (AVX512F and AVX512_BF16).
pub(crate) fn bf16_supported() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512bf16")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The packed weights of the training step in progress: `None` outside a BF16
/// training step (evaluation and FP32 steps take the FP32 product). A scratch of the
/// step, not part of the network's value, so any two compare equal.
#[derive(Clone, Debug, Default)]
pub(crate) struct StepWeights(pub(crate) Option<Arc<Bf16Weights>>);

impl PartialEq for StepWeights {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// `x` rounded to bf16 (its bits): round to nearest, ties to even; a NaN stays a (quiet)
/// NaN of the same sign; a subnormal becomes a zero of the same sign (what
/// `vcvtneps2bf16` and `vdpbf16ps` do with them).
pub(crate) fn to_bf16(x: f32) -> u16 {
    let bits = x.to_bits();
    if x.is_nan() {
        return ((bits >> 16) | 0x0040) as u16;
    }
    if x.is_subnormal() {
        return ((bits >> 16) & 0x8000) as u16;
    }
    let round = 0x7fff + ((bits >> 16) & 1);
    (bits.wrapping_add(round) >> 16) as u16
}

/// The `f32` value of bf16 bits.
#[cfg(test)]
pub(crate) fn from_bf16(h: u16) -> f32 {
    f32::from_bits(u32::from(h) << 16)
}

/// Two bf16 values in one 32-bit word, `lo` first (the pair `vdpbf16ps` multiplies).
fn pair(lo: f32, hi: f32) -> u32 {
    join(to_bf16(lo), to_bf16(hi))
}

/// Two bf16 values in one 32-bit word, `lo` first.
fn join(lo: u16, hi: u16) -> u32 {
    u32::from(lo) | (u32::from(hi) << 16)
}

/// `dst[i] = to_bf16(src[i])`, 16 at a time by `vcvtneps2bf16` (the same bits: tested).
fn round_row(src: &[f32], dst: &mut [u16]) {
    assert_eq!(src.len(), dst.len(), "round_row: lengths");
    #[cfg(target_arch = "x86_64")]
    if bf16_supported() {
        // SAFETY: the features are present; the lengths are equal.
        unsafe { avx::round_row(src, dst) };
        return;
    }
    for (d, &x) in dst.iter_mut().zip(src) {
        *d = to_bf16(x);
    }
}

/// `op(b)` (`[k x n]`) rounded and packed: column blocks of [`BLOCK`] (the last one
/// padded to a multiple of 16 with zeros), each `[k / 2 rounded up][width]` pairs of
/// consecutive rows (the odd last row paired with a zero).
#[derive(Debug, PartialEq)]
pub(crate) struct PackedB {
    k: usize,
    n: usize,
    /// Pairs of `k` rows.
    kp: usize,
    data: Vec<u32>,
}

impl PackedB {
    pub(crate) fn new(b: Op<'_>, k: usize, n: usize) -> Self {
        let kp = k.div_ceil(2);
        let mut data = vec![0u32; kp * n.next_multiple_of(16)];
        // Block `j0 / BLOCK` starts at `j0 * kp`: every block before it is BLOCK wide.
        let width = |j0: usize| (n - j0).min(BLOCK).next_multiple_of(16);
        match b {
            // Rows 2p and 2p + 1, rounded along j (contiguous), then cut into the blocks.
            Op::N(b) => {
                let (mut lo, mut hi) = (vec![0u16; n], vec![0u16; n]);
                for p in 0..kp {
                    round_row(&b[2 * p * n..][..n], &mut lo);
                    if 2 * p + 1 < k {
                        round_row(&b[(2 * p + 1) * n..][..n], &mut hi);
                    } else {
                        hi.fill(0);
                    }
                    for j0 in (0..n).step_by(BLOCK) {
                        let w = width(j0);
                        let out = &mut data[j0 * kp + p * w..][..w];
                        for ((o, &x), &y) in out.iter_mut().zip(&lo[j0..]).zip(&hi[j0..]) {
                            *o = join(x, y);
                        }
                    }
                }
            }
            // Column j of `op(b)` is row j of the stored array: read along l (the
            // weights, packed once a step).
            Op::T(b) => {
                for j in 0..n {
                    let (j0, jj) = (j - j % BLOCK, j % BLOCK);
                    let w = width(j0);
                    let row = &b[j * k..][..k];
                    for p in 0..kp {
                        let hi = if 2 * p + 1 < k { row[2 * p + 1] } else { 0.0 };
                        data[j0 * kp + p * w + jj] = pair(row[2 * p], hi);
                    }
                }
            }
        }
        Self { k, n, kp, data }
    }
}

/// `op(a)` (`[m x k]`) rounded and packed: `[m][k / 2 rounded up]` pairs.
fn pack_a(a: Op<'_>, m: usize, k: usize) -> Vec<u32> {
    let kp = k.div_ceil(2);
    let mut out = vec![0u32; m * kp];
    match a {
        Op::N(a) => {
            let mut t = vec![0u16; 2 * kp];
            for (row, o) in a[..m * k].chunks_exact(k).zip(out.chunks_exact_mut(kp)) {
                round_row(row, &mut t[..k]);
                for (o, q) in o.iter_mut().zip(t.chunks_exact(2)) {
                    *o = join(q[0], q[1]);
                }
            }
        }
        // Rows 2p and 2p + 1 of the stored array, rounded along i (contiguous); the
        // writes walk the `m` packed rows, each along its pairs.
        Op::T(a) => {
            let (mut lo, mut hi) = (vec![0u16; m], vec![0u16; m]);
            for p in 0..kp {
                round_row(&a[2 * p * m..][..m], &mut lo);
                if 2 * p + 1 < k {
                    round_row(&a[(2 * p + 1) * m..][..m], &mut hi);
                } else {
                    hi.fill(0);
                }
                for (i, (&x, &y)) in lo.iter().zip(&hi).enumerate() {
                    out[i * kp + p] = join(x, y);
                }
            }
        }
    }
    out
}

/// A packed right operand's address, `k`, reading (transposed or not) and `n`.
type PackKey = (usize, usize, bool, usize);

/// The rounded, packed weights of one training step, made the first time a product
/// reads them as its right operand; the parameters do not change during a step, so a
/// slice of them is known by its address, length and reading.
#[derive(Debug)]
pub(crate) struct Bf16Weights {
    /// Address range of the parameter vector.
    lo: usize,
    hi: usize,
    packed: Mutex<Vec<(PackKey, Arc<PackedB>)>>,
}

impl Bf16Weights {
    /// An empty cache for the parameter vector `params`.
    pub(crate) fn new(params: &[f32]) -> Self {
        let r = params.as_ptr_range();
        Self {
            lo: r.start as usize,
            hi: r.end as usize,
            packed: Mutex::new(Vec::new()),
        }
    }

    /// `op(b)` packed: from the cache when `b` lies in the parameter vector.
    fn get(&self, b: Op<'_>, k: usize, n: usize) -> Arc<PackedB> {
        let (s, t) = match b {
            Op::N(s) => (s, false),
            Op::T(s) => (s, true),
        };
        let r = s.as_ptr_range();
        if (r.start as usize) < self.lo || r.end as usize > self.hi {
            return Arc::new(PackedB::new(b, k, n));
        }
        let key = (r.start as usize, k, t, n);
        let mut cache = self.packed.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, p)) = cache.iter().find(|(q, _)| *q == key) {
            return Arc::clone(p);
        }
        let p = Arc::new(PackedB::new(b, k, n));
        cache.push((key, Arc::clone(&p)));
        p
    }
}

/// [`super::gemm::mm`] with bf16 operands and FP32 sums; `weights` packs (and keeps)
/// the right operand when it is a slice of the parameters.
///
/// # Panics
/// If an operand is shorter than its shape, or the CPU lacks AVX512_BF16 (the trainer
/// refuses the option before: [`bf16_supported`]).
pub(crate) fn mm_bf16(
    weights: Option<&Bf16Weights>,
    out: Out<'_>,
    [m, n, k]: [usize; 3],
    a: Op<'_>,
    b: Op<'_>,
) {
    let (c, acc) = match out {
        Out::Set(c) => (c, false),
        Out::Add(c) => (c, true),
    };
    let len = |o: &Op<'_>| match o {
        Op::N(x) | Op::T(x) => x.len(),
    };
    assert!(c.len() >= m * n, "mm_bf16: output {} < {m} x {n}", c.len());
    assert!(len(&a) >= m * k, "mm_bf16: lhs {} < {m} x {k}", len(&a));
    assert!(len(&b) >= k * n, "mm_bf16: rhs {} < {k} x {n}", len(&b));
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !acc {
            c[..m * n].fill(0.0);
        }
        return;
    }
    assert!(bf16_supported(), "mm_bf16: this CPU lacks AVX512_BF16");
    let pb = match weights {
        Some(w) => w.get(b, k, n),
        None => Arc::new(PackedB::new(b, k, n)),
    };
    let pa = pack_a(a, m, k);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: AVX512F and AVX512_BF16 are present (asserted above); `pa` holds `m * kp`
    // pairs, `pb` the blocks of `k x n`, `c` at least `m * n` values.
    unsafe {
        avx::product(&mut c[..m * n], acc, m, &pa, &pb);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (pa, pb, acc);
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{PackedB, BLOCK, ROWS};
    use std::arch::x86_64::*;

    /// [`super::round_row`]: 16 values per `vcvtneps2bf16`, the tail by
    /// [`super::to_bf16`].
    #[target_feature(enable = "avx512f,avx512bf16")]
    pub(super) unsafe fn round_row(src: &[f32], dst: &mut [u16]) {
        let full = src.len() / 16 * 16;
        for (s, d) in src[..full]
            .chunks_exact(16)
            .zip(dst[..full].chunks_exact_mut(16))
        {
            // SAFETY: 16 values read, 16 written.
            unsafe {
                let v = _mm512_loadu_ps(s.as_ptr());
                let h: __m256i = std::mem::transmute(_mm512_cvtneps_pbh(v));
                _mm256_storeu_si256(d.as_mut_ptr().cast(), h);
            }
        }
        for (d, &x) in dst[full..].iter_mut().zip(&src[full..]) {
            *d = super::to_bf16(x);
        }
    }

    /// `c (+)= a b` from the packed operands, block by block of columns, [`ROWS`] rows
    /// at a time.
    #[target_feature(enable = "avx512f,avx512bf16")]
    pub(super) unsafe fn product(c: &mut [f32], acc: bool, m: usize, a: &[u32], b: &PackedB) {
        let (n, kp) = (b.n, b.kp);
        debug_assert_eq!(a.len(), m * kp);
        debug_assert!(b.k.div_ceil(2) == kp);
        let mut off = 0;
        for j0 in (0..n).step_by(BLOCK) {
            let cols = (n - j0).min(BLOCK);
            let vecs = cols.div_ceil(16);
            let block = &b.data[off..off + kp * vecs * 16];
            off += kp * vecs * 16;
            for i0 in (0..m).step_by(ROWS) {
                let rows = (m - i0).min(ROWS);
                let t = Tile {
                    a: &a[i0 * kp..(i0 + rows) * kp],
                    b: block,
                    kp,
                    c: &mut c[i0 * n + j0..],
                    ldc: n,
                    cols,
                    acc,
                };
                // SAFETY: the features are enabled in this function.
                unsafe {
                    match (rows, vecs) {
                        (4, 4) => t.run::<4, 4>(),
                        (4, 3) => t.run::<4, 3>(),
                        (4, 2) => t.run::<4, 2>(),
                        (4, 1) => t.run::<4, 1>(),
                        (3, 4) => t.run::<3, 4>(),
                        (3, 3) => t.run::<3, 3>(),
                        (3, 2) => t.run::<3, 2>(),
                        (3, 1) => t.run::<3, 1>(),
                        (2, 4) => t.run::<2, 4>(),
                        (2, 3) => t.run::<2, 3>(),
                        (2, 2) => t.run::<2, 2>(),
                        (2, 1) => t.run::<2, 1>(),
                        (1, 4) => t.run::<1, 4>(),
                        (1, 3) => t.run::<1, 3>(),
                        (1, 2) => t.run::<1, 2>(),
                        _ => t.run::<1, 1>(),
                    }
                }
            }
        }
    }

    /// One register tile: `R` rows of `a`, `V` vectors of 16 columns of a block of `b`.
    struct Tile<'a> {
        a: &'a [u32],
        b: &'a [u32],
        kp: usize,
        /// The tile's top-left value of the output, its row stride and valid columns.
        c: &'a mut [f32],
        ldc: usize,
        cols: usize,
        acc: bool,
    }

    impl Tile<'_> {
        #[target_feature(enable = "avx512f,avx512bf16")]
        unsafe fn run<const R: usize, const V: usize>(self) {
            let width = V * 16;
            let mask = |v: usize| -> __mmask16 {
                let valid = self.cols.saturating_sub(v * 16).min(16);
                ((1u32 << valid) - 1) as __mmask16
            };
            let mut sums = [[_mm512_setzero_ps(); V]; R];
            if self.acc {
                for (r, row) in sums.iter_mut().enumerate() {
                    for (v, s) in row.iter_mut().enumerate() {
                        // SAFETY: the mask keeps the load to the tile's valid columns
                        // of row `r`, inside `c`.
                        *s = unsafe {
                            _mm512_maskz_loadu_ps(
                                mask(v),
                                self.c.as_ptr().add(r * self.ldc + v * 16),
                            )
                        };
                    }
                }
            }
            let bp = self.b.as_ptr();
            for p in 0..self.kp {
                let mut bv = [_mm512_setzero_si512(); V];
                for (v, x) in bv.iter_mut().enumerate() {
                    // SAFETY: the block holds `kp * width` pairs.
                    *x = unsafe { _mm512_loadu_si512(bp.add(p * width + v * 16).cast()) };
                }
                for (r, row) in sums.iter_mut().enumerate() {
                    let av = _mm512_set1_epi32(self.a[r * self.kp + p] as i32);
                    // SAFETY: a 512-bit integer vector reinterpreted as 32 bf16 values.
                    let av: __m512bh = unsafe { std::mem::transmute(av) };
                    for (s, &x) in row.iter_mut().zip(&bv) {
                        // SAFETY: as above.
                        let x: __m512bh = unsafe { std::mem::transmute(x) };
                        *s = _mm512_dpbf16_ps(*s, av, x);
                    }
                }
            }
            for (r, row) in sums.iter().enumerate() {
                for (v, &s) in row.iter().enumerate() {
                    // SAFETY: the mask keeps the store inside `c`'s valid columns.
                    unsafe {
                        _mm512_mask_storeu_ps(
                            self.c.as_mut_ptr().add(r * self.ldc + v * 16),
                            mask(v),
                            s,
                        );
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::train::gemm::mm;

    fn data(len: usize, seed: usize) -> Vec<f32> {
        (0..len)
            .map(|i| {
                let x = ((i * 7919 + seed * 104_729) % 1013) as f32 / 506.5 - 1.0;
                // Values that bf16 does not hold exactly.
                x * 1.000_123 + 1e-3
            })
            .collect()
    }

    fn at(x: &[f32], t: bool, rows: usize, cols: usize, r: usize, c: usize) -> f32 {
        if t {
            x[c * rows + r]
        } else {
            x[r * cols + c]
        }
    }

    /// The f64 product of the bf16-rounded operands, and the sums of `|a| |b|`.
    fn reference(
        [m, n, k]: [usize; 3],
        a: &[f32],
        ta: bool,
        b: &[f32],
        tb: bool,
        round: bool,
    ) -> (Vec<f64>, Vec<f64>) {
        let r = |x: f32| {
            if round {
                f64::from(from_bf16(to_bf16(x)))
            } else {
                f64::from(x)
            }
        };
        let (mut c, mut abs) = (vec![0.0; m * n], vec![0.0; m * n]);
        for i in 0..m {
            for j in 0..n {
                for l in 0..k {
                    let p = r(at(a, ta, m, k, i, l)) * r(at(b, tb, k, n, l, j));
                    c[i * n + j] += p;
                    abs[i * n + j] += p.abs();
                }
            }
        }
        (c, abs)
    }

    fn op(x: &[f32], t: bool) -> Op<'_> {
        if t {
            Op::T(x)
        } else {
            Op::N(x)
        }
    }

    #[test]
    fn rounding_is_to_nearest_even_keeps_nan_and_flushes_subnormals() {
        assert_eq!(to_bf16(1.0), 0x3f80);
        // 1 + 2^-8 is halfway between 1 and 1 + 2^-7: ties to the even 1.
        assert_eq!(to_bf16(1.0 + 2f32.powi(-8)), 0x3f80);
        // 1 + 3 * 2^-8 is halfway between 1 + 2^-7 and 1 + 2^-6: ties to the even upper.
        assert_eq!(to_bf16(1.0 + 3.0 * 2f32.powi(-8)), 0x3f82);
        assert_eq!(to_bf16(1.0 + 2f32.powi(-8) + 2f32.powi(-20)), 0x3f81);
        assert_eq!(to_bf16(-2.5), 0xc020);
        assert!(from_bf16(to_bf16(f32::NAN)).is_nan());
        assert!(from_bf16(to_bf16(-f32::NAN)).is_nan());
        // A NaN whose payload lies in the dropped bits only stays a NaN.
        assert!(from_bf16(to_bf16(f32::from_bits(0x7f80_0001))).is_nan());
        assert_eq!(to_bf16(f32::INFINITY), 0x7f80);
        assert_eq!(to_bf16(f32::MAX), 0x7f80, "rounds up to infinity");
        assert_eq!(to_bf16(-1e-40), 0x8000);
        assert_eq!(to_bf16(f32::MIN_POSITIVE), 0x0080);
    }

    #[test]
    fn the_hardware_rounding_gives_the_bits_of_to_bf16() {
        if !bf16_supported() {
            eprintln!("no AVX512_BF16 on this CPU: the BF16 product is refused, not tested");
            return;
        }
        let mut src: Vec<f32> = [
            0.0,
            -0.0,
            1.0,
            1.0 + 2f32.powi(-8),
            1.0 + 3.0 * 2f32.powi(-8),
            -2.5,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7f80_0001),
            f32::from_bits(0xffc1_2345),
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MAX,
            f32::MIN_POSITIVE,
            1e-40,
            -1e-40,
            f32::from_bits(1),
        ]
        .to_vec();
        src.extend(data(47, 8).iter().map(|x| x * 1e-3));
        let mut hw = vec![0u16; src.len()];
        round_row(&src, &mut hw);
        for (x, h) in src.iter().zip(&hw) {
            let want = to_bf16(*x);
            if x.is_nan() {
                assert!(from_bf16(*h).is_nan(), "{x}: {h:#06x}");
            } else {
                assert_eq!(*h, want, "{x} ({:#010x})", x.to_bits());
            }
        }
    }

    #[test]
    fn the_hardware_product_matches_the_f64_product_of_rounded_inputs() {
        if !bf16_supported() {
            eprintln!("no AVX512_BF16 on this CPU: the BF16 product is refused, not tested");
            return;
        }
        for &(m, n, k) in &[
            (1, 1, 1),
            (5, 17, 3),
            (37, 19, 23),
            (9, 130, 64),
            (4, 64, 257),
            (13, 65, 2),
        ] {
            let a = data(m * k, 1);
            let b = data(k * n, 2);
            for ta in [false, true] {
                for tb in [false, true] {
                    let (want, abs) = reference([m, n, k], &a, ta, &b, tb, true);
                    let mut c = vec![7.0f32; m * n];
                    mm_bf16(None, Out::Set(&mut c), [m, n, k], op(&a, ta), op(&b, tb));
                    let tol = |i: usize| (k as f64 + 2.0) * 2f64.powi(-24) * abs[i] + 1e-30;
                    for (i, (&x, &y)) in c.iter().zip(&want).enumerate() {
                        let e = (f64::from(x) - y).abs();
                        assert!(e <= tol(i), "{m}x{n}x{k} {ta} {tb} [{i}]: {x} vs {y}");
                    }
                    let before = c.clone();
                    mm_bf16(None, Out::Add(&mut c), [m, n, k], op(&a, ta), op(&b, tb));
                    for (i, (&x, &y)) in c.iter().zip(&before).enumerate() {
                        let e = (f64::from(x) - 2.0 * want[i]).abs();
                        assert!(
                            e <= 2.0 * tol(i) + 1e-6 * f64::from(y.abs()),
                            "acc {m}x{n}x{k} [{i}]: {x}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_product_is_within_bf16_error_of_the_fp32_product_and_not_equal_to_it() {
        if !bf16_supported() {
            eprintln!("no AVX512_BF16 on this CPU: the BF16 product is refused, not tested");
            return;
        }
        let (m, n, k) = (33, 70, 45);
        let (a, b) = (data(m * k, 3), data(k * n, 4));
        let mut fp32 = vec![0.0f32; m * n];
        mm(Out::Set(&mut fp32), [m, n, k], Op::N(&a), Op::T(&b));
        let mut bf = vec![0.0f32; m * n];
        mm_bf16(None, Out::Set(&mut bf), [m, n, k], Op::N(&a), Op::T(&b));
        let (_, abs) = reference([m, n, k], &a, false, &b, true, false);
        let mut differ = 0;
        for (i, (&x, &y)) in bf.iter().zip(&fp32).enumerate() {
            // Each operand is off by at most 2^-9 of itself, so a product by 2^-8.
            assert!(
                f64::from((x - y).abs()) <= 2f64.powi(-7) * abs[i],
                "[{i}]: {x} vs {y}"
            );
            differ += usize::from(x != y);
        }
        assert!(
            differ > m * n / 2,
            "only {differ} of {} values differ from FP32",
            m * n
        );
    }

    #[test]
    fn nan_operands_give_nan_and_cached_weights_give_the_same_bits() {
        if !bf16_supported() {
            eprintln!("no AVX512_BF16 on this CPU: the BF16 product is refused, not tested");
            return;
        }
        let (m, n, k) = (6, 20, 11);
        let mut a = data(m * k, 5);
        let params = data(k * n + 10, 6);
        let w = &params[10..];
        let cache = Bf16Weights::new(&params);
        let mut plain = vec![0.0f32; m * n];
        mm_bf16(None, Out::Set(&mut plain), [m, n, k], Op::N(&a), Op::N(w));
        for _ in 0..2 {
            let mut cached = vec![0.0f32; m * n];
            mm_bf16(
                Some(&cache),
                Out::Set(&mut cached),
                [m, n, k],
                Op::N(&a),
                Op::N(w),
            );
            assert_eq!(
                cached.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                plain.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
        assert_eq!(cache.packed.lock().unwrap().len(), 1, "packed once");
        a[2 * k + 3] = f32::NAN;
        mm_bf16(
            Some(&cache),
            Out::Set(&mut plain),
            [m, n, k],
            Op::N(&a),
            Op::N(w),
        );
        for i in 0..m {
            for j in 0..n {
                assert_eq!(plain[i * n + j].is_nan(), i == 2, "[{i}][{j}]");
            }
        }
    }
}
