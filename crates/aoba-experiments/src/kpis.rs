//! The industry KPIs of a method on a set, as written to `results.json`, the
//! `aoba evaluate` files and `report.md`: a summary over all instants, a row per
//! query instant, and the CDF of the beam-power difference.

use aoba_protocol::{InstantKpis, Metrics, TOP_K};
use aoba_protocol::{BPD_CAP_DB, MARGIN_DB};
use serde::{Deserialize, Serialize};

/// KPIs over every instant of a run (3GPP TR 38.843 BM-Case2, DeepSense 6G).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KpiSummary {
    /// Top-K accuracy for K = 1..=5.
    pub top_k_accuracy: [f64; TOP_K],
    /// Share of instants whose beam is within 1 dB of the best.
    pub top1_within_1db: f64,
    /// Mean beam-power difference, best beam over beam used (dB).
    pub bpd_mean_db: f64,
    /// 90th percentile of the beam-power difference (dB).
    pub bpd_p90_db: f64,
    /// 95th percentile of the beam-power difference (dB).
    pub bpd_p95_db: f64,
    /// DeepSense's distance-based accuracy over the top 3 (Δ = 5 beams).
    pub dba: f64,
    /// Reference-signal overhead reduction `1 - N / M`.
    pub overhead_reduction: f64,
}

impl KpiSummary {
    /// The summary of `m`.
    pub fn of(m: &Metrics) -> Self {
        let k = m.kpis();
        let h = &m.power_differences;
        Self {
            top_k_accuracy: std::array::from_fn(|i| k.top_k_accuracy(i + 1)),
            top1_within_1db: k.within_margin_accuracy(),
            bpd_mean_db: h.mean(),
            bpd_p90_db: h.percentile(0.90),
            bpd_p95_db: h.percentile(0.95),
            dba: k.dba_score(),
            overhead_reduction: m.overhead_reduction(),
        }
    }
}

/// Header of [`per_instant_rows`].
pub const PER_INSTANT_HEADER: [&str; 11] = [
    "tau",
    "normalized_gain",
    "top1",
    "top2",
    "top3",
    "top4",
    "top5",
    "top1_within_1db",
    "bpd_mean_db",
    "dba",
    "count",
];

/// One CSV row per query instant: `tau` (from `taus`, the query instants of the
/// set's periods; blank past its end), its gain and KPIs.
pub fn per_instant_rows(m: &Metrics, taus: &[f64]) -> Vec<Vec<String>> {
    let gains = m.gain_per_instant();
    m.kpis_per_instant
        .iter()
        .zip(&gains)
        .enumerate()
        .map(|(i, (k, g)): (usize, (&InstantKpis, &f64))| {
            let tau = taus.get(i).map_or(String::new(), |t| format!("{t:.4}"));
            let mut r = vec![tau, format!("{g:.6}")];
            r.extend((1..=TOP_K).map(|j| format!("{:.6}", k.top_k_accuracy(j))));
            r.push(format!("{:.6}", k.within_margin_accuracy()));
            r.push(format!("{:.4}", k.mean_power_difference_db()));
            r.push(format!("{:.6}", k.dba_score()));
            r.push(k.count.to_string());
            r
        })
        .collect()
}

/// The beam-power-difference CDF at every `step_db` from `step_db` to `max_db`:
/// `(dB, share of instants whose difference is at most that)`.
pub fn bpd_cdf(m: &Metrics, step_db: f64, max_db: f64) -> Vec<(f64, f64)> {
    let fine = m.power_differences.cdf();
    let n = (max_db / step_db).round() as usize;
    let mut j = 0;
    let mut last = 0.0;
    (1..=n)
        .map(|i| {
            let x = i as f64 * step_db;
            while j < fine.len() && fine[j].0 <= x + 1e-9 {
                last = fine[j].1;
                j += 1;
            }
            (x, last)
        })
        .collect()
}

/// One line that says what the KPIs are, for reports.
pub fn legend() -> String {
    format!(
        "Top-K: the best beam among the K first ranked; ≤{MARGIN_DB} dB: the beam used within {MARGIN_DB} dB of the best; \
         ΔP: beam-power difference best/used in dB (capped at {BPD_CAP_DB} dB); DBA: DeepSense's distance-based accuracy over the top 3 \
         (Δ = 5 beams); RS reduction: 1 − beams measured / beams of a full sweep every period."
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cdf_resamples_the_fine_histogram() {
        let mut m = Metrics::default();
        for db in [0.0, 0.3, 1.0, 2.5] {
            m.power_differences.add(db);
        }
        let c = bpd_cdf(&m, 0.5, 3.0);
        assert_eq!(c.len(), 6);
        // <= 0.5 dB: 0.0 and 0.3; <= 1.0: the bin of 1.0 ends at 1.01, so still 2.
        assert!((c[0].1 - 0.5).abs() < 1e-12, "{c:?}");
        assert!((c[1].1 - 0.5).abs() < 1e-12);
        assert!((c[2].1 - 0.75).abs() < 1e-12);
        assert!((c[5].1 - 1.0).abs() < 1e-12);
    }
}
