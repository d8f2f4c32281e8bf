//! The protocol a user asks for by name, laid over a method's own: the
//! candidate strategy, count and centre, the switching rule, what the base station
//! receives, and the genie ablation. `aoba evaluate` and the Python package's
//! `evaluate` share it, and with it their checks and messages.

use anyhow::{bail, Context, Result};
use aoba_dataset::Dataset;
use aoba_protocol::{
    AlignerConfig, CandidateStrategy, CentreRule, GainSource, PilotReport, SwitchingRule,
    KEEP_PATHS_MAX_DB, PAPER_SCAN_EVERY,
};
use std::path::Path;

/// A switching rule by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SwitchingChoice {
    /// Only the first period scans, then tracking.
    TrackOnly,
    /// A full scan every period.
    ScanEveryT,
    /// A full scan every [`ProtocolOptions::every`] periods.
    Periodic,
    /// Scan when the measured gain drops below the threshold.
    Adaptive,
    /// Scan on a measured power drop, the window edge or after a number of
    /// tracking periods.
    Triggered,
}

impl std::str::FromStr for SwitchingChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "track-only" => Self::TrackOnly,
            "scan-every-t" => Self::ScanEveryT,
            "periodic" => Self::Periodic,
            "adaptive" => Self::Adaptive,
            "triggered" => Self::Triggered,
            other => {
                return Err(format!(
                    "switching `{other}`: expected track-only, scan-every-t, periodic, adaptive or triggered"
                ))
            }
        })
    }
}

/// What the base station receives per probed beam.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ReportChoice {
    /// The complex pilot.
    #[default]
    Complex,
    /// A quantised L1-RSRP report (needs a link-budget data set).
    Rsrp,
}

impl std::str::FromStr for ReportChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "complex" => Ok(Self::Complex),
            "rsrp" => Ok(Self::Rsrp),
            other => Err(format!("report `{other}`: expected complex or rsrp")),
        }
    }
}

/// The protocol options of `aoba evaluate` (each `None` keeps the method's own).
#[derive(Debug, Clone, PartialEq)]
pub struct ProtocolOptions {
    /// Candidate strategy when tracking.
    pub strategy: Option<CandidateStrategy>,
    /// Candidate beams S when tracking.
    pub tracking_beams: Option<usize>,
    /// Where tracking windows are centred.
    pub centre: Option<CentreRule>,
    /// Beams within this many dB of the strongest stay in the window (0: the
    /// paper's window).
    pub keep_paths_db: Option<f64>,
    /// Switching rule.
    pub switching: Option<SwitchingChoice>,
    /// Periodic rule: a full scan every this many periods.
    pub every: usize,
    /// Triggered rule: scan after a measured power drop of this many dB.
    pub drop_db: f64,
    /// Triggered rule: also scan when the strongest pilot sits on the window's edge.
    pub edge: bool,
    /// Triggered rule: scan at the latest after this many tracking periods (0: never).
    pub max_track: usize,
    /// What the base station receives per probed beam.
    pub report: ReportChoice,
    /// Ablation (genie): candidate windows centred on the true best beams.
    pub genie_candidates: bool,
}

impl Default for ProtocolOptions {
    fn default() -> Self {
        Self {
            strategy: None,
            tracking_beams: None,
            centre: None,
            keep_paths_db: None,
            switching: None,
            every: PAPER_SCAN_EVERY,
            drop_db: 6.0,
            edge: true,
            max_track: 7,
            report: ReportChoice::Complex,
            genie_candidates: false,
        }
    }
}

impl ProtocolOptions {
    /// Lay these options over `cfg`, checked against `set` (the data set at
    /// `dataset`, named in errors).
    pub fn apply(&self, set: &Dataset, dataset: &Path, cfg: &mut AlignerConfig) -> Result<()> {
        let q = set.spec.beams;
        if let Some(s) = self.strategy {
            cfg.strategy = s;
        }
        if let Some(s) = self.tracking_beams {
            if s == 0 || s > q {
                bail!("--tracking-beams {s}: must be in 1..={q} (the codebook of the data set)");
            }
            cfg.tracking_beams = s;
        }
        if let Some(c) = self.centre {
            cfg.centre = c;
        }
        if let Some(db) = self.keep_paths_db {
            if !(db.is_finite() && (0.0..=KEEP_PATHS_MAX_DB).contains(&db)) {
                bail!(
                    "--keep-paths-db {db}: must be in 0..={KEEP_PATHS_MAX_DB} dB (0: the paper's window)"
                );
            }
            cfg.keep_paths_db = db;
        }
        if self.every == 0 {
            bail!("--every 0: a periodic rule scans every N >= 1 periods");
        }
        if !self.drop_db.is_finite() || self.drop_db <= 0.0 || self.drop_db > 60.0 {
            bail!("--drop-db {}: must be in (0, 60] dB", self.drop_db);
        }
        if let Some(sw) = self.switching {
            cfg.switching = match sw {
                SwitchingChoice::TrackOnly => SwitchingRule::None,
                SwitchingChoice::ScanEveryT => SwitchingRule::AlwaysScan,
                SwitchingChoice::Periodic => SwitchingRule::Periodic { every: self.every },
                SwitchingChoice::Adaptive => SwitchingRule::Adaptive {
                    gain: GainSource::Measured,
                },
                SwitchingChoice::Triggered => SwitchingRule::Triggered {
                    drop_db: self.drop_db,
                    edge: self.edge,
                    max_track: self.max_track,
                },
            };
        }
        if self.genie_candidates {
            cfg.genie_candidates = true;
        }
        cfg.report = match self.report {
            ReportChoice::Complex => PilotReport::Complex,
            ReportChoice::Rsrp => PilotReport::rsrp_for(&set.spec.noise).with_context(|| {
                format!(
                    "--report rsrp: {} has no link budget (its noise model is {:?}), so pilots have no dBm",
                    dataset.display(),
                    set.spec.noise
                )
            })?,
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_unknown_names_are_named() {
        assert_eq!("triggered".parse(), Ok(SwitchingChoice::Triggered));
        assert_eq!("rsrp".parse(), Ok(ReportChoice::Rsrp));
        assert_eq!("uneven".parse(), Ok(CandidateStrategy::Uneven { j0: 2 }));
        let e = "sometimes".parse::<SwitchingChoice>().unwrap_err();
        assert!(e.contains("`sometimes`") && e.contains("periodic"), "{e}");
        assert!("odd"
            .parse::<CandidateStrategy>()
            .unwrap_err()
            .contains("`odd`"));
    }
}
