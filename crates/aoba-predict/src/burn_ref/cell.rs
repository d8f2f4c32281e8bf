//! Fused LSTM cell: one `Linear(input + hidden -> 4 * hidden)` computes all four gates.
//!
//! burn 0.22 has a sequence `Lstm` but no cell; stepping it one element at a time runs
//! eight separate matmuls. This cell does one matmul per step (plus, in
//! [`LstmCell::forward_sequence`], a single input projection for the whole sequence).
//! Gate order in the fused output is PyTorch's: input `i`, forget `f`, cell `g`, output `o`.

use crate::burn_ref::act::tanh;
use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::sigmoid;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

/// Configuration of an [`LstmCell`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LstmCellConfig {
    /// Size of the input features.
    pub input_size: usize,
    /// Size of the hidden (and cell) state.
    pub hidden_size: usize,
}

impl LstmCellConfig {
    /// A configuration with the given sizes.
    pub fn new(input_size: usize, hidden_size: usize) -> Self {
        Self {
            input_size,
            hidden_size,
        }
    }

    /// Builds the cell on `device` (PyTorch-like init: U(-k, k), k = 1/sqrt(input + hidden)).
    pub fn init(&self, device: &Device) -> LstmCell {
        assert!(
            self.input_size > 0 && self.hidden_size > 0,
            "LSTM sizes must be > 0"
        );
        LstmCell {
            gates: LinearConfig::new(self.input_size + self.hidden_size, 4 * self.hidden_size)
                .init(device),
            input_size: self.input_size,
            hidden_size: self.hidden_size,
        }
    }
}

/// Hidden and cell state of an LSTM, each `[batch, hidden]`.
#[derive(Clone, Debug)]
pub struct LstmState {
    /// Hidden state `h`.
    pub hidden: Tensor<2>,
    /// Cell state `c`.
    pub cell: Tensor<2>,
}

impl LstmState {
    /// All-zero state for `batch` rows.
    pub fn zeros(batch: usize, hidden_size: usize, device: &Device) -> Self {
        Self {
            hidden: Tensor::zeros([batch, hidden_size], device),
            cell: Tensor::zeros([batch, hidden_size], device),
        }
    }
}

/// LSTM cell with fused gates. `gates.weight` is `[input + hidden, 4 * hidden]`: rows
/// `0..input` multiply the input, rows `input..` the previous hidden state.
#[derive(Module, Debug)]
pub struct LstmCell {
    /// The fused gate projection.
    pub gates: Linear,
    /// Input feature size.
    pub input_size: usize,
    /// Hidden state size.
    pub hidden_size: usize,
}

impl LstmCell {
    /// One step: `x` is `[batch, input]`; returns the new state.
    pub fn forward(&self, x: Tensor<2>, state: LstmState) -> LstmState {
        let z = self.gates.forward(Tensor::cat(vec![x, state.hidden], 1));
        self.apply_gates(z, state.cell)
    }

    /// Runs the cell over `xs` `[batch, steps, input]` from the zero state.
    ///
    /// Returns the hidden state after every step, `[batch, steps, hidden]`, and the final state.
    /// The input part of the projection is computed for all steps in one matmul.
    pub fn forward_sequence(&self, xs: Tensor<3>) -> (Tensor<3>, LstmState) {
        let [batch, steps, input] = xs.dims();
        assert_eq!(
            input, self.input_size,
            "LstmCell: input feature size mismatch"
        );
        let device = xs.device();
        let h = self.hidden_size;
        let weight = self.gates.weight.val();
        let w_x = weight.clone().narrow(0, 0, input);
        let w_h = weight.narrow(0, input, h);
        let mut zx = xs.reshape([batch * steps, input]).matmul(w_x);
        if let Some(bias) = &self.gates.bias {
            zx = zx + bias.val().unsqueeze_dim::<2>(0);
        }
        let zx = zx.reshape([batch, steps, 4 * h]);
        let mut state = LstmState::zeros(batch, h, &device);
        let mut outs = Vec::with_capacity(steps);
        for t in 0..steps {
            let zt = zx.clone().narrow(1, t, 1).reshape([batch, 4 * h]);
            let z = if t == 0 {
                zt // h_0 = 0: the recurrent term vanishes
            } else {
                zt + state.hidden.clone().matmul(w_h.clone())
            };
            state = self.apply_gates(z, state.cell);
            outs.push(state.hidden.clone());
        }
        (Tensor::stack(outs, 1), state)
    }

    fn apply_gates(&self, z: Tensor<2>, cell: Tensor<2>) -> LstmState {
        let h = self.hidden_size;
        let i = sigmoid(z.clone().narrow(1, 0, h));
        let f = sigmoid(z.clone().narrow(1, h, h));
        let g = tanh(z.clone().narrow(1, 2 * h, h));
        let o = sigmoid(z.narrow(1, 3 * h, h));
        let cell = f * cell + i * g;
        let hidden = o * tanh(cell.clone());
        LstmState { hidden, cell }
    }
}
