//! A model as plain arrays: its configuration, parameters and BatchNorm running
//! statistics, without any tensor library. This is what the native engine trains, what a
//! model folder holds (`weights.bpk` is its burnpack encoding, the same file burn writes
//! for the same model) and what [`NativeModel`] freezes for inference.

use crate::engine::files::WEIGHTS_FILE;
use crate::engine::files::{
    read_config_of, read_expected, read_weights, write_folder, ModelFileError,
};
use crate::engine::{init_native, NativeModel, NetConfig, NetState};
use crate::error::{ConfigError, NativeError};
use std::path::Path;

/// A model of configuration `C` (an [`crate::OdeLstmConfig`] or a
/// [`crate::LstmBaselineConfig`]) as plain arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct Network<C> {
    pub(crate) config: C,
    pub(crate) state: NetState,
}

impl<C: NetConfig> Network<C> {
    /// The initial network of `config` for `seed`: the weights `crate::init_seeded`
    /// gives burn's model for the same seed, bit for bit.
    pub fn init(config: &C, seed: u64) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            config: config.clone(),
            state: init_native(config, seed),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &C {
        &self.config
    }

    /// Number of output classes (probed beams), S or Q.
    pub fn num_beams(&self) -> usize {
        self.config.num_beams()
    }

    /// Input channels per beam.
    pub fn in_channels(&self) -> usize {
        self.config.in_channels()
    }

    /// The network frozen for fast single-user inference (validation mode).
    pub fn native(&self) -> Result<NativeModel, NativeError> {
        self.state.freeze()
    }

    /// The weights and running statistics as burnpack bytes (`weights.bpk`).
    pub fn to_bytes(&self) -> Result<Vec<u8>, ModelFileError> {
        self.state.to_burnpack()
    }

    /// The network of `config` with the weights of the burnpack `bytes` (written by
    /// [`Network::to_bytes`] or by burn for the same model). The error names the first
    /// tensor that is missing, extra, of another shape or not finite; a configuration
    /// out of its bounds, or bytes too few for its weights, are refused before the
    /// network is built.
    pub fn from_bytes(config: &C, bytes: Vec<u8>) -> Result<Self, ModelFileError> {
        config
            .validate()
            .map_err(|e| ModelFileError::InvalidConfig(e.to_string()))?;
        // Nothing is built for weights too short to hold the configuration's values.
        let values = config.stored_values();
        if (bytes.len() as u64) < values.saturating_mul(4) {
            return Err(ModelFileError::Record(format!(
                "{} bytes cannot hold the {values} weights of this configuration ({} bytes \
                 at least)",
                bytes.len(),
                values.saturating_mul(4)
            )));
        }
        let mut state = config.init_net(0);
        state.load_burnpack(bytes)?;
        Ok(Self {
            config: config.clone(),
            state,
        })
    }

    /// The network of `config` holding `state`.
    pub(crate) fn from_state(config: C, state: NetState) -> Self {
        Self { config, state }
    }
}

/// Saves `network` into directory `dir` (created if needed): `config.json` +
/// `weights.bpk`, the same files `save_model` writes for the same model.
pub fn save_network<C: NetConfig>(network: &Network<C>, dir: &Path) -> Result<(), ModelFileError> {
    write_folder(dir, network.config(), &network.to_bytes()?)
}

/// Loads the network of `dir`, checking that the stored kind and configuration equal
/// `expected` (as `load_model`, without burn).
pub fn load_network<C: NetConfig>(dir: &Path, expected: &C) -> Result<Network<C>, ModelFileError> {
    let (stored, sum) = read_expected(dir, expected)?;
    let bytes = read_weights(dir, &stored, sum)?;
    network_from(dir, &stored, bytes)
}

/// Loads the network of `dir` with the configuration stored there.
pub fn load_network_any<C: NetConfig>(dir: &Path) -> Result<Network<C>, ModelFileError> {
    let (stored, sum) = read_config_of::<C>(dir)?;
    let bytes = read_weights(dir, &stored, sum)?;
    network_from(dir, &stored, bytes)
}

fn network_from<C: NetConfig>(
    dir: &Path,
    config: &C,
    bytes: Vec<u8>,
) -> Result<Network<C>, ModelFileError> {
    Network::from_bytes(config, bytes).map_err(|e| match e {
        ModelFileError::Record(m) => {
            ModelFileError::Record(format!("{}: {m}", dir.join(WEIGHTS_FILE).display()))
        }
        other => other,
    })
}
