//! The predictor inside the alignment protocol: which beams of each stage a
//! model sees ([`PilotView`]), training sets built by running the protocol over
//! a data set ([`WindowSamples`]; the trainer's batches of them,
//! [`protocol_samples`]), training on them ([`train_on_sets`]), a model as an
//! `aoba_protocol::BeamPredictor` ([`ProtocolPredictor`]), one recipe per model
//! kind ([`ModelRecipe`]) and the model folder as a whole ([`ModelDir`]).

mod error;
mod harness;
mod lockstep;
mod model_dir;
mod online;
mod recipe;
mod samples;
mod training;
mod view;

pub use error::{SamplesError, TrainModelError};
pub use model_dir::{
    protocol_predictor, train_recipe, AnyModel, ModelDir, ProtocolFile, PROTOCOL_FILE,
};
pub use online::ProtocolPredictor;
pub use recipe::{
    ModelConfig, ModelKind, ModelRecipe, Preset, Refinements, TRAINING_SCAN_EVERY, WINDOW,
};
pub use samples::{protocol_samples, sample_switching, WindowSamples};
pub use training::{train_on_sets, TrainJob, TrainedModel};
pub use view::{PilotEncoding, PilotView};
