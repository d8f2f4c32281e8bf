//! One recipe per model kind: what a model is built from (configuration preset),
//! what it sees of each stage (its [`PilotView`]), the protocol it is trained
//! under, and its window of stages. The CLI's `aoba train` and `reproduce` both
//! build their models from a [`ModelRecipe`], so the two paths cannot drift.

use super::view::{PilotEncoding, PilotView};
use crate::spec::{LstmBaselineConfig, OdeLstmConfig};
use aoba_protocol::{
    AlignerConfig, CandidateStrategy, SwitchingRule, PAPER_STRATEGY, PAPER_TRACKING_BEAMS,
};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Stages (pilots) in a model's input window (FACTS §1).
pub const WINDOW: usize = 10;

/// Tracking periods between two scans in the protocol the tracking models train under
/// (the authors' code: three tracking periods, then one scan).
pub const TRAINING_SCAN_EVERY: usize = 4;

/// The kinds of learned predictor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// ODE-LSTM on the S tracking beams (AOBA).
    Track,
    /// ODE-LSTM on all Q beams of a scan.
    Scan,
    /// One-step LSTM on all Q beams of a scan.
    Lstm,
    /// One-step LSTM on the S tracking beams (the same-overhead baseline).
    LstmTrack,
}

impl ModelKind {
    /// Whether the model sees the tracking beams (else all beams of a scan).
    pub fn tracks(&self) -> bool {
        matches!(self, Self::Track | Self::LstmTrack)
    }

    /// Whether it is an ODE-LSTM (else the one-step LSTM).
    pub fn is_ode_lstm(&self) -> bool {
        matches!(self, Self::Track | Self::Scan)
    }
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Track => "track",
            Self::Scan => "scan",
            Self::Lstm => "lstm",
            Self::LstmTrack => "lstm-track",
        })
    }
}

/// A named ODE-LSTM design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The authors' model exactly as FACTS §4 describes it (real/imaginary input,
    /// stride-3 CNN, mean over the beam axis).
    Paper,
    /// The physics input (phase-free pilots, fractional peak and drift), a CNN that
    /// keeps the beam position, the pilot skip and the bump head.
    Refined,
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Paper => "paper",
            Self::Refined => "refined",
        })
    }
}

impl std::str::FromStr for Preset {
    type Err = String;

    /// `paper` or `refined`.
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "paper" => Ok(Self::Paper),
            "refined" => Ok(Self::Refined),
            other => Err(format!("preset `{other}`: expected paper or refined")),
        }
    }
}

/// The changes of the refined design, each of which can be switched on alone
/// (the ablation of the predictor-quality study).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Refinements {
    /// Input encoding of each stage.
    pub encoding: PilotEncoding,
    /// Extractor that keeps the beam position (flattened conv map) instead of the mean.
    pub keep_position: bool,
    /// Dense skip from the last pilot's input to the logits.
    pub pilot_skip: bool,
    /// The bump head's physical prior (needs [`PilotEncoding::Physics`]).
    #[serde(default)]
    pub bump_head: bool,
    /// The learned logits anchored to the prior at the pilot instant (needs the bump head).
    #[serde(default)]
    pub anchored: bool,
}

impl Refinements {
    /// The refinements a preset stands for.
    pub fn of(preset: Preset) -> Self {
        match preset {
            Preset::Paper => Self {
                encoding: PilotEncoding::ReIm,
                keep_position: false,
                pilot_skip: false,
                bump_head: false,
                anchored: false,
            },
            Preset::Refined => Self {
                encoding: PilotEncoding::Physics,
                keep_position: true,
                pilot_skip: true,
                bump_head: true,
                anchored: true,
            },
        }
    }

    /// The preset these are, if any.
    pub fn preset(&self) -> Option<Preset> {
        [Preset::Paper, Preset::Refined]
            .into_iter()
            .find(|p| Self::of(*p) == *self)
    }
}

impl Refinements {
    /// A file-name-safe name: the preset's, or the switched-on changes.
    pub fn slug(&self) -> String {
        match self.preset() {
            Some(p) => p.to_string(),
            None => {
                let enc = match self.encoding {
                    PilotEncoding::ReIm => "reim",
                    PilotEncoding::Power => "power",
                    PilotEncoding::Physics => "physics",
                };
                let mut s = format!("custom-{enc}");
                for (on, name) in [
                    (self.keep_position, "-position"),
                    (self.pilot_skip, "-skip"),
                    (self.bump_head, "-bump"),
                    (self.anchored, "-anchor"),
                ] {
                    if on {
                        s += name;
                    }
                }
                s
            }
        }
    }
}

impl fmt::Display for Refinements {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(p) = self.preset() {
            return write!(f, "{p}");
        }
        let mut parts = Vec::new();
        match self.encoding {
            PilotEncoding::ReIm => {}
            PilotEncoding::Power => parts.push("phase-free input"),
            PilotEncoding::Physics => parts.push("physics input"),
        }
        if self.keep_position {
            parts.push("keep position");
        }
        if self.pilot_skip {
            parts.push("pilot skip");
        }
        if self.bump_head {
            parts.push("bump head");
        }
        if self.anchored {
            parts.push("anchored");
        }
        write!(f, "paper + {}", parts.join(" + "))
    }
}

/// Everything that defines a learned predictor before training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelRecipe {
    /// The kind of model.
    pub kind: ModelKind,
    /// Candidate strategy of the tracking models.
    pub strategy: CandidateStrategy,
    /// Tracking beams S.
    pub tracking_beams: usize,
    /// Codebook size Q.
    pub codebook_beams: usize,
    /// Design of the ODE-LSTM (the one-step LSTM ignores it: it is the authors'
    /// baseline and keeps their design).
    pub refinements: Refinements,
}

/// The configuration a recipe builds.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelConfig {
    /// An ODE-LSTM.
    OdeLstm(OdeLstmConfig),
    /// A one-step LSTM.
    Lstm(LstmBaselineConfig),
}

impl ModelRecipe {
    /// A recipe with the given kind and preset and the paper's tracking design
    /// ([`PAPER_TRACKING_BEAMS`], [`PAPER_STRATEGY`]) on `Q = 64` beams.
    pub fn new(kind: ModelKind, preset: Preset) -> Self {
        Self {
            kind,
            strategy: PAPER_STRATEGY,
            tracking_beams: PAPER_TRACKING_BEAMS,
            codebook_beams: 64,
            refinements: Refinements::of(preset),
        }
    }

    /// The same recipe with another candidate strategy.
    pub fn with_strategy(mut self, strategy: CandidateStrategy) -> Self {
        self.strategy = strategy;
        self
    }

    /// What the model sees of each stage.
    pub fn view(&self) -> PilotView {
        let encoding = match self.kind {
            ModelKind::Track | ModelKind::Scan => self.refinements.encoding,
            ModelKind::Lstm | ModelKind::LstmTrack => PilotEncoding::ReIm,
        };
        if self.kind.tracks() {
            PilotView::tracking(self.tracking_beams, self.strategy).with_encoding(encoding)
        } else {
            PilotView::scanning(self.codebook_beams).with_encoding(encoding)
        }
    }

    /// The protocol the model is trained (and by default evaluated) under: tracking
    /// with a scan every [`TRAINING_SCAN_EVERY`] periods, or a scan every period.
    pub fn aligner(&self) -> AlignerConfig {
        AlignerConfig {
            strategy: self.strategy,
            tracking_beams: self.tracking_beams,
            switching: if self.kind.tracks() {
                SwitchingRule::Periodic {
                    every: TRAINING_SCAN_EVERY,
                }
            } else {
                SwitchingRule::AlwaysScan
            },
            ..AlignerConfig::default()
        }
    }

    /// The model configuration.
    pub fn config(&self) -> ModelConfig {
        let r = self.refinements;
        let (beams, channels) = (self.view().beams(), self.view().channels());
        match self.kind {
            ModelKind::Track | ModelKind::Scan => {
                let (mut c, refined) = if self.kind == ModelKind::Track {
                    (OdeLstmConfig::tracking(), OdeLstmConfig::tracking_refined())
                } else {
                    (OdeLstmConfig::scanning(), OdeLstmConfig::scanning_refined())
                };
                if r.keep_position {
                    c.extractor = refined.extractor;
                }
                c.extractor.num_beams = beams;
                c.extractor.in_channels = channels;
                c.pilot_skip = r.pilot_skip;
                c.bump_head = r.bump_head;
                c.anchored = r.anchored;
                ModelConfig::OdeLstm(c)
            }
            ModelKind::Lstm | ModelKind::LstmTrack => {
                let mut c = if self.kind == ModelKind::Lstm {
                    LstmBaselineConfig::scanning()
                } else {
                    LstmBaselineConfig::tracking()
                };
                c.extractor.num_beams = beams;
                c.extractor.in_channels = channels;
                ModelConfig::Lstm(c)
            }
        }
    }

    /// A short name for reports: kind, strategy where it matters, and the design.
    pub fn describe(&self) -> String {
        match self.kind {
            ModelKind::Track => format!(
                "ODE-LSTM tracking ({}, {})",
                self.strategy, self.refinements
            ),
            ModelKind::Scan => format!("ODE-LSTM scanning ({})", self.refinements),
            ModelKind::Lstm => "one-step LSTM (all beams)".into(),
            ModelKind::LstmTrack => format!("one-step LSTM tracking ({})", self.strategy),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_recipes_are_the_authors_presets() {
        let track = ModelRecipe::new(ModelKind::Track, Preset::Paper);
        assert_eq!(
            track.config(),
            ModelConfig::OdeLstm(OdeLstmConfig::tracking())
        );
        assert_eq!(track.view().channels(), 2);
        let scan = ModelRecipe::new(ModelKind::Scan, Preset::Paper);
        assert_eq!(
            scan.config(),
            ModelConfig::OdeLstm(OdeLstmConfig::scanning())
        );
        assert_eq!(
            ModelRecipe::new(ModelKind::Lstm, Preset::Refined).config(),
            ModelConfig::Lstm(LstmBaselineConfig::scanning()),
            "the LSTM baseline stays the authors' whatever the ODE-LSTM preset"
        );
    }

    #[test]
    fn refined_recipes_are_the_refined_presets() {
        let track = ModelRecipe::new(ModelKind::Track, Preset::Refined);
        assert_eq!(
            track.config(),
            ModelConfig::OdeLstm(OdeLstmConfig::tracking_refined())
        );
        assert_eq!(track.view().channels(), 5);
        assert_eq!(
            ModelRecipe::new(ModelKind::Scan, Preset::Refined).config(),
            ModelConfig::OdeLstm(OdeLstmConfig::scanning_refined())
        );
        assert_eq!(track.refinements.to_string(), "refined");
        let one = Refinements {
            pilot_skip: true,
            ..Refinements::of(Preset::Paper)
        };
        assert_eq!(one.to_string(), "paper + pilot skip");
        assert_eq!(one.preset(), None);
    }

    #[test]
    fn training_protocols() {
        let t = ModelRecipe::new(ModelKind::LstmTrack, Preset::Paper).aligner();
        assert_eq!(t.switching, SwitchingRule::Periodic { every: 4 });
        let s = ModelRecipe::new(ModelKind::Scan, Preset::Paper).aligner();
        assert_eq!(s.switching, SwitchingRule::AlwaysScan);
    }
}
