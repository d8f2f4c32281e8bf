//! The predictor inside the alignment protocol: which beams of each stage a
//! model sees ([`view`]), training sets built by running the protocol over a
//! data set ([`samples`]), training on them ([`training`]), a model as an
//! `aoba_protocol::BeamPredictor` ([`online`]), one recipe per model kind
//! ([`recipe`]) and the model folder as a whole ([`model_dir`]).

pub mod model_dir;
pub mod online;
pub mod recipe;
pub mod samples;
pub mod training;
pub mod view;

pub use model_dir::{
    protocol_predictor, train_recipe, AnyModel, ModelDir, ProtocolFile, PROTOCOL_FILE,
};
pub use online::ProtocolPredictor;
pub use recipe::{
    ModelConfig, ModelKind, ModelRecipe, Preset, Refinements, TRAINING_SCAN_EVERY, WINDOW,
};
pub use samples::protocol_samples;
pub use training::{train_on_sets, TrainedModel};
pub use view::{PilotEncoding, PilotView};
