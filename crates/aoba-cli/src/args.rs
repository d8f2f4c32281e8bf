//! The argument groups that several commands share, each turned into what
//! the library takes: the scenario (`--scenario`, `--bs`, ...), the data
//! source (the scenario plus `--deepmimo`, `--max-paths`, `--max-order`), the
//! motion (`--mobility`, `--blockers`, ...), the ODE-LSTM design (`--preset`
//! and its ablation overrides), the method (`--model DIR` or `--baseline`)
//! and the training engine on a device. The commands under `cmd/` take them
//! from here, never from one another.

use anyhow::{Context, Result};
use aoba_channel::parse_position;
use aoba_experiments::SourceChoice;
use aoba_experiments::{describe_users, moved, Baseline, Motion, ScenarioOptions, Setting, Site};
use aoba_predict::bench::BenchModel;
use aoba_predict::bridge::{ModelKind, PilotEncoding, Preset, Refinements};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// The scenario flags.
#[derive(Args, Clone, Debug)]
pub struct ScenarioArgs {
    /// Scenario: `o1` (built-in), FILE.toml (a box scene; its user grid is
    /// where users move), FILE.xml (a Mitsuba / Sionna RT scene) or
    /// sionna:NAME (a scene of the installed sionna-rt, e.g. sionna:munich).
    #[arg(long, default_value = "o1")]
    pub scenario: String,
    /// Base station id.
    #[arg(long, default_value_t = 1)]
    pub bs: u32,
    /// A base station of a mesh scene at `x,y,z` (repeatable: ids 1, 2, ...),
    /// instead of those of its setup.
    #[arg(long = "bs-position", value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub bs_position: Vec<String>,
    /// Azimuth of the base station array's broadside, in degrees from +x
    /// counter-clockwise (the ULA lies across it) [default: the setup's, or 0].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub bs_azimuth_deg: Option<f64>,
    /// Setup of a mesh scene (TOML: base stations, users, ground objects)
    /// [default: NAME.aoba.toml beside NAME.xml, or aoba's own for a
    /// sionna-rt scene].
    #[arg(long, value_name = "FILE")]
    pub setup: Option<PathBuf>,
}

impl ScenarioArgs {
    /// The options, with every `--bs-position` parsed (an error names the value).
    pub fn options(&self) -> Result<ScenarioOptions> {
        let bs_positions = self
            .bs_position
            .iter()
            .map(|s| Ok(parse_position(s, "--bs-position")?.to_array()))
            .collect::<Result<_>>()?;
        Ok(ScenarioOptions {
            scenario: self.scenario.clone(),
            bs: self.bs,
            bs_positions,
            bs_azimuth_deg: self.bs_azimuth_deg,
            setup: self.setup.clone(),
        })
    }

    /// The resolved scenario.
    pub fn site(&self) -> Result<Site> {
        Site::load(&self.options()?)
    }
}

/// Arguments shared by every command that builds a data-set generator.
#[derive(Args, Clone)]
pub struct SourceArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Take channels from a DeepMIMO v4 scenario folder (nearest grid user) instead of the ray tracer.
    #[arg(long)]
    pub deepmimo: Option<PathBuf>,
    /// Paths kept per position.
    #[arg(long, default_value_t = 5)]
    pub max_paths: usize,
    /// Highest reflection order of the ray tracer.
    #[arg(long, default_value_t = 3)]
    pub max_order: usize,
}

/// The one path from the source flags to what a command needs: [`SourceArgs::choice`]
/// (the flags, not yet built: `aoba benchmark` builds it once per suite), and
/// [`SourceArgs::setting`] (the choice built, with its users moving as asked).
impl SourceArgs {
    /// What these flags choose, not yet built.
    pub fn choice(&self) -> Result<SourceChoice> {
        Ok(SourceChoice {
            scenario: self.scenario.options()?,
            deepmimo: self.deepmimo.clone(),
            max_paths: self.max_paths,
            max_order: self.max_order,
        })
    }

    /// The path source and where its users are, moving as `motion` says (routes
    /// on a box scene run on its streets; `Motion::paper()`: the paper's lines),
    /// saying on stderr how large a user area is.
    pub fn setting(&self, motion: Motion) -> Result<Setting> {
        let (site, setting) = self.choice()?.build_site()?;
        let setting = moved(&site, setting, motion)?;
        if setting.users.area().is_some() {
            eprintln!("{}", describe_users(&setting.users));
        }
        Ok(setting)
    }
}

/// The motion flags.
#[derive(Args, Clone, Debug)]
pub struct MotionArgs {
    /// How users move: `straight` (the paper's lines) or `routes` (straight
    /// segments and turns through the streets, braking, stopping, cruising
    /// at the set's speed; pedestrians when every speed is at most 3 m/s).
    #[arg(long, default_value = "straight")]
    pub mobility: String,
    /// Moving blockers (cars and a fifth buses) per trajectory, attenuating
    /// the paths they cross by TR 38.901 blockage model B (0: none).
    #[arg(long, default_value_t = 0)]
    pub blockers: usize,
    /// Blockers start within this distance of the user (m).
    #[arg(long, default_value_t = 60.0)]
    pub blocker_radius: f64,
}

impl MotionArgs {
    /// The motion these flags ask for.
    pub fn motion(&self) -> Result<Motion> {
        Motion::named(&self.mobility, self.blockers, self.blocker_radius)
            .context("--mobility / --blockers / --blocker-radius")
    }
}

/// A learned model by name: one set of names for `aoba train --model` and
/// `aoba bench train|infer --model`.
#[derive(Clone, Copy, ValueEnum, PartialEq, Debug)]
pub enum ModelArg {
    /// ODE-LSTM on the S tracking beams.
    Track,
    /// ODE-LSTM on all Q beams.
    Scan,
    /// One-step LSTM on all Q beams (alias: `lstm-scan`, its former name in
    /// `aoba bench`).
    #[value(alias = "lstm-scan")]
    Lstm,
    /// One-step LSTM on the S tracking beams (the same-overhead baseline).
    LstmTrack,
}

impl ModelArg {
    /// The kind `aoba train` builds.
    pub fn kind(self) -> ModelKind {
        match self {
            Self::Track => ModelKind::Track,
            Self::Scan => ModelKind::Scan,
            Self::Lstm => ModelKind::Lstm,
            Self::LstmTrack => ModelKind::LstmTrack,
        }
    }

    /// The benchmark presets of `aoba bench train|infer --model`: this one, or all.
    pub fn bench_models(m: Option<Self>) -> Vec<BenchModel> {
        match m {
            None => BenchModel::ALL.to_vec(),
            Some(Self::Track) => vec![BenchModel::OdeTrack],
            Some(Self::Scan) => vec![BenchModel::OdeScan],
            Some(Self::Lstm) => vec![BenchModel::LstmScan],
            Some(Self::LstmTrack) => vec![BenchModel::LstmTrack],
        }
    }
}

/// The ODE-LSTM design options shared by `aoba train` and `aoba reproduce`.
#[derive(Args, Clone)]
pub struct DesignArgs {
    /// ODE-LSTM design: `refined` (default; physics input, position-keeping CNN,
    /// pilot skip, bump head) or the authors' `paper` model (FACTS §4).
    #[arg(long, default_value = "refined")]
    pub preset: Preset,
    /// Override the preset's input encoding (ablation): `re-im` (real and imaginary
    /// parts, the authors'), `power` (phase-free: magnitude, dB below the strongest
    /// pilot, beam position) or `physics` (phase-free plus the fractional power peak
    /// and its drift per stage).
    #[arg(long)]
    pub encoding: Option<PilotEncoding>,
    /// Override whether the extractor keeps the beam position (ablation).
    #[arg(long)]
    pub keep_position: Option<bool>,
    /// Override whether the last pilot's input skips to the logits (ablation).
    #[arg(long)]
    pub pilot_skip: Option<bool>,
    /// Override whether the bump head adds its physical prior (ablation; needs
    /// `--encoding physics`).
    #[arg(long)]
    pub bump_head: Option<bool>,
    /// Override whether the learned logits are anchored to the prior at the pilot
    /// instant (ablation; needs the bump head).
    #[arg(long)]
    pub anchored: Option<bool>,
}

impl DesignArgs {
    /// The refinements these options select.
    pub fn refinements(&self) -> Refinements {
        let mut r = Refinements::of(self.preset);
        if let Some(e) = self.encoding {
            r.encoding = e;
        }
        if let Some(k) = self.keep_position {
            r.keep_position = k;
        }
        if let Some(s) = self.pilot_skip {
            r.pilot_skip = s;
        }
        if let Some(b) = self.bump_head {
            r.bump_head = b;
        }
        match self.anchored {
            Some(a) => r.anchored = a,
            // The anchor gates the learned part against the bump: without the bump, off.
            None if !r.bump_head => r.anchored = false,
            None => {}
        }
        r
    }
}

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
    /// (uneven candidates, a scan every 4 periods): `hold` (the strongest probed
    /// beam of the last stage), `ekf` (the EKF angle tracker on the probed beams),
    /// `arima` (ARIMA on the series of strongest probed beams), `drift` (the
    /// fractional power peak carried along at the measured drift) or
    /// `window-oracle` (genie: the truly best probed beam; with genie-centred
    /// windows the ceiling of the tracking design).
    #[arg(long)]
    pub baseline: Option<Baseline>,
    /// Data set (.npz from `aoba dataset`).
    #[arg(long)]
    pub dataset: PathBuf,
}

/// Whether `--device` names the CPU (`cpu` or `flex`, as `aoba_predict::device_named`).
fn cpu(device: &str) -> bool {
    matches!(device, "cpu" | "flex")
}

/// The training engine of `--engine` on `--device`: by default the native engine on the
/// CPU and burn elsewhere; the native engine runs on the CPU only.
pub fn engine_for(
    engine: Option<aoba_predict::TrainEngine>,
    device: &str,
) -> anyhow::Result<aoba_predict::TrainEngine> {
    use aoba_predict::TrainEngine;
    if engine == Some(TrainEngine::Burn) && !aoba_predict::HAS_BURN {
        anyhow::bail!("--engine burn: {}", aoba_predict::NoBurn);
    }
    match engine {
        Some(TrainEngine::Native) if !cpu(device) => anyhow::bail!(
            "--engine native trains on the CPU; --device {device} needs --engine burn"
        ),
        Some(e) => Ok(e),
        None if cpu(device) => Ok(TrainEngine::Native),
        None => Ok(TrainEngine::Burn),
    }
}
