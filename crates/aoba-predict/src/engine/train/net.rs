//! The network the training engine runs, as plain arrays: one flat parameter vector
//! (`Params`, in burn's layouts: a Linear's weight `[inputs][outputs]`, a convolution's
//! `[out][in][1][k]`), the layers as indices into it (`Net`), the BatchNorm running
//! statistics. `burn_ref/native_io.rs` reads a burn model into one and writes one back.

use crate::spec::{ExtractorConfig, OdeSolver};

/// All trainable parameters in one vector, tensor by tensor.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Params {
    /// The values.
    pub data: Vec<f32>,
    /// `(offset, len)` of each tensor.
    pub slots: Vec<(usize, usize)>,
}

impl Params {
    pub(crate) fn push(&mut self, values: Vec<f32>) -> usize {
        self.slots.push((self.data.len(), values.len()));
        self.data.extend(values);
        self.slots.len() - 1
    }

    /// Tensor `slot` of `v` (the parameters or a gradient of the same layout).
    pub fn of<'a>(&self, v: &'a [f32], slot: usize) -> &'a [f32] {
        let (o, n) = self.slots[slot];
        &v[o..o + n]
    }

    /// Tensor `slot` of `v`, mutable.
    pub fn of_mut<'a>(&self, v: &'a mut [f32], slot: usize) -> &'a mut [f32] {
        let (o, n) = self.slots[slot];
        &mut v[o..o + n]
    }

    /// Tensor `slot` of the parameters.
    pub fn get(&self, slot: usize) -> &[f32] {
        self.of(&self.data, slot)
    }

    /// Tensor `slot` of the parameters, mutable.
    pub fn get_mut(&mut self, slot: usize) -> &mut [f32] {
        let (o, n) = self.slots[slot];
        &mut self.data[o..o + n]
    }
}

/// A dense layer: weight slot `[inputs][outputs]`, optional bias slot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Lin {
    pub w: usize,
    pub b: Option<usize>,
    pub inputs: usize,
    pub outputs: usize,
}

/// A BatchNorm: `gamma` and `beta` slots, its running statistics (`run`, an index into
/// the running statistics), epsilon and momentum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bn {
    pub gamma: usize,
    pub beta: usize,
    pub channels: usize,
    pub run: usize,
    pub eps: f32,
    pub momentum: f64,
}

/// A `(1, k)` convolution along the beam axis, then its BatchNorm (if any) and ReLU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Conv {
    /// Weight `[cout][cin * k]` (burn's `[cout][cin][1][k]`).
    pub w: usize,
    pub b: Option<usize>,
    pub cin: usize,
    pub cout: usize,
    pub k: usize,
    pub stride: usize,
    pub pad: usize,
    pub win: usize,
    pub wout: usize,
    pub bn: Option<Bn>,
}

/// The neural ODE `f(s) = outer(tanh(inner(s)))` and its solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Ode {
    pub inner: Lin,
    pub outer: Lin,
    pub solver: OdeSolver,
    pub sub_steps: usize,
}

/// The bump head's slots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bump {
    pub shift: Lin,
    pub log_kappa: usize,
    pub log_alpha: usize,
    pub gamma: usize,
}

/// Running mean and (biased) variance of one BatchNorm.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Running {
    pub mean: Vec<f32>,
    pub var: Vec<f32>,
}

/// The layers of an ODE-LSTM or a one-step LSTM, as slots of a [`Params`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Net {
    pub beams: usize,
    pub channels: usize,
    pub input_bn: Option<Bn>,
    pub convs: Vec<Conv>,
    /// The flattening projection (then ReLU); `None`: mean over the beam axis.
    pub project: Option<Lin>,
    pub features: usize,
    pub hidden: usize,
    /// Fused gates `[features + hidden][4 hidden]` (PyTorch's order i, f, g, o).
    pub lstm: Lin,
    /// `None`: the one-step LSTM (one output per period, held over its queries).
    pub ode: Option<Ode>,
    pub head: Lin,
    pub skip: Option<Lin>,
    pub bump: Option<Bump>,
    pub anchor: Option<usize>,
    pub dropout: f64,
    /// The products of a training step: FP32, or bf16 operands with FP32 sums
    /// (evaluation always takes FP32).
    pub precision: crate::TrainPrecision,
    /// The packed weights of a BF16 training step in progress.
    pub bf16: super::gemm_bf16::StepWeights,
}

/// A network, its parameters and running statistics, as the native training engine
/// holds them (opaque outside this crate).
#[derive(Clone, Debug, PartialEq)]
pub struct NetState {
    pub(crate) net: Net,
    pub(crate) params: Params,
    pub(crate) running: Vec<Running>,
}

/// The extractor's layers: input BatchNorm, convolutions, projection.
pub(crate) type Extracted = (Option<Bn>, Vec<Conv>, Option<Lin>);

impl Net {
    /// The layers both models have: the extractor `cfg` read as `extracted`, the LSTM
    /// and the head; no ODE, skip, bump or anchor (the one-step LSTM).
    pub(crate) fn base(
        cfg: &ExtractorConfig,
        (hidden, dropout): (usize, f64),
        (input_bn, convs, project): Extracted,
        lstm: Lin,
        head: Lin,
    ) -> Self {
        Self {
            beams: cfg.num_beams,
            channels: cfg.in_channels,
            input_bn,
            convs,
            project,
            features: cfg.feature_size(),
            hidden,
            lstm,
            ode: None,
            head,
            skip: None,
            bump: None,
            anchor: None,
            dropout,
            precision: crate::TrainPrecision::Fp32,
            bf16: super::gemm_bf16::StepWeights::default(),
        }
    }
}

impl Net {
    /// Channels and width of the last conv map (the input's without convolutions).
    pub fn map_shape(&self) -> (usize, usize) {
        match self.convs.last() {
            Some(c) => (c.cout, c.wout),
            None => (self.channels, self.beams),
        }
    }
}

// The product of a training step, FP32 or BF16 (`gemm_bf16.rs`).
impl NetState {
    /// The product of the step in progress: `mm_bf16` in a BF16 training step (the
    /// weights packed once for the step), else the FP32 `mm`.
    pub(crate) fn mm(
        &self,
        out: super::gemm::Out<'_>,
        dims: [usize; 3],
        a: super::gemm::Op<'_>,
        b: super::gemm::Op<'_>,
    ) {
        match &self.net.bf16.0 {
            Some(w) => super::gemm_bf16::mm_bf16(Some(w), out, dims, a, b),
            None => super::gemm::mm(out, dims, a, b),
        }
    }

    /// A copy of this state whose training steps take the BF16 product, for one step.
    pub(crate) fn for_bf16_step(&self) -> NetState {
        let mut s = self.clone();
        s.net.bf16 = super::gemm_bf16::StepWeights(Some(std::sync::Arc::new(
            super::gemm_bf16::Bf16Weights::new(&s.params.data),
        )));
        s
    }
}
