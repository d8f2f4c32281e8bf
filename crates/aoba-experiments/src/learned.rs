//! Training the learned predictors that `reproduce` compares (ODE-LSTM on
//! tracking beams per candidate strategy, ODE-LSTM on all beams, the
//! one-step LSTM), or reusing them from an earlier run, and handing them to
//! the experiments as predictor factories.

use crate::methods::Factory;
use crate::reproduce::{LearnedModels, Setting};
use anyhow::{anyhow, Result};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_predict::bridge::{train_on_sets, PilotView, ProtocolPredictor};
use aoba_predict::burn::tensor::Device;
use aoba_predict::PredictorConfig;
use aoba_predict::{
    BeamPredictor as _, EpochStats, LstmBaselineConfig, OdeLstmConfig, OnEpoch, TrainConfig,
};
use aoba_protocol::{AlignerConfig, CandidateStrategy, SwitchingRule};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// What to train and on how much data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainPlan {
    /// Training trajectories (1 s), speeds mixed: one model over all speeds.
    pub train_trajectories: usize,
    /// Validation trajectories.
    pub val_trajectories: usize,
    /// Speeds mixed into the training set (m/s).
    pub speeds_mps: Vec<f64>,
    /// Epochs of the tracking models.
    pub epochs: usize,
    /// Epochs of the all-beam models (about 10x costlier per epoch).
    pub scan_epochs: usize,
    /// Initial learning rate.
    pub lr: f64,
    /// Batch size.
    pub batch_size: usize,
    /// Candidate strategies to train tracking models for.
    pub strategies: Vec<CandidateStrategy>,
    /// Train the all-beam ODE-LSTM.
    pub scanning: bool,
    /// Train the one-step LSTM baseline.
    pub lstm: bool,
    /// Tracking beams S.
    pub tracking_beams: usize,
    /// Seed.
    pub seed: u64,
}

impl TrainPlan {
    /// Small sets and few epochs (minutes on 2 cores).
    pub fn quick(seed: u64) -> Self {
        Self {
            train_trajectories: 1536,
            val_trajectories: 192,
            speeds_mps: vec![5.0, 10.0, 15.0, 20.0, 25.0, 30.0],
            epochs: 14,
            scan_epochs: 5,
            lr: 2e-3,
            batch_size: 32,
            strategies: vec![
                CandidateStrategy::Even,
                CandidateStrategy::Uneven { j0: 2 },
                CandidateStrategy::Interleaved,
            ],
            scanning: true,
            lstm: true,
            tracking_beams: 11,
            seed,
        }
    }
    /// The paper's protocol (10,240 trajectories per speed, 60 epochs, lr 3e-5), here with
    /// one model over all speeds.
    pub fn full(seed: u64) -> Self {
        Self {
            train_trajectories: 10_240 * 6,
            val_trajectories: 2_560,
            epochs: 60,
            scan_epochs: 60,
            lr: 3e-5,
            ..Self::quick(seed)
        }
    }
}

/// The trained models.
pub struct TrainedModels {
    tracking: BTreeMap<String, Factory>,
    scanning: Option<Factory>,
    lstm: Option<Factory>,
    notes: Vec<String>,
}

impl LearnedModels for TrainedModels {
    fn tracking(&self, strategy: CandidateStrategy) -> Option<Factory> {
        self.tracking.get(&strategy.to_string()).cloned()
    }
    fn scanning(&self) -> Option<Factory> {
        self.scanning.clone()
    }
    fn lstm(&self) -> Option<Factory> {
        self.lstm.clone()
    }
    fn describe(&self) -> Vec<String> {
        self.notes.clone()
    }
}

fn set(
    setting: &Setting,
    kind: DatasetKind,
    n: usize,
    plan: &TrainPlan,
    salt: u64,
) -> Result<Dataset> {
    let mut spec = DatasetSpec::new(kind, plan.speeds_mps[0], plan.seed * 7919 + salt);
    spec.trajectories = n;
    spec.speeds_mps = plan.speeds_mps.clone();
    Ok(
        DatasetGenerator::new(spec, setting.source.clone(), setting.grid.clone())?
            .generate(&|_| {})?,
    )
}

fn note(name: &str, history: &[EpochStats], reused: bool, seconds: f64) -> String {
    match (reused, history.last()) {
        (true, _) => format!("{name}: reused from an earlier run"),
        (false, Some(h)) => format!(
            "{name}: {} epochs in {seconds:.0} s, final train loss {:.3}, validation accuracy {:.3}",
            history.len(),
            h.train.loss,
            h.valid.map(|v| v.accuracy).unwrap_or(f64::NAN)
        ),
        (false, None) => format!("{name}: no epochs"),
    }
}

/// Train (or reuse from `dir`) every model of `plan` on `device` (evaluation then runs
/// on the native CPU engine).
pub fn train_models(
    setting: &Setting,
    plan: &TrainPlan,
    dir: &Path,
    device: &Device,
    log: &(dyn Fn(&str) + Sync),
) -> Result<TrainedModels> {
    log(&format!(
        "training sets: {} + {} validation trajectories of 1 s, speeds {:?} mixed",
        plan.train_trajectories, plan.val_trajectories, plan.speeds_mps
    ));
    let train = set(
        setting,
        DatasetKind::Train,
        plan.train_trajectories,
        plan,
        1,
    )?;
    let val = set(setting, DatasetKind::Val, plan.val_trajectories, plan, 2)?;
    let tc = TrainConfig {
        epochs: plan.epochs,
        lr: plan.lr,
        seed: plan.seed,
        ..TrainConfig::default()
    };
    let s = plan.tracking_beams;
    let mut out = TrainedModels {
        tracking: BTreeMap::new(),
        scanning: None,
        lstm: None,
        notes: vec![format!(
            "trained on {} trajectories (speeds {:?} mixed, one model for all speeds), {} epochs (all-beam models {}), lr {}, batch {}",
            plan.train_trajectories, plan.speeds_mps, plan.epochs, plan.scan_epochs, plan.lr, plan.batch_size
        )],
    };
    let sets = (&train, &val);
    for &st in &plan.strategies {
        let aligner = AlignerConfig {
            strategy: st,
            tracking_beams: s,
            switching: SwitchingRule::Periodic { every: 4 },
            ..AlignerConfig::default()
        };
        let view = PilotView::Tracking {
            beams: s,
            strategy: st,
        };
        let sub = format!(
            "ode_lstm_track_{}",
            st.to_string().replace(['(', ')', '='], "_")
        );
        let job = Job {
            name: format!("ODE-LSTM tracking ({st})"),
            label: "ODE-LSTM",
            view,
            aligner: &aligner,
            train_config: tc.clone(),
            dir: dir.join(sub),
        };
        let f = train_one(
            &OdeLstmConfig::tracking(),
            job,
            sets,
            plan,
            device,
            log,
            &mut out.notes,
        )?;
        out.tracking.insert(st.to_string(), f);
    }
    let tc = TrainConfig {
        epochs: plan.scan_epochs,
        ..tc
    };
    let scan_view = PilotView::Scanning {
        beams: train.spec.beams,
    };
    let scan_aligner = AlignerConfig {
        switching: SwitchingRule::AlwaysScan,
        ..AlignerConfig::default()
    };
    let scan_job = |name: &str, label: &'static str, sub: &str| Job {
        name: name.to_string(),
        label,
        view: scan_view,
        aligner: &scan_aligner,
        train_config: tc.clone(),
        dir: dir.join(sub),
    };
    if plan.scanning {
        let job = scan_job("ODE-LSTM scanning (all beams)", "ODE-LSTM", "ode_lstm_scan");
        out.scanning = Some(train_one(
            &OdeLstmConfig::scanning(),
            job,
            sets,
            plan,
            device,
            log,
            &mut out.notes,
        )?);
    }
    if plan.lstm {
        let job = scan_job("one-step LSTM (all beams)", "LSTM", "lstm_scan");
        out.lstm = Some(train_one(
            &LstmBaselineConfig::scanning(),
            job,
            sets,
            plan,
            device,
            log,
            &mut out.notes,
        )?);
    }
    Ok(out)
}

/// One model to train: what it is called, what it sees, where it lives.
struct Job<'a> {
    name: String,
    label: &'static str,
    view: PilotView,
    aligner: &'a AlignerConfig,
    train_config: TrainConfig,
    dir: std::path::PathBuf,
}

/// Train (or reuse) one model, note how it went, and return its factory.
fn train_one<C: PredictorConfig>(
    config: &C,
    job: Job,
    (train, val): (&Dataset, &Dataset),
    plan: &TrainPlan,
    device: &Device,
    log: &(dyn Fn(&str) + Sync),
    notes: &mut Vec<String>,
) -> Result<Factory>
where
    C::Model: Sync,
{
    let name = job.name;
    log(&format!("training {name}"));
    let t0 = std::time::Instant::now();
    let mut on_epoch = OnEpoch(|e: &EpochStats| {
        log(&format!(
            "  {name} epoch {}: train loss {:.3}, val accuracy {:.3}, {:.1} s",
            e.epoch + 1,
            e.train.loss,
            e.valid.map(|v| v.accuracy).unwrap_or(f64::NAN),
            e.seconds
        ))
    });
    let m = train_on_sets(
        config,
        train,
        val,
        job.view,
        job.aligner,
        job.train_config,
        plan.batch_size,
        &job.dir,
        device,
        &mut on_epoch,
    )
    .map_err(|e| anyhow!("{name}: {e}"))?;
    notes.push(note(
        &name,
        &m.history,
        m.reused,
        t0.elapsed().as_secs_f64(),
    ));
    // Evaluation runs one user at a time: the native engine computes the same
    // function as the burn model, several times faster (aoba-predict tests/native.rs).
    let native = m.model.native().map_err(|e| anyhow!("{name}: {e}"))?;
    let (view, label) = (job.view, job.label);
    Ok(Arc::new(move || {
        Box::new(ProtocolPredictor::new(native.clone(), view, 10, label))
    }))
}
