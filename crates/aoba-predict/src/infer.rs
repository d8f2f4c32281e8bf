//! Single-user inference: from one user's window of pilots, the predicted beam and the
//! beam probabilities at arbitrary instants within the period that follows the last pilot.
//!
//! Only the last period is computed: extractor and LSTM over the window, then the ODE from
//! the last pilot through the requested offsets (batch of one; no autodiff, dropout off,
//! BatchNorm running statistics).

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
        if num_pilots == 0 || offsets.is_empty() {
            return Err("need at least one pilot and one offset".into());
        }
        if pilots.len() != 2 * num_pilots * n {
            return Err(format!(
                "pilots: {} values, expected 2 x {num_pilots} pilots x {n} beams",
                pilots.len()
            ));
        }
        if offsets.iter().any(|o| !o.is_finite()) {
            return Err("offsets must be finite".into());
        }
        let k = offsets.len();
        let x = Tensor::<4>::from_data(
            TensorData::new(pilots.to_vec(), [1, 2, num_pilots, n]),
            &self.device,
        );
        let o = Tensor::<2>::from_data(TensorData::new(offsets.to_vec(), [1, k]), &self.device);
        let logits = self.model.forward_last_period(x, o); // [1, k, n]
        let probs: Vec<f32> = probabilities(logits)
            .into_data()
            .try_into_vec::<f32>()
            .map_err(|e| format!("reading probabilities: {e:?}"))?;
        let rows: Vec<Vec<f32>> = probs.chunks(n).map(|r| r.to_vec()).collect();
        let beams = rows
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
        Ok(Prediction {
            offsets: offsets.to_vec(),
            beams,
            probabilities: rows,
        })
    }
}
