//! The industry's beam-prediction KPIs for one query instant, as pure formulas
//! (3GPP TR 38.843 BM-Case2 and DeepSense 6G), and the histogram that gives the
//! beam-power-difference percentiles and CDF. [`crate::Metrics`] accumulates them.
//!
//! With `ranked` the predictor's beams best first, `b*` the true best beam and
//! `g = G(ranked[0]) / G(b*)` the normalised gain of the beam used:
//! - Top-K hit: `b*` is among `ranked[..K]`.
//! - Top-1 within a margin `m` dB: `10 log10(1 / g) <= m`.
//! - Beam-power difference: `ΔP = 10 log10(G(b*) / G(ranked[0])) = -10 log10 g` dB
//!   (capped at [`BPD_CAP_DB`]).
//! - DBA distance at `k`: `min over j < k of min(|ranked[j] - b*| / Δ, 1)`, Δ = 5 beams;
//!   the DBA score is `(1/3) Σ_{k=1..3} (1 - mean distance at k)`.

/// The margin of "Top-1 within a margin" (dB).
pub const MARGIN_DB: f64 = 1.0;
/// DeepSense's distance normalisation of the DBA score (beams).
pub const DBA_DELTA: f64 = 5.0;
/// How many of the top beams the DBA score reads.
pub const DBA_TOP: usize = 3;
/// Beam-power differences are capped here (dB): a beam with no gain at all.
pub const BPD_CAP_DB: f64 = 100.0;
/// Width of one histogram bin of the beam-power difference (dB).
pub const BPD_BIN_DB: f64 = 0.01;
/// The histogram's bins cover `[0, BPD_RANGE_DB)`; larger differences share one overflow bin.
pub const BPD_RANGE_DB: f64 = 60.0;

/// Whether the true best beam is among the first `k` ranked beams.
pub fn top_k_hit(ranked: &[usize], best: usize, k: usize) -> bool {
    ranked.iter().take(k).any(|&b| b == best)
}

/// Beam-power difference (dB) between the best beam and the beam used, from the
/// normalised gain of the beam used (`0 <= g <= 1`); capped at [`BPD_CAP_DB`].
pub fn power_difference_db(normalized_gain: f64) -> f64 {
    if normalized_gain > 0.0 {
        (-10.0 * normalized_gain.log10()).clamp(0.0, BPD_CAP_DB)
    } else {
        BPD_CAP_DB
    }
}

/// Whether the beam used is within `margin_db` of the best beam.
pub fn within_margin(normalized_gain: f64, margin_db: f64) -> bool {
    power_difference_db(normalized_gain) <= margin_db + 1e-12
}

/// DeepSense's normalised distance of the best of the first `k` ranked beams to the
/// true best beam: `min_j min(|ranked[j] - best| / DBA_DELTA, 1)`; 1 for an empty list.
pub fn dba_distance(ranked: &[usize], best: usize, k: usize) -> f64 {
    ranked
        .iter()
        .take(k)
        .map(|&b| ((b as f64 - best as f64).abs() / DBA_DELTA).min(1.0))
        .fold(1.0, f64::min)
}

/// Counts of beam-power differences in bins of [`BPD_BIN_DB`] over `[0, BPD_RANGE_DB)`,
/// plus an overflow bin, and their exact sum (for the mean).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BpdHistogram {
    counts: Vec<u64>,
    sum_db: f64,
}

impl Default for BpdHistogram {
    fn default() -> Self {
        Self {
            counts: vec![0; Self::bins() + 1],
            sum_db: 0.0,
        }
    }
}

impl BpdHistogram {
    fn bins() -> usize {
        (BPD_RANGE_DB / BPD_BIN_DB).round() as usize
    }

    /// Count one difference (dB, `>= 0`).
    pub fn add(&mut self, db: f64) {
        let i = ((db / BPD_BIN_DB).floor().max(0.0) as usize).min(Self::bins());
        self.counts[i] += 1;
        self.sum_db += db;
    }

    /// Add all counts of `other`.
    pub fn merge(&mut self, other: &BpdHistogram) {
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.sum_db += other.sum_db;
    }

    /// Number of differences counted.
    pub fn count(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Mean difference (dB); 0 when empty.
    pub fn mean(&self) -> f64 {
        self.sum_db / self.count().max(1) as f64
    }

    /// The `p`-quantile (`0 < p <= 1`), as the upper edge of the first bin where the
    /// cumulative share reaches `p`: exact to [`BPD_BIN_DB`]; [`BPD_CAP_DB`] when it
    /// falls in the overflow bin; 0 when empty.
    pub fn percentile(&self, p: f64) -> f64 {
        let n = self.count();
        if n == 0 {
            return 0.0;
        }
        let need = (p * n as f64).ceil().max(1.0) as u64;
        let mut cum = 0;
        for (i, &c) in self.counts.iter().enumerate() {
            cum += c;
            if cum >= need {
                return if i == Self::bins() {
                    BPD_CAP_DB
                } else {
                    (i + 1) as f64 * BPD_BIN_DB
                };
            }
        }
        BPD_CAP_DB
    }

    /// The CDF at the upper edges `0.01, 0.02, ...` of the bins up to the last one
    /// that holds a count: `(difference dB, share of instants <= it)`.
    pub fn cdf(&self) -> Vec<(f64, f64)> {
        let n = self.count().max(1) as f64;
        let last = self.counts[..Self::bins()]
            .iter()
            .rposition(|&c| c > 0)
            .unwrap_or(0);
        let mut cum = 0;
        self.counts[..=last]
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                cum += c;
                ((i + 1) as f64 * BPD_BIN_DB, cum as f64 / n)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_k_on_a_hand_case() {
        let ranked = [10, 11, 9, 12, 8];
        assert!(top_k_hit(&ranked, 10, 1));
        assert!(!top_k_hit(&ranked, 9, 2));
        assert!(top_k_hit(&ranked, 9, 3));
        assert!(top_k_hit(&ranked, 8, 5));
        assert!(!top_k_hit(&ranked, 7, 5));
    }

    #[test]
    fn power_difference_and_margin_on_hand_cases() {
        assert_eq!(power_difference_db(1.0), 0.0);
        assert!((power_difference_db(0.5) - 3.0103).abs() < 1e-4);
        assert!((power_difference_db(0.1) - 10.0).abs() < 1e-12);
        assert_eq!(power_difference_db(0.0), BPD_CAP_DB);
        // 1 dB is a gain of 10^-0.1 = 0.794.
        assert!(within_margin(0.80, MARGIN_DB));
        assert!(within_margin(10f64.powf(-0.1), MARGIN_DB));
        assert!(!within_margin(0.79, MARGIN_DB));
    }

    #[test]
    fn dba_on_a_hand_case() {
        // Best beam 20, ranked 23, 21, 30: distances 3/5, 1/5, 1.
        let r = [23, 21, 30];
        assert!((dba_distance(&r, 20, 1) - 0.6).abs() < 1e-12);
        assert!((dba_distance(&r, 20, 2) - 0.2).abs() < 1e-12);
        assert!((dba_distance(&r, 20, 3) - 0.2).abs() < 1e-12);
        // Farther than 5 beams counts as 1.
        assert_eq!(dba_distance(&[40], 20, 1), 1.0);
        assert_eq!(dba_distance(&[], 20, 3), 1.0);
        // Score of this one instant: mean of (1 - 0.6), (1 - 0.2), (1 - 0.2) = 0.6667.
        let score = (1..=3).map(|k| 1.0 - dba_distance(&r, 20, k)).sum::<f64>() / 3.0;
        assert!((score - 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn histogram_mean_percentiles_and_cdf() {
        let mut h = BpdHistogram::default();
        for db in [0.0, 0.0, 0.5, 1.234, 3.0, 3.0, 3.0, 7.5, 20.0, 80.0] {
            h.add(db);
        }
        assert_eq!(h.count(), 10);
        assert!((h.mean() - 118.234 / 10.0).abs() < 1e-9);
        // The median is the 5th value: 3.0 dB, in bin [3.00, 3.01).
        assert!((h.percentile(0.5) - 3.01).abs() < 1e-9);
        // The 90th percentile is the 9th value (20 dB), the 95th the overflow.
        assert!((h.percentile(0.9) - 20.01).abs() < 1e-9);
        assert_eq!(h.percentile(0.95), BPD_CAP_DB);
        let cdf = h.cdf();
        assert!((cdf[0].0 - 0.01).abs() < 1e-12);
        assert!((cdf[0].1 - 0.2).abs() < 1e-12);
        let at = |db: f64| cdf.iter().find(|(x, _)| *x >= db - 1e-9).unwrap().1;
        assert!((at(1.24) - 0.4).abs() < 1e-12);
        assert!((at(3.01) - 0.7).abs() < 1e-12);
        // The CDF ends at the last counted bin below the overflow (20 dB): 9 of 10.
        assert!((cdf.last().unwrap().1 - 0.9).abs() < 1e-12);
        let mut g = BpdHistogram::default();
        g.merge(&h);
        g.merge(&h);
        assert_eq!(g.count(), 20);
        assert!((g.percentile(0.5) - 3.01).abs() < 1e-9);
    }
}
