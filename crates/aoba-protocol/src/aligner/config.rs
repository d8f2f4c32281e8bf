//! Settings of the aligner ([`AlignerConfig`]): candidate strategy and size,
//! switching rule, candidate centre ([`CentreRule`]) and the paths kept in the
//! window, the genie ablation and
//! the pilot report, with their ranges ([`AlignerConfig::validate`]).

use super::AlignError;
use crate::candidates::{CandidateStrategy, PAPER_STRATEGY, PAPER_TRACKING_BEAMS};
use crate::rsrp::PilotReport;
use crate::switching::{GainSource, SwitchingRule, PAPER_SCAN_EVERY, TRIGGERED_DROP_MAX_DB};
use aoba_dataset::compact;
use serde::{Deserialize, Serialize};

/// Where the candidate centre comes from.
/// Written by the names of `--centre` (`measured`, `predicted`, `lead`); older
/// files' `measured_strongest` and `last_predicted` are read too.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CentreRule {
    /// The strongest measured beam of the last stage (the paper's).
    #[serde(rename = "measured", alias = "measured_strongest")]
    MeasuredStrongest,
    /// The beam predicted for the last instant of the previous period.
    #[serde(rename = "predicted", alias = "last_predicted")]
    LastPredicted,
    /// The strongest measured beam of the last stage, led ahead by the motion the
    /// window cannot otherwise cover: by the end of this stage's period the beam
    /// will be about twice the drift measured between the last two stages ahead of
    /// it, so a window that reaches `front` beams ahead moves on by
    /// `max(0, 2 |drift| - front)` beams. Measured pilots only; the same window as
    /// [`CentreRule::MeasuredStrongest`] while the beam moves slowly.
    #[serde(rename = "lead")]
    Lead,
}

impl std::str::FromStr for CentreRule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "measured" => Ok(Self::MeasuredStrongest),
            "predicted" => Ok(Self::LastPredicted),
            "lead" => Ok(Self::Lead),
            other => Err(format!(
                "centre `{other}`: expected measured, lead or predicted"
            )),
        }
    }
}

impl std::fmt::Display for CentreRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::MeasuredStrongest => "measured",
            Self::LastPredicted => "predicted",
            Self::Lead => "lead",
        })
    }
}

/// Default of [`AlignerConfig::keep_paths_db`]: beams within 3 dB of the strongest.
/// The sidelobes of one path under DFT beams are 13 dB down or more, so only
/// another path (or the main lobe's neighbour, already in the window) passes.
pub const KEEP_PATHS_DB: f64 = 3.0;

/// Largest [`AlignerConfig::keep_paths_db`] accepted (dB).
pub const KEEP_PATHS_MAX_DB: f64 = 60.0;

fn default_keep_paths_db() -> f64 {
    KEEP_PATHS_DB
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
    /// Other paths: beams of the last stage measured within this many dB of the
    /// strongest stay in the window (strongest first, as many as its span holds),
    /// so that a flicker between two paths cannot push the stronger one out.
    /// 0 keeps only the strongest (the paper's window). Absent in older files: the
    /// default, [`KEEP_PATHS_DB`].
    #[serde(default = "default_keep_paths_db")]
    pub keep_paths_db: f64,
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
            strategy: PAPER_STRATEGY,
            tracking_beams: PAPER_TRACKING_BEAMS,
            switching: SwitchingRule::Periodic {
                every: PAPER_SCAN_EVERY,
            },
            centre: CentreRule::Lead,
            keep_paths_db: KEEP_PATHS_DB,
            genie_candidates: false,
            report: PilotReport::Complex,
        }
    }
}

impl AlignerConfig {
    /// The same protocol with the paper's tracking windows: centred on the
    /// strongest measured beam, no other path kept.
    pub fn with_paper_windows(self) -> Self {
        Self {
            centre: CentreRule::MeasuredStrongest,
            keep_paths_db: 0.0,
            ..self
        }
    }

    /// Checks every setting: `tracking_beams` >= 1, `strategy`'s J0 in
    /// `1..tracking_beams`, a periodic rule's `every` >= 1, a triggered rule's
    /// `drop_db` in (0, [`TRIGGERED_DROP_MAX_DB`]] (the CLI's `--drop-db` bounds), `keep_paths_db` in 0..=[`KEEP_PATHS_MAX_DB`]. The error names the
    /// field, value and range.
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
                let allowed = if self.tracking_beams >= 2 {
                    format!("1..={} (below tracking_beams)", self.tracking_beams - 1)
                } else {
                    // No J0 fits: say what would.
                    format!(
                        "none with tracking_beams = {}: an uneven window needs J0 >= 1 beams \
                         behind the centre and one ahead; use tracking_beams >= {} or the \
                         even strategy",
                        self.tracking_beams,
                        j0 + 1
                    )
                };
                return bad("strategy.j0", j0.to_string(), allowed);
            }
        }
        if !(self.keep_paths_db.is_finite()
            && (0.0..=KEEP_PATHS_MAX_DB).contains(&self.keep_paths_db))
        {
            return bad(
                "keep_paths_db",
                compact(self.keep_paths_db),
                format!("finite, 0..={KEEP_PATHS_MAX_DB} dB (0: the paper's window)"),
            );
        }
        if let PilotReport::Rsrp {
            tx_power_dbm,
            resource_elements,
        } = self.report
        {
            if !(tx_power_dbm.is_finite() && (-200.0..=200.0).contains(&tx_power_dbm)) {
                return bad(
                    "report.tx_power_dbm",
                    compact(tx_power_dbm),
                    "finite, -200..=200 dBm".into(),
                );
            }
            if !(resource_elements.is_finite() && (1.0..=1e9).contains(&resource_elements)) {
                return bad(
                    "report.resource_elements",
                    compact(resource_elements),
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
                if !(drop_db.is_finite() && drop_db > 0.0 && drop_db <= TRIGGERED_DROP_MAX_DB) =>
            {
                bad(
                    "switching.drop_db",
                    compact(drop_db),
                    format!("(0, {TRIGGERED_DROP_MAX_DB}] dB (as --drop-db)"),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn older_files_read_with_the_default_window_and_new_ones_round_trip() {
        let old = r#"{"strategy":{"kind":"uneven","j0":2},"tracking_beams":11,
            "switching":{"kind":"periodic","every":4},"centre":"measured_strongest",
            "genie_candidates":false}"#;
        let cfg: AlignerConfig = serde_json::from_str(old).expect("an older file");
        assert_eq!(cfg.centre, CentreRule::MeasuredStrongest);
        assert_eq!(cfg.keep_paths_db, KEEP_PATHS_DB);
        let paper = AlignerConfig::default().with_paper_windows();
        let text = serde_json::to_string(&paper).unwrap();
        assert!(
            text.contains(r#""centre":"measured""#) && text.contains(r#""keep_paths_db":0.0"#),
            "{text}"
        );
        assert_eq!(serde_json::from_str::<AlignerConfig>(&text).unwrap(), paper);
        let lead = serde_json::to_string(&AlignerConfig::default()).unwrap();
        assert!(lead.contains(r#""centre":"lead""#), "{lead}");
    }

    #[test]
    fn the_kept_paths_are_checked() {
        for bad in [-1.0, 61.0, f64::NAN] {
            let cfg = AlignerConfig {
                keep_paths_db: bad,
                ..AlignerConfig::default()
            };
            let e = cfg.validate().unwrap_err().to_string();
            assert!(e.contains("keep_paths_db"), "{e}");
        }
        assert!(AlignerConfig::default()
            .with_paper_windows()
            .validate()
            .is_ok());
    }

    #[test]
    fn an_uneven_window_too_small_for_any_j0_says_what_would_fit() {
        let cfg = AlignerConfig {
            tracking_beams: 1,
            ..AlignerConfig::default()
        };
        let e = cfg.validate().unwrap_err().to_string();
        assert!(
            e.contains("tracking_beams >= 3 or the even strategy") && !e.contains("1..=0"),
            "{e}"
        );
    }

    #[test]
    fn huge_numbers_are_written_compactly_and_the_triggered_margin_is_bounded_as_the_cli() {
        let cfg = AlignerConfig {
            keep_paths_db: 1e308,
            ..AlignerConfig::default()
        };
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains("= 1e308:") && e.len() < 120, "{e}");
        let triggered = |drop_db| AlignerConfig {
            switching: SwitchingRule::Triggered {
                drop_db,
                edge: true,
                max_track: 8,
            },
            ..AlignerConfig::default()
        };
        for bad in [1e308, 60.5, 0.0, -3.0, f64::INFINITY] {
            let e = triggered(bad).validate().unwrap_err().to_string();
            assert!(
                e.contains("switching.drop_db") && e.contains("(0, 60] dB"),
                "{bad}: {e}"
            );
        }
        assert_eq!(
            triggered(1e308).validate().unwrap_err().to_string(),
            "aligner setting `switching.drop_db` = 1e308: allowed (0, 60] dB (as --drop-db)"
        );
        for good in [0.5, 6.0, TRIGGERED_DROP_MAX_DB] {
            assert!(triggered(good).validate().is_ok(), "{good}");
        }
    }
}
