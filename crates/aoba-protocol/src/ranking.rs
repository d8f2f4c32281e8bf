//! Ranked predictions: at each query instant a predictor orders the beams of the
//! codebook from most to least likely to be the best, with a score each (3GPP
//! BM-Case2 reports Top-K beams; DeepSense's DBA score reads the top 3). The
//! protocol uses the first beam of the ranking.

/// How many ranked beams a [`crate::PeriodRecord`] keeps per instant (Top-1..Top-5).
pub const TOP_K: usize = 5;

/// Beams ranked best first, each with the predictor's score (higher is better;
/// a probability for learned models, an array gain for the EKF, a negative beam
/// distance for trackers that name one beam).
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    beams: Vec<usize>,
    scores: Vec<f32>,
}

/// `x`'s bits as an unsigned integer that sorts as [`f32::total_cmp`] orders.
fn total_order_bits(x: f32) -> u32 {
    let b = x.to_bits();
    if b >> 31 == 1 {
        !b
    } else {
        b | 0x8000_0000
    }
}

impl Ranking {
    /// All `scores.len()` beams ordered by descending score; ties go to the lower
    /// beam index, so the first beam is the arg-max that takes the first maximum.
    /// A NaN score ranks last.
    pub fn from_scores(scores: &[f32]) -> Self {
        // One integer per beam, ordered as (score descending in `f32::total_cmp`'s
        // order, NaN as -inf; then beam ascending), so that a plain integer sort
        // gives the order: the one of the comparison sort it replaces, several
        // times faster on the 64 beams of every query instant.
        let mut keys: Vec<u64> = scores
            .iter()
            .enumerate()
            .map(|(b, &s)| {
                let s = if s.is_nan() { f32::NEG_INFINITY } else { s };
                (u64::from(!total_order_bits(s)) << 32) | b as u64
            })
            .collect();
        keys.sort_unstable();
        let beams: Vec<usize> = keys.iter().map(|k| (k & 0xFFFF_FFFF) as usize).collect();
        let scores = beams.iter().map(|&b| scores[b]).collect();
        Self { beams, scores }
    }

    /// All `q` beams ranked by their distance to the (fractional) beam position `at`;
    /// the score is minus the distance. At an equal distance the lower beam comes
    /// first, except that the beam `at.round()` (clamped to the codebook) always
    /// comes first, so the top beam equals rounding.
    pub fn by_distance(at: f64, q: usize) -> Self {
        let top = if q == 0 {
            0
        } else {
            at.round().clamp(0.0, (q - 1) as f64) as usize
        };
        let dist = |b: usize| (b as f64 - at).abs();
        let beams = if at.is_finite() && at.abs() < 1e9 {
            Self::walk_out(at, top, q)
        } else {
            Self::sorted_by_distance(at, top, q)
        };
        let scores = beams.iter().map(|&b| -(dist(b) as f32)).collect();
        Self { beams, scores }
    }

    /// The order of [`Ranking::by_distance`] without sorting: `top`, then the beams at
    /// or below `at` (walking down) and those above it (walking up) merged by
    /// distance, the lower beam first at a tie. Each side's distances strictly grow
    /// while `|at|` is far below 2^52, so the merge gives the sorted order.
    fn walk_out(at: f64, top: usize, q: usize) -> Vec<usize> {
        let dist = |b: usize| (b as f64 - at).abs();
        let mut beams = Vec::with_capacity(q);
        if q == 0 {
            return beams;
        }
        beams.push(top);
        // Beams 0..up are at or below `at`, up..q above it.
        let up0 = (0..q).find(|&b| b as f64 > at).unwrap_or(q);
        let (mut down, mut up) = (up0, up0);
        while down > 0 || up < q {
            let take_down = match (down > 0, up < q) {
                (true, true) => dist(down - 1) <= dist(up),
                (d, _) => d,
            };
            let b = if take_down {
                down -= 1;
                down
            } else {
                up += 1;
                up - 1
            };
            if b != top {
                beams.push(b);
            }
        }
        beams
    }

    /// The order of [`Ranking::by_distance`] by sorting: for a position that is not
    /// finite or too far out for [`Ranking::walk_out`]'s exact distances.
    fn sorted_by_distance(at: f64, top: usize, q: usize) -> Vec<usize> {
        let dist = |b: usize| (b as f64 - at).abs();
        let mut beams: Vec<usize> = (0..q).collect();
        beams.sort_unstable_by(|&a, &b| {
            (b == top)
                .cmp(&(a == top))
                .then(dist(a).total_cmp(&dist(b)))
                .then(a.cmp(&b))
        });
        beams
    }

    /// All `q` beams ranked around one named beam (nearest first): what a
    /// predictor that names a single beam (hold, ARIMA) implies.
    pub fn around(beam: usize, q: usize) -> Self {
        Self::by_distance(beam as f64, q)
    }

    /// The ranked beams, best first.
    pub fn beams(&self) -> &[usize] {
        &self.beams
    }

    /// The score of each ranked beam, in the same order.
    pub fn scores(&self) -> &[f32] {
        &self.scores
    }

    /// The top beam (`None` for an empty ranking).
    pub fn best(&self) -> Option<usize> {
        self.beams.first().copied()
    }

    /// The first `k` beams (fewer if the ranking is shorter).
    pub fn top(&self, k: usize) -> &[usize] {
        &self.beams[..k.min(self.beams.len())]
    }

    /// The ranking with `first` moved to the front (a predictor whose chosen beam
    /// must lead its ranking, whatever the scores say); unchanged if `first` is absent.
    pub fn led_by(mut self, first: usize) -> Self {
        if let Some(i) = self.beams.iter().position(|&b| b == first) {
            let b = self.beams.remove(i);
            let s = self.scores.remove(i);
            self.beams.insert(0, b);
            self.scores.insert(0, s);
        }
        self
    }

    /// True when the ranking holds each of the beams `0..q` exactly once.
    pub fn is_permutation_of(&self, q: usize) -> bool {
        let mut seen = vec![false; q];
        self.beams.len() == q
            && self
                .beams
                .iter()
                .all(|&b| b < q && !std::mem::replace(&mut seen[b], true))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_keys_give_the_comparison_sorts_order() {
        // The comparison sort `from_scores` used before: descending total order,
        // NaN as -inf, ties to the lower beam.
        let reference = |scores: &[f32]| -> Vec<usize> {
            let key = |b: usize| {
                let s = scores[b];
                if s.is_nan() {
                    f32::NEG_INFINITY
                } else {
                    s
                }
            };
            let mut beams: Vec<usize> = (0..scores.len()).collect();
            beams.sort_by(|&a, &b| key(b).total_cmp(&key(a)).then(a.cmp(&b)));
            beams
        };
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        let mut state = 7u64;
        for case in 0..500 {
            let n = 1 + case % 70;
            let scores: Vec<f32> = (0..n)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let r = (state >> 33) as u32;
                    match r % 10 {
                        0 => specials[(r as usize / 10) % specials.len()],
                        // Repeated values, so that ties are common.
                        1..=3 => ((r / 10) % 4) as f32 * 0.25,
                        _ => f32::from_bits(r).clamp(-1e30, 1e30),
                    }
                })
                .collect();
            assert_eq!(
                Ranking::from_scores(&scores).beams(),
                &reference(&scores)[..],
                "{scores:?}"
            );
        }
    }

    #[test]
    fn scores_rank_descending_with_ties_to_the_lower_beam() {
        let r = Ranking::from_scores(&[0.1, 0.4, 0.4, f32::NAN, 0.05]);
        assert_eq!(r.beams(), &[1, 2, 0, 4, 3]);
        assert_eq!(r.best(), Some(1));
        assert_eq!(r.top(2), &[1, 2]);
        assert!(r.is_permutation_of(5));
        assert_eq!(r.scores()[0], 0.4);
    }

    #[test]
    fn distance_ranking_starts_at_the_rounded_beam() {
        let r = Ranking::around(3, 8);
        assert_eq!(r.beams(), &[3, 2, 4, 1, 5, 0, 6, 7]);
        // 2.5 rounds to 3: the tie with 2 goes to 3; then 1 and 4 tie at 1.5.
        assert_eq!(Ranking::by_distance(2.5, 8).top(4), &[3, 2, 1, 4]);
        // Outside the codebook: clamped, then nearest.
        assert_eq!(Ranking::by_distance(9.2, 8).top(3), &[7, 6, 5]);
        assert_eq!(Ranking::by_distance(-1.0, 4).beams(), &[0, 1, 2, 3]);
        assert!(Ranking::by_distance(2.4, 8).is_permutation_of(8));
    }

    #[test]
    fn walking_out_gives_the_sorted_distance_order() {
        // Every position on a grid of quarter beams (halves are the ties), inside and
        // outside the codebook, for small and odd codebooks.
        for q in [0usize, 1, 2, 3, 7, 64] {
            for k in -40..=(4 * q as i64 + 40) {
                let at = k as f64 / 4.0 - 0.3 * ((k % 3) as f64 == 1.0) as u8 as f64;
                let top = if q == 0 {
                    0
                } else {
                    at.round().clamp(0.0, (q - 1) as f64) as usize
                };
                assert_eq!(
                    Ranking::walk_out(at, top, q),
                    Ranking::sorted_by_distance(at, top, q),
                    "q {q}, at {at}"
                );
            }
        }
    }

    #[test]
    fn led_by_moves_one_beam_to_the_front() {
        let r = Ranking::from_scores(&[0.5, 0.3, 0.2]).led_by(2);
        assert_eq!(r.beams(), &[2, 0, 1]);
        assert_eq!(r.scores(), &[0.2, 0.5, 0.3]);
    }
}
