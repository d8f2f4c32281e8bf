//! The native engine, the crate's core: a model as plain `f32` arrays ([`crate::Network`],
//! `network.rs`), its model files (`files.rs`, and the burnpack writer and reader in
//! `train/pack.rs`), the training engine (`train/`: forward and analytic backward passes,
//! Adam, initial weights, dropout masks in `dropout.rs`) and inference (`infer.rs`:
//! [`NativeModel`], one user or a batch, with the forward pass of `forward.rs` and the
//! SIMD kernels of `kernels.rs` and, for many users at once, `kernels_many.rs`; frozen
//! from a network by `extract.rs`). Training, saving, loading and predicting need nothing else;
//! burn is only the reference it is checked against (`crate::burn_ref`, the `burn` cargo
//! feature).

pub(crate) mod dropout;
mod extract;
pub(crate) mod files;
mod forward;
mod infer;
mod kernels;
mod kernels_many;
pub(crate) mod network;
pub(crate) mod train;

pub use infer::{detect_simd, NativeModel, Simd};
pub(crate) use infer::{NativeBump, NativeConv, NativeOde};
pub(crate) use train::{bf16_supported, Adam, AdamSettings, BatchView, Clip, Mode, NetState};
pub use train::{init_native, NetConfig};
