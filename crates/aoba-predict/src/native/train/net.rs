//! The network the training engine runs, as plain arrays: one flat parameter vector
//! (`Params`, in burn's layouts: a Linear's weight `[inputs][outputs]`, a convolution's
//! `[out][in][1][k]`), the layers as indices into it (`Net`), the BatchNorm running
//! statistics, and the conversions from and to the burn models ([`NativeTrainable`]),
//! which is how a natively trained model is saved in the ordinary model folder format.

use crate::error::NativeError;
use crate::extractor::FeatureExtractor;
use crate::lstm_baseline::LstmBaseline;
use crate::model::OdeLstm;
use crate::spec::{ExtractorConfig, LstmBaselineConfig, OdeLstmConfig, OdeSolver, Pooling};
use burn::module::{Param, RunningState};
use burn::nn::{BatchNorm, Linear};
use burn::tensor::{Gradients, Tensor, TensorData};

/// All trainable parameters in one vector, tensor by tensor.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Params {
    /// The values.
    pub data: Vec<f32>,
    /// `(offset, len)` of each tensor.
    pub slots: Vec<(usize, usize)>,
}

impl Params {
    pub(super) fn push(&mut self, values: Vec<f32>) -> usize {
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
}

/// A network, its parameters and running statistics, as the native training engine
/// holds them (opaque outside this crate).
#[derive(Clone, Debug, PartialEq)]
pub struct NetState {
    pub(crate) net: Net,
    pub(crate) params: Params,
    pub(crate) running: Vec<Running>,
}

fn host<const D: usize>(t: Tensor<D>) -> Result<Vec<f32>, NativeError> {
    t.into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .map_err(|e| NativeError::Readback(format!("{e:?}")))
}

/// `p` with `values` (same id; trainable, as every parameter of these models is).
fn set<const D: usize>(p: &Param<Tensor<D>>, values: &[f32]) -> Param<Tensor<D>> {
    p.clone()
        .map(|t| {
            let shape = t.shape();
            assert_eq!(shape.num_elements(), values.len(), "parameter size");
            Tensor::from_data(TensorData::new(values.to_vec(), shape), &t.device())
        })
        .set_require_grad(true)
}

/// The extractor's layers: input BatchNorm, convolutions, projection.
type Extracted = (Option<Bn>, Vec<Conv>, Option<Lin>);

/// Reads a burn model's tensors (or, with `grads`, their gradients) into [`Params`] in
/// a fixed order.
struct Reader<'g> {
    params: Params,
    running: Vec<Running>,
    grads: Option<&'g Gradients>,
}

impl Reader<'_> {
    fn new(grads: Option<&Gradients>) -> Reader<'_> {
        Reader {
            params: Params {
                data: Vec::new(),
                slots: Vec::new(),
            },
            running: Vec::new(),
            grads,
        }
    }

    fn param<const D: usize>(&mut self, p: &Param<Tensor<D>>) -> Result<usize, NativeError> {
        let v = p.val();
        let values = match self.grads {
            None => host(v)?,
            Some(g) => {
                let n = v.shape().num_elements();
                match v.grad(g) {
                    Some(t) => host(t)?,
                    None => vec![0.0; n],
                }
            }
        };
        Ok(self.params.push(values))
    }

    fn linear(&mut self, l: &Linear) -> Result<Lin, NativeError> {
        let [inputs, outputs] = l.weight.val().dims();
        Ok(Lin {
            w: self.param(&l.weight)?,
            b: match &l.bias {
                Some(b) => Some(self.param(b)?),
                None => None,
            },
            inputs,
            outputs,
        })
    }

    fn bn(&mut self, bn: &BatchNorm) -> Result<Bn, NativeError> {
        self.running.push(Running {
            mean: host(bn.running_mean.value_sync())?,
            var: host(bn.running_var.value_sync())?,
        });
        Ok(Bn {
            gamma: self.param(&bn.gamma)?,
            beta: self.param(&bn.beta)?,
            channels: bn.gamma.val().dims()[0],
            run: self.running.len() - 1,
            eps: bn.epsilon as f32,
            momentum: bn.momentum,
        })
    }

    /// The extractor: input norm, convolutions, projection; returns the feature size.
    fn extractor(
        &mut self,
        e: &FeatureExtractor,
        cfg: &ExtractorConfig,
    ) -> Result<Extracted, NativeError> {
        let input_bn = match &e.input_norm {
            Some(bn) => Some(self.bn(bn)?),
            None => None,
        };
        let widths = cfg.widths();
        let mut convs = Vec::new();
        let mut cin = cfg.in_channels;
        let mut win = cfg.num_beams;
        for (i, c) in e.convs.iter().enumerate() {
            let [cout, cin_w, kh, k] = c.weight.val().dims();
            if kh != 1 || cin_w != cin || k != cfg.kernel {
                return Err(NativeError::ConvShape);
            }
            let w = self.param(&c.weight)?;
            let b = match &c.bias {
                Some(b) => Some(self.param(b)?),
                None => None,
            };
            let bn = match e.norms.get(i) {
                Some(bn) => Some(self.bn(bn)?),
                None => None,
            };
            convs.push(Conv {
                w,
                b,
                cin,
                cout,
                k,
                stride: cfg.stride,
                pad: cfg.padding,
                win,
                wout: widths[i],
                bn,
            });
            cin = cout;
            win = widths[i];
        }
        let project = match &e.project {
            Some(l) => Some(self.linear(l)?),
            None => None,
        };
        Ok((input_bn, convs, project))
    }
}

/// Writes [`Params`] back into a burn model's tensors in the order [`Reader`] read them.
struct Writer<'a> {
    state: &'a NetState,
    next: usize,
}

impl Writer<'_> {
    fn param<const D: usize>(&mut self, p: &Param<Tensor<D>>) -> Param<Tensor<D>> {
        let v = self.state.params.get(self.next);
        self.next += 1;
        set(p, v)
    }

    fn linear(&mut self, l: &mut Linear) {
        l.weight = self.param(&l.weight);
        if let Some(b) = &l.bias {
            l.bias = Some(self.param(b));
        }
    }

    fn bn(&mut self, bn: &mut BatchNorm, run: usize) {
        let r = &self.state.running[run];
        let device = bn.gamma.val().device();
        let vec =
            |v: &[f32]| Tensor::<1>::from_data(TensorData::new(v.to_vec(), [v.len()]), &device);
        bn.running_mean = RunningState::new(vec(&r.mean));
        bn.running_var = RunningState::new(vec(&r.var));
        bn.gamma = self.param(&bn.gamma);
        bn.beta = self.param(&bn.beta);
    }

    fn extractor(&mut self, e: &mut FeatureExtractor) {
        let net = &self.state.net;
        if let (Some(bn), Some(spec)) = (&mut e.input_norm, net.input_bn) {
            self.bn(bn, spec.run);
        }
        let runs: Vec<Option<usize>> = net.convs.iter().map(|c| c.bn.map(|b| b.run)).collect();
        for (i, c) in e.convs.iter_mut().enumerate() {
            c.weight = self.param(&c.weight);
            if let Some(b) = &c.bias {
                c.bias = Some(self.param(b));
            }
            if let (Some(bn), Some(run)) = (e.norms.get_mut(i), runs[i]) {
                self.bn(bn, run);
            }
        }
        if let Some(l) = &mut e.project {
            self.linear(l);
        }
    }
}

/// A burn model that the native engine can train: read into the engine's plain arrays
/// and written back from them (implemented by both models). The engine trains every
/// parameter: it does not honour parameters frozen in the burn model (none of this
/// crate's models freezes any), and the model it writes back has all of them trainable.
pub trait NativeTrainable {
    /// The model's layers, parameters and running statistics as they are now.
    #[doc(hidden)]
    fn to_net(&self) -> Result<NetState, NativeError>;
    /// `self` (any model of the same configuration) with the values of `state`.
    #[doc(hidden)]
    fn with_net(self, state: &NetState) -> Self;
    /// The gradients `grads` of the model's parameters, in the layout of
    /// [`NativeTrainable::to_net`]'s parameters (what the engine is checked against).
    #[doc(hidden)]
    fn grads_net(&self, grads: &Gradients) -> Result<Vec<f32>, NativeError>;
}

fn shared(
    r: &mut Reader<'_>,
    e: &FeatureExtractor,
    cfg: &ExtractorConfig,
    lstm: &crate::cell::LstmCell,
) -> Result<(Extracted, Lin), NativeError> {
    let extracted = r.extractor(e, cfg)?;
    let lstm = r.linear(&lstm.gates)?;
    Ok((extracted, lstm))
}

impl Net {
    /// The layers both models have: the extractor `cfg` read as `extracted`, the LSTM
    /// and the head; no ODE, skip, bump or anchor (the one-step LSTM).
    pub(super) fn base(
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
        }
    }
}

impl Reader<'_> {
    /// `net`, whose every parameter this reader read, with those values (its pooling
    /// checked against the extractor `cfg`).
    fn finish(self, net: Net, cfg: &ExtractorConfig) -> Result<NetState, NativeError> {
        check_pooling(cfg, &net)?;
        Ok(NetState {
            net,
            params: self.params,
            running: self.running,
        })
    }
}

impl NativeTrainable for OdeLstm {
    fn to_net(&self) -> Result<NetState, NativeError> {
        read_ode_lstm(self, None)
    }

    fn grads_net(&self, grads: &Gradients) -> Result<Vec<f32>, NativeError> {
        Ok(read_ode_lstm(self, Some(grads))?.params.data)
    }

    fn with_net(mut self, state: &NetState) -> Self {
        let mut w = Writer { state, next: 0 };
        w.extractor(&mut self.extractor);
        w.linear(&mut self.lstm.gates);
        w.linear(&mut self.ode.inner);
        w.linear(&mut self.ode.outer);
        w.linear(&mut self.head);
        if let Some(l) = &mut self.skip {
            w.linear(l);
        }
        if let Some(b) = &mut self.bump {
            w.linear(&mut b.shift);
            b.log_kappa = w.param(&b.log_kappa);
            b.log_alpha = w.param(&b.log_alpha);
            b.gamma = w.param(&b.gamma);
        }
        if let Some(a) = &self.anchor {
            self.anchor = Some(w.param(a));
        }
        assert_eq!(w.next, state.params.slots.len(), "every parameter written");
        self
    }
}

/// An ODE-LSTM's values (or, with `grads`, their gradients) as a [`NetState`].
fn read_ode_lstm(m: &OdeLstm, grads: Option<&Gradients>) -> Result<NetState, NativeError> {
    let cfg: &OdeLstmConfig = &m.config;
    let mut r = Reader::new(grads);
    let (extracted, lstm) = shared(&mut r, &m.extractor, &cfg.extractor, &m.lstm)?;
    let inner = r.linear(&m.ode.inner)?;
    let outer = r.linear(&m.ode.outer)?;
    let head = r.linear(&m.head)?;
    let skip = match &m.skip {
        Some(l) => Some(r.linear(l)?),
        None => None,
    };
    let bump = match &m.bump {
        Some(b) => Some(Bump {
            shift: r.linear(&b.shift)?,
            log_kappa: r.param(&b.log_kappa)?,
            log_alpha: r.param(&b.log_alpha)?,
            gamma: r.param(&b.gamma)?,
        }),
        None => None,
    };
    let anchor = match &m.anchor {
        Some(a) => Some(r.param(a)?),
        None => None,
    };
    let net = Net {
        ode: Some(Ode {
            inner,
            outer,
            solver: cfg.solver,
            sub_steps: cfg.sub_steps,
        }),
        skip,
        bump,
        anchor,
        ..Net::base(
            &cfg.extractor,
            (cfg.hidden_size, cfg.dropout),
            extracted,
            lstm,
            head,
        )
    };
    r.finish(net, &cfg.extractor)
}

impl NativeTrainable for LstmBaseline {
    fn to_net(&self) -> Result<NetState, NativeError> {
        read_lstm_baseline(self, None)
    }

    fn grads_net(&self, grads: &Gradients) -> Result<Vec<f32>, NativeError> {
        Ok(read_lstm_baseline(self, Some(grads))?.params.data)
    }

    fn with_net(mut self, state: &NetState) -> Self {
        let mut w = Writer { state, next: 0 };
        w.extractor(&mut self.extractor);
        w.linear(&mut self.lstm.gates);
        w.linear(&mut self.head);
        assert_eq!(w.next, state.params.slots.len(), "every parameter written");
        self
    }
}

/// A one-step LSTM's values (or, with `grads`, their gradients) as a [`NetState`].
fn read_lstm_baseline(
    m: &LstmBaseline,
    grads: Option<&Gradients>,
) -> Result<NetState, NativeError> {
    let cfg: &LstmBaselineConfig = &m.config;
    let mut r = Reader::new(grads);
    let (extracted, lstm) = shared(&mut r, &m.extractor, &cfg.extractor, &m.lstm)?;
    let head = r.linear(&m.head)?;
    let net = Net::base(
        &cfg.extractor,
        (cfg.hidden_size, cfg.dropout),
        extracted,
        lstm,
        head,
    );
    r.finish(net, &cfg.extractor)
}

/// The projection takes the flattened last map; the mean keeps its channels.
fn check_pooling(cfg: &ExtractorConfig, net: &Net) -> Result<(), NativeError> {
    let (channels, width) = cfg.conv_output();
    match (cfg.pooling, net.project) {
        (Pooling::Flatten { .. }, Some(p)) if p.inputs != channels * width => {
            Err(NativeError::Projection {
                inputs: p.inputs,
                channels,
                width,
            })
        }
        _ => Ok(()),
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
