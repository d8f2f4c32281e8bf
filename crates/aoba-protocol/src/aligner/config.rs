//! Settings of the aligner ([`AlignerConfig`]): candidate strategy and size,
//! switching rule, candidate centre ([`CentreRule`]), the genie ablation and
//! the pilot report, with their ranges ([`AlignerConfig::validate`]).

use super::AlignError;
use crate::candidates::CandidateStrategy;
use crate::rsrp::PilotReport;
use crate::switching::{GainSource, SwitchingRule, PAPER_SCAN_EVERY};
use serde::{Deserialize, Serialize};

/// Where the candidate centre comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CentreRule {
    /// The strongest measured beam of the last stage.
    MeasuredStrongest,
    /// The beam predicted for the last instant of the previous period.
    LastPredicted,
}

/// Settings of the aligner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlignerConfig {
    /// Candidate strategy in tracking mode.
    pub strategy: CandidateStrategy,
    /// Candidate beams S.
    pub tracking_beams: usize,
    /// Mode switching rule.
    pub switching: SwitchingRule,
    /// Candidate centre.
    pub centre: CentreRule,
    /// Ablation: centre and direction from the true best beams (the authors' code).
    pub genie_candidates: bool,
    /// What the base station receives per probed beam: the complex pilot (default)
    /// or a quantised RSRP report.
    #[serde(default)]
    pub report: PilotReport,
}

impl Default for AlignerConfig {
    fn default() -> Self {
        Self {
            strategy: CandidateStrategy::Uneven { j0: 2 },
            tracking_beams: 11,
            switching: SwitchingRule::Periodic {
                every: PAPER_SCAN_EVERY,
            },
            centre: CentreRule::MeasuredStrongest,
            genie_candidates: false,
            report: PilotReport::Complex,
        }
    }
}

impl AlignerConfig {
    /// Checks every setting: `tracking_beams` >= 1, `strategy`'s J0 in
    /// `1..tracking_beams`, a periodic rule's `every` >= 1, a triggered rule's
    /// `drop_db` finite and >= 0. The error names the field, value and range.
    pub fn validate(&self) -> Result<(), AlignError> {
        let bad = |field: &str, value: String, allowed: String| {
            Err(AlignError::InvalidConfig {
                field: field.into(),
                value,
                allowed,
            })
        };
        if self.tracking_beams == 0 {
            return bad("tracking_beams", "0".into(), ">= 1".into());
        }
        if let CandidateStrategy::Uneven { j0 } = self.strategy {
            if j0 == 0 || j0 >= self.tracking_beams {
                return bad(
                    "strategy.j0",
                    j0.to_string(),
                    format!("1..={} (below tracking_beams)", self.tracking_beams - 1),
                );
            }
        }
        if let PilotReport::Rsrp {
            tx_power_dbm,
            resource_elements,
        } = self.report
        {
            if !(tx_power_dbm.is_finite() && (-200.0..=200.0).contains(&tx_power_dbm)) {
                return bad(
                    "report.tx_power_dbm",
                    tx_power_dbm.to_string(),
                    "finite, -200..=200 dBm".into(),
                );
            }
            if !(resource_elements.is_finite() && (1.0..=1e9).contains(&resource_elements)) {
                return bad(
                    "report.resource_elements",
                    resource_elements.to_string(),
                    "1..=1e9".into(),
                );
            }
        }
        match self.switching {
            SwitchingRule::Periodic { every: 0 } => bad(
                "switching.every",
                "0".into(),
                ">= 1 (1: a scan every period)".into(),
            ),
            SwitchingRule::Triggered { drop_db, .. }
                if !(drop_db.is_finite() && drop_db >= 0.0) =>
            {
                bad(
                    "switching.drop_db",
                    drop_db.to_string(),
                    "finite, >= 0 dB".into(),
                )
            }
            _ => Ok(()),
        }
    }

    /// True when running this configuration reads ground truth.
    pub fn needs_genie(&self) -> bool {
        self.genie_candidates
            || matches!(
                self.switching,
                SwitchingRule::Adaptive {
                    gain: GainSource::Genie
                }
            )
    }
}
