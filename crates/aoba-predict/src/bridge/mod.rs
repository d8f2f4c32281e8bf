//! The predictor inside the alignment protocol: which beams of each stage a
//! model sees ([`view`]), training sets built by running the protocol over a
//! data set ([`samples`]), training on them ([`training`]), and a model as an
//! `aoba_protocol::BeamPredictor` ([`online`]).

pub mod online;
pub mod samples;
pub mod training;
pub mod view;

pub use online::ProtocolPredictor;
pub use samples::protocol_samples;
pub use training::{train_on_sets, TrainedModel};
pub use view::PilotView;
