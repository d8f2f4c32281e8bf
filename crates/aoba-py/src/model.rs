//! `aoba.load_model(dir)`: a model folder written by `aoba train` or
//! `aoba reproduce`, as its native engine. The `Model` is a callable (one
//! user's window of pilots and the query offsets in, the beam probabilities
//! out) and a predictor that `aoba.evaluate` runs under the protocol it was
//! trained for. Its weights come out under PyTorch's names and layouts
//! (`state_dict`, `save_safetensors`) with its configuration (`config`), for a
//! PyTorch re-implementation (`examples/python/aoba_torch.py`).

use crate::errors::{value_error, OrPy};
use crate::numpy_in::{checked_values, f32_array};
use aoba_predict::bridge::{AnyModel, ModelDir, ProtocolFile};
use aoba_predict::{NamedTensor, NativeModel};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// A trained model (native engine) and the protocol it was trained for.
#[pyclass(frozen, module = "aoba")]
pub struct Model {
    pub(crate) dir: PathBuf,
    pub(crate) native: NativeModel,
    pub(crate) protocol: ProtocolFile,
    pub(crate) kind: &'static str,
    /// The weights under PyTorch's names and layouts ([`torch_tensors`]).
    tensors: Vec<NamedTensor>,
    /// The `config` object of `config.json`.
    config: serde_json::Value,
}

/// Load the model folder `dir` (`config.json`, `weights.bpk`, `protocol.json`).
#[pyfunction]
pub fn load_model(py: Python<'_>, dir: PathBuf) -> PyResult<Model> {
    if !dir.is_dir() {
        return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
            "{}: no such model folder (`aoba train --out DIR` writes one)",
            dir.display()
        )));
    }
    py.detach(|| -> anyhow::Result<Model> {
        let loaded = ModelDir::load(&dir)
            .map_err(anyhow::Error::from)
            .map_err(|e| e.context(format!("loading the model in {}", dir.display())))?;
        let kind = loaded.model.kind();
        let native = loaded.model.native()?;
        let (tensors, config) = match &loaded.model {
            AnyModel::OdeLstm(m) => (m.tensors(), serde_json::to_value(m.config())?),
            AnyModel::Lstm(m) => (m.tensors(), serde_json::to_value(m.config())?),
        };
        Ok(Model {
            dir,
            native,
            protocol: loaded.protocol,
            kind,
            tensors: torch_tensors(tensors),
            config,
        })
    })
    .or_py()
}

#[pymethods]
impl Model {
    /// Beam probabilities `[K, beams]` at the `K` query offsets `taus`
    /// (fractions of the period after the last pilot, increasing) from one
    /// user's window `pilots` (`[channels, P, beams]`, as a `View` holds it).
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        pilots: &Bound<'py, PyAny>,
        taus: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (c, b) = (self.native.in_channels(), self.native.num_beams());
        let a = f32_array(pilots, "pilots")?;
        let p = a.shape().get(1).copied().unwrap_or(0);
        let values = checked_values(&a, "pilots", &[Some(c), None, Some(b)])?;
        let offsets = checked_values(&f32_array(taus, "taus")?, "taus", &[None])?;
        let native = self.native.clone();
        let prediction = py.detach(|| native.predict(&values, p, &offsets)).or_py()?;
        let flat: Vec<f32> = prediction.probabilities.concat();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([offsets.len(), b])?
            .into_any())
    }

    /// `ode_lstm` or `lstm_baseline`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// Beams per pilot the model takes (S when tracking, Q when scanning).
    #[getter]
    fn beams(&self) -> usize {
        self.native.num_beams()
    }

    /// Input channels per beam (2: real and imaginary part).
    #[getter]
    fn channels(&self) -> usize {
        self.native.in_channels()
    }

    /// The folder it was loaded from.
    #[getter]
    fn dir(&self) -> PathBuf {
        self.dir.clone()
    }

    /// Its `protocol.json` (the view, the aligner, the switching rule, ...) as a dict.
    #[getter]
    fn protocol<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.protocol).map_err(|e| value_error(e.to_string()))?;
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The model's configuration as a dict: the `config` object of its
    /// `config.json` (`extractor`: `num_beams`, `in_channels`, `conv_channels`,
    /// `kernel`, `stride`, `padding`, `input_norm`, `conv_norm`, `bn_epsilon`,
    /// `bn_momentum`, `pooling`; `hidden_size`, `dropout` and, for an
    /// `ode_lstm`, `ode_hidden_size`, `solver`, `sub_steps`, `pilot_skip`,
    /// `bump_head`, `anchored`). With `kind` it is all it takes to build the
    /// network (`aoba_torch.build(model.kind, model.config())`).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.config).map_err(|e| value_error(e.to_string()))?;
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The weights as a dict of float32 numpy arrays named and laid out as
    /// PyTorch modules hold them, for `torch_module.load_state_dict`
    /// (`{k: torch.from_numpy(v) for k, v in model.state_dict().items()}`):
    /// the trained parameters and BatchNorm running statistics as they are
    /// (no BatchNorm folded). The names follow burn's module tree (the model's
    /// `weights.bpk`); what differs from burn is mapped so:
    ///
    /// - `extractor.input_norm.*` and `extractor.norms.{i}.*` (`BatchNorm2d`):
    ///   `weight`, `bias` (burn's `gamma`, `beta`), `running_mean`,
    ///   `running_var` `[channels]` (burn's running variance is of the biased
    ///   batch variance; no `num_batches_tracked`: PyTorch fills it in).
    /// - `extractor.convs.{i}.weight` `[out, in, 1, kernel]`, `.bias` `[out]`:
    ///   `Conv2d` with kernel `(1, kernel)`, stride `(1, stride)`, padding
    ///   `(0, padding)` over pilots `[N, channels, 1, beams]` (as burn's).
    /// - Linear layers (`extractor.project`, `ode.inner`, `ode.outer`, `head`,
    ///   `skip`, `bump.shift`): `weight` `[outputs, inputs]` (burn's
    ///   `[inputs, outputs]` transposed), `bias` `[outputs]`. `extractor.project`
    ///   takes the last conv map flattened channel-major (`[channels, width]`).
    /// - `lstm.weight_ih` `[4 hidden, features]`, `lstm.weight_hh`
    ///   `[4 hidden, hidden]`, `lstm.bias_ih` `[4 hidden]`, `lstm.bias_hh`
    ///   (zeros): `nn.LSTMCell`, gates i, f, g, o; burn's one fused
    ///   `lstm.gates` (`weight` `[features + hidden, 4 hidden]`, one bias) split.
    /// - Scalars `[1]`: `bump.log_kappa`, `bump.log_alpha`, `bump.gamma` and
    ///   `anchor` (ln tau0 of the anchor gate), as burn names them.
    ///
    /// `examples/python/aoba_torch.py` is a PyTorch module of both kinds with
    /// these names (and the forward pass: what each tensor does).
    fn state_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for t in &self.tensors {
            let a = PyArray1::from_slice(py, &t.values).reshape(t.shape.clone())?;
            dict.set_item(&t.name, a)?;
        }
        Ok(dict)
    }

    /// Writes the tensors of `state_dict()` to `path` as a safetensors file
    /// (atomically: a crash leaves the old file or none), its metadata the
    /// model's `kind` and `config` (JSON); `safetensors.torch.load_file(path)`
    /// reads it.
    fn save_safetensors(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let metadata = [
            ("format", "pt".to_string()),
            ("aoba_kind", self.kind.to_string()),
            ("aoba_config", self.config.to_string()),
        ];
        let bytes = safetensors_bytes(&self.tensors, &metadata);
        py.detach(|| write_file(&path, &bytes)).or_py()
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({}, {} beams, from {})",
            self.kind,
            self.native.num_beams(),
            self.dir.display()
        )
    }
}

/// burn's tensors of a network ([`aoba_predict::Network::tensors`]) under
/// PyTorch's names and layouts, as `Model::state_dict` documents them.
fn torch_tensors(burn: Vec<NamedTensor>) -> Vec<NamedTensor> {
    let tensor = |name: &str, shape: Vec<usize>, values: Vec<f32>| NamedTensor {
        name: name.to_string(),
        shape,
        values,
    };
    let mut out = Vec::with_capacity(burn.len() + 2);
    for t in burn {
        let norm =
            t.name.starts_with("extractor.input_norm.") || t.name.starts_with("extractor.norms.");
        if t.name == "lstm.gates.weight" {
            let cols = t.shape[1];
            let hidden = cols / 4;
            let features = t.shape[0] - hidden;
            let (wx, wh) = t.values.split_at(features * cols);
            out.push(tensor(
                "lstm.weight_ih",
                vec![cols, features],
                transpose(wx, features, cols),
            ));
            out.push(tensor(
                "lstm.weight_hh",
                vec![cols, hidden],
                transpose(wh, hidden, cols),
            ));
        } else if t.name == "lstm.gates.bias" {
            let zeros = vec![0.0; t.values.len()];
            out.push(tensor("lstm.bias_ih", t.shape.clone(), t.values));
            out.push(tensor("lstm.bias_hh", t.shape, zeros));
        } else if norm && (t.name.ends_with(".gamma") || t.name.ends_with(".beta")) {
            let (at, field) = t.name.rsplit_once('.').expect("a dotted name");
            let field = if field == "gamma" { "weight" } else { "bias" };
            out.push(tensor(&format!("{at}.{field}"), t.shape, t.values));
        } else if t.shape.len() == 2 && t.name.ends_with(".weight") {
            let (inputs, outputs) = (t.shape[0], t.shape[1]);
            let values = transpose(&t.values, inputs, outputs);
            out.push(tensor(&t.name, vec![outputs, inputs], values));
        } else {
            out.push(t);
        }
    }
    out
}

/// The `[rows, cols]` row-major matrix `m` transposed.
fn transpose(m: &[f32], rows: usize, cols: usize) -> Vec<f32> {
    (0..cols)
        .flat_map(|c| (0..rows).map(move |r| m[r * cols + c]))
        .collect()
}

/// A safetensors file of `tensors` (float32, little-endian, in their order)
/// with string `metadata`: the header's length (u64, little-endian), the JSON
/// header padded with spaces to a multiple of 8 bytes, the data.
fn safetensors_bytes(tensors: &[NamedTensor], metadata: &[(&str, String)]) -> Vec<u8> {
    let mut header = serde_json::Map::new();
    let meta: serde_json::Map<String, serde_json::Value> = metadata
        .iter()
        .map(|(k, v)| (k.to_string(), serde_json::Value::String(v.clone())))
        .collect();
    header.insert("__metadata__".into(), meta.into());
    let mut offset = 0usize;
    for t in tensors {
        let end = offset + 4 * t.values.len();
        header.insert(
            t.name.clone(),
            serde_json::json!({"dtype": "F32", "shape": t.shape, "data_offsets": [offset, end]}),
        );
        offset = end;
    }
    let mut json = serde_json::Value::Object(header).to_string().into_bytes();
    json.resize(json.len().div_ceil(8) * 8, b' ');
    let mut bytes = Vec::with_capacity(8 + json.len() + offset);
    bytes.extend_from_slice(&(json.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&json);
    for t in tensors {
        for v in &t.values {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    bytes
}

/// Writes `bytes` to `path` atomically, the error naming the file.
fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    aoba_channel::outdir::write_atomic(path, bytes).map_err(|e| {
        anyhow::Error::from(e).context(format!("writing the safetensors file {}", path.display()))
    })
}
