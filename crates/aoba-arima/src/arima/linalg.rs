//! Small dense linear-algebra helpers (the matrices here are at most a few
//! dozen rows): LU solves, a minimum-norm least-squares solve through the
//! pseudo-inverse (as `numpy.linalg.pinv(X).dot(y)` does) and the discrete
//! Lyapunov equation of the stationary state covariance.

/// Solves `A x = b` in place by LU decomposition with partial pivoting.
///
/// `a` is `n x n`, row-major, and is overwritten; `b` receives the solution.
/// Returns `false` when a zero pivot makes the system singular.
pub fn lu_solve(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    debug_assert_eq!(a.len(), n * n);
    debug_assert_eq!(b.len(), n);
    for col in 0..n {
        let mut piv = col;
        let mut best = a[col * n + col].abs();
        for row in col + 1..n {
            let v = a[row * n + col].abs();
            if v > best {
                best = v;
                piv = row;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if piv != col {
            for k in 0..n {
                a.swap(col * n + k, piv * n + k);
            }
            b.swap(col, piv);
        }
        let d = a[col * n + col];
        for row in col + 1..n {
            let f = a[row * n + col] / d;
            if f != 0.0 {
                a[row * n + col] = f;
                for k in col + 1..n {
                    a[row * n + k] -= f * a[col * n + k];
                }
                b[row] -= f * b[col];
            } else {
                a[row * n + col] = 0.0;
            }
        }
    }
    for row in (0..n).rev() {
        let mut s = b[row];
        for k in row + 1..n {
            s -= a[row * n + k] * b[k];
        }
        b[row] = s / a[row * n + row];
    }
    true
}

/// Minimum-norm least-squares solution `pinv(X) y` of an `m x n` row-major
/// matrix `x`, with numpy's default cut-off: singular values at or below
/// `1e-15 * max(singular values)` are treated as zero.
///
/// Empty problems (`m == 0` or `n == 0`) give a zero vector of length `n`,
/// as numpy does.
pub fn pinv_solve(x: &[f64], m: usize, n: usize, y: &[f64]) -> Vec<f64> {
    debug_assert_eq!(x.len(), m * n);
    debug_assert_eq!(y.len(), m);
    if m == 0 || n == 0 {
        return vec![0.0; n];
    }
    const RCOND: f64 = 1e-15;
    if m >= n {
        // A = U S V': pinv(A) y = V S^-1 U' y.
        let (u, s, v) = jacobi_svd(x, m, n);
        let smax = s.iter().cloned().fold(0.0, f64::max);
        let mut out = vec![0.0; n];
        for (k, &sk) in s.iter().enumerate() {
            if sk > RCOND * smax {
                let uy: f64 = (0..m).map(|i| u[i * n + k] * y[i]).sum();
                let c = uy / sk;
                for (j, o) in out.iter_mut().enumerate() {
                    *o += v[j * n + k] * c;
                }
            }
        }
        out
    } else {
        // Work with A' (n x m, tall): A' = U S V', so A = V S U' and
        // pinv(A) y = U S^-1 V' y.
        let mut xt = vec![0.0; n * m];
        for i in 0..m {
            for j in 0..n {
                xt[j * m + i] = x[i * n + j];
            }
        }
        let (u, s, v) = jacobi_svd(&xt, n, m);
        let smax = s.iter().cloned().fold(0.0, f64::max);
        let mut out = vec![0.0; n];
        for (k, &sk) in s.iter().enumerate() {
            if sk > RCOND * smax {
                let vy: f64 = (0..m).map(|i| v[i * m + k] * y[i]).sum();
                let c = vy / sk;
                for (j, o) in out.iter_mut().enumerate() {
                    *o += u[j * m + k] * c;
                }
            }
        }
        out
    }
}

/// One-sided (Hestenes) Jacobi SVD of a tall `m x n` (`m >= n`) row-major
/// matrix. Returns `(U, s, V)` with `U` `m x n`, `V` `n x n`, both row-major,
/// and `A = U diag(s) V'`.
fn jacobi_svd(a: &[f64], m: usize, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut u = a.to_vec();
    let mut v = vec![0.0; n * n];
    for j in 0..n {
        v[j * n + j] = 1.0;
    }
    for _sweep in 0..80 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for i in 0..m {
                    let up = u[i * n + p];
                    let uq = u[i * n + q];
                    alpha += up * up;
                    beta += uq * uq;
                    gamma += up * uq;
                }
                if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for i in 0..m {
                    let up = u[i * n + p];
                    let uq = u[i * n + q];
                    u[i * n + p] = c * up - s * uq;
                    u[i * n + q] = s * up + c * uq;
                }
                for i in 0..n {
                    let vp = v[i * n + p];
                    let vq = v[i * n + q];
                    v[i * n + p] = c * vp - s * vq;
                    v[i * n + q] = s * vp + c * vq;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut s = vec![0.0; n];
    for (k, sk) in s.iter_mut().enumerate() {
        let norm = (0..m)
            .map(|i| u[i * n + k] * u[i * n + k])
            .sum::<f64>()
            .sqrt();
        *sk = norm;
        if norm > 0.0 {
            for i in 0..m {
                u[i * n + k] /= norm;
            }
        }
    }
    (u, s, v)
}

/// Solves the discrete Lyapunov equation `P = T P T' + Q` for symmetric `Q`
/// (`k x k`, row-major), the unconditional covariance of a stationary state.
///
/// The symmetric unknowns are stacked into a linear system of size
/// `k (k + 1) / 2` solved by LU. Returns `None` when that system is singular
/// (a unit root of the transition matrix).
pub fn solve_discrete_lyapunov(t: &[f64], q: &[f64], k: usize) -> Option<Vec<f64>> {
    let idx = |i: usize, j: usize| -> usize {
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        // position of (a, b), a <= b, in row-wise upper-triangular order
        a * k - a * (a + 1) / 2 + b
    };
    let nu = k * (k + 1) / 2;
    let mut sys = vec![0.0; nu * nu];
    let mut rhs = vec![0.0; nu];
    // Equation for (i, j), i <= j:
    // P_ij - sum_{a,b} T_ia T_jb P_ab = Q_ij
    for i in 0..k {
        for j in i..k {
            let row = idx(i, j);
            rhs[row] = q[i * k + j];
            sys[row * nu + row] += 1.0;
            for a in 0..k {
                let tia = t[i * k + a];
                if tia == 0.0 {
                    continue;
                }
                for b in 0..k {
                    let tjb = t[j * k + b];
                    if tjb == 0.0 {
                        continue;
                    }
                    sys[row * nu + idx(a, b)] -= tia * tjb;
                }
            }
        }
    }
    if !lu_solve(&mut sys, nu, &mut rhs) {
        return None;
    }
    let mut p = vec![0.0; k * k];
    for i in 0..k {
        for j in 0..k {
            p[i * k + j] = rhs[idx(i, j)];
        }
    }
    Some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pinv_matches_exact_solution_and_min_norm() {
        // Over-determined, full rank.
        let x = [1.0, 0.0, 1.0, 1.0, 1.0, 2.0];
        let y = [1.0, 3.0, 5.0];
        let b = pinv_solve(&x, 3, 2, &y);
        assert!((b[0] - 1.0).abs() < 1e-12 && (b[1] - 2.0).abs() < 1e-12);
        // Under-determined: minimum-norm solution of x1 + x2 = 2 is (1, 1).
        let b = pinv_solve(&[1.0, 1.0], 1, 2, &[2.0]);
        assert!((b[0] - 1.0).abs() < 1e-12 && (b[1] - 1.0).abs() < 1e-12);
        // Rank deficient (duplicate columns).
        let x = [1.0, 1.0, 2.0, 2.0, 3.0, 3.0];
        let b = pinv_solve(&x, 3, 2, &[2.0, 4.0, 6.0]);
        assert!((b[0] - 1.0).abs() < 1e-12 && (b[1] - 1.0).abs() < 1e-12);
        assert_eq!(pinv_solve(&[], 0, 3, &[]), vec![0.0; 3]);
    }

    #[test]
    fn lyapunov_ar1() {
        let p = solve_discrete_lyapunov(&[0.5], &[2.0], 1).unwrap();
        assert!((p[0] - 2.0 / 0.75).abs() < 1e-12);
    }
}
