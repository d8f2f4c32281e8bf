//! `aoba predict`: run a trained model through the alignment protocol on
//! trajectories of a data set and write, per period and query instant, the
//! predicted beam, its probability, the true best beam and the normalised
//! gain (CSV), plus a summary.

use crate::common::write_atomic;
use anyhow::{bail, Context, Result};
use aoba_dataset::npz::read_npz;
use aoba_predict::bridge::{PilotView, ProtocolPredictor};
use aoba_predict::files::read_model_kind;
use aoba_predict::{
    load_model_any, BeamPredictor as _, LstmBaseline, OdeLstm, SingleUserPredictor, UserPredictor,
};
use aoba_protocol::{
    AlignerConfig, BeamAligner, Metrics, SampleEnvironment, SampleGenie, SwitchingRule,
};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

/// Arguments of `aoba predict`.
#[derive(Args)]
pub struct PredictArgs {
    /// Model directory written by `aoba train`.
    #[arg(long)]
    model: PathBuf,
    /// Data set (.npz from `aoba dataset`).
    #[arg(long)]
    dataset: PathBuf,
    /// Only this trajectory (default: all).
    #[arg(long)]
    trajectory: Option<usize>,
    /// Write the per-instant predictions here (CSV).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Inference engine: the native frozen copy (fast, CPU) or burn.
    #[arg(long, value_enum, default_value = "native")]
    engine: EngineArg,
}

/// Inference engine of `aoba predict`.
#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum EngineArg {
    /// The model frozen into plain arrays (same function, faster on one user).
    Native,
    /// The burn model on the CPU device.
    Burn,
}

fn protocol_of(dir: &Path, beams: usize, q: usize) -> Result<(PilotView, AlignerConfig)> {
    let p = dir.join("protocol.json");
    if let Ok(text) = std::fs::read_to_string(&p) {
        let v: serde_json::Value =
            serde_json::from_str(&text).with_context(|| format!("{}", p.display()))?;
        let view = serde_json::from_value(v["view"].clone())
            .with_context(|| format!("{}: view", p.display()))?;
        let aligner = serde_json::from_value(v["aligner"].clone())
            .with_context(|| format!("{}: aligner", p.display()))?;
        return Ok((view, aligner));
    }
    Ok(if beams == q {
        (
            PilotView::Scanning { beams },
            AlignerConfig {
                switching: SwitchingRule::AlwaysScan,
                ..AlignerConfig::default()
            },
        )
    } else {
        (
            PilotView::Tracking {
                beams,
                strategy: AlignerConfig::default().strategy,
            },
            AlignerConfig {
                tracking_beams: beams,
                ..AlignerConfig::default()
            },
        )
    })
}

/// Run `aoba predict`.
pub fn run(a: PredictArgs) -> Result<()> {
    let set = read_npz(&a.dataset)?;
    let device = aoba_predict::cpu_device();
    let kind =
        read_model_kind(&a.model).map_err(|e| anyhow::anyhow!("{}: {e}", a.model.display()))?;
    let q = set.spec.beams;
    let indices: Vec<usize> = match a.trajectory {
        Some(i) if i >= set.samples.len() => bail!(
            "--trajectory {i}: the data set has {} trajectories",
            set.samples.len()
        ),
        Some(i) => vec![i],
        None => (0..set.samples.len()).collect(),
    };
    macro_rules! run_with {
        ($model:expr) => {{
            let model = $model.map_err(|e| anyhow::anyhow!("{}: {e}", a.model.display()))?;
            let beams = model.num_beams();
            let (view, aligner) = protocol_of(&a.model, beams, q)?;
            if view.beams() != beams || (matches!(view, PilotView::Scanning { .. }) && beams != q) {
                bail!(
                    "{}: the model takes {beams} beams per pilot but the data set {} has a codebook of Q = {q} beams",
                    a.model.display(),
                    a.dataset.display()
                );
            }
            let engine: Box<dyn UserPredictor> = match a.engine {
                EngineArg::Native => Box::new(model.native().map_err(anyhow::Error::msg)?),
                EngineArg::Burn => Box::new(SingleUserPredictor::new(model, &device)),
            };
            let mut pred = ProtocolPredictor::new(engine, view, 10, kind.clone());
            let mut metrics = Metrics::default();
            let mut rows = String::from("trajectory,period,mode,tau,predicted_beam,probability,best_beam,normalized_gain\n");
            for &i in &indices {
                let s = &set.samples[i];
                let mut env = SampleEnvironment::new(s, 0);
                let genie = SampleGenie(s);
                let run = BeamAligner::new(aligner.clone(), &mut pred).run(&mut env, None)?;
                metrics.add(&run, &genie);
                let probs = pred.chosen_probabilities();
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
            (metrics, rows)
        }};
    }
    let (metrics, rows) = match kind.as_str() {
        "ode_lstm" => run_with!(load_model_any::<OdeLstm>(&a.model, &device)),
        "lstm_baseline" => run_with!(load_model_any::<LstmBaseline>(&a.model, &device)),
        other => bail!("{}: unknown model kind `{other}`", a.model.display()),
    };
    if let Some(out) = &a.out {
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
