//! Training the learned predictors that `reproduce` compares (ODE-LSTM on
//! tracking beams per candidate strategy, ODE-LSTM on all beams, the
//! one-step LSTM), or reusing them from an earlier run, and handing them to
//! the experiments as predictor factories.

use crate::methods::Factory;
use crate::reproduce::{LearnedModels, Setting};
use anyhow::{anyhow, Result};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_predict::bridge::{train_on_sets, PilotView, ProtocolPredictor};
use aoba_predict::{
    EpochStats, LstmBaselineConfig, OdeLstmConfig, SingleUserPredictor, TrainConfig,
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

/// Train (or reuse from `dir`) every model of `plan`.
pub fn train_models(
    setting: &Setting,
    plan: &TrainPlan,
    dir: &Path,
    log: &(dyn Fn(&str) + Sync),
) -> Result<TrainedModels> {
    let device = aoba_predict::cpu_device();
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
    let epoch_log = |name: String| {
        move |e: &EpochStats| {
            log(&format!(
                "  {name} epoch {}: train loss {:.3}, val accuracy {:.3}, {:.1} s",
                e.epoch + 1,
                e.train.loss,
                e.valid.map(|v| v.accuracy).unwrap_or(f64::NAN),
                e.seconds
            ))
        }
    };
    for &st in &plan.strategies {
        let name = format!("ODE-LSTM tracking ({st})");
        log(&format!("training {name}"));
        let t0 = std::time::Instant::now();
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
        let cfg = OdeLstmConfig::tracking();
        let sub = dir.join(format!(
            "ode_lstm_track_{}",
            st.to_string().replace(['(', ')', '='], "_")
        ));
        let m = train_on_sets(
            &cfg,
            &train,
            &val,
            view,
            &aligner,
            tc.clone(),
            plan.batch_size,
            &sub,
            &device,
            &mut epoch_log(name.clone()),
        )
        .map_err(|e| anyhow!("{name}: {e}"))?;
        out.notes.push(note(
            &name,
            &m.history,
            m.reused,
            t0.elapsed().as_secs_f64(),
        ));
        let model = m.model;
        let dev = device.clone();
        out.tracking.insert(
            st.to_string(),
            Arc::new(move || {
                Box::new(ProtocolPredictor::new(
                    SingleUserPredictor::new(model.clone(), &dev),
                    view,
                    10,
                    "ODE-LSTM",
                ))
            }),
        );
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
    if plan.scanning {
        let name = "ODE-LSTM scanning (all beams)".to_string();
        log(&format!("training {name}"));
        let t0 = std::time::Instant::now();
        let m = train_on_sets(
            &OdeLstmConfig::scanning(),
            &train,
            &val,
            scan_view,
            &scan_aligner,
            tc.clone(),
            plan.batch_size,
            &dir.join("ode_lstm_scan"),
            &device,
            &mut epoch_log(name.clone()),
        )
        .map_err(|e| anyhow!("{name}: {e}"))?;
        out.notes.push(note(
            &name,
            &m.history,
            m.reused,
            t0.elapsed().as_secs_f64(),
        ));
        let model = m.model;
        let dev = device.clone();
        out.scanning = Some(Arc::new(move || {
            Box::new(ProtocolPredictor::new(
                SingleUserPredictor::new(model.clone(), &dev),
                scan_view,
                10,
                "ODE-LSTM",
            ))
        }));
    }
    if plan.lstm {
        let name = "one-step LSTM (all beams)".to_string();
        log(&format!("training {name}"));
        let t0 = std::time::Instant::now();
        let m = train_on_sets(
            &LstmBaselineConfig::scanning(),
            &train,
            &val,
            scan_view,
            &scan_aligner,
            tc,
            plan.batch_size,
            &dir.join("lstm_scan"),
            &device,
            &mut epoch_log(name.clone()),
        )
        .map_err(|e| anyhow!("{name}: {e}"))?;
        out.notes.push(note(
            &name,
            &m.history,
            m.reused,
            t0.elapsed().as_secs_f64(),
        ));
        let model = m.model;
        let dev = device.clone();
        out.lstm = Some(Arc::new(move || {
            Box::new(ProtocolPredictor::new(
                SingleUserPredictor::new(model.clone(), &dev),
                scan_view,
                10,
                "LSTM",
            ))
        }));
    }
    Ok(out)
}
