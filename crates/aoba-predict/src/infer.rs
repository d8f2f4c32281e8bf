//! Single-user inference: from one user's window of pilots, the predicted beam and the
//! beam probabilities at arbitrary instants within the period that follows the last pilot.
//!
//! Only the last period is computed: extractor and LSTM over the window, then the ODE from
//! the last pilot through the requested offsets (batch of one; no autodiff, dropout off,
//! BatchNorm running statistics).
//!
//! Two engines implement [`UserPredictor`]: [`SingleUserPredictor`] runs the burn model
//! (any backend), [`crate::native::NativeModel`] a frozen copy on plain `f32` arrays,
//! several times faster for one user on the CPU.

use crate::labels::candidate_to_global;
use crate::loss::probabilities;
use crate::predictor::BeamPredictor;
use burn::tensor::{Device, Tensor, TensorData};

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

/// Wraps a model for single-user prediction on a plain (non-autodiff) device.
#[derive(Clone, Debug)]
pub struct SingleUserPredictor<M: BeamPredictor> {
    model: M,
    device: Device,
}

impl<M: BeamPredictor> SingleUserPredictor<M> {
    /// Puts `model` in validation mode on `device` (autodiff is stripped).
    pub fn new(model: M, device: &Device) -> Self {
        let device = device.clone().without_autodiff();
        let model = model.valid().to_device(&device);
        Self { model, device }
    }

    /// The wrapped model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Predicts at `offsets` (increasing, fractions of the period) after the last pilot.
    ///
    /// `pilots` is one user's window, `[2, P, beams]` row-major (real parts of all pilots,
    /// then imaginary parts).
    pub fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, String> {
        let n = self.model.num_beams();
        let c = self.model.in_channels();
        check_request(n, c, pilots, num_pilots, offsets)?;
        let k = offsets.len();
        let x = Tensor::<4>::from_data(
            TensorData::new(pilots.to_vec(), [1, c, num_pilots, n]),
            &self.device,
        );
        let o = Tensor::<2>::from_data(TensorData::new(offsets.to_vec(), [1, k]), &self.device);
        let logits = self.model.forward_last_period(x, o); // [1, k, n]
        let probs: Vec<f32> = probabilities(logits)
            .into_data()
            .try_into_vec::<f32>()
            .map_err(|e| format!("reading probabilities: {e:?}"))?;
        Ok(Prediction::from_probabilities(offsets, probs, n))
    }
}

impl<M: BeamPredictor> UserPredictor for SingleUserPredictor<M> {
    fn num_beams(&self) -> usize {
        self.model.num_beams()
    }

    fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, String> {
        SingleUserPredictor::predict(self, pilots, num_pilots, offsets)
    }
}

impl UserPredictor for crate::native::NativeModel {
    fn num_beams(&self) -> usize {
        crate::native::NativeModel::num_beams(self)
    }

    fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, String> {
        crate::native::NativeModel::predict(self, pilots, num_pilots, offsets)
    }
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
    ) -> Result<Prediction, String> {
        (**self).predict(pilots, num_pilots, offsets)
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
    ) -> Result<Prediction, String>;
}

/// Checks a single-user request: a window of `num_pilots >= 1` pilots on `beams` beams
/// with `channels` input channels, all finite, and at least one finite offset.
pub fn check_request(
    beams: usize,
    channels: usize,
    pilots: &[f32],
    num_pilots: usize,
    offsets: &[f32],
) -> Result<(), String> {
    if num_pilots == 0 || offsets.is_empty() {
        return Err("need at least one pilot and one offset".into());
    }
    if pilots.len() != channels * num_pilots * beams {
        return Err(format!(
            "pilots: {} values, expected {channels} channels x {num_pilots} pilots x {beams} beams",
            pilots.len()
        ));
    }
    if let Some(i) = pilots.iter().position(|v| !v.is_finite()) {
        return Err(format!("pilots: value {i} is {} (not finite)", pilots[i]));
    }
    if offsets.iter().any(|o| !o.is_finite()) {
        return Err("offsets must be finite".into());
    }
    Ok(())
}
