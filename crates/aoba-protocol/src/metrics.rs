//! Metrics of a run against ground truth: normalised beamforming gain per
//! instant, top-1 accuracy, training overhead, spectral efficiency.

use crate::aligner::RunRecord;
use crate::stage::Genie;
use serde::Serialize;

/// Accumulated metrics over runs.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Metrics {
    /// Sum of normalised gains per query-instant index.
    pub gain_sum_per_instant: Vec<f64>,
    /// Count per query-instant index.
    pub count_per_instant: Vec<usize>,
    /// Correct top-1 predictions.
    pub correct: usize,
    /// All predictions.
    pub total: usize,
    /// Sum of spectral efficiencies.
    pub se_sum: f64,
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
}

impl Metrics {
    /// Add one run.
    pub fn add(&mut self, run: &RunRecord, genie: &dyn Genie) {
        for (n, p) in run.periods.iter().enumerate() {
            if self.gain_sum_per_instant.len() < p.beams.len() {
                self.gain_sum_per_instant.resize(p.beams.len(), 0.0);
                self.count_per_instant.resize(p.beams.len(), 0);
            }
            for (k, &b) in p.beams.iter().enumerate() {
                self.gain_sum_per_instant[k] += genie.normalized_gain(n, k, b);
                self.count_per_instant[k] += 1;
                self.correct += usize::from(genie.best_beam(n, Some(k)) == b);
                self.total += 1;
                self.se_sum += genie.spectral_efficiency(n, k, b);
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
        self.correct += o.correct;
        self.total += o.total;
        self.se_sum += o.se_sum;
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
    /// Mean spectral efficiency (bit/s/Hz).
    pub fn spectral_efficiency(&self) -> f64 {
        self.se_sum / self.total.max(1) as f64
    }
}
