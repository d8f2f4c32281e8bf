//! Mode switching: when to fall back from tracking to a full scan. None,
//! periodic (a scan every `every` periods), adaptive (scan when the gain at
//! the last instant of the latest period falls below the running mean G0 of
//! that value), with the gain either measured (realisable) or the genie's, and
//! triggered (realisable: scan when the measured power on the data beam drops
//! by a margin, when the strongest probed beam sits on the candidate window's
//! edge, or after a longest run of tracking periods).

use crate::stage::Mode;
use serde::{Deserialize, Serialize};

/// Where the adaptive rule's gain comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GainSource {
    /// Realisable: power measured on the data beam at the last instant of
    /// the period, divided by the strongest pilot power of the period's
    /// alignment stage (how much the link faded since the pilot).
    Measured,
    /// Genie (the authors' code): the true normalised gain.
    Genie,
}

/// The paper's periodic rule: a full scan every `PAPER_SCAN_EVERY`-th period
/// (Ts = 4T), the default of [`crate::AlignerConfig`], of `reproduce` and of the
/// training mix of tracking models.
pub const PAPER_SCAN_EVERY: usize = 4;

/// The largest power-drop margin of the triggered rule (dB): its `drop_db`
/// lies in (0, `TRIGGERED_DROP_MAX_DB`], from the CLI's `--drop-db` or a
/// `protocol.json` alike ([`crate::AlignerConfig::validate`]).
pub const TRIGGERED_DROP_MAX_DB: f64 = 60.0;

/// A switching rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SwitchingRule {
    /// Always track after the first scan.
    None,
    /// Always scan (no tracking).
    AlwaysScan,
    /// Scan every `every` periods (the authors: 4 = three tracking periods, then a scan).
    Periodic {
        /// Period of the scans, in alignment periods.
        every: usize,
    },
    /// Scan when the last-instant gain drops below the running mean of it.
    Adaptive {
        /// Where the gain comes from.
        gain: GainSource,
    },
    /// Scan when the latest period shows the link slipping, from measurements only:
    /// the power measured on the data beam at its last instant fell more than
    /// `drop_db` below the strongest pilot of its stage, or (with `edge`) its
    /// strongest probed beam was the first or last of the candidate window; and in
    /// any case after `max_track` tracking periods in a row.
    Triggered {
        /// Power-drop margin (dB).
        drop_db: f64,
        /// Also scan when the strongest tracking pilot is on the window's edge.
        edge: bool,
        /// Longest run of tracking periods (0: no limit).
        max_track: usize,
    },
}

impl std::fmt::Display for SwitchingRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::None => write!(f, "track-only"),
            Self::AlwaysScan => write!(f, "scan-every-T"),
            Self::Periodic { every } => write!(f, "periodic(Ts={every}T)"),
            Self::Adaptive {
                gain: GainSource::Measured,
            } => write!(f, "adaptive(measured)"),
            Self::Adaptive {
                gain: GainSource::Genie,
            } => write!(f, "adaptive(genie)"),
            Self::Triggered {
                drop_db,
                edge,
                max_track,
            } => write!(
                f,
                "triggered(drop {drop_db} dB{}{})",
                if *edge { ", edge" } else { "" },
                if *max_track > 0 {
                    format!(", at most {max_track} tracking")
                } else {
                    String::new()
                }
            ),
        }
    }
}

/// What the base station saw in one period, for the triggered rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodObservation {
    /// Mode of the period's stage.
    pub mode: Mode,
    /// Measured power on the data beam at the last instant over the stage's
    /// strongest pilot power.
    pub power_ratio: f64,
    /// The strongest probed beam was the first or last candidate (tracking only).
    pub on_edge: bool,
}

/// The state a rule needs across periods.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Switcher {
    history: Vec<f64>,
    last: Option<PeriodObservation>,
    tracking_run: usize,
}

impl Switcher {
    /// A fresh switcher (a trajectory starts with a scan).
    pub fn new() -> Self {
        Self::default()
    }

    /// Record the gain (true or estimated) at the last instant of a period.
    pub fn record(&mut self, gain: f64) {
        if gain.is_finite() {
            self.history.push(gain);
        }
    }

    /// Record what the latest period showed (the triggered rule's input).
    pub fn observe(&mut self, o: PeriodObservation) {
        self.tracking_run = match o.mode {
            Mode::Scan => 0,
            Mode::Track => self.tracking_run + 1,
        };
        self.last = Some(o);
    }

    /// Threshold G0: the mean of the recorded gains (`None` before any).
    pub fn threshold(&self) -> Option<f64> {
        (!self.history.is_empty())
            .then(|| self.history.iter().sum::<f64>() / self.history.len() as f64)
    }

    /// Mode of stage `n` under `rule`.
    pub fn decide(&self, rule: &SwitchingRule, n: usize) -> Mode {
        if n == 0 {
            return Mode::Scan;
        }
        match rule {
            SwitchingRule::None => Mode::Track,
            SwitchingRule::AlwaysScan => Mode::Scan,
            SwitchingRule::Periodic { every } => {
                if *every > 0 && n.is_multiple_of(*every) {
                    Mode::Scan
                } else {
                    Mode::Track
                }
            }
            SwitchingRule::Adaptive { .. } => match (self.history.last(), self.threshold()) {
                // A relative margin keeps rounding in the mean from firing on a flat sequence.
                (Some(&g), Some(g0)) if g < g0 * (1.0 - 1e-9) => Mode::Scan,
                _ => Mode::Track,
            },
            SwitchingRule::Triggered {
                drop_db,
                edge,
                max_track,
            } => {
                let slipped = self.last.is_some_and(|o| {
                    o.power_ratio < 10f64.powf(-drop_db / 10.0)
                        || (*edge && o.mode == Mode::Track && o.on_edge)
                });
                if slipped || (*max_track > 0 && self.tracking_run >= *max_track) {
                    Mode::Scan
                } else {
                    Mode::Track
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_scans_every_ts() {
        let s = Switcher::new();
        let rule = SwitchingRule::Periodic { every: 4 };
        let modes: Vec<Mode> = (0..9).map(|n| s.decide(&rule, n)).collect();
        use Mode::*;
        assert_eq!(
            modes,
            vec![Scan, Track, Track, Track, Scan, Track, Track, Track, Scan]
        );
        assert_eq!(s.decide(&SwitchingRule::None, 5), Track);
        assert_eq!(s.decide(&SwitchingRule::AlwaysScan, 5), Scan);
    }

    #[test]
    fn triggered_scans_on_a_drop_an_edge_or_a_long_run() {
        let rule = SwitchingRule::Triggered {
            drop_db: 3.0,
            edge: true,
            max_track: 3,
        };
        let obs = |mode, db: f64, on_edge| PeriodObservation {
            mode,
            power_ratio: 10f64.powf(db / 10.0),
            on_edge,
        };
        let mut s = Switcher::new();
        assert_eq!(s.decide(&rule, 0), Mode::Scan);
        s.observe(obs(Mode::Scan, -0.5, true)); // a scan's edge does not count
        assert_eq!(s.decide(&rule, 1), Mode::Track);
        s.observe(obs(Mode::Track, -2.9, false));
        assert_eq!(
            s.decide(&rule, 2),
            Mode::Track,
            "2.9 dB is inside the margin"
        );
        s.observe(obs(Mode::Track, -3.1, false));
        assert_eq!(s.decide(&rule, 3), Mode::Scan, "3.1 dB drop");
        s.observe(obs(Mode::Scan, 0.0, false));
        s.observe(obs(Mode::Track, 0.0, true));
        assert_eq!(s.decide(&rule, 5), Mode::Scan, "edge hit");
        let no_edge = SwitchingRule::Triggered {
            drop_db: 3.0,
            edge: false,
            max_track: 3,
        };
        assert_eq!(s.decide(&no_edge, 5), Mode::Track);
        s.observe(obs(Mode::Track, 0.0, false));
        assert_eq!(s.decide(&no_edge, 6), Mode::Track, "two tracking periods");
        s.observe(obs(Mode::Track, 0.0, false));
        assert_eq!(s.decide(&no_edge, 7), Mode::Scan, "three tracking periods");
    }

    #[test]
    fn adaptive_scans_below_the_running_mean() {
        let rule = SwitchingRule::Adaptive {
            gain: GainSource::Measured,
        };
        let mut s = Switcher::new();
        assert_eq!(s.decide(&rule, 0), Mode::Scan);
        // gains 0.9, 0.95 -> mean 0.925, last 0.95: track
        s.record(0.9);
        s.record(0.95);
        assert_eq!(s.decide(&rule, 2), Mode::Track);
        // 0.6 -> mean 0.8167, last 0.6 < mean: scan
        s.record(0.6);
        assert!((s.threshold().unwrap() - 0.816_666).abs() < 1e-5);
        assert_eq!(s.decide(&rule, 3), Mode::Scan);
        // back to 1.0 -> mean 0.8625, 1.0 above: track
        s.record(1.0);
        assert_eq!(s.decide(&rule, 4), Mode::Track);
        // A constant sequence never triggers a scan (not strictly below).
        let mut c = Switcher::new();
        for _ in 0..10 {
            c.record(0.8);
            assert_eq!(c.decide(&rule, 5), Mode::Track);
        }
        // NaN is ignored.
        c.record(f64::NAN);
        assert!(
            (c.threshold().unwrap() - 0.8).abs() < 1e-12,
            "NaN is not averaged in"
        );
    }
}
