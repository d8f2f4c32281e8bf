//! Speed measurements of the predictors, behind `aoba bench train` and `aoba bench infer`:
//! training samples per second (forward, loss, backward and Adam step on random batches)
//! and the latency of one user's prediction at 99 instants after a 10-pilot window, with
//! burn or with the native engine (training: FP32 or BF16 products). Figures are medians over timed repetitions after two
//! warm-up runs.

use crate::batch::HostBatch;
use crate::engine::network::Network;
use crate::engine::{init_native, Adam, BatchView, Mode};
use crate::error::BenchError;
use crate::prediction::UserPredictor;
use crate::spec::{LstmBaselineConfig, OdeLstmConfig};
use crate::TrainPrecision;
use std::fmt;
use std::time::Instant;

/// The presets that can be measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchModel {
    /// ODE-LSTM on S = 11 tracking beams.
    OdeTrack,
    /// ODE-LSTM on Q = 64 beams.
    OdeScan,
    /// One-step LSTM on S = 11 beams.
    LstmTrack,
    /// One-step LSTM on Q = 64 beams.
    LstmScan,
}

impl BenchModel {
    /// All presets, in the order they are reported.
    pub const ALL: [BenchModel; 4] = [
        Self::OdeTrack,
        Self::OdeScan,
        Self::LstmTrack,
        Self::LstmScan,
    ];

    /// Number of input beams.
    pub fn beams(self) -> usize {
        match self {
            Self::OdeTrack | Self::LstmTrack => 11,
            Self::OdeScan | Self::LstmScan => 64,
        }
    }
}

impl fmt::Display for BenchModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::OdeTrack => "ode-lstm tracking S=11",
            Self::OdeScan => "ode-lstm scanning Q=64",
            Self::LstmTrack => "lstm tracking S=11",
            Self::LstmScan => "lstm scanning Q=64",
        })
    }
}

/// Inference engine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// The burn model (`SingleUserPredictor`).
    Burn,
    /// The frozen native copy ([`crate::NativeModel`]).
    Native,
}

/// Training speed of one preset.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainSpeed {
    /// The preset.
    pub model: BenchModel,
    /// Batch size.
    pub batch: usize,
    /// Median wall-clock time of a step, seconds.
    pub seconds_per_step: f64,
    /// `batch / seconds_per_step`.
    pub samples_per_second: f64,
}

/// Single-user latency of one preset.
#[derive(Clone, Debug, PartialEq)]
pub struct InferLatency {
    /// The preset.
    pub model: BenchModel,
    /// The engine.
    pub engine: Engine,
    /// Query instants per call.
    pub instants: usize,
    /// Median wall-clock time of a call, seconds.
    pub seconds: f64,
}

/// A random batch: `b` samples of `p` pilots on `beams` beams (standard normal, real and
/// imaginary part), `k` sorted offsets in `[0, 1)` per period, uniform labels.
fn random_batch(beams: usize, b: usize, p: usize, k: usize, seed: u64) -> HostBatch {
    HostBatch::random(2, beams, b, p, k, seed)
}

/// The median of `v`: its middle value once sorted by [`f64::total_cmp`] (the upper of
/// the two middle values for an even count).
///
/// # Panics
/// If `v` is empty.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times `runs` calls of `f` after two warm-up calls; the median in seconds.
fn timed(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times = Vec::with_capacity(runs);
    for r in 0..runs.max(1) + 2 {
        let t0 = Instant::now();
        f();
        if r >= 2 {
            times.push(t0.elapsed().as_secs_f64());
        }
    }
    median(times)
}

#[cfg(feature = "burn")]
fn train_config<C: crate::BeamModelConfig>(
    cfg: &C,
    model: BenchModel,
    batch: usize,
    steps: usize,
    device: &burn::tensor::Device,
) -> TrainSpeed {
    use crate::burn_ref::loss::query_cross_entropy;
    use crate::BeamModel;
    use burn::optim::{AdamConfig, GradientsParams};
    let device = device.clone().autodiff();
    let mut net = Some(crate::init_seeded(cfg, &device, 1));
    let mut optim = AdamConfig::new().init();
    let hb = random_batch(model.beams(), batch, 10, 9, 2);
    let seconds = timed(steps, || {
        let m = net.take().expect("model");
        let (x, o, y) = hb.to_tensors(&device);
        let loss = query_cross_entropy(m.forward_queries(x, o), y);
        let _ = loss.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(loss.backward(), &m);
        net = Some(optim.step(1e-4, m, grads));
    });
    TrainSpeed {
        model,
        batch,
        seconds_per_step: seconds,
        samples_per_second: batch as f64 / seconds,
    }
}

/// [`train_speed`] on the native engine (the step [`crate::Trainer`] runs with
/// [`crate::TrainEngine::Native`]: dropout mask, forward, loss, backward, running
/// statistics, Adam) from the same initial weights and batch, its products at
/// `precision` ([`crate::NativeError::Bf16Unsupported`] for BF16 on a CPU without
/// AVX512_BF16).
pub fn train_speed_native(
    model: BenchModel,
    batch: usize,
    steps: usize,
    precision: TrainPrecision,
) -> Result<TrainSpeed, BenchError> {
    if precision == TrainPrecision::Bf16 && !crate::engine::bf16_supported() {
        return Err(crate::error::NativeError::Bf16Unsupported.into());
    }
    let run = (model, batch, steps, precision);
    match model {
        BenchModel::OdeTrack => native_config(&OdeLstmConfig::tracking(), run),
        BenchModel::OdeScan => native_config(&OdeLstmConfig::scanning(), run),
        BenchModel::LstmTrack => native_config(&LstmBaselineConfig::tracking(), run),
        BenchModel::LstmScan => native_config(&LstmBaselineConfig::scanning(), run),
    }
}

fn native_config<C: crate::NetConfig>(
    cfg: &C,
    (model, batch, steps, precision): (BenchModel, usize, usize, TrainPrecision),
) -> Result<TrainSpeed, BenchError> {
    let mut net = init_native(cfg, 1);
    net.net.precision = precision;
    let tc = crate::TrainConfig::default();
    let mut adam = Adam::new(tc.native_adam(), net.params.data.len());
    let hb = random_batch(model.beams(), batch, 10, 9, 2);
    let view = BatchView::of(&hb);
    let mut step = 0u64;
    let seconds = timed(steps, || {
        step += 1;
        let mask = net.dropout_mask(step, &view);
        let out = net.step(&view, Mode::Train(mask.as_deref()));
        std::hint::black_box(out.loss);
        net.update_running(&out.stats);
        let mut grads = out.grads.expect("training step");
        adam.step(&mut net.params, &mut grads, 1e-4);
    });
    Ok(TrainSpeed {
        model,
        batch,
        seconds_per_step: seconds,
        samples_per_second: batch as f64 / seconds,
    })
}

/// Training speed of `model` at `batch` samples (P = 10 pilots, K = 9 queries per period),
/// median over `steps` timed steps, on `device` (made autodiff), with burn
/// ([`BenchError::NoBurn`] in a build without the `burn` cargo feature).
pub fn train_speed(
    model: BenchModel,
    batch: usize,
    steps: usize,
    device: crate::Device,
) -> Result<TrainSpeed, BenchError> {
    #[cfg(not(feature = "burn"))]
    {
        let _ = (model, batch, steps, device);
        Err(BenchError::NoBurn)
    }
    #[cfg(feature = "burn")]
    Ok(train_speed_burn(model, batch, steps, &device.burn()))
}

#[cfg(feature = "burn")]
fn train_speed_burn(
    model: BenchModel,
    batch: usize,
    steps: usize,
    device: &burn::tensor::Device,
) -> TrainSpeed {
    match model {
        BenchModel::OdeTrack => {
            train_config(&OdeLstmConfig::tracking(), model, batch, steps, device)
        }
        BenchModel::OdeScan => {
            train_config(&OdeLstmConfig::scanning(), model, batch, steps, device)
        }
        BenchModel::LstmTrack => {
            train_config(&LstmBaselineConfig::tracking(), model, batch, steps, device)
        }
        BenchModel::LstmScan => {
            train_config(&LstmBaselineConfig::scanning(), model, batch, steps, device)
        }
    }
}

fn engine_for<C: crate::Trainable>(
    cfg: &C,
    engine: Engine,
) -> Result<Box<dyn UserPredictor>, BenchError> {
    let net = Network::init(cfg, 1).expect("a preset is valid");
    Ok(match engine {
        #[cfg(feature = "burn")]
        Engine::Burn => {
            let device = burn::tensor::Device::flex();
            Box::new(crate::SingleUserPredictor::new(
                net.to_burn(&device),
                &device,
            ))
        }
        #[cfg(not(feature = "burn"))]
        Engine::Burn => return Err(BenchError::NoBurn),
        Engine::Native => Box::new(net.native()?),
    })
}

/// Latency of one user's prediction at `instants` evenly spaced instants after a
/// 10-pilot window, median over `runs` calls, on the CPU.
pub fn infer_latency(
    model: BenchModel,
    engine: Engine,
    instants: usize,
    runs: usize,
) -> Result<InferLatency, BenchError> {
    let pred = match model {
        BenchModel::OdeTrack => engine_for(&OdeLstmConfig::tracking(), engine)?,
        BenchModel::OdeScan => engine_for(&OdeLstmConfig::scanning(), engine)?,
        BenchModel::LstmTrack => engine_for(&LstmBaselineConfig::tracking(), engine)?,
        BenchModel::LstmScan => engine_for(&LstmBaselineConfig::scanning(), engine)?,
    };
    let hb = random_batch(model.beams(), 1, 10, 1, 3);
    let offsets: Vec<f32> = (1..=instants)
        .map(|i| i as f32 / (instants + 1) as f32)
        .collect();
    let mut failure = None;
    let seconds = timed(runs, || {
        match pred.predict(&hb.pilots, 10, &offsets) {
            Ok(p) => {
                std::hint::black_box(p);
            }
            Err(e) => failure = Some(e),
        };
    });
    if let Some(e) = failure {
        return Err(e.into());
    }
    Ok(InferLatency {
        model,
        engine,
        instants,
        seconds,
    })
}
