//! Typed errors of aoba-predict outside training (whose errors are in `train::errors`)
//! and outside the protocol bridge (`bridge::error`): device names, batches, model
//! configurations, single-user requests, freezing a model for native inference, and
//! the speed measurements.
//!
//! Every message says the whole problem; an error that wraps another shows the wrapped
//! one's message as its own (`#[error(transparent)]`), so a chain printer such as
//! anyhow's `{:#}` prints each cause once.

use thiserror::Error;

/// burn was asked for (an engine, a device or its inference) in a build without the
/// `burn` cargo feature.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
#[error(
    "burn is not in this build: use the native engine, or rebuild with the `burn` cargo \
     feature (`cargo build --release -p aoba-cli --features burn`)"
)]
pub struct NoBurn;

/// A training device that cannot be had ([`crate::device_named`]).
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum DeviceError {
    /// `wgpu` was asked for in a build without the `wgpu` cargo feature.
    #[error(
        "this build has no wgpu backend: rebuild with \
         `cargo build --release -p aoba-cli --features wgpu` \
         (or `cargo run --release -p aoba-cli --features wgpu -- ...`)"
    )]
    NoWgpu,
    /// A name that is neither `cpu` nor `wgpu`.
    #[error("unknown device `{0}` (expected `cpu` or `wgpu`)")]
    Unknown(String),
}

/// A batch whose lengths do not match its shapes, or whose labels are out of range
/// ([`crate::HostBatch::validate`]), or a source with no batch size.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum BatchShapeError {
    /// A dimension of the pilots, or `K`, is zero.
    #[error("empty dimension in batch: pilots {pilots_shape:?}, K {queries}")]
    EmptyDimension {
        /// Shape of the pilots.
        pilots_shape: [usize; 4],
        /// Queries per period.
        queries: usize,
    },
    /// The number of pilot values does not match their shape.
    #[error("pilots: {values} values for shape {pilots_shape:?}")]
    Pilots {
        /// Values given.
        values: usize,
        /// Shape of the pilots.
        pilots_shape: [usize; 4],
    },
    /// The number of offsets or labels does not match `[batch, P, K]`.
    #[error(
        "offsets/labels: {offsets}/{labels} values, expected {expected} for \
         [{batch}, {periods}, {queries}]"
    )]
    Queries {
        /// Offsets given.
        offsets: usize,
        /// Labels given.
        labels: usize,
        /// Values expected, `batch * periods * queries`.
        expected: usize,
        /// Batch size.
        batch: usize,
        /// Periods `P`.
        periods: usize,
        /// Queries per period `K`.
        queries: usize,
    },
    /// A label is not an index into the probed beams.
    #[error("label {label} outside 0..{beams}")]
    Label {
        /// The label.
        label: i64,
        /// Number of probed beams.
        beams: usize,
    },
    /// A source was asked for batches of zero samples.
    #[error("batch_size must be > 0")]
    ZeroBatchSize,
    /// An array of the training samples could not be allocated.
    #[error(
        "the training samples' {array} ({elements} values, {bytes} bytes) do not fit in the \
         memory available now: train on fewer trajectories (--trajectories) or periods, or \
         free memory"
    )]
    OutOfMemory {
        /// The array.
        array: &'static str,
        /// Its values.
        elements: usize,
        /// Its bytes.
        bytes: usize,
    },
    /// A batch whose channels or beams are not the model's.
    #[error(
        "batch of {channels} channels x {beams} beams for a model of {model_channels} \
         channels x {model_beams} beams"
    )]
    ModelShape {
        /// Channels of the batch.
        channels: usize,
        /// Beams of the batch.
        beams: usize,
        /// Channels the model reads.
        model_channels: usize,
        /// Beams the model reads.
        model_beams: usize,
    },
}

/// A model configuration whose sizes do not fit together
/// ([`crate::ModelSpec::validate`], [`crate::ExtractorConfig::validate`]).
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ConfigError {
    /// The extractor has no beam or no input channel.
    #[error("num_beams and in_channels must be > 0")]
    NoBeamsOrChannels,
    /// A convolution kernel or stride is zero.
    #[error("kernel and stride must be > 0")]
    NoKernelOrStride,
    /// Flatten pooling to zero features.
    #[error("pooling.features must be > 0")]
    NoPoolingFeatures,
    /// BatchNorm epsilon not positive (or not finite).
    #[error("bn_epsilon must be > 0, got {0}")]
    BnEpsilon(f64),
    /// BatchNorm momentum outside `[0, 1]`.
    #[error("bn_momentum must be in [0, 1], got {0}")]
    BnMomentum(f64),
    /// A convolution layer with no output channel.
    #[error("conv_channels[{0}] must be > 0")]
    NoConvChannels(usize),
    /// The beam axis is narrower than a convolution's kernel.
    #[error("conv layer {layer}: beam width {width} + 2*padding is smaller than the kernel")]
    KernelWiderThanBeams {
        /// Index of the layer.
        layer: usize,
        /// Beam width entering it.
        width: usize,
    },
    /// An ODE-LSTM with no LSTM or ODE hidden unit.
    #[error("hidden_size and ode_hidden_size must be > 0")]
    NoHiddenUnits,
    /// An LSTM with no hidden unit.
    #[error("hidden_size must be > 0")]
    NoHiddenSize,
    /// An ODE solved in zero steps.
    #[error("sub_steps must be > 0")]
    NoSubSteps,
    /// The bump head without the physics encoding.
    #[error("bump_head needs the physics encoding (5 input channels), got {0}")]
    BumpHeadChannels(usize),
    /// Anchoring without the bump head.
    #[error("anchored needs the bump head (bump_head = true)")]
    AnchoredWithoutBump,
    /// Dropout outside `[0, 1)`.
    #[error("dropout must be in [0, 1), got {0}")]
    Dropout(f64),
    /// A size above its bound (the `MAX_*` constants of the configurations).
    #[error("`{field}` = {value} is more than the largest accepted, {max}")]
    TooLarge {
        /// The setting, e.g. `hidden_size`, `conv_channels[1]`.
        field: String,
        /// Its value.
        value: u64,
        /// Its bound.
        max: u64,
    },
    /// Sizes within their bounds that together make too big a model.
    #[error(
        "the model would hold {values} weights ({} bytes), more than the limit of {max}: \
         lower hidden_size, ode_hidden_size, conv_channels or pooling.features",
        .values.saturating_mul(4)
    )]
    TooManyWeights {
        /// The values its weights file would hold.
        values: u64,
        /// [`crate::ModelSpec::MAX_STORED_VALUES`].
        max: u64,
    },
}

/// A single-user prediction that cannot be made ([`crate::UserPredictor::predict`]).
#[derive(Clone, Debug, PartialEq, Error)]
pub enum PredictError {
    /// No pilot or no offset.
    #[error("need at least one pilot and one offset")]
    Empty,
    /// The window's length does not match its channels, pilots and beams.
    #[error(
        "pilots: {values} values, expected {channels} channels x {pilots} pilots x \
         {beams} beams"
    )]
    WindowLength {
        /// Values given.
        values: usize,
        /// Input channels of the model.
        channels: usize,
        /// Pilots in the window.
        pilots: usize,
        /// Beams of the model.
        beams: usize,
    },
    /// A pilot value is NaN or infinite.
    #[error("pilots: value {index} is {value} (not finite)")]
    NonFinitePilot {
        /// Position in the window.
        index: usize,
        /// The value.
        value: f32,
    },
    /// An offset is NaN or infinite.
    #[error("offsets must be finite")]
    NonFiniteOffset,
    /// The model's output is NaN or infinite.
    #[error("the model produced non-finite probabilities")]
    NonFiniteOutput,
    /// burn's probabilities could not be read back to the host.
    #[error("reading probabilities: {0}")]
    Readback(String),
    /// Another engine's own failure, in its words.
    #[error("{0}")]
    Engine(String),
}

/// A burn model that cannot be frozen into a [`crate::NativeModel`].
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum NativeError {
    /// A parameter could not be read back to the host.
    #[error("reading a parameter: {0}")]
    Readback(String),
    /// A convolution that is not `(1, k)` along the beam axis.
    #[error("native inference supports (1, k) convolutions along the beam axis only")]
    ConvShape,
    /// A convolution padding other than symmetric zero padding.
    #[error("native inference: unsupported conv padding {0}")]
    ConvPadding(String),
    /// BF16 training products were asked for on a CPU without AVX512_BF16.
    #[error(
        "training precision `bf16` needs a CPU with AVX512_BF16 (the `vdpbf16ps` \
         instruction; this one lacks it, and it is not emulated): train with `--precision fp32`"
    )]
    Bf16Unsupported,
    /// The projection does not take the flattened convolution map.
    #[error("projection takes {inputs} inputs, the conv map has {channels} x {width}")]
    Projection {
        /// Inputs of the projection.
        inputs: usize,
        /// Channels of the map.
        channels: usize,
        /// Width of the map.
        width: usize,
    },
}

/// A latency measurement that failed ([`crate::bench::infer_latency`]).
#[derive(Clone, Debug, PartialEq, Error)]
pub enum BenchError {
    /// The model could not be frozen for the native engine.
    #[error(transparent)]
    Native(#[from] NativeError),
    /// A timed prediction failed.
    #[error(transparent)]
    Predict(#[from] PredictError),
    /// The burn engine was asked for in a build without burn.
    #[error(
        "burn is not in this build: measure `--engine native`, or rebuild with the `burn` \
         cargo feature (`cargo build --release -p aoba-cli --features burn`)"
    )]
    NoBurn,
}
