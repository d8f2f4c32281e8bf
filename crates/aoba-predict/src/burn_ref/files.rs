//! burn's side of the model files (the `burn` cargo feature): a burn module's record as
//! burnpack bytes and back, and model folders of burn modules. The folder format is
//! [`crate::files`]'; the native [`crate::Network`] reads and writes the same files.

use crate::burn_ref::beam_model::{BeamModel, BeamModelConfig};
use crate::engine::files::{
    read_config_of, read_expected, read_weights, write_folder, ModelFileError,
};
use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device};
use std::path::Path;

/// Serialises the model's parameters (running statistics synchronised) to burnpack bytes.
pub fn model_to_bytes<M: Module>(model: &M) -> Result<Vec<u8>, ModelFileError> {
    // `valid()` synchronises BatchNorm running statistics and drops autodiff; parameter ids
    // are kept, so an optimizer state saved beside these weights still matches them.
    let bytes = model
        .valid()
        .into_record()
        .into_bytes()
        .map_err(|e| ModelFileError::Record(e.to_string()))?;
    Ok(bytes.to_vec())
}

/// Applies burnpack bytes (from [`model_to_bytes`]) to `model`.
pub fn model_from_bytes<M: Module>(model: M, bytes: Vec<u8>) -> Result<M, ModelFileError> {
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes))
        .map_err(|e| ModelFileError::Record(e.to_string()))?;
    model
        .try_load_record(record)
        .map_err(|e| ModelFileError::Record(e.to_string()))
}

/// Saves `model` into directory `dir` (created if needed): `config.json` + `weights.bpk`.
pub fn save_model<M: BeamModel>(model: &M, dir: &Path) -> Result<(), ModelFileError> {
    write_folder::<M::Config>(dir, model.config(), &model_to_bytes(model)?)
}

/// Loads a model from `dir`, checking that the stored kind and configuration equal
/// `expected`; a difference is reported as [`ModelFileError::ConfigMismatch`].
pub fn load_model<M: BeamModel>(
    dir: &Path,
    expected: &M::Config,
    device: &Device,
) -> Result<M, ModelFileError> {
    let (stored, sum) = read_expected(dir, expected)?;
    let bytes = read_weights(dir, &stored, sum)?;
    model_from_bytes(stored.init(device), bytes)
}

/// Loads a model from `dir` using the configuration stored there.
pub fn load_model_any<M: BeamModel>(dir: &Path, device: &Device) -> Result<M, ModelFileError> {
    let (stored, sum) = read_config_of::<M::Config>(dir)?;
    let bytes = read_weights(dir, &stored, sum)?;
    model_from_bytes(stored.init(device), bytes)
}
