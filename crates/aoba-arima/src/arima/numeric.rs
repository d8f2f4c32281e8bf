//! Elementary numeric helpers that reproduce numpy's exact floating-point
//! behaviour where it matters (pairwise summation in `np.sum` / `np.mean`),
//! plus differencing and the constancy test used throughout pmdarima.

/// `np.sum` of a contiguous float64 array (numpy's pairwise summation with
/// 8 accumulators and blocks of 128), bit-for-bit.
pub fn np_sum(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        let mut r = 0.0;
        for &v in a {
            r += v;
        }
        r
    } else if n <= 128 {
        let mut r = [0.0f64; 8];
        r.copy_from_slice(&a[..8]);
        let mut i = 8;
        while i < n - (n % 8) {
            for j in 0..8 {
                r[j] += a[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        while i < n {
            res += a[i];
            i += 1;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        np_sum(&a[..n2]) + np_sum(&a[n2..])
    }
}

/// `np.mean` (NaN for an empty slice).
pub fn np_mean(a: &[f64]) -> f64 {
    np_sum(a) / a.len() as f64
}

/// `np.var` with `ddof = 0`.
pub fn np_var(a: &[f64]) -> f64 {
    let m = np_mean(a);
    let sq: Vec<f64> = a.iter().map(|v| (v - m) * (v - m)).collect();
    np_mean(&sq)
}

/// `d`-th order first differences (`np.diff(x, n=d)`); empty when
/// `d >= x.len()`.
pub fn diff(x: &[f64], d: usize) -> Vec<f64> {
    let mut out = x.to_vec();
    for _ in 0..d {
        if out.len() <= 1 {
            return Vec::new();
        }
        out = out.windows(2).map(|w| w[1] - w[0]).collect();
    }
    out
}

/// pmdarima's `is_constant`: every element equals the first one (an empty
/// slice counts as constant).
pub fn is_constant(x: &[f64]) -> bool {
    x.iter().all(|&v| v == x[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diff_and_constant() {
        assert_eq!(diff(&[1.0, 4.0, 9.0, 16.0], 1), vec![3.0, 5.0, 7.0]);
        assert_eq!(diff(&[1.0, 4.0, 9.0, 16.0], 2), vec![2.0, 2.0]);
        assert!(diff(&[1.0], 1).is_empty());
        assert!(is_constant(&[2.0, 2.0]));
        assert!(!is_constant(&[2.0, 2.5]));
        assert_eq!(np_sum(&[1.0; 20]), 20.0);
        assert_eq!(np_var(&[1.0, 3.0]), 1.0);
    }
}
