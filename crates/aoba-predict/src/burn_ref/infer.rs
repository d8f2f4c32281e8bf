//! Single-user inference with the burn model: from one user's window of pilots, the
//! predicted beam and the beam probabilities at arbitrary instants within the period that
//! follows the last pilot.
//!
//! Only the last period is computed: extractor and LSTM over the window, then the ODE from
//! the last pilot through the requested offsets (batch of one; no autodiff, dropout off,
//! BatchNorm running statistics). The other engine, [`crate::NativeModel`], computes the
//! same on plain `f32` arrays, several times faster for one user on the CPU; both answer
//! through [`UserPredictor`].

use crate::burn_ref::beam_model::BeamModel;
use crate::burn_ref::loss::probabilities;
use crate::error::PredictError;
use crate::prediction::{check_request, Prediction, UserPredictor};
use burn::tensor::{Device, Tensor, TensorData};

/// Wraps a model for single-user prediction on a plain (non-autodiff) device.
#[derive(Clone, Debug)]
pub struct SingleUserPredictor<M: BeamModel> {
    model: M,
    device: Device,
}

impl<M: BeamModel> SingleUserPredictor<M> {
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
    ) -> Result<Prediction, PredictError> {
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
            .map_err(|e| PredictError::Readback(format!("{e:?}")))?;
        Ok(Prediction::from_probabilities(offsets, probs, n))
    }
}

impl<M: BeamModel> UserPredictor for SingleUserPredictor<M> {
    fn num_beams(&self) -> usize {
        self.model.num_beams()
    }

    fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, PredictError> {
        SingleUserPredictor::predict(self, pilots, num_pilots, offsets)
    }
}
