//! Errors of a run of the aligner ([`AlignError`]).

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum AlignError {
    /// The configuration or predictor reads ground truth but no genie was given.
    #[error("{0} reads ground truth (a genie ablation): pass a genie to run it")]
    GenieRequired(String),
    /// The predictor returned the wrong number of beams or a beam outside the codebook.
    #[error("predictor `{name}` returned {got} beams for {want} instants (or a beam >= {q})")]
    BadPrediction {
        /// Predictor name.
        name: String,
        /// Beams returned.
        got: usize,
        /// Instants asked.
        want: usize,
        /// Codebook size.
        q: usize,
    },
    /// The predictor could not predict (see [`BeamPredictor::failure`](crate::BeamPredictor::failure)).
    #[error("predictor `{name}` failed at period {period}: {message}")]
    PredictorFailed {
        /// Predictor name.
        name: String,
        /// Period (0-based).
        period: usize,
        /// What went wrong.
        message: String,
    },
    /// The predictor cannot run under this configuration (see
    /// [`BeamPredictor::unfit`](crate::BeamPredictor::unfit)).
    #[error("predictor `{name}` cannot run under this protocol: {message}")]
    Unfit {
        /// Predictor name.
        name: String,
        /// Why, and what would work.
        message: String,
    },
    /// A setting of the aligner is out of its range.
    #[error("aligner setting `{field}` = {value}: allowed {allowed}")]
    InvalidConfig {
        /// The setting, e.g. `switching.every`.
        field: String,
        /// Its value.
        value: String,
        /// The allowed values.
        allowed: String,
    },
}
