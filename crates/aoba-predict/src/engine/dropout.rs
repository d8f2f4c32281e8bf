//! Dropout masks drawn on the host: SplitMix64 expanded in parallel blocks, two elements
//! per 64-bit draw. The native engine applies them; burn's dropout layer
//! (`burn_ref/dropout.rs`) draws its seed from burn's RNG and uses the same mask.

use crate::rng::SeedRng;

/// The mask of `n` elements for drop probability `prob` from `seed`: SplitMix64, two
/// elements per 64-bit draw, kept elements `1 / (1 - prob)`, dropped ones 0.
pub(crate) fn mask(seed: u64, n: usize, prob: f64) -> Vec<f32> {
    use rayon::prelude::*;
    let keep = 1.0 - prob;
    let threshold = (keep * 4_294_967_296.0) as u64; // P(u32 < threshold) = keep
    let scale = (1.0 / keep) as f32;
    // SplitMix64 is a counter: draw `j` of the stream is `mix(state + (j + 1) * gamma)`,
    // so blocks of the mask are made in parallel and equal the sequential stream.
    let start = SeedRng::new(seed).state;
    let mut mask = vec![0.0f32; n + (n & 1)];
    const BLOCK: usize = 1 << 14;
    mask.par_chunks_mut(2 * BLOCK)
        .enumerate()
        .for_each(|(b, out)| {
            let mut rng = SeedRng {
                state: start.wrapping_add((b as u64 * BLOCK as u64).wrapping_mul(GAMMA)),
            };
            for pair in out.chunks_exact_mut(2) {
                let bits = rng.next_u64();
                pair[0] = if bits >> 32 < threshold { scale } else { 0.0 };
                pair[1] = if bits & 0xffff_ffff < threshold {
                    scale
                } else {
                    0.0
                };
            }
        });
    mask.truncate(n);
    mask
}

/// SplitMix64's increment ([`SeedRng::next_u64`]).
const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parallel_mask_is_the_sequential_stream() {
        for n in [1, 2, 7, 40_000, 70_001] {
            let mut rng = SeedRng::new(5);
            let t = (0.7f64 * 4_294_967_296.0) as u64;
            let mut want = Vec::new();
            while want.len() < n {
                let bits = rng.next_u64();
                for half in [bits >> 32, bits & 0xffff_ffff] {
                    want.push(if half < t { (1.0 / 0.7f64) as f32 } else { 0.0 });
                }
            }
            want.truncate(n);
            assert_eq!(mask(5, n, 0.3), want, "n = {n}");
        }
    }
}
