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

/// One tensor of a [`Network`]'s weights ([`Network::tensors`]).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedTensor {
    /// burn's name, e.g. `extractor.convs.0.weight`, `lstm.gates.bias`.
    pub name: String,
    /// Its shape.
    pub shape: Vec<usize>,
    /// Its values, row-major (`shape`'s product of them).
    pub values: Vec<f32>,
}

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

    /// Every tensor of the weights (parameters and BatchNorm running statistics) as
    /// `weights.bpk` holds it, in the file's order: burn's name (the path in the module
    /// tree), shape and values, read from the network as it is (nothing folded).
    ///
    /// burn's layouts: a Linear's `weight` is `[inputs, outputs]` (PyTorch's transposed);
    /// a convolution's `[out, in, 1, kernel]` (PyTorch's `Conv2d`); a BatchNorm has
    /// `gamma`, `beta`, `running_mean`, `running_var` (the variance biased); the LSTM
    /// cell is one fused Linear `lstm.gates` over `[features + hidden]` to `4 hidden`,
    /// gates in PyTorch's order i, f, g, o, with the one bias.
    pub fn tensors(&self) -> Vec<NamedTensor> {
        self.state
            .burnpack_tensors()
            .into_iter()
            .map(|(name, shape, values, _)| NamedTensor {
                name,
                shape,
                values,
            })
            .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LstmBaselineConfig, OdeLstmConfig};

    fn total<C: NetConfig>(n: &Network<C>) -> usize {
        let running: usize = n
            .state
            .running
            .iter()
            .map(|r| r.mean.len() + r.var.len())
            .sum();
        n.state.params.data.len() + running
    }

    #[test]
    fn tensors_hold_every_value_once_under_burn_names() {
        let net = Network::init(&OdeLstmConfig::tracking_refined(), 3).unwrap();
        let t = net.tensors();
        for x in &t {
            assert_eq!(
                x.shape.iter().product::<usize>(),
                x.values.len(),
                "{}",
                x.name
            );
        }
        assert_eq!(t.iter().map(|x| x.values.len()).sum::<usize>(), total(&net));
        let names: std::collections::BTreeSet<_> = t.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(names.len(), t.len());
        let gates = t.iter().find(|x| x.name == "lstm.gates.weight").unwrap();
        assert_eq!(gates.shape, vec![64 + 64, 4 * 64]);
        let first = t
            .iter()
            .find(|x| x.name == "extractor.convs.0.weight")
            .unwrap();
        assert_eq!(first.shape, vec![32, 5, 1, 3]);
        for name in ["skip.weight", "bump.log_kappa", "anchor", "ode.inner.bias"] {
            assert!(names.contains(name), "{name}");
        }
        let kappa = t.iter().find(|x| x.name == "bump.log_kappa").unwrap();
        assert_eq!(kappa.values, vec![crate::spec::bump::INITIAL_LOG_KAPPA]);
        let lstm = Network::init(&LstmBaselineConfig::tracking(), 3).unwrap();
        let t = lstm.tensors();
        assert_eq!(
            t.iter().map(|x| x.values.len()).sum::<usize>(),
            total(&lstm)
        );
        assert!(t.iter().all(|x| !x.name.starts_with("ode.")));
        assert_eq!(t[0].name, "extractor.input_norm.gamma");
    }
}
