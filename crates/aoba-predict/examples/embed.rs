//! Embedding aoba in an online system: load a model folder written by
//! `aoba train`, put the model inside a `BeamAligner` and let it run a user
//! stage by stage. At each alignment stage the aligner asks the radio for
//! pilots on the beams it chose (all of them when scanning, the candidate set
//! when tracking), and answers with the beam to use at every query instant
//! of the period.
//!
//! ```text
//! cargo run -p aoba-predict --example embed -- MODEL_DIR
//! ```
//!
//! Without `MODEL_DIR` it first trains a tiny tracking model (one epoch on a
//! few trajectories, seconds) in a temporary folder. The radio here is a
//! simulated user on the O1 street; in a real system it is the base station
//! sending pilots on the beams it is asked for.

use aoba_channel::{Scene, TraceConfig, Tracer};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec, TrajectorySample};
use aoba_predict::bridge::{
    protocol_predictor, train_recipe, ModelDir, ModelKind, ModelRecipe, Preset, TrainJob,
};
use aoba_predict::{Device, EpochStats, OnEpoch, TrainConfig};
use aoba_protocol::{BeamAligner, Environment, RunRecord, SampleEnvironment};
use num_complex::Complex32;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::Arc;

type Result<T> = std::result::Result<T, Box<dyn Error>>;

fn main() -> Result<()> {
    let (dir, trained) = match std::env::args_os().nth(1) {
        Some(dir) => (PathBuf::from(dir), false),
        None => {
            let dir = std::env::temp_dir().join(format!("aoba-embed-{}", std::process::id()));
            println!(
                "no model folder given: training a tiny one in {}",
                dir.display()
            );
            train_tiny_model(&dir)?;
            (dir, true)
        }
    };
    let user = simulated_user(7)?;
    let run = align(&dir, &user, true)?;
    for (n, period) in run.periods.iter().enumerate() {
        let shown: Vec<usize> = period.beams.iter().step_by(10).copied().collect();
        println!(
            "period {n} ({:?}): beams at every 10th of {} instants {shown:?}",
            period.mode,
            period.beams.len()
        );
    }
    println!("training overhead {:.3}", run.overhead());
    if trained {
        std::fs::remove_dir_all(&dir)?;
    }
    Ok(())
}

/// Runs `user` through the protocol with the model in `dir`, under the
/// protocol the model was trained for; `verbose` prints each stage's request.
pub fn align(dir: &Path, user: &TrajectorySample, verbose: bool) -> Result<RunRecord> {
    let loaded = ModelDir::load(dir)?;
    let kind = loaded.model.kind();
    // The native engine: the network frozen for fast single-user inference.
    let engine = loaded.model.native()?;
    let mut model = protocol_predictor(engine, loaded.protocol.view, kind).from_folder(dir);
    let mut aligner = BeamAligner::new(loaded.protocol.aligner, &mut model);
    let mut radio = Radio {
        user: SampleEnvironment::new(user, 0),
        verbose,
    };
    // No genie: a realisable protocol reads only what the radio measures.
    Ok(aligner.run(&mut radio, None)?)
}

/// What the aligner sees of the world: pilots on the beams it asks for, and
/// the power received on the data beam.
struct Radio<'a> {
    /// The simulated user behind this radio.
    user: SampleEnvironment<'a>,
    verbose: bool,
}

impl Environment for Radio<'_> {
    fn periods(&self) -> usize {
        self.user.periods()
    }
    fn beams(&self) -> usize {
        self.user.beams()
    }
    fn query_taus(&self, n: usize) -> Vec<f64> {
        self.user.query_taus(n)
    }
    /// Stage `n`: send pilots on `probed` (the candidate beams the aligner
    /// chose) and return what the user received on each.
    fn pilots(&mut self, n: usize, probed: &[usize]) -> Vec<Complex32> {
        if self.verbose {
            println!("stage {n}: pilots on {}", show_beams(probed));
        }
        self.user.pilots(n, probed)
    }
    fn noise_variance(&self, n: usize) -> f64 {
        self.user.noise_variance(n)
    }
    fn data_power(&mut self, n: usize, k: usize, beam: usize) -> f64 {
        self.user.data_power(n, k, beam)
    }
}

/// `probed` for a person: `11 beams 53..=63`, or the list where it has gaps.
fn show_beams(probed: &[usize]) -> String {
    match (probed.first(), probed.last()) {
        (Some(a), Some(b)) if b - a + 1 == probed.len() => {
            format!("{} beams {a}..={b}", probed.len())
        }
        _ => format!("{} beams {probed:?}", probed.len()),
    }
}

/// Trains a tiny tracking ODE-LSTM into `dir` (the whole model folder).
pub fn train_tiny_model(dir: &Path) -> Result<()> {
    let train = o1_set(DatasetKind::Train, 16, 1)?;
    let val = o1_set(DatasetKind::Val, 4, 2)?;
    let recipe = ModelRecipe::new(ModelKind::Track, Preset::Paper);
    let config = TrainConfig {
        epochs: 1,
        lr: 1e-3,
        ..TrainConfig::default()
    };
    let mut quiet = OnEpoch(|_: &EpochStats| {});
    let job = TrainJob {
        train: &train,
        val: &val,
        config,
        batch_size: 32,
        dir,
        device: Device::Cpu,
    };
    train_recipe(&recipe, &job, &mut quiet)?;
    Ok(())
}

/// One user of a test set on the O1 street, at 20 m/s.
pub fn simulated_user(seed: u64) -> Result<TrajectorySample> {
    let mut set = o1_set(DatasetKind::Test, 1, seed)?;
    Ok(set.samples.remove(0))
}

/// `n` trajectories of a data set of `kind` on the O1 street at 20 m/s.
fn o1_set(kind: DatasetKind, n: usize, seed: u64) -> Result<Dataset> {
    let scene = Arc::new(Scene::preset("o1")?);
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default())?);
    let grid = scene
        .user_grid
        .clone()
        .ok_or("the O1 scene has a user grid")?;
    let mut spec = DatasetSpec::new(kind, 20.0, seed);
    spec.trajectories = n;
    Ok(DatasetGenerator::new(spec, tracer, grid)?.generate(&|_| {})?)
}
