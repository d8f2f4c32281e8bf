//! The engine-neutral contract of single-user inference: the request (one user's window
//! of pilots and the instants to predict at, checked by [`check_request`]), the answer
//! ([`Prediction`]) and the [`UserPredictor`] trait that both engines implement (the
//! burn model, [`crate::SingleUserPredictor`], and its frozen native copy,
//! [`crate::NativeModel`]).

use crate::error::PredictError;
use crate::labels::candidate_to_global;

/// Prediction for one user at a list of instants.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// The query offsets (fractions of the period after the last pilot).
    pub offsets: Vec<f32>,
    /// Predicted beam index (into the probed set) at each offset.
    pub beams: Vec<usize>,
    /// Beam probabilities at each offset, `offsets.len()` rows of `beams` values.
    pub probabilities: Vec<Vec<f32>>,
}

impl Prediction {
    /// A prediction from probabilities `[K][beams]` row-major: the arg-max of each row
    /// (the first on ties).
    pub fn from_probabilities(offsets: &[f32], probs: Vec<f32>, beams: usize) -> Self {
        let rows: Vec<Vec<f32>> = probs.chunks(beams).map(|r| r.to_vec()).collect();
        let best = rows
            .iter()
            .map(|r| {
                r.iter()
                    .enumerate()
                    .fold((0usize, f32::NEG_INFINITY), |best, (i, &p)| {
                        if p > best.1 {
                            (i, p)
                        } else {
                            best
                        }
                    })
                    .0
            })
            .collect();
        Self {
            offsets: offsets.to_vec(),
            beams: best,
            probabilities: rows,
        }
    }

    /// The predicted beams mapped to global codebook indices through `candidates`
    /// (the probed set of the last pilot). `None` if an index falls outside the set.
    pub fn global_beams(&self, candidates: &[usize]) -> Option<Vec<usize>> {
        self.beams
            .iter()
            .map(|&b| candidate_to_global(candidates, b))
            .collect()
    }
}

/// One user's request in a batch ([`UserPredictor::predict_batch`]): what
/// [`UserPredictor::predict_in_view`] takes for that user alone.
#[derive(Clone, Copy, Debug)]
pub struct WindowRequest<'a> {
    /// The user's window `[channels, P, beams]` row-major.
    pub pilots: &'a [f32],
    /// Pilots P in the window.
    pub num_pilots: usize,
    /// Query offsets after the last pilot (increasing, fractions of the period).
    pub offsets: &'a [f32],
    /// The global codebook beam of each column of the window, `[P, beams]`.
    pub view_beams: &'a [usize],
}

impl<P: UserPredictor + ?Sized> UserPredictor for Box<P> {
    fn num_beams(&self) -> usize {
        (**self).num_beams()
    }

    fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, PredictError> {
        (**self).predict(pilots, num_pilots, offsets)
    }

    fn predict_in_view(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
        view_beams: &[usize],
    ) -> Result<Prediction, PredictError> {
        (**self).predict_in_view(pilots, num_pilots, offsets, view_beams)
    }

    fn predict_batch(
        &self,
        requests: &[WindowRequest<'_>],
    ) -> Vec<Result<Prediction, PredictError>> {
        (**self).predict_batch(requests)
    }

    fn reset(&mut self) {
        (**self).reset()
    }
}

/// One user's prediction from a window of pilots, whatever the engine.
pub trait UserPredictor: Send {
    /// Number of probed beams the model expects.
    fn num_beams(&self) -> usize;

    /// Predicts at `offsets` (increasing, fractions of the period) after the last pilot;
    /// `pilots` is one user's window `[2, P, beams]` row-major.
    fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, PredictError>;

    /// [`UserPredictor::predict`], told which global codebook beam each column
    /// of the window is (`view_beams`, `[P, beams]` row-major: the last
    /// `beams` are the last pilot's). The protocol calls this one; the models
    /// ignore the beams (the default), a predictor written outside this crate
    /// (the Python package's) may read them.
    fn predict_in_view(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
        view_beams: &[usize],
    ) -> Result<Prediction, PredictError> {
        let _ = view_beams;
        self.predict(pilots, num_pilots, offsets)
    }

    /// The predictions of many users at once, in the order of `requests`: each
    /// one exactly what [`UserPredictor::predict_in_view`] gives for that
    /// request alone, to the bit (an engine that batches keeps each user's
    /// arithmetic, so that a user's numbers never depend on who shares its
    /// batch). The default answers the requests one by one.
    fn predict_batch(
        &self,
        requests: &[WindowRequest<'_>],
    ) -> Vec<Result<Prediction, PredictError>> {
        requests
            .iter()
            .map(|r| self.predict_in_view(r.pilots, r.num_pilots, r.offsets, r.view_beams))
            .collect()
    }

    /// A new user (trajectory) starts. The models keep nothing between calls
    /// (the default does nothing); a predictor with state forgets it here.
    fn reset(&mut self) {}
}

/// Checks a single-user request: a window of `num_pilots >= 1` pilots on `beams` beams
/// with `channels` input channels, all finite, and at least one finite offset.
pub fn check_request(
    beams: usize,
    channels: usize,
    pilots: &[f32],
    num_pilots: usize,
    offsets: &[f32],
) -> Result<(), PredictError> {
    if num_pilots == 0 || offsets.is_empty() {
        return Err(PredictError::Empty);
    }
    if pilots.len() != channels * num_pilots * beams {
        return Err(PredictError::WindowLength {
            values: pilots.len(),
            channels,
            pilots: num_pilots,
            beams,
        });
    }
    if let Some(i) = pilots.iter().position(|v| !v.is_finite()) {
        return Err(PredictError::NonFinitePilot {
            index: i,
            value: pilots[i],
        });
    }
    if offsets.iter().any(|o| !o.is_finite()) {
        return Err(PredictError::NonFiniteOffset);
    }
    Ok(())
}
