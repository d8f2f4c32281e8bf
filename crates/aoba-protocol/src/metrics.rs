//! Metrics of a run against ground truth: normalised beamforming gain per
//! instant, top-1 accuracy, training overhead, spectral efficiency, and the
//! industry KPIs of [`crate::kpi`] (Top-K, Top-1 within 1 dB, beam-power
//! difference, overhead reduction, DBA score) per query instant and overall.

use crate::aligner::RunRecord;
use crate::kpi::{
    dba_distance, power_difference_db, top_k_hit, within_margin, BpdHistogram, DBA_TOP, MARGIN_DB,
};
use crate::ranking::TOP_K;
use crate::stage::Genie;
use serde::{Deserialize, Serialize};

/// The KPI counts of one query-instant index.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct InstantKpis {
    /// Predictions counted.
    pub count: usize,
    /// Best beam among the top `k + 1` ranked beams, for `k = 0..TOP_K`.
    pub top_k: [usize; TOP_K],
    /// Beam used within [`MARGIN_DB`] of the best.
    pub within_margin: usize,
    /// Sum of beam-power differences (dB).
    pub bpd_sum_db: f64,
    /// Sum of `1 - dba_distance` at `k = 1..=3`.
    pub dba_sum: [f64; DBA_TOP],
}

impl InstantKpis {
    fn merge(&mut self, o: &InstantKpis) {
        self.count += o.count;
        for k in 0..TOP_K {
            self.top_k[k] += o.top_k[k];
        }
        self.within_margin += o.within_margin;
        self.bpd_sum_db += o.bpd_sum_db;
        for k in 0..DBA_TOP {
            self.dba_sum[k] += o.dba_sum[k];
        }
    }
    /// Top-`k` accuracy (`1 <= k <= TOP_K`).
    pub fn top_k_accuracy(&self, k: usize) -> f64 {
        self.top_k[k.clamp(1, TOP_K) - 1] as f64 / self.count.max(1) as f64
    }
    /// Share of instants whose beam is within [`MARGIN_DB`] of the best.
    pub fn within_margin_accuracy(&self) -> f64 {
        self.within_margin as f64 / self.count.max(1) as f64
    }
    /// Mean beam-power difference (dB).
    pub fn mean_power_difference_db(&self) -> f64 {
        self.bpd_sum_db / self.count.max(1) as f64
    }
    /// DeepSense's DBA score over the top 3.
    pub fn dba_score(&self) -> f64 {
        self.dba_sum.iter().sum::<f64>() / (DBA_TOP as f64 * self.count.max(1) as f64)
    }
}

/// Accumulated metrics over runs.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Metrics {
    /// Sum of normalised gains per query-instant index.
    pub gain_sum_per_instant: Vec<f64>,
    /// Count per query-instant index.
    pub count_per_instant: Vec<usize>,
    /// Correct top-1 predictions.
    pub correct: usize,
    /// All predictions.
    pub total: usize,
    /// Sum of the finite spectral efficiencies.
    pub se_sum: f64,
    /// Instants whose spectral efficiency has no value: noiseless pilots, so an
    /// infinite SNR (kept out of `se_sum`, which stays finite).
    pub se_noiseless: usize,
    /// Beams probed.
    pub probed: usize,
    /// Q x periods.
    pub full_scan_beams: usize,
    /// Runs.
    pub runs: usize,
    /// Scan stages.
    pub scans: usize,
    /// Periods.
    pub periods: usize,
    /// KPI counts per query-instant index.
    pub kpis_per_instant: Vec<InstantKpis>,
    /// Beam-power differences of every prediction.
    pub power_differences: BpdHistogram,
}

impl Metrics {
    /// Add one run.
    pub fn add(&mut self, run: &RunRecord, genie: &dyn Genie) {
        for (n, p) in run.periods.iter().enumerate() {
            if self.gain_sum_per_instant.len() < p.beams.len() {
                self.gain_sum_per_instant.resize(p.beams.len(), 0.0);
                self.count_per_instant.resize(p.beams.len(), 0);
            }
            if self.kpis_per_instant.len() < p.beams.len() {
                self.kpis_per_instant
                    .resize(p.beams.len(), InstantKpis::default());
            }
            for (k, &b) in p.beams.iter().enumerate() {
                self.gain_sum_per_instant[k] += genie.normalized_gain(n, k, b);
                self.count_per_instant[k] += 1;
                self.correct += usize::from(genie.best_beam(n, Some(k)) == b);
                self.total += 1;
                let se = genie.spectral_efficiency(n, k, b);
                if se.is_finite() {
                    self.se_sum += se;
                } else {
                    self.se_noiseless += 1;
                }
                let best = genie.best_beam(n, Some(k));
                let ranked = p.ranked.get(k).map_or(&[][..], Vec::as_slice);
                let gain = genie.normalized_gain(n, k, b);
                let bpd = power_difference_db(gain);
                let kpi = &mut self.kpis_per_instant[k];
                kpi.count += 1;
                for (j, hit) in kpi.top_k.iter_mut().enumerate() {
                    *hit += usize::from(b == best || top_k_hit(ranked, best, j + 1));
                }
                kpi.within_margin += usize::from(within_margin(gain, MARGIN_DB));
                kpi.bpd_sum_db += bpd;
                for (j, d) in kpi.dba_sum.iter_mut().enumerate() {
                    *d += 1.0 - dba_distance(ranked, best, j + 1);
                }
                self.power_differences.add(bpd);
            }
            self.probed += p.probed.len();
        }
        self.full_scan_beams += run.codebook_beams * run.periods.len();
        self.runs += 1;
        self.scans += run.scans();
        self.periods += run.periods.len();
    }
    /// Merge another accumulator.
    pub fn merge(&mut self, o: &Metrics) {
        if self.gain_sum_per_instant.len() < o.gain_sum_per_instant.len() {
            self.gain_sum_per_instant
                .resize(o.gain_sum_per_instant.len(), 0.0);
            self.count_per_instant.resize(o.count_per_instant.len(), 0);
        }
        for k in 0..o.gain_sum_per_instant.len() {
            self.gain_sum_per_instant[k] += o.gain_sum_per_instant[k];
            self.count_per_instant[k] += o.count_per_instant[k];
        }
        if self.kpis_per_instant.len() < o.kpis_per_instant.len() {
            self.kpis_per_instant
                .resize(o.kpis_per_instant.len(), InstantKpis::default());
        }
        for (a, b) in self.kpis_per_instant.iter_mut().zip(&o.kpis_per_instant) {
            a.merge(b);
        }
        self.power_differences.merge(&o.power_differences);
        self.correct += o.correct;
        self.total += o.total;
        self.se_sum += o.se_sum;
        self.se_noiseless += o.se_noiseless;
        self.probed += o.probed;
        self.full_scan_beams += o.full_scan_beams;
        self.runs += o.runs;
        self.scans += o.scans;
        self.periods += o.periods;
    }
    /// Mean normalised gain over all instants.
    pub fn mean_gain(&self) -> f64 {
        self.gain_sum_per_instant.iter().sum::<f64>() / self.total.max(1) as f64
    }
    /// Mean normalised gain per query-instant index.
    pub fn gain_per_instant(&self) -> Vec<f64> {
        self.gain_sum_per_instant
            .iter()
            .zip(&self.count_per_instant)
            .map(|(s, &c)| s / c.max(1) as f64)
            .collect()
    }
    /// Top-1 accuracy.
    pub fn accuracy(&self) -> f64 {
        self.correct as f64 / self.total.max(1) as f64
    }
    /// Training overhead (1 = full scan every period).
    pub fn overhead(&self) -> f64 {
        self.probed as f64 / self.full_scan_beams.max(1) as f64
    }
    /// Mean spectral efficiency (bit/s/Hz); `f64::INFINITY` when some instant's
    /// pilots were noiseless (infinite SNR): see
    /// [`Metrics::defined_spectral_efficiency`] for files.
    pub fn spectral_efficiency(&self) -> f64 {
        self.defined_spectral_efficiency().unwrap_or(f64::INFINITY)
    }
    /// Mean spectral efficiency (bit/s/Hz), or `None` when it has no value:
    /// some instant's pilots were noiseless, so its SNR, and `log2(1 + SNR)`,
    /// is infinite (a noiseless set). What files write (`null` there, with a
    /// note saying why), never an infinity serialised as `null` unexplained.
    pub fn defined_spectral_efficiency(&self) -> Option<f64> {
        (self.se_noiseless == 0).then(|| self.se_sum / self.total.max(1) as f64)
    }
    /// The KPI counts over all instants.
    pub fn kpis(&self) -> InstantKpis {
        let mut all = InstantKpis::default();
        for k in &self.kpis_per_instant {
            all.merge(k);
        }
        all
    }
    /// Reference-signal overhead reduction `1 - N / M`: beams measured over the
    /// beams a full sweep every period would measure.
    pub fn overhead_reduction(&self) -> f64 {
        1.0 - self.overhead()
    }
}
