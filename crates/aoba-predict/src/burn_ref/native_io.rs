//! A burn model's parameters and running statistics read into the native engine's
//! [`NetState`] and written back ([`NativeTrainable`], the `burn` cargo feature): how the
//! engine is checked against burn autodiff, and how a burn model is frozen.

use crate::burn_ref::extractor::FeatureExtractor;
use crate::burn_ref::lstm_baseline::LstmBaseline;
use crate::burn_ref::model::OdeLstm;
use crate::engine::train::net::{
    Bn, Bump, Conv, Extracted, Lin, Net, NetState, Ode, Params, Running,
};
use crate::error::NativeError;
use crate::spec::{ExtractorConfig, LstmBaselineConfig, OdeLstmConfig, Pooling};
use burn::module::{Param, RunningState};
use burn::nn::{BatchNorm, Linear};
use burn::tensor::{Gradients, Tensor, TensorData};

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
    lstm: &crate::burn_ref::cell::LstmCell,
) -> Result<(Extracted, Lin), NativeError> {
    let extracted = r.extractor(e, cfg)?;
    let lstm = r.linear(&lstm.gates)?;
    Ok((extracted, lstm))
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
