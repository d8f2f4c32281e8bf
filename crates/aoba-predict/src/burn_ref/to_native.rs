//! Freezing a burn model into a [`NativeModel`] through its [`NetState`](super::NetState)
//! (the `burn` cargo feature).

use super::NativeTrainable;
use crate::burn_ref::lstm_baseline::LstmBaseline;
use crate::burn_ref::model::OdeLstm;
use crate::engine::NativeModel;
use crate::error::NativeError;

impl NativeModel {
    /// Freezes an ODE-LSTM (its running statistics and weights as they are now).
    pub fn from_ode_lstm(m: &OdeLstm) -> Result<Self, NativeError> {
        m.to_net()?.freeze()
    }

    /// Freezes a one-step LSTM baseline.
    pub fn from_lstm_baseline(m: &LstmBaseline) -> Result<Self, NativeError> {
        m.to_net()?.freeze()
    }
}

/// A burn model that can be frozen into a [`NativeModel`] for fast single-user inference
/// on the CPU (validation mode: BatchNorm running statistics, no dropout).
pub trait ToNative {
    /// A frozen copy of the model's weights and running statistics as they are now.
    fn native(&self) -> Result<NativeModel, NativeError>;
}

impl ToNative for OdeLstm {
    fn native(&self) -> Result<NativeModel, NativeError> {
        NativeModel::from_ode_lstm(self)
    }
}

impl ToNative for LstmBaseline {
    fn native(&self) -> Result<NativeModel, NativeError> {
        NativeModel::from_lstm_baseline(self)
    }
}
