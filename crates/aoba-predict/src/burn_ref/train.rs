//! The trainer's burn engine (`TrainEngine::Burn`): the burn module of the network on an
//! autodiff device and burn's Adam over it, one step per batch. The reference the native
//! engine is checked against, and the GPU path. A checkpoint of a burn run keeps burn's
//! own record of the weights, whose parameter ids key the optimizer state beside it.

use super::evaluate::evaluate;
use super::rng::with_backend_seed;
use super::NativeTrainable;
use crate::batch::{BatchSource, HostBatch};
use crate::burn_ref::beam_model::{BeamModel, BeamModelConfig};
use crate::burn_ref::files::{model_from_bytes, model_to_bytes};
use crate::burn_ref::loss::{query_cross_entropy, top1_counts};
use crate::device::Device;
use crate::engine::network::Network;
use crate::engine::{NetConfig, NetState};
use crate::rng::SeedRng;
use crate::train::{CheckpointError, EvalStats, GradClip, TrainConfig, TrainError};
use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::Bytes;

/// What the trainer holds of a burn run.
pub(crate) enum BurnSide<C: NetConfig + BeamModelConfig> {
    /// Nothing yet (a fresh run, or a native one).
    None,
    /// A burn run's checkpoint parts, read before its device was known.
    Pending { weights: Vec<u8>, optim: Vec<u8> },
    /// The model and optimizer after the last epoch.
    Live(BurnRun<C>),
}

/// A burn model on an autodiff device and its optimizer.
pub(crate) struct BurnRun<C: NetConfig + BeamModelConfig> {
    model: Option<C::Model>,
    optim: ModuleOptimizer,
    device: burn::tensor::Device,
}

impl<C: NetConfig + BeamModelConfig> Clone for BurnRun<C> {
    fn clone(&self) -> Self {
        Self {
            model: self.model.clone(),
            optim: self.optim.clone(),
            device: self.device.clone(),
        }
    }
}

impl<C: NetConfig + BeamModelConfig> BurnSide<C> {
    /// The run of the next epoch on `device`: the last one's, the checkpoint's, or a
    /// fresh one from `net`.
    pub(crate) fn run(
        &self,
        net: &Network<C>,
        config: &TrainConfig,
        device: Device,
    ) -> Result<BurnRun<C>, TrainError> {
        let device = device.burn().autodiff();
        Ok(match self {
            Self::Live(r) => r.clone(),
            Self::Pending { weights, optim } => {
                let model = with_backend_seed(&device, 0, || net.config().init(&device));
                BurnRun {
                    model: Some(model_from_bytes(model, weights.clone())?),
                    optim: optimizer(config)
                        .from_bytes(Bytes::from_bytes_vec(optim.clone()))
                        .map_err(|e| CheckpointError::Optimizer(e.to_string()))?,
                    device,
                }
            }
            Self::None => BurnRun {
                model: Some(net.to_burn(&device).train()),
                optim: optimizer(config),
                device,
            },
        })
    }

    /// The weights and optimizer parts of a checkpoint of this run.
    pub(crate) fn parts(
        &self,
        net: &Network<C>,
        config: &TrainConfig,
        device: Device,
    ) -> Result<(Vec<u8>, Vec<u8>), TrainError> {
        let fresh;
        let run = match self {
            Self::Pending { weights, optim } => return Ok((weights.clone(), optim.clone())),
            Self::Live(run) => run,
            Self::None => {
                fresh = self.run(net, config, device)?;
                &fresh
            }
        };
        let optim = run
            .optim
            .into_bytes()
            .map_err(|e| CheckpointError::Optimizer(e.to_string()))?
            .to_vec();
        Ok((model_to_bytes(run.model())?, optim))
    }
}

impl<C: NetConfig + BeamModelConfig> BurnRun<C> {
    fn model(&self) -> &C::Model {
        self.model.as_ref().expect("a model between steps")
    }

    /// One step on `batch` with dropout seeded by `dropout_seed`: the loss and the top-1
    /// counts.
    pub(crate) fn step(
        &mut self,
        batch: &HostBatch,
        dropout_seed: u64,
        lr: f64,
        epoch: usize,
        index: usize,
    ) -> Result<(f64, (usize, usize)), TrainError> {
        let model = self.model.take().expect("a model between steps");
        let (x, o, y) = batch.to_tensors(&self.device);
        let logits = with_backend_seed(&self.device, dropout_seed, || model.forward_queries(x, o));
        let loss = query_cross_entropy(logits.clone(), y.clone());
        let value = loss.clone().into_scalar::<f32>() as f64;
        if !value.is_finite() {
            return Err(TrainError::NonFiniteLoss {
                epoch,
                batch: index,
                value,
            });
        }
        let counts = top1_counts(logits, y);
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        self.model = Some(self.optim.step(lr, model, grads));
        Ok((value, counts))
    }

    /// The validation pass of the model as it is now.
    pub(crate) fn evaluate(
        &self,
        source: &mut dyn BatchSource,
        epoch: usize,
        rng: &mut SeedRng,
    ) -> Result<EvalStats, TrainError> {
        evaluate(self.model(), source, &self.device, epoch, rng)
    }

    /// The model's weights and running statistics as they are now.
    pub(crate) fn net(&self) -> Result<NetState, TrainError> {
        Ok(self.model().valid().to_net()?)
    }
}

/// burn's Adam with these settings and the gradient clipping.
fn optimizer(config: &TrainConfig) -> burn::optim::ModuleOptimizer {
    use burn::grad_clipping::GradientClipping;
    use burn::optim::AdamConfig;
    let optim = AdamConfig::new()
        .with_beta_1(config.beta1)
        .with_beta_2(config.beta2)
        .with_epsilon(config.adam_epsilon)
        .init();
    match config.grad_clip {
        GradClip::None => optim,
        GradClip::Value(v) => optim.with_grad_clipping(GradientClipping::Value(v)),
        GradClip::PerTensorNorm(v) => optim.with_grad_clipping(GradientClipping::Norm(v)),
    }
}
