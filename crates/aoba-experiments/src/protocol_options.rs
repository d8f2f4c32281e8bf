//! The protocol a user asks for by name, laid over a method's own: the
//! candidate strategy, count and centre, the switching rule, what the base station
//! receives, and the genie ablation. `aoba evaluate` and the Python package's
//! `evaluate` share it, and with it their checks and messages.

use anyhow::{bail, Context, Result};
use aoba_dataset::{compact, Dataset};
use aoba_protocol::{
    AlignerConfig, CandidateStrategy, CentreRule, GainSource, PilotReport, SwitchingRule,
    KEEP_PATHS_MAX_DB, PAPER_SCAN_EVERY, TRIGGERED_DROP_MAX_DB,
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

impl SwitchingChoice {
    /// The rule of this name, with its settings at their defaults
    /// ([`DEFAULT_EVERY`], [`DEFAULT_DROP_DB`], ...).
    pub fn rule(self) -> SwitchingRule {
        match self {
            Self::TrackOnly => SwitchingRule::None,
            Self::ScanEveryT => SwitchingRule::AlwaysScan,
            Self::Periodic => SwitchingRule::Periodic {
                every: DEFAULT_EVERY,
            },
            Self::Adaptive => SwitchingRule::Adaptive {
                gain: GainSource::Measured,
            },
            Self::Triggered => SwitchingRule::Triggered {
                drop_db: DEFAULT_DROP_DB,
                edge: DEFAULT_EDGE,
                max_track: DEFAULT_MAX_TRACK,
            },
        }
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

/// The periodic rule's scan interval when `--switching periodic` is given without `--every`.
pub const DEFAULT_EVERY: usize = PAPER_SCAN_EVERY;
/// The triggered rule's power-drop margin (dB) when `--switching triggered` is given without `--drop-db`.
pub const DEFAULT_DROP_DB: f64 = 6.0;
/// The triggered rule's `--edge` when `--switching triggered` is given without it.
pub const DEFAULT_EDGE: bool = true;
/// The triggered rule's `--max-track` when `--switching triggered` is given without it.
pub const DEFAULT_MAX_TRACK: usize = 7;

/// The protocol options of `aoba evaluate` (each `None` keeps the method's own).
/// The settings of one switching rule (`every` of the periodic rule; `drop_db`,
/// `edge`, `max_track` of the triggered one) are an error under any other rule:
/// a flag is never silently ignored.
#[derive(Debug, Clone, PartialEq, Default)]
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
    /// Periodic rule: a full scan every this many periods ([`DEFAULT_EVERY`]).
    pub every: Option<usize>,
    /// Triggered rule: scan after a measured power drop of this many dB ([`DEFAULT_DROP_DB`]).
    pub drop_db: Option<f64>,
    /// Triggered rule: also scan when the strongest pilot sits on the window's
    /// edge ([`DEFAULT_EDGE`]).
    pub edge: Option<bool>,
    /// Triggered rule: scan at the latest after this many tracking periods (0:
    /// never; [`DEFAULT_MAX_TRACK`]).
    pub max_track: Option<usize>,
    /// What the base station receives per probed beam.
    pub report: ReportChoice,
    /// Ablation (genie): candidate windows centred on the true best beams.
    pub genie_candidates: bool,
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
        if let CandidateStrategy::Uneven { j0 } = cfg.strategy {
            if j0 >= cfg.tracking_beams {
                bail!(
                    "--tracking-beams {}: the uneven strategy keeps J0 = {j0} beams behind \
                     the centre and at least one ahead, so it needs {} or more tracking beams; \
                     pass --tracking-beams {} or more, or --strategy even",
                    cfg.tracking_beams,
                    j0 + 1,
                    j0 + 1
                );
            }
        }
        if let Some(c) = self.centre {
            cfg.centre = c;
        }
        if let Some(db) = self.keep_paths_db {
            if !(db.is_finite() && (0.0..=KEEP_PATHS_MAX_DB).contains(&db)) {
                bail!(
                    "--keep-paths-db {}: must be in 0..={KEEP_PATHS_MAX_DB} dB (0: the paper's window)",
                    compact(db)
                );
            }
            cfg.keep_paths_db = db;
        }
        if self.every == Some(0) {
            bail!("--every 0: a periodic rule scans every N >= 1 periods (1: every period)");
        }
        if let Some(db) = self.drop_db {
            if !db.is_finite() || db <= 0.0 || db > TRIGGERED_DROP_MAX_DB {
                bail!(
                    "--drop-db {}: must be in (0, {TRIGGERED_DROP_MAX_DB}] dB",
                    compact(db)
                );
            }
        }
        if let Some(sw) = self.switching {
            cfg.switching = sw.rule();
        }
        self.apply_rule_settings(&mut cfg.switching)?;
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

    /// Lay `--every` over a periodic `rule` and `--drop-db`, `--edge`,
    /// `--max-track` over a triggered one; any of them under another rule is an
    /// error that names the rule and says what to pass.
    fn apply_rule_settings(&self, rule: &mut SwitchingRule) -> Result<()> {
        let whose = if self.switching.is_some() {
            "--switching"
        } else {
            "the method's own; --switching not given"
        };
        let refuse = |flag: String, wanted: &str, rule: &SwitchingRule| -> Result<()> {
            bail!(
                "{flag} applies to the {wanted} switching rule only, and this run's rule is \
                 {rule} ({whose}); add --switching {wanted} (Python: switching=\"{wanted}\"), \
                 or leave the flag out"
            )
        };
        if let Some(n) = self.every {
            match rule {
                SwitchingRule::Periodic { every } => *every = n,
                other => return refuse(format!("--every {n}"), "periodic", other),
            }
        }
        let triggered: Vec<String> = [
            self.drop_db.map(|d| format!("--drop-db {}", compact(d))),
            self.edge.map(|e| format!("--edge {e}")),
            self.max_track.map(|m| format!("--max-track {m}")),
        ]
        .into_iter()
        .flatten()
        .collect();
        if triggered.is_empty() {
            return Ok(());
        }
        match rule {
            SwitchingRule::Triggered {
                drop_db,
                edge,
                max_track,
            } => {
                *drop_db = self.drop_db.unwrap_or(*drop_db);
                *edge = self.edge.unwrap_or(*edge);
                *max_track = self.max_track.unwrap_or(*max_track);
                Ok(())
            }
            other => refuse(triggered.join(" "), "triggered", other),
        }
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

    #[test]
    fn large_and_small_values_are_written_compactly() {
        assert_eq!(compact(1e308), "1e308");
        assert_eq!(compact(-1.0), "-1");
        assert_eq!(compact(6.5), "6.5");
        assert_eq!(compact(1e-9), "1e-9");
    }

    /// The rule `apply` leaves over the method's own rule `own` (without a data set).
    fn rule_after(o: &ProtocolOptions, own: SwitchingRule) -> Result<SwitchingRule> {
        let mut rule = o.switching.map_or(own, SwitchingChoice::rule);
        o.apply_rule_settings(&mut rule)?;
        Ok(rule)
    }

    #[test]
    fn a_rule_setting_under_another_rule_is_an_error_naming_the_rule_to_pass() {
        let periodic = SwitchingRule::Periodic { every: 4 };
        let every1 = ProtocolOptions {
            every: Some(1),
            ..Default::default()
        };
        // Over the method's own periodic rule, --every applies.
        assert_eq!(
            rule_after(&every1, periodic).unwrap(),
            SwitchingRule::Periodic { every: 1 }
        );
        let e = rule_after(&every1, SwitchingRule::AlwaysScan)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--every 1 applies to the periodic switching rule only")
                && e.contains("--switching periodic"),
            "{e}"
        );
        for o in [
            ProtocolOptions {
                drop_db: Some(3.0),
                ..Default::default()
            },
            ProtocolOptions {
                edge: Some(false),
                ..Default::default()
            },
            ProtocolOptions {
                max_track: Some(2),
                ..Default::default()
            },
        ] {
            let e = rule_after(&o, periodic).unwrap_err().to_string();
            assert!(e.contains("--switching triggered"), "{e}");
            let with = ProtocolOptions {
                switching: Some(SwitchingChoice::Triggered),
                ..o.clone()
            };
            assert!(matches!(
                rule_after(&with, periodic).unwrap(),
                SwitchingRule::Triggered { .. }
            ));
        }
        let e = rule_after(
            &ProtocolOptions {
                switching: Some(SwitchingChoice::Triggered),
                every: Some(2),
                ..Default::default()
            },
            periodic,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("(--switching)"), "{e}");
    }
}
