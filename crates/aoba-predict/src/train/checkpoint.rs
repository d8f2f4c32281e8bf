//! The training checkpoint (`checkpoint.bin`): its framing — the magic `AOBACKP3`,
//! length-prefixed parts (metadata, weights, optimizer state, best weights), then the
//! CRC-32 of everything before it — and its metadata. A flipped byte is
//! [`CheckpointError::Checksum`], a short or overlong file [`CheckpointError::Truncated`],
//! both naming the file. The trainer ([`crate::Trainer`]) fills and reads the parts.

use super::config::TrainConfig;
use super::errors::CheckpointError;
use super::state::TrainState;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file name of a training checkpoint inside a model folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// Layout 3: layout 2 (four parts) and a CRC-32 trailer.
const MAGIC: &[u8; 8] = b"AOBACKP3";
/// Older layouts, without a checksum; refused.
const OLD_MAGICS: [&[u8; 8]; 2] = [b"AOBACKP1", b"AOBACKP2"];
/// Number of parts of a checkpoint.
pub(crate) const PARTS: usize = 4;

/// The first part of a checkpoint: what the run was and where it stands.
#[derive(Serialize, Deserialize)]
pub(crate) struct CheckpointMeta {
    pub(crate) kind: String,
    pub(crate) model_config: serde_json::Value,
    pub(crate) train_config: TrainConfig,
    pub(crate) state: TrainState,
    /// The caller's description of what else shaped the run (data, protocol, batch
    /// size); a resumed run must give the same.
    #[serde(default)]
    pub(crate) context: serde_json::Value,
}

/// The checkpoint file of `parts`.
pub(crate) fn encode(parts: [&[u8]; PARTS]) -> Vec<u8> {
    let len: usize = parts.iter().map(|p| 8 + p.len()).sum();
    let mut out = Vec::with_capacity(MAGIC.len() + len + 4);
    out.extend_from_slice(MAGIC);
    for part in parts {
        out.extend_from_slice(&(part.len() as u64).to_le_bytes());
        out.extend_from_slice(part);
    }
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

fn bad(path: &Path, message: &str) -> CheckpointError {
    CheckpointError::NotCheckpoint {
        path: path.to_path_buf(),
        reason: message.to_string(),
    }
}

fn truncated(path: &Path, expected: u64, found: usize) -> CheckpointError {
    CheckpointError::Truncated {
        path: path.to_path_buf(),
        expected,
        found: found as u64,
    }
}

/// Reads the checkpoint file at `path` whole.
pub(crate) fn read(path: &Path) -> Result<Vec<u8>, CheckpointError> {
    std::fs::read(path).map_err(|cause| CheckpointError::Io {
        path: path.to_path_buf(),
        cause,
    })
}

/// The parts of the checkpoint `bytes` read from `path`, checked whole.
pub(crate) fn decode(path: &Path, bytes: &[u8]) -> Result<Vec<Vec<u8>>, CheckpointError> {
    match bytes.get(..MAGIC.len()) {
        Some(m) if m == MAGIC => {}
        Some(m) if OLD_MAGICS.iter().any(|o| m == *o) => {
            return Err(bad(
                path,
                "a checkpoint of an older aoba (no checksum): delete it to train afresh",
            ))
        }
        _ if bytes.len() < MAGIC.len() && MAGIC.starts_with(bytes) => {
            return Err(truncated(path, (MAGIC.len() + 4) as u64, bytes.len()))
        }
        _ => return Err(bad(path, "not an aoba checkpoint (bad magic)")),
    }
    let mut parts = Vec::with_capacity(PARTS);
    let mut pos = MAGIC.len();
    for _ in 0..PARTS {
        let len_bytes: [u8; 8] = bytes
            .get(pos..pos + 8)
            .and_then(|s| s.try_into().ok())
            .ok_or_else(|| truncated(path, (pos + 8 + 4) as u64, bytes.len()))?;
        let len = u64::from_le_bytes(len_bytes);
        pos += 8;
        let end = usize::try_from(len)
            .ok()
            .and_then(|l| pos.checked_add(l))
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| truncated(path, pos as u64 + len + 4, bytes.len()))?;
        parts.push(bytes[pos..end].to_vec());
        pos = end;
    }
    if bytes.len() != pos + 4 {
        return Err(truncated(path, (pos + 4) as u64, bytes.len()));
    }
    let stored = u32::from_le_bytes(bytes[pos..].try_into().expect("4 bytes"));
    let found = crc32fast::hash(&bytes[..pos]);
    if stored != found {
        return Err(CheckpointError::Checksum {
            path: path.to_path_buf(),
            stored,
            found,
        });
    }
    Ok(parts)
}

/// Reads the checkpoint at `path` and checks its framing and checksum, without
/// building a model: a cheap test of a file before a run spends time on data.
pub fn check_checkpoint_file(path: &Path) -> Result<(), CheckpointError> {
    decode(path, &read(path)?).map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_flipped_byte_and_every_cut_is_caught() {
        let path = Path::new("checkpoint.bin");
        let file = encode([b"meta", b"weights", b"", b"best"]);
        assert_eq!(
            decode(path, &file).unwrap(),
            vec![
                b"meta".to_vec(),
                b"weights".to_vec(),
                vec![],
                b"best".to_vec()
            ]
        );
        for i in 0..file.len() {
            let mut f = file.clone();
            f[i] ^= 0x10;
            let err = decode(path, &f).unwrap_err();
            assert!(
                matches!(
                    err,
                    CheckpointError::NotCheckpoint { .. }
                        | CheckpointError::Truncated { .. }
                        | CheckpointError::Checksum { .. }
                ),
                "flip at {i}: {err}"
            );
            assert!(err.to_string().contains("checkpoint.bin"), "{err}");
        }
        for n in 0..file.len() {
            let err = decode(path, &file[..n]).unwrap_err();
            assert!(
                matches!(err, CheckpointError::Truncated { .. }),
                "cut at {n}: {err}"
            );
        }
    }
}
