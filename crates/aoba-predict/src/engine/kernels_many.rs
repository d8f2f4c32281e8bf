//! Dense layers of many users at once: `y_u = x_u W + b` for every user `u` of a batch,
//! each weight vector loaded once for a group of users, every output element summed in
//! exactly the order of the single-user [`Dense::accumulate`], so that a user's bits
//! never depend on who shares its batch.
//!
//! [`Dense::accumulate`] on AVX-512 (AVX2) sums each 16-lane (8-lane) vector of a
//! 32-column (16-column) block over the inputs in four independent chains (inputs
//! `i mod 4`, the `m mod 4` leftover inputs appended to chain 0), then adds
//! `(c0 + c1) + (c2 + c3)` to `y`. Every vector of a block follows that same recipe,
//! and the chains are independent, so they may be computed in any grouping: here `R` of
//! them at a time (all four for a small group, down to one for a large one, to stay
//! within the vector registers) for `G` users, each weight vector feeding `G` fused
//! multiply-adds. Columns beyond the blocks, and the portable path, go through the
//! single-user code for each user.

use super::kernels::{accumulate_rows, Dense, AVX2, AVX512};

/// Users per pass of the AVX-512 kernel: 2 x 8 accumulators of one chain at a time.
const GROUP_AVX512: usize = 8;
/// Users per pass of the AVX2 kernel (16 vector registers): 2 x 4 accumulators.
const GROUP_AVX2: usize = 4;

impl Dense {
    /// `y_u = x_u W + b` for every user `u`: `x` is `[users][inputs]`, `y`
    /// `[users][outputs]`, both row-major. Each row is bit for bit what
    /// [`Dense::forward`] gives for it alone.
    #[inline(always)]
    pub(crate) fn forward_many<const ISA: u8>(&self, x: &[f32], y: &mut [f32]) {
        for row in y.chunks_exact_mut(self.outputs) {
            row.copy_from_slice(&self.bias);
        }
        self.accumulate_many::<ISA>(x, y);
    }

    /// `y_u += x_u W` for every user `u` (`x` `[users][inputs]`, `y`
    /// `[users][outputs]`): each row bit for bit [`Dense::accumulate`] of it alone.
    ///
    /// Crate-private: `ISA` must not exceed what the CPU has, which only
    /// [`super::NativeModel`]'s dispatch guarantees.
    #[inline(always)]
    pub(crate) fn accumulate_many<const ISA: u8>(&self, x: &[f32], y: &mut [f32]) {
        let (m, n) = (self.inputs, self.outputs);
        if n == 0 {
            return;
        }
        debug_assert_eq!(y.len() % n, 0);
        let users = y.len() / n;
        debug_assert_eq!(x.len(), users * m);
        let group = match ISA {
            AVX512 => GROUP_AVX512,
            AVX2 => GROUP_AVX2,
            _ => 1,
        };
        if m == 0 {
            for yu in y.chunks_exact_mut(n) {
                self.accumulate::<ISA>(&[], yu);
            }
            return;
        }
        if group == 1 {
            for (xu, yu) in x.chunks_exact(m).zip(y.chunks_exact_mut(n)) {
                self.accumulate::<ISA>(xu, yu);
            }
            return;
        }
        for (xg, yg) in x.chunks(group * m).zip(y.chunks_mut(group * n)) {
            let size = yg.len() / n;
            if size == 1 {
                self.accumulate::<ISA>(xg, yg);
                continue;
            }
            // SAFETY: ISA is AVX512 or AVX2 only inside the forward pass compiled for,
            // and dispatched to only on, a CPU with those features; `xg` holds `size`
            // rows of `m` inputs and `yg` `size` rows of `n` outputs, and the weights
            // `m * n` values (`Dense::new`).
            let done = match ISA {
                #[cfg(target_arch = "x86_64")]
                AVX512 => unsafe { x86::group_avx512(&self.weight, n, size, xg, yg) },
                #[cfg(target_arch = "x86_64")]
                AVX2 => unsafe { x86::group_avx2(&self.weight, n, size, xg, yg) },
                _ => 0,
            };
            if done < n {
                for (xu, yu) in xg.chunks_exact(m).zip(yg.chunks_exact_mut(n)) {
                    accumulate_rows::<ISA>(&self.weight, n, done, xu, &mut yu[done..]);
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! The column blocks of `y_u += x_u W` for a group of users, with AVX-512 and AVX2
    //! intrinsics; the group size and the chains summed at a time are const parameters
    //! so that the accumulators live in registers.
    use std::arch::x86_64::*;

    /// The blocked columns of a group of `size` (2 to 8) users on AVX-512; returns how
    /// many columns it did (`n / 32 * 32`, as `accumulate_avx512`).
    ///
    /// # Safety
    /// The CPU must have AVX-512F; `w.len() == m * n`, `x.len() == size * m`,
    /// `y.len() == size * n` for some `m`.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn group_avx512(
        w: &[f32],
        n: usize,
        size: usize,
        x: &[f32],
        y: &mut [f32],
    ) -> usize {
        // Accumulators 2 x R x G within the 32 registers, leaving room for the
        // weights: all four chains at once for two users, one at a time for five.
        match size {
            2 => group_avx512_of::<2, 4>(w, n, x, y),
            3 => group_avx512_of::<3, 2>(w, n, x, y),
            4 => group_avx512_of::<4, 2>(w, n, x, y),
            5 => group_avx512_of::<5, 1>(w, n, x, y),
            6 => group_avx512_of::<6, 1>(w, n, x, y),
            7 => group_avx512_of::<7, 1>(w, n, x, y),
            8 => group_avx512_of::<8, 1>(w, n, x, y),
            _ => unreachable!("AVX-512 groups have 2 to {} users", super::GROUP_AVX512),
        }
    }

    /// `group_avx512` for `G` users, `R` (1, 2 or 4) of the four chains at a time.
    ///
    /// # Safety
    /// As `group_avx512`, with `size == G`.
    #[target_feature(enable = "avx512f")]
    unsafe fn group_avx512_of<const G: usize, const R: usize>(
        w: &[f32],
        n: usize,
        x: &[f32],
        y: &mut [f32],
    ) -> usize {
        let m = x.len() / G;
        let quads = m / 4 * 4;
        let blocked = n / 32 * 32;
        let (wp, xp, yp) = (w.as_ptr(), x.as_ptr(), y.as_mut_ptr());
        for j0 in (0..blocked).step_by(32) {
            // chains[c][g][half]: chain c (inputs c mod 4) of user g.
            let mut chains = [[[_mm512_setzero_ps(); 2]; G]; 4];
            // Input `i` into the accumulators `acc` of all G users.
            macro_rules! input {
                ($acc:expr, $i:expr) => {{
                    let i = $i;
                    let row = wp.add(i * n + j0);
                    let (w0, w1) = (_mm512_loadu_ps(row), _mm512_loadu_ps(row.add(16)));
                    for g in 0..G {
                        let xv = _mm512_set1_ps(*xp.add(g * m + i));
                        $acc[g][0] = _mm512_fmadd_ps(xv, w0, $acc[g][0]);
                        $acc[g][1] = _mm512_fmadd_ps(xv, w1, $acc[g][1]);
                    }
                }};
            }
            for first in (0..4).step_by(R) {
                let mut acc = [[[_mm512_setzero_ps(); 2]; G]; R];
                let mut i = 0;
                while i < quads {
                    for (r, a) in acc.iter_mut().enumerate() {
                        input!(a, i + first + r);
                    }
                    i += 4;
                }
                if first == 0 {
                    for i in quads..m {
                        input!(acc[0], i);
                    }
                }
                chains[first..first + R].copy_from_slice(&acc);
            }
            // y += (c0 + c1) + (c2 + c3), per user and half.
            let [c0, c1, c2, c3] = &chains;
            for (g, (((a, b), c), d)) in c0.iter().zip(c1).zip(c2).zip(c3).enumerate() {
                for (half, (((&a, &b), &c), &d)) in a.iter().zip(b).zip(c).zip(d).enumerate() {
                    let sum = _mm512_add_ps(_mm512_add_ps(a, b), _mm512_add_ps(c, d));
                    let out = yp.add(g * n + j0 + 16 * half);
                    _mm512_storeu_ps(out, _mm512_add_ps(_mm512_loadu_ps(out), sum));
                }
            }
        }
        blocked
    }

    /// The blocked columns of a group of `size` (2 to 4) users on AVX2; returns how
    /// many columns it did (`n / 16 * 16`, as `accumulate_avx2`).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA; `w.len() == m * n`, `x.len() == size * m`,
    /// `y.len() == size * n` for some `m`.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn group_avx2(
        w: &[f32],
        n: usize,
        size: usize,
        x: &[f32],
        y: &mut [f32],
    ) -> usize {
        // Accumulators 2 x R x G within the 16 registers, leaving room for the
        // weights and the broadcast inputs.
        match size {
            2 => group_avx2_of::<2, 2>(w, n, x, y),
            3 => group_avx2_of::<3, 1>(w, n, x, y),
            4 => group_avx2_of::<4, 1>(w, n, x, y),
            _ => unreachable!("AVX2 groups have 2 to {} users", super::GROUP_AVX2),
        }
    }

    /// `group_avx2` for `G` users, `R` (1, 2 or 4) of the four chains at a time.
    ///
    /// # Safety
    /// As `group_avx2`, with `size == G`.
    #[target_feature(enable = "avx2,fma")]
    unsafe fn group_avx2_of<const G: usize, const R: usize>(
        w: &[f32],
        n: usize,
        x: &[f32],
        y: &mut [f32],
    ) -> usize {
        let m = x.len() / G;
        let quads = m / 4 * 4;
        let blocked = n / 16 * 16;
        let (wp, xp, yp) = (w.as_ptr(), x.as_ptr(), y.as_mut_ptr());
        for j0 in (0..blocked).step_by(16) {
            let mut chains = [[[_mm256_setzero_ps(); 2]; G]; 4];
            macro_rules! input {
                ($acc:expr, $i:expr) => {{
                    let i = $i;
                    let row = wp.add(i * n + j0);
                    let (w0, w1) = (_mm256_loadu_ps(row), _mm256_loadu_ps(row.add(8)));
                    for g in 0..G {
                        let xv = _mm256_set1_ps(*xp.add(g * m + i));
                        $acc[g][0] = _mm256_fmadd_ps(xv, w0, $acc[g][0]);
                        $acc[g][1] = _mm256_fmadd_ps(xv, w1, $acc[g][1]);
                    }
                }};
            }
            for first in (0..4).step_by(R) {
                let mut acc = [[[_mm256_setzero_ps(); 2]; G]; R];
                let mut i = 0;
                while i < quads {
                    for (r, a) in acc.iter_mut().enumerate() {
                        input!(a, i + first + r);
                    }
                    i += 4;
                }
                if first == 0 {
                    for i in quads..m {
                        input!(acc[0], i);
                    }
                }
                chains[first..first + R].copy_from_slice(&acc);
            }
            // y += (c0 + c1) + (c2 + c3), per user and half.
            let [c0, c1, c2, c3] = &chains;
            for (g, (((a, b), c), d)) in c0.iter().zip(c1).zip(c2).zip(c3).enumerate() {
                for (half, (((&a, &b), &c), &d)) in a.iter().zip(b).zip(c).zip(d).enumerate() {
                    let sum = _mm256_add_ps(_mm256_add_ps(a, b), _mm256_add_ps(c, d));
                    let out = yp.add(g * n + j0 + 8 * half);
                    _mm256_storeu_ps(out, _mm256_add_ps(_mm256_loadu_ps(out), sum));
                }
            }
        }
        blocked
    }
}

#[cfg(test)]
mod tests {
    use super::super::kernels::PORTABLE;
    use super::super::{detect_simd, Simd};
    use super::*;

    /// Values of every sign and several magnitudes, so that any other summation order
    /// than the single-user one rounds differently somewhere.
    fn values(len: usize, seed: u32) -> Vec<f32> {
        (0..len)
            .map(|i| {
                let t = (i as f32 + 1.0) * 0.618_034 + seed as f32 * 0.414_213_5;
                (t * 12.9898).sin() * (1.0 + (t * 3.7).cos().abs() * 100.0)
            })
            .collect()
    }

    /// Every instruction set of this CPU, the portable one first.
    fn paths() -> Vec<u8> {
        let mut isas = vec![PORTABLE];
        if detect_simd() >= Simd::Avx2 {
            isas.push(AVX2);
        }
        if detect_simd() >= Simd::Avx512 {
            isas.push(AVX512);
        }
        isas
    }

    /// `accumulate_many` and `forward_many` against the single-user `accumulate` and
    /// `forward` of each user, bit for bit.
    fn check<const ISA: u8>(inputs: usize, outputs: usize, users: usize) {
        let d = Dense::new(
            values(inputs * outputs, 1),
            Some(values(outputs, 2)),
            inputs,
            outputs,
        );
        let x = values(users * inputs, 3 + users as u32);
        let mut y0 = values(users * outputs, 4);
        // A negative zero, which `+ 0.0` would turn positive.
        if let Some(v) = y0.last_mut() {
            *v = -0.0;
        }
        let mut many = y0.clone();
        d.accumulate_many::<ISA>(&x, &mut many);
        let mut forward = vec![f32::NAN; users * outputs];
        d.forward_many::<ISA>(&x, &mut forward);
        for u in 0..users {
            let xu = &x[u * inputs..][..inputs];
            let mut one = y0[u * outputs..][..outputs].to_vec();
            d.accumulate::<ISA>(xu, &mut one);
            let mut fwd = vec![0.0; outputs];
            d.forward::<ISA>(xu, &mut fwd);
            for j in 0..outputs {
                let (a, b) = (many[u * outputs + j], one[j]);
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "ISA {ISA}, {inputs}x{outputs}, {users} users, user {u}, output {j}: \
                     batched {a} vs alone {b}"
                );
                let (a, b) = (forward[u * outputs + j], fwd[j]);
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "forward, ISA {ISA}, user {u}, {j}"
                );
            }
        }
    }

    fn check_on(isa: u8, inputs: usize, outputs: usize, users: usize) {
        match isa {
            AVX512 => check::<AVX512>(inputs, outputs, users),
            AVX2 => check::<AVX2>(inputs, outputs, users),
            _ => check::<PORTABLE>(inputs, outputs, users),
        }
    }

    #[test]
    fn batched_dense_is_each_users_dense_bit_for_bit() {
        let outputs = [1, 9, 16, 31, 32, 40, 64, 100, 256, 1024];
        let inputs = [1, 2, 3, 4, 5, 6, 7, 8, 9, 13, 256];
        let users = [1, 2, 3, 4, 5, 6, 7, 8, 9, 17];
        for isa in paths() {
            for &n in &outputs {
                for &m in &inputs {
                    // The largest layers with a few group sizes only (debug builds).
                    let all: &[usize] = if n * m > 20_000 { &[1, 5, 17] } else { &users };
                    for &b in all {
                        check_on(isa, m, n, b);
                    }
                }
            }
        }
    }

    #[test]
    fn every_group_size_of_the_largest_layers_is_each_users_dense() {
        // The LSTM's recurrent shape (256 x 1024) and the ODE's (256 x 256) with every
        // group size and remainder of both SIMD kernels.
        for isa in paths() {
            for users in [2, 3, 4, 6, 7, 8, 9, 12, 16] {
                check_on(isa, 256, 256, users);
            }
            check_on(isa, 256, 1024, 9);
        }
    }

    #[test]
    fn no_inputs_or_no_users_leave_y_as_the_single_user_code_does() {
        for isa in paths() {
            for users in [0, 1, 3, 9] {
                check_on(isa, 0, 40, users);
                check_on(isa, 7, 33, users);
            }
        }
    }
}
