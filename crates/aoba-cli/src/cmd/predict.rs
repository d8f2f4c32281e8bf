//! `aoba predict`: run a trained model through the alignment protocol on
//! trajectories of a data set and write, per period and query instant, the
//! predicted beam, its probability, the true best beam and the normalised
//! gain (CSV), plus a summary.

use crate::common::{remove_stale_beside, write_atomic};
use anyhow::{bail, Context, Result};
use aoba_channel::{Codebook, Ula};
use aoba_dataset::npz::read_npz;
use aoba_predict::bridge::{protocol_predictor, ModelDir, PilotView, ProtocolPredictor};
use aoba_predict::UserPredictor;
use aoba_protocol::baselines::ekf::{EkfConfig, EkfPredictor};
use aoba_protocol::baselines::{ArimaPredictor, DriftTracker, HoldLastBeam, WindowOracle};
use aoba_protocol::{
    AlignerConfig, BeamAligner, BeamPredictor, Metrics, SampleEnvironment, SampleGenie,
    SwitchingRule,
};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// What runs through the protocol, and on which data set: the options that
/// `aoba predict` and `aoba evaluate` share.
#[derive(Args)]
pub struct MethodArgs {
    /// Model directory written by `aoba train` (its protocol is the default).
    #[arg(
        long,
        required_unless_present = "baseline",
        conflicts_with = "baseline"
    )]
    pub model: Option<PathBuf>,
    /// Run a classical baseline instead of a model, under the default protocol
    /// (uneven candidates, a scan every 4 periods).
    #[arg(long, value_enum)]
    pub baseline: Option<BaselineArg>,
    /// Data set (.npz from `aoba dataset`).
    #[arg(long)]
    pub dataset: PathBuf,
}

/// Arguments of `aoba predict`.
#[derive(Args)]
pub struct PredictArgs {
    #[command(flatten)]
    method: MethodArgs,
    /// Only this trajectory (default: all).
    #[arg(long)]
    trajectory: Option<usize>,
    /// Write the per-instant predictions here (CSV).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override the switching rule of the model's protocol: a full scan every N
    /// periods (1: every period; 0: only the first, then tracking).
    #[arg(long)]
    scan_every: Option<usize>,
    /// Inference engine: the native frozen copy (fast, CPU) or burn.
    #[arg(long, value_enum, default_value = "native")]
    engine: EngineArg,
}

/// A baseline of `aoba predict --baseline`.
#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum BaselineArg {
    /// Hold the strongest probed beam of the last stage.
    Hold,
    /// The EKF angle tracker on the probed beams.
    Ekf,
    /// ARIMA on the series of strongest probed beams.
    Arima,
    /// The fractional power peak carried along at the measured drift.
    Drift,
    /// The truly best probed beam (genie; with genie-centred windows it is the
    /// ceiling of the tracking design).
    WindowOracle,
}

/// What runs through the protocol: a model (with its probabilities) or a baseline.
enum Runner {
    Model(ProtocolPredictor<Box<dyn UserPredictor>>),
    Baseline(Box<dyn BeamPredictor>),
}

impl Runner {
    fn predictor(&mut self) -> &mut dyn BeamPredictor {
        match self {
            Self::Model(p) => p,
            Self::Baseline(b) => b.as_mut(),
        }
    }
    fn probabilities(&self) -> Vec<Vec<f32>> {
        match self {
            Self::Model(p) => p.chosen_probabilities(),
            Self::Baseline(_) => Vec::new(),
        }
    }
}

/// Inference engine of `aoba predict`.
#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum EngineArg {
    /// The model frozen into plain arrays (same function, faster on one user).
    Native,
    /// The burn model on the CPU device.
    Burn,
}

/// Run `aoba predict`.
pub fn run(a: PredictArgs) -> Result<()> {
    let set = read_npz(&a.method.dataset)?;
    let device = aoba_predict::cpu_device();
    let q = set.spec.beams;
    let indices: Vec<usize> = match a.trajectory {
        Some(i) if i >= set.samples.len() => bail!(
            "--trajectory {i}: the data set has {} trajectories",
            set.samples.len()
        ),
        Some(i) => vec![i],
        None => (0..set.samples.len()).collect(),
    };
    let (mut runner, mut aligner) = match (&a.method.model, a.method.baseline) {
        (Some(model), _) => {
            let (runner, aligner) = model_runner(model, &a, q, &device)?;
            (runner, aligner)
        }
        (None, Some(b)) => {
            let spec = &set.spec;
            let cb = Codebook::dft(spec.codebook, spec.beams, spec.elements)?;
            let ula = Ula {
                elements: spec.elements,
                spacing_wavelengths: spec.spacing_wavelengths,
            };
            let mut aligner = AlignerConfig::default();
            let p: Box<dyn BeamPredictor> = match b {
                BaselineArg::Hold => Box::new(HoldLastBeam),
                BaselineArg::Ekf => Box::new(EkfPredictor::new(
                    cb,
                    ula,
                    EkfConfig {
                        period_s: spec.period_s,
                        ..EkfConfig::default()
                    },
                )),
                BaselineArg::Arima => Box::new(ArimaPredictor::default()),
                BaselineArg::Drift => Box::new(DriftTracker),
                BaselineArg::WindowOracle => {
                    aligner.genie_candidates = true;
                    Box::new(WindowOracle)
                }
            };
            (Runner::Baseline(p), aligner)
        }
        (None, None) => bail!("pass --model DIR or --baseline NAME"),
    };
    match a.scan_every {
        None => {}
        Some(0) => aligner.switching = SwitchingRule::None,
        Some(1) => aligner.switching = SwitchingRule::AlwaysScan,
        Some(every) => aligner.switching = SwitchingRule::Periodic { every },
    }
    let mut metrics = Metrics::default();
    let mut rows = String::from(
        "trajectory,period,mode,tau,predicted_beam,probability,best_beam,normalized_gain\n",
    );
    for &i in &indices {
        let s = &set.samples[i];
        let mut env = SampleEnvironment::new(s, 0);
        let genie = SampleGenie(s);
        let needs = aligner.needs_genie() || runner.predictor().needs_genie();
        let g: Option<&dyn aoba_protocol::Genie> = if needs { Some(&genie) } else { None };
        let run = BeamAligner::new(aligner.clone(), runner.predictor())
            .run(&mut env, g)
            .with_context(|| format!("trajectory {i} of {}", a.method.dataset.display()))?;
        metrics.add(&run, &genie);
        let probs = runner.probabilities();
        for (n, p) in run.periods.iter().enumerate() {
            for (k, (&b, tau)) in p.beams.iter().zip(&p.taus).enumerate() {
                use aoba_protocol::Genie;
                rows += &format!(
                    "{i},{n},{:?},{tau:.4},{b},{:.4},{},{:.5}\n",
                    p.mode,
                    probs.get(n).and_then(|r| r.get(k)).copied().unwrap_or(0.0),
                    genie.best_beam(n, Some(k)),
                    genie.normalized_gain(n, k, b)
                );
            }
        }
    }
    if let Some(out) = &a.out {
        remove_stale_beside(out);
        write_atomic(out, rows.as_bytes())?;
    }
    println!(
        "{} trajectories: mean normalised gain {:.3}, top-1 accuracy {:.3}, overhead {:.3}",
        indices.len(),
        metrics.mean_gain(),
        metrics.accuracy(),
        metrics.overhead()
    );
    Ok(())
}

/// Loads the model folder `dir` and checks that its beams fit the codebook of
/// `Q = q` beams of the data set at `dataset` (shared by `predict` and `evaluate`).
pub fn load_fitting_model(
    dir: &std::path::Path,
    dataset: &std::path::Path,
    q: usize,
    device: &aoba_predict::burn::tensor::Device,
) -> Result<ModelDir> {
    let loaded = ModelDir::load(dir, device)
        .with_context(|| format!("loading the model in {}", dir.display()))?;
    let beams = loaded.model.num_beams();
    if matches!(loaded.protocol.view, PilotView::Scanning { .. }) && beams != q {
        bail!(
            "{}: the model takes {beams} beams per pilot but the data set {} has a codebook of Q = {q} beams",
            dir.display(),
            dataset.display()
        );
    }
    if beams > q {
        bail!(
            "{}: the model takes {beams} beams per pilot, more than the codebook of {} (Q = {q})",
            dir.display(),
            dataset.display()
        );
    }
    Ok(loaded)
}

/// The model of `dir` inside the protocol, and the protocol it was trained for.
fn model_runner(
    dir: &std::path::Path,
    a: &PredictArgs,
    q: usize,
    device: &aoba_predict::burn::tensor::Device,
) -> Result<(Runner, AlignerConfig)> {
    let loaded = load_fitting_model(dir, &a.method.dataset, q, device)?;
    let (view, aligner) = (loaded.protocol.view, loaded.protocol.aligner.clone());
    if matches!(view, PilotView::Scanning { .. }) && matches!(a.scan_every, Some(e) if e != 1) {
        eprintln!(
            "note: an all-beam model predicts only after scans; tracking periods hold the strongest probed beam"
        );
    }
    let kind = loaded.model.kind();
    let engine: Box<dyn UserPredictor> = match a.engine {
        EngineArg::Native => Box::new(loaded.model.native()?),
        EngineArg::Burn => loaded.model.burn_predictor(device),
    };
    Ok((
        Runner::Model(protocol_predictor(engine, view, kind).from_folder(dir)),
        aligner,
    ))
}
