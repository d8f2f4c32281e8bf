//! What a run of the aligner leaves: per period ([`PeriodRecord`]) the mode,
//! the probed beams and the beams used, and per trajectory ([`RunRecord`])
//! the periods with the training overhead.

use crate::stage::Mode;
use serde::Serialize;

/// What happened in one period.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodRecord {
    /// Mode of its alignment stage.
    pub mode: Mode,
    /// Probed beams.
    pub probed: Vec<usize>,
    /// Query instants (fractions of T).
    pub taus: Vec<f64>,
    /// Beam used at each query instant.
    pub beams: Vec<usize>,
    /// The predictor's top [`TOP_K`](crate::TOP_K) beams at each query instant, best first (the
    /// first is `beams[k]`).
    pub ranked: Vec<Vec<usize>>,
    /// The gain fed to the switching rule at the end of the period.
    pub switching_gain: f64,
}

/// A whole trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// Codebook size Q.
    pub codebook_beams: usize,
    /// Whether ground truth was read (genie ablation or oracle).
    pub used_genie: bool,
    /// Periods in order.
    pub periods: Vec<PeriodRecord>,
}

impl RunRecord {
    /// Training overhead: beams probed over `Q x periods` (full scan every T = 1).
    pub fn overhead(&self) -> f64 {
        let probed: usize = self.periods.iter().map(|p| p.probed.len()).sum();
        probed as f64 / (self.codebook_beams * self.periods.len()).max(1) as f64
    }
    /// Overhead without the first stage (the initial acquisition scan that
    /// every run needs): `S / Q` for a run that only tracks.
    pub fn overhead_after_acquisition(&self) -> f64 {
        let probed: usize = self.periods.iter().skip(1).map(|p| p.probed.len()).sum();
        probed as f64 / (self.codebook_beams * self.periods.len().saturating_sub(1)).max(1) as f64
    }
    /// Number of scan stages.
    pub fn scans(&self) -> usize {
        self.periods.iter().filter(|p| p.mode == Mode::Scan).count()
    }
}
