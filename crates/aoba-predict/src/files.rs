//! Model files: a directory holding the weights (`weights.bpk`, burnpack) and the
//! configuration (`config.json`, with the model kind and a format version).
//!
//! Loading against an expected configuration compares the stored one field by field and
//! fails with [`ModelFileError::ConfigMismatch`], which names every differing field.
//! Every file is written atomically (temporary file in the same directory, fsync, rename).

use crate::predictor::{BeamPredictor, PredictorConfig};
use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::fmt;
use std::path::{Path, PathBuf};

/// File name of the configuration inside a model directory.
pub const CONFIG_FILE: &str = "config.json";
/// File name of the weights inside a model directory.
pub const WEIGHTS_FILE: &str = "weights.bpk";
/// Version of the model directory layout.
pub const MODEL_FORMAT_VERSION: u32 = 1;

/// One field whose value differs between two configurations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldDiff {
    /// Dotted path of the field (`extractor.num_beams`, `extractor.conv_channels[1]`).
    pub path: String,
    /// Value expected by the caller (JSON), or `<absent>`.
    pub expected: String,
    /// Value found in the file (JSON), or `<absent>`.
    pub found: String,
}

impl fmt::Display for FieldDiff {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}`: expected {}, found {}",
            self.path, self.expected, self.found
        )
    }
}

/// Errors of model files (and of checkpoints, which reuse them).
#[derive(Debug)]
pub enum ModelFileError {
    /// Reading or writing a file failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A JSON document could not be parsed or did not have the expected shape.
    Json {
        /// The file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
    /// The weights could not be decoded or applied to the model.
    Record(String),
    /// The file holds another kind of model.
    KindMismatch {
        /// Kind the caller asked for.
        expected: String,
        /// Kind in the file.
        found: String,
    },
    /// The stored configuration differs from the expected one.
    ConfigMismatch(Vec<FieldDiff>),
    /// The stored configuration is invalid.
    InvalidConfig(String),
    /// The format version is not supported.
    Version(u32),
}

impl fmt::Display for ModelFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelFileError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            ModelFileError::Json { path, message } => write!(f, "{}: {message}", path.display()),
            ModelFileError::Record(m) => write!(f, "weights: {m}"),
            ModelFileError::KindMismatch { expected, found } => {
                write!(
                    f,
                    "model kind mismatch: expected `{expected}`, found `{found}`"
                )
            }
            ModelFileError::ConfigMismatch(diffs) => {
                write!(f, "model config mismatch in {} field(s): ", diffs.len())?;
                for (i, d) in diffs.iter().enumerate() {
                    if i > 0 {
                        write!(f, "; ")?;
                    }
                    write!(f, "{d}")?;
                }
                Ok(())
            }
            ModelFileError::InvalidConfig(m) => write!(f, "invalid stored config: {m}"),
            ModelFileError::Version(v) => write!(f, "unsupported format version {v}"),
        }
    }
}

impl std::error::Error for ModelFileError {}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ModelFileError + '_ {
    move |source| ModelFileError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory is written,
/// flushed to disk and renamed over `path`. A crash leaves either the old or the new file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ModelFileError> {
    use std::io::Write;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp).map_err(io_err(&tmp))?;
        f.write_all(bytes).map_err(io_err(&tmp))?;
        f.sync_all().map_err(io_err(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io_err(path))?;
    if let Ok(d) = std::fs::File::open(&dir) {
        let _ = d.sync_all(); // make the rename durable (best effort)
    }
    Ok(())
}

/// Field-by-field differences between two serialisable values (compared as JSON).
pub fn config_diff<C: Serialize>(expected: &C, found: &C) -> Vec<FieldDiff> {
    let e = serde_json::to_value(expected).unwrap_or(Value::Null);
    let f = serde_json::to_value(found).unwrap_or(Value::Null);
    let mut out = Vec::new();
    diff_values("", &e, &f, &mut out);
    out
}

/// Differences between two JSON values, appended to `out` with dotted paths.
pub fn diff_values(path: &str, expected: &Value, found: &Value, out: &mut Vec<FieldDiff>) {
    let show = |v: Option<&Value>| {
        v.map(|v| v.to_string())
            .unwrap_or_else(|| "<absent>".into())
    };
    match (expected, found) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => diff_values(&p, x, y, out),
                    (x, y) => out.push(FieldDiff {
                        path: p,
                        expected: show(x),
                        found: show(y),
                    }),
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                diff_values(&format!("{path}[{i}]"), x, y, out);
            }
        }
        (a, b) if a == b => {}
        (a, b) => out.push(FieldDiff {
            path: if path.is_empty() {
                "<root>".into()
            } else {
                path.into()
            },
            expected: a.to_string(),
            found: b.to_string(),
        }),
    }
}

#[derive(Serialize, Deserialize)]
struct ConfigFile {
    format_version: u32,
    kind: String,
    config: Value,
}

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
pub fn save_model<M: BeamPredictor>(model: &M, dir: &Path) -> Result<(), ModelFileError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let weights = model_to_bytes(model)?;
    write_atomic(&dir.join(WEIGHTS_FILE), &weights)?;
    let cfg = ConfigFile {
        format_version: MODEL_FORMAT_VERSION,
        kind: M::KIND.to_string(),
        config: serde_json::to_value(model.config()).expect("config serialises"),
    };
    let json = serde_json::to_vec_pretty(&cfg).expect("config serialises");
    write_atomic(&dir.join(CONFIG_FILE), &json)
}

fn read_config_file(dir: &Path) -> Result<(ConfigFile, PathBuf), ModelFileError> {
    let path = dir.join(CONFIG_FILE);
    let text = std::fs::read(&path).map_err(io_err(&path))?;
    let file: ConfigFile = serde_json::from_slice(&text).map_err(|e| ModelFileError::Json {
        path: path.clone(),
        message: e.to_string(),
    })?;
    if file.format_version != MODEL_FORMAT_VERSION {
        return Err(ModelFileError::Version(file.format_version));
    }
    Ok((file, path))
}

/// Reads the kind and configuration stored in a model directory.
pub fn read_model_config<C: PredictorConfig>(dir: &Path) -> Result<(String, C), ModelFileError> {
    let (file, path) = read_config_file(dir)?;
    let config: C = serde_json::from_value(file.config).map_err(|e| ModelFileError::Json {
        path,
        message: e.to_string(),
    })?;
    Ok((file.kind, config))
}

/// Reads the model kind stored in a model directory (`"ode_lstm"`, `"lstm_baseline"`).
pub fn read_model_kind(dir: &Path) -> Result<String, ModelFileError> {
    Ok(read_config_file(dir)?.0.kind)
}

fn read_config_of<M: BeamPredictor>(dir: &Path) -> Result<M::Config, ModelFileError> {
    let (file, path) = read_config_file(dir)?;
    if file.kind != M::KIND {
        return Err(ModelFileError::KindMismatch {
            expected: M::KIND.into(),
            found: file.kind,
        });
    }
    serde_json::from_value(file.config).map_err(|e| ModelFileError::Json {
        path,
        message: e.to_string(),
    })
}

/// Loads a model from `dir`, checking that the stored kind and configuration equal
/// `expected`; a difference is reported as [`ModelFileError::ConfigMismatch`].
pub fn load_model<M: BeamPredictor>(
    dir: &Path,
    expected: &M::Config,
    device: &Device,
) -> Result<M, ModelFileError> {
    let stored = read_config_of::<M>(dir)?;
    let diffs = config_diff(expected, &stored);
    if !diffs.is_empty() {
        return Err(ModelFileError::ConfigMismatch(diffs));
    }
    load_weights(dir, &stored, device)
}

/// Loads a model from `dir` using the configuration stored there.
pub fn load_model_any<M: BeamPredictor>(dir: &Path, device: &Device) -> Result<M, ModelFileError> {
    let stored = read_config_of::<M>(dir)?;
    load_weights(dir, &stored, device)
}

fn load_weights<C: PredictorConfig>(
    dir: &Path,
    config: &C,
    device: &Device,
) -> Result<C::Model, ModelFileError> {
    config.validate().map_err(ModelFileError::InvalidConfig)?;
    let path = dir.join(WEIGHTS_FILE);
    let bytes = std::fs::read(&path).map_err(io_err(&path))?;
    model_from_bytes(config.init(device), bytes)
}
