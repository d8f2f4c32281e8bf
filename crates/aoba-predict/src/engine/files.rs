//! Model files: a directory holding the weights (`weights.bpk`, burnpack) and the
//! configuration (`config.json`, with the model kind and a format version).
//!
//! Loading against an expected configuration compares the stored one field by field and
//! fails with [`ModelFileError::ConfigMismatch`], which names every differing field.
//! Every file is written atomically (temporary file in the same directory, fsync, rename).
//!
//! `config.json` records the size and CRC-32 of `weights.bpk` (written after the weights,
//! so a folder is complete once it exists); loading checks them and fails with
//! [`ModelFileError::Checksum`] naming `weights.bpk` when the weights were damaged.
//! Folders of format version 1 carry no checksum: they are refused with a message to
//! retrain ([`ModelFileError::Version`]) rather than trusted unchecked.
//!
//! Nothing is allocated before it is checked: `config.json` is read with a cap
//! ([`MAX_CONFIG_BYTES`]), its sizes are checked against their bounds
//! ([`ModelSpec::validate`]), and the weights the configuration implies are checked
//! against the length of `weights.bpk` and the length recorded for it before the file is
//! read (with a cap, [`MAX_WEIGHTS_BYTES`]) or a network is built.

use crate::spec::ModelSpec;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::fmt;
use std::path::{Path, PathBuf};

/// File name of the configuration inside a model directory.
pub const CONFIG_FILE: &str = "config.json";
/// File name of the weights inside a model directory.
pub const WEIGHTS_FILE: &str = "weights.bpk";
/// Most bytes of a model folder's `config.json` or `protocol.json`: 1 MiB (they are a
/// few KiB).
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;
/// Most bytes of a `weights.bpk`: 4 bytes for each of [`ModelSpec::MAX_STORED_VALUES`],
/// and 64 MiB for the container's metadata and alignment.
pub const MAX_WEIGHTS_BYTES: u64 = 4 * crate::spec::MAX_STORED_VALUES + (64 << 20);

/// Version of the model directory layout (2: `config.json` holds the weights' checksum).
pub const MODEL_FORMAT_VERSION: u32 = 2;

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

/// Errors of model files (a checkpoint's weights reuse them, see
/// [`crate::CheckpointError::Model`]). Each message already names its cause, so
/// none is also returned as [`std::error::Error::source`]: `{e:#}` prints it once.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    /// Reading or writing a file failed.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// A JSON document could not be parsed or did not have the expected shape.
    #[error("{}: {message}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
    /// The weights could not be decoded or applied to the model.
    #[error("weights: {0}")]
    Record(String),
    /// The file holds another kind of model.
    #[error("model kind mismatch: expected `{expected}`, found `{found}`")]
    KindMismatch {
        /// Kind the caller asked for.
        expected: String,
        /// Kind in the file.
        found: String,
    },
    /// The stored configuration differs from the expected one.
    #[error("model config mismatch in {} field(s): {}", .0.len(), join_diffs(.0))]
    ConfigMismatch(Vec<FieldDiff>),
    /// The stored configuration is invalid.
    #[error("invalid stored config: {0}")]
    InvalidConfig(String),
    /// The format version is not supported.
    #[error("{}", version_message(*.0))]
    Version(u32),
    /// A file's contents do not match the checksum recorded for it.
    #[error(
        "{}: checksum mismatch (recorded crc32 {stored:08x}, the file has {found:08x}): \
         the file is damaged; {remedy}",
        path.display()
    )]
    Checksum {
        /// The damaged file.
        path: PathBuf,
        /// CRC-32 recorded when it was written.
        stored: u32,
        /// CRC-32 of what is there now.
        found: u32,
        /// What to do about it.
        remedy: &'static str,
    },
    /// A setting in a file is out of its range.
    #[error("{}: `{field}` = {value}: allowed {allowed}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The setting, e.g. `aligner.switching.every`.
        field: String,
        /// Its value.
        value: String,
        /// The allowed values.
        allowed: String,
    },
    /// `weights.bpk` is smaller than the weights its `config.json` describes.
    #[error(
        "{}: {found} bytes, but the model of config.json holds {values} weights, \
         {least} bytes at least: the two files do not belong together; {remedy}",
        path.display()
    )]
    WeightsTooSmall {
        /// The weights file.
        path: PathBuf,
        /// Its length.
        found: u64,
        /// The values the configuration's model holds.
        values: u64,
        /// The least length those take (4 bytes each).
        least: u64,
        /// What to do about it.
        remedy: &'static str,
    },
    /// A file is shorter (or longer) than recorded.
    #[error(
        "{}: {found} bytes where {expected} were written: the file is truncated or damaged; \
         {remedy}",
        path.display()
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Bytes expected.
        expected: u64,
        /// Bytes found.
        found: u64,
        /// What to do about it.
        remedy: &'static str,
    },
}

/// Differing fields (of a [`ModelFileError::ConfigMismatch`], a checkpoint or a
/// protocol file of another run), `; `-separated.
pub(crate) fn join_diffs(diffs: &[FieldDiff]) -> String {
    diffs
        .iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join("; ")
}

/// The message of [`ModelFileError::Version`].
fn version_message(v: u32) -> String {
    if v == 1 {
        "model format version 1 (written by an older aoba, without a checksum of the \
         weights) is no longer read: retrain the model with `aoba train`"
            .into()
    } else {
        format!("unsupported format version {v}")
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ModelFileError + '_ {
    move |cause| ModelFileError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

/// Writes `bytes` to `path` through aoba-channel's one atomic writer
/// ([`aoba_channel::outdir::write_atomic`]): a synced temporary sibling renamed over
/// `path`, then the folder synced. A crash leaves either the old or the new file (and at
/// most a temporary file that the next run's [`aoba_channel::outdir::remove_stale_temps`]
/// removes).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ModelFileError> {
    aoba_channel::outdir::write_atomic(path, bytes).map_err(|e| ModelFileError::Io {
        path: e.path,
        cause: e.error,
    })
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
    /// Size and CRC-32 of `weights.bpk` (absent in format version 1).
    #[serde(default)]
    weights: Option<FileSum>,
}

/// Size and CRC-32 of a file, as recorded beside it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileSum {
    /// Length in bytes.
    pub bytes: u64,
    /// CRC-32 (IEEE) of the contents.
    pub crc32: u32,
}

impl FileSum {
    /// The size and checksum of `bytes`.
    pub fn of(bytes: &[u8]) -> Self {
        Self {
            bytes: bytes.len() as u64,
            crc32: crc32fast::hash(bytes),
        }
    }

    /// Checks `bytes`, read from `path`, against this record; `remedy` tells the user
    /// what to do when they differ.
    pub fn check(
        &self,
        path: &Path,
        bytes: &[u8],
        remedy: &'static str,
    ) -> Result<(), ModelFileError> {
        let found = Self::of(bytes);
        if found.bytes != self.bytes {
            return Err(ModelFileError::Truncated {
                path: path.to_path_buf(),
                expected: self.bytes,
                found: found.bytes,
                remedy,
            });
        }
        if found.crc32 != self.crc32 {
            return Err(ModelFileError::Checksum {
                path: path.to_path_buf(),
                stored: self.crc32,
                found: found.crc32,
                remedy,
            });
        }
        Ok(())
    }
}

/// What to do about a damaged `weights.bpk`.
const RETRAIN: &str = "retrain the model (`aoba train`) or restore the folder from a copy";

/// Writes `weights`, then `config.json` with their checksum (so a folder is complete
/// once `config.json` exists).
pub(crate) fn write_folder<C: ModelSpec>(
    dir: &Path,
    config: &C,
    weights: &[u8],
) -> Result<(), ModelFileError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    write_atomic(&dir.join(WEIGHTS_FILE), weights)?;
    let cfg = ConfigFile {
        format_version: MODEL_FORMAT_VERSION,
        kind: C::KIND.to_string(),
        config: serde_json::to_value(config).expect("config serialises"),
        weights: Some(FileSum::of(weights)),
    };
    let json = serde_json::to_vec_pretty(&cfg).expect("config serialises");
    write_atomic(&dir.join(CONFIG_FILE), &json)
}

fn read_config_file(dir: &Path) -> Result<(ConfigFile, PathBuf), ModelFileError> {
    let path = dir.join(CONFIG_FILE);
    let text = aoba_channel::limits::read_capped(&path, MAX_CONFIG_BYTES, "model configuration")
        .map_err(io_err(&path))?;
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
pub fn read_model_config<C: ModelSpec>(dir: &Path) -> Result<(String, C), ModelFileError> {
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

pub(crate) fn read_config_of<C: ModelSpec>(
    dir: &Path,
) -> Result<(C, Option<FileSum>), ModelFileError> {
    let (file, path) = read_config_file(dir)?;
    if file.kind != C::KIND {
        return Err(ModelFileError::KindMismatch {
            expected: C::KIND.into(),
            found: file.kind,
        });
    }
    let config = serde_json::from_value(file.config).map_err(|e| ModelFileError::Json {
        path,
        message: e.to_string(),
    })?;
    Ok((config, file.weights))
}

/// The stored configuration of `dir`, checked to equal `expected`; a difference is
/// reported as [`ModelFileError::ConfigMismatch`].
pub(crate) fn read_expected<C: ModelSpec>(
    dir: &Path,
    expected: &C,
) -> Result<(C, Option<FileSum>), ModelFileError> {
    let (stored, sum) = read_config_of::<C>(dir)?;
    let diffs = config_diff(expected, &stored);
    if !diffs.is_empty() {
        return Err(ModelFileError::ConfigMismatch(diffs));
    }
    Ok((stored, sum))
}

/// `weights.bpk` of `dir`, checked against the size and CRC-32 recorded in its
/// `config.json`, for a valid stored `config`.
pub(crate) fn read_weights<C: ModelSpec>(
    dir: &Path,
    config: &C,
    sum: Option<FileSum>,
) -> Result<Vec<u8>, ModelFileError> {
    config.validate().map_err(|m| {
        ModelFileError::InvalidConfig(format!("{}: {m}", dir.join(CONFIG_FILE).display()))
    })?;
    let path = dir.join(WEIGHTS_FILE);
    // Format 2 always records the sum (read_config_file refuses other versions).
    let sum = sum.ok_or_else(|| ModelFileError::Json {
        path: dir.join(CONFIG_FILE),
        message: "no `weights` checksum recorded: retrain the model".into(),
    })?;
    // The lengths first: what the configuration implies, what was recorded, what is
    // there; only then is the file read (never more than the limit).
    let found = std::fs::metadata(&path).map_err(io_err(&path))?.len();
    if found != sum.bytes {
        return Err(ModelFileError::Truncated {
            path,
            expected: sum.bytes,
            found,
            remedy: RETRAIN,
        });
    }
    let values = config.stored_values();
    let least = values.saturating_mul(4);
    if found < least {
        return Err(ModelFileError::WeightsTooSmall {
            path,
            found,
            values,
            least,
            remedy: RETRAIN,
        });
    }
    let bytes = aoba_channel::limits::read_capped(&path, MAX_WEIGHTS_BYTES, "weights file")
        .map_err(io_err(&path))?;
    sum.check(&path, &bytes, RETRAIN)?;
    Ok(bytes)
}
