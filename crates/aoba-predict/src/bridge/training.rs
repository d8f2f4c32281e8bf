//! Training a model on protocol samples of a training and a validation set,
//! with a checkpoint every epoch (an interrupted run resumes from it) and the
//! finished model saved as a model directory that later runs reuse.

use super::error::TrainModelError;
use super::samples::protocol_samples;
use super::view::PilotView;
use crate::device::Device;
use crate::engine::files::WEIGHTS_FILE;
use crate::engine::network::{load_network, save_network, Network};
use crate::train::{EpochStats, TrainConfig, TrainObserver, CHECKPOINT_FILE};
use crate::trainer::{Trainable, Trainer};
use aoba_dataset::Dataset;
use aoba_protocol::AlignerConfig;
use std::path::Path;

/// A trained (or reloaded) model and its training curve.
pub struct TrainedModel<M> {
    /// The model, validation mode.
    pub model: M,
    /// Per-epoch statistics (empty when reloaded from a model without checkpoint).
    pub history: Vec<EpochStats>,
    /// Epoch (0-based) whose weights these are (`None` when reloaded).
    pub epoch: Option<usize>,
    /// Whether it was loaded from an earlier, finished run instead of trained now.
    pub reused: bool,
}

impl<M> TrainedModel<M> {
    /// The training curve and the epoch whose weights were kept.
    pub fn report(self) -> (Vec<EpochStats>, Option<usize>) {
        (self.history, self.epoch)
    }

    /// The same training record around `f(model)`.
    pub fn map<N>(self, f: impl FnOnce(M) -> N) -> TrainedModel<N> {
        TrainedModel {
            model: f(self.model),
            history: self.history,
            epoch: self.epoch,
            reused: self.reused,
        }
    }
}

/// What shapes a run besides the model and training configurations: the protocol and
/// view, the batch size, both sets' specs and a checksum of their pilots (which differ
/// with the channel source, base station and scene). Stored in the checkpoint, so a
/// resumed run must match it.
fn run_context(
    train: &Dataset,
    val: &Dataset,
    view: PilotView,
    aligner: &AlignerConfig,
    batch_size: usize,
) -> serde_json::Value {
    let mut crc = crc32fast::Hasher::new();
    for s in train.samples.iter().chain(&val.samples) {
        for v in s.pilots_re.iter().chain(&s.pilots_im) {
            crc.update(&v.to_le_bytes());
        }
    }
    serde_json::json!({
        "view": view,
        "aligner": aligner,
        "batch_size": batch_size,
        "train_set": train.spec,
        "val_set": val.spec,
        "channel_data_crc32": format!("{:08x}", crc.finalize()),
    })
}

/// What a model is trained on and where: the training and validation sets, the
/// trainer's settings, the batch size, the model folder and the device.
#[derive(Clone, Debug)]
pub struct TrainJob<'a> {
    /// The training set.
    pub train: &'a Dataset,
    /// The validation set.
    pub val: &'a Dataset,
    /// The trainer's settings (epochs, learning rate, seed, engine, ...).
    pub config: TrainConfig,
    /// Samples per batch.
    pub batch_size: usize,
    /// The model folder (created if needed; its checkpoint is resumed).
    pub dir: &'a Path,
    /// The training device.
    pub device: Device,
}

/// Train `config` on `job`'s sets as the protocol under `aligner` feeds it
/// through `view`, saving the model in `job.dir`. A checkpoint there is resumed
/// (a finished one trains no further, so the model is reused with its
/// history); a model without a checkpoint is reused if its configuration is
/// the same.
/// Progress (every batch and epoch) goes to `observer`.
pub fn train_on_sets<C: Trainable>(
    config: &C,
    view: PilotView,
    aligner: &AlignerConfig,
    job: &TrainJob<'_>,
    observer: &mut dyn TrainObserver,
) -> Result<TrainedModel<Network<C>>, TrainModelError> {
    let TrainJob {
        train,
        val,
        batch_size,
        dir,
        device,
        ..
    } = *job;
    let train_config = job.config.clone();
    let ckpt = dir.join(CHECKPOINT_FILE);
    if !ckpt.exists() && dir.join(WEIGHTS_FILE).exists() {
        if let Ok(model) = load_network(dir, config) {
            return Ok(TrainedModel {
                model,
                history: Vec::new(),
                epoch: None,
                reused: true,
            });
        }
    }
    std::fs::create_dir_all(dir).map_err(|cause| TrainModelError::CreateDir {
        path: dir.to_path_buf(),
        cause,
    })?;
    let seed = train_config.seed;
    let context = run_context(train, val, view, aligner, batch_size);
    let mut trainer =
        Trainer::resume_or_new_in(config, train_config, context, &ckpt)?.on_device(device);
    let reused = trainer.finished();
    if !reused {
        let mut tr = protocol_samples(train, view, aligner, batch_size, seed)?;
        let mut va =
            protocol_samples(val, view, aligner, batch_size, seed + 1)?.with_shuffle(false);
        trainer.fit(&mut tr, Some(&mut va), observer)?;
    }
    let history = trainer.history().to_vec();
    let epoch = trainer.returned_epoch();
    let model = trainer.into_network();
    save_network(&model, dir)?;
    Ok(TrainedModel {
        model,
        history,
        epoch,
        reused,
    })
}
