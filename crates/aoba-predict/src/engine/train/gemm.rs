//! The one matrix product of the training engine: row-major `f32` arrays, either operand
//! read transposed, through the `gemm` crate's cache-blocked SIMD kernels on the calling
//! thread (the engine parallelises over chunks of the batch, never inside a product, so
//! every sum is taken in the same order on any number of threads).

/// Where a product goes: `Set` replaces the contents of the slice, `Add` adds to them.
pub(crate) enum Out<'a> {
    Set(&'a mut [f32]),
    Add(&'a mut [f32]),
}

/// An operand as the product reads it: `N` as stored (row-major), `T` transposed
/// (BLAS's `'N'` and `'T'`).
#[derive(Clone, Copy)]
pub(crate) enum Op<'a> {
    N(&'a [f32]),
    T(&'a [f32]),
}

/// `c[m x n] (+)= op(a) op(b)`, the shape given as `[m, n, k]`.
///
/// `a` is `[m x k]` row-major (`Op::N`), or `[k x m]` read transposed (`Op::T`); `b` is
/// `[k x n]`, or `[n x k]` read transposed. With `Out::Add` the product is added to `c`,
/// with `Out::Set` it replaces it.
pub(crate) fn mm(out: Out<'_>, [m, n, k]: [usize; 3], a: Op<'_>, b: Op<'_>) {
    let (c, acc) = match out {
        Out::Set(c) => (c, false),
        Out::Add(c) => (c, true),
    };
    let (a, ta) = match a {
        Op::N(a) => (a, false),
        Op::T(a) => (a, true),
    };
    let (b, tb) = match b {
        Op::N(b) => (b, false),
        Op::T(b) => (b, true),
    };
    assert!(c.len() >= m * n, "mm: output {} < {m} x {n}", c.len());
    assert!(a.len() >= m * k, "mm: lhs {} < {m} x {k}", a.len());
    assert!(b.len() >= k * n, "mm: rhs {} < {k} x {n}", b.len());
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !acc {
            c[..m * n].fill(0.0);
        }
        return;
    }
    let (a_rs, a_cs) = if ta { (1, m as isize) } else { (k as isize, 1) };
    let (b_rs, b_cs) = if tb { (1, k as isize) } else { (n as isize, 1) };
    // SAFETY: the asserts above bound every index the strides reach: lhs (i, l) at
    // i * a_rs + l * a_cs < m * k, rhs (l, j) < k * n, dst (i, j) = i * n + j < m * n.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            acc,
            a.as_ptr(),
            a_cs,
            a_rs,
            b.as_ptr(),
            b_cs,
            b_rs,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// Adds `bias` (`[n]`) to every row of `c` (`[rows x n]`).
pub(crate) fn add_bias(c: &mut [f32], bias: &[f32]) {
    for row in c.chunks_exact_mut(bias.len()) {
        for (x, &b) in row.iter_mut().zip(bias) {
            *x += b;
        }
    }
}

/// Adds the column sums of `d` (`[rows x n]`) to `g` (`[n]`): a bias's gradient.
pub(crate) fn add_col_sums(g: &mut [f32], d: &[f32]) {
    for row in d.chunks_exact(g.len()) {
        for (x, &v) in g.iter_mut().zip(row) {
            *x += v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(m: usize, n: usize, k: usize, a: &[f32], ta: bool, b: &[f32], tb: bool) -> Vec<f32> {
        let mut c = vec![0.0f32; m * n];
        for i in 0..m {
            for j in 0..n {
                let mut s = 0.0f64;
                for l in 0..k {
                    let x = if ta { a[l * m + i] } else { a[i * k + l] };
                    let y = if tb { b[j * k + l] } else { b[l * n + j] };
                    s += f64::from(x) * f64::from(y);
                }
                c[i * n + j] = s as f32;
            }
        }
        c
    }

    fn op(x: &[f32], t: bool) -> Op<'_> {
        if t {
            Op::T(x)
        } else {
            Op::N(x)
        }
    }

    #[test]
    fn every_transpose_matches_the_naive_product_and_accumulates() {
        let (m, n, k) = (37, 19, 23);
        let a: Vec<f32> = (0..m * k)
            .map(|i| ((i * 7919) % 101) as f32 / 50.0 - 1.0)
            .collect();
        let b: Vec<f32> = (0..k * n)
            .map(|i| ((i * 104_729) % 97) as f32 / 48.0 - 1.0)
            .collect();
        for ta in [false, true] {
            for tb in [false, true] {
                let want = naive(m, n, k, &a, ta, &b, tb);
                let mut c = vec![7.0f32; m * n];
                let dims = [m, n, k];
                mm(Out::Set(&mut c), dims, op(&a, ta), op(&b, tb));
                for (x, y) in c.iter().zip(&want) {
                    assert!((x - y).abs() < 1e-4, "{ta} {tb}: {x} vs {y}");
                }
                mm(Out::Add(&mut c), dims, op(&a, ta), op(&b, tb));
                for (x, y) in c.iter().zip(&want) {
                    assert!((x - 2.0 * y).abs() < 2e-4, "acc {ta} {tb}: {x} vs {y}");
                }
            }
        }
    }
}
