//! A model folder as a whole: `config.json` and `weights.bpk` (the model, see
//! [`crate::save_model`]) and `protocol.json` ([`ProtocolFile`]: how the model sees
//! the stages and the protocol it was trained for). Every path that trains a
//! model ([`train_recipe`]) writes all three; [`ModelDir::load`] reads them back
//! and fails with a clear message when one is missing.

mod consistency;

use super::error::TrainModelError;
use super::online::ProtocolPredictor;
use super::recipe::{ModelConfig, ModelRecipe, WINDOW};
use super::training::{train_on_sets, TrainJob, TrainedModel};
use super::view::PilotView;
use crate::engine::files::{config_diff, read_model_kind, write_atomic, ModelFileError};
use crate::engine::network::{load_network_any, Network};
use crate::engine::NativeModel;
use crate::error::{NativeError, NoBurn};
use crate::prediction::UserPredictor;
use crate::spec::{LstmBaselineConfig, ModelSpec, OdeLstmConfig};
use crate::train::TrainObserver;
use aoba_protocol::{AlignError, AlignerConfig, CandidateStrategy};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the protocol description inside a model directory.
pub const PROTOCOL_FILE: &str = "protocol.json";

/// `protocol.json`: what the model sees and the protocol it was trained for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProtocolFile {
    /// The recipe the model was built from (absent in files of older versions).
    #[serde(default)]
    pub recipe: Option<ModelRecipe>,
    /// The beams and encoding the model takes of each stage.
    pub view: PilotView,
    /// The protocol it was trained under (and is evaluated under by default).
    pub aligner: AlignerConfig,
    /// Speeds of its training set (m/s).
    pub speeds_mps: Vec<f64>,
}

impl ProtocolFile {
    /// The protocol file of a model built from `recipe` and trained at `speeds_mps`.
    pub fn of(recipe: &ModelRecipe, speeds_mps: &[f64]) -> Self {
        Self {
            recipe: Some(recipe.clone()),
            view: recipe.view(),
            aligner: recipe.aligner(),
            speeds_mps: speeds_mps.to_vec(),
        }
    }

    /// Checks every setting against its range, for the file at `path`: the view
    /// (at least one beam, J0 below its beams), the aligner
    /// ([`AlignerConfig::validate`]), a tracking view that takes exactly the
    /// aligner's `tracking_beams`, and finite, non-negative training speeds.
    pub fn validate(&self, path: &Path) -> Result<(), ModelFileError> {
        let bad = |field: &str, value: String, allowed: String| {
            Err(ModelFileError::Invalid {
                path: path.to_path_buf(),
                field: field.into(),
                value,
                allowed,
            })
        };
        let beams = self.view.beams();
        if beams == 0 {
            return bad("view.beams", "0".into(), ">= 1".into());
        }
        if let PilotView::Tracking {
            strategy: CandidateStrategy::Uneven { j0 },
            ..
        } = self.view
        {
            if j0 == 0 || j0 >= beams {
                return bad(
                    "view.strategy.j0",
                    j0.to_string(),
                    format!("1..={} (below view.beams)", beams.saturating_sub(1)),
                );
            }
        }
        if let Err(AlignError::InvalidConfig {
            field,
            value,
            allowed,
        }) = self.aligner.validate()
        {
            return bad(&format!("aligner.{field}"), value, allowed);
        }
        if matches!(self.view, PilotView::Tracking { .. }) && self.aligner.tracking_beams != beams {
            return bad(
                "aligner.tracking_beams",
                self.aligner.tracking_beams.to_string(),
                format!("{beams} (the beams of the tracking view)"),
            );
        }
        if let Some(v) = self
            .speeds_mps
            .iter()
            .find(|v| !(v.is_finite() && **v >= 0.0))
        {
            return bad("speeds_mps", v.to_string(), "finite, >= 0 m/s".into());
        }
        Ok(())
    }

    /// Writes `dir/protocol.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), ModelFileError> {
        let json = serde_json::to_vec_pretty(self).expect("protocol serialises");
        write_atomic(&dir.join(PROTOCOL_FILE), &json)
    }

    /// Reads `dir/protocol.json` and [validates](Self::validate) it; a missing file is
    /// an error that says how to make one.
    pub fn read(dir: &Path) -> Result<Self, ModelFileError> {
        let path = dir.join(PROTOCOL_FILE);
        let text = aoba_channel::limits::read_capped(
            &path,
            crate::engine::files::MAX_CONFIG_BYTES,
            "protocol description",
        )
        .map_err(|cause| match cause.kind() {
            std::io::ErrorKind::NotFound => ModelFileError::Json {
                path: path.clone(),
                message: "missing: this model folder has no protocol description; \
                          retrain it with `aoba train` (or `aoba reproduce`), which writes \
                          protocol.json next to the weights"
                    .into(),
            },
            _ => ModelFileError::Io {
                path: path.clone(),
                cause,
            },
        })?;
        let file: Self = serde_json::from_slice(&text).map_err(|e| ModelFileError::Json {
            path: path.clone(),
            message: e.to_string(),
        })?;
        file.validate(&path)?;
        Ok(file)
    }
}

/// A trained model of either kind.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyModel {
    /// An ODE-LSTM.
    OdeLstm(Box<Network<OdeLstmConfig>>),
    /// A one-step LSTM.
    Lstm(Box<Network<LstmBaselineConfig>>),
}

impl AnyModel {
    /// Number of beams the model takes and predicts over.
    pub fn num_beams(&self) -> usize {
        match self {
            Self::OdeLstm(m) => m.num_beams(),
            Self::Lstm(m) => m.num_beams(),
        }
    }

    /// The frozen native copy.
    pub fn native(&self) -> Result<NativeModel, NativeError> {
        match self {
            Self::OdeLstm(m) => m.native(),
            Self::Lstm(m) => m.native(),
        }
    }

    /// The burn model as a single-user predictor on the CPU ([`NoBurn`] in a build
    /// without the `burn` cargo feature).
    pub fn burn_predictor(self) -> Result<Box<dyn UserPredictor>, NoBurn> {
        #[cfg(not(feature = "burn"))]
        {
            Err(NoBurn)
        }
        #[cfg(feature = "burn")]
        {
            use crate::burn_ref::infer::SingleUserPredictor;
            let device = burn::tensor::Device::flex();
            Ok(match self {
                Self::OdeLstm(m) => Box::new(SingleUserPredictor::new(m.to_burn(&device), &device)),
                Self::Lstm(m) => Box::new(SingleUserPredictor::new(m.to_burn(&device), &device)),
            })
        }
    }

    /// The model kind written in `config.json`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::OdeLstm(_) => OdeLstmConfig::KIND,
            Self::Lstm(_) => LstmBaselineConfig::KIND,
        }
    }
}

/// A model folder read back: the model and its protocol file.
#[derive(Debug, Clone)]
pub struct ModelDir {
    /// The model.
    pub model: AnyModel,
    /// Its `protocol.json`.
    pub protocol: ProtocolFile,
}

impl ModelDir {
    /// Loads `dir`: `config.json` (whichever kind it holds), `weights.bpk` and
    /// `protocol.json`, and checks that the view fits the model.
    pub fn load(dir: &Path) -> Result<Self, ModelFileError> {
        let protocol = ProtocolFile::read(dir)?;
        let model = match read_model_kind(dir)?.as_str() {
            OdeLstmConfig::KIND => AnyModel::OdeLstm(Box::new(load_network_any(dir)?)),
            LstmBaselineConfig::KIND => AnyModel::Lstm(Box::new(load_network_any(dir)?)),
            other => {
                return Err(ModelFileError::KindMismatch {
                    expected: format!("{} or {}", OdeLstmConfig::KIND, LstmBaselineConfig::KIND),
                    found: other.into(),
                })
            }
        };
        if protocol.view.beams() != model.num_beams() {
            return Err(ModelFileError::Json {
                path: dir.join(PROTOCOL_FILE),
                message: format!(
                    "view.beams = {} but the model in config.json takes {} beams",
                    protocol.view.beams(),
                    model.num_beams()
                ),
            });
        }
        consistency::check(dir, &protocol, &model)?;
        Ok(Self { model, protocol })
    }
}

/// A model inside the protocol, from any engine, seeing the last [`WINDOW`] stages.
pub fn protocol_predictor<P: UserPredictor>(
    engine: P,
    view: PilotView,
    name: impl Into<String>,
) -> ProtocolPredictor<P> {
    ProtocolPredictor::new(engine, view, WINDOW, name)
}

/// Trains (or resumes, or reuses) the model of `recipe` on `job`'s sets in
/// `job.dir`, and writes the whole model folder, `protocol.json` included.
pub fn train_recipe(
    recipe: &ModelRecipe,
    job: &TrainJob<'_>,
    observer: &mut dyn TrainObserver,
) -> Result<TrainedModel<AnyModel>, TrainModelError> {
    let (train, dir) = (job.train, job.dir);
    let (view, aligner) = (recipe.view(), recipe.aligner());
    let protocol = ProtocolFile::of(recipe, &train.spec.speeds_mps);
    if dir.join(PROTOCOL_FILE).exists() {
        // A finished model of another recipe is neither resumed nor overwritten.
        let existing = ProtocolFile::read(dir)?;
        let diffs = config_diff(&protocol, &existing);
        if !diffs.is_empty() {
            return Err(TrainModelError::OtherRecipe {
                path: dir.join(PROTOCOL_FILE),
                diffs,
            });
        }
    }
    let out = match recipe.config() {
        ModelConfig::OdeLstm(c) => train_on_sets(&c, view, &aligner, job, observer)?
            .map(|m| AnyModel::OdeLstm(Box::new(m))),
        ModelConfig::Lstm(c) => {
            train_on_sets(&c, view, &aligner, job, observer)?.map(|m| AnyModel::Lstm(Box::new(m)))
        }
    };
    protocol.write(dir)?;
    Ok(out)
}
