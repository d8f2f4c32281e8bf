//! Memory before a job: the bytes a data set's generation needs, estimated from its
//! spec ([`dataset_memory_estimate`]), the memory this process may still take
//! ([`available_memory`]: `MemAvailable` of `/proc/meminfo`, and the address-space
//! limit `ulimit -v` sets, read from `/proc/self/limits`, less what the process maps
//! already), and the check that refuses a job whose estimate exceeds it
//! ([`check_memory`]), with a message giving both. Other crates call the same check
//! before their own large arrays (training samples: [`training_samples_estimate`]).

use crate::error::{DatasetError, Result};
use crate::spec::DatasetSpec;
use std::fmt;

/// Bytes one trajectory holds besides its arrays (the sample's own fields and its
/// vectors' headers, with allocator slack).
const TRAJECTORY_OVERHEAD: u128 = 512;
/// Bytes per instant of the per-instant arrays of a trajectory: time and offset
/// (f64), position (3 x f64), best beam (u16), path count, line of sight and its
/// blockage (one byte each).
const PER_INSTANT: u128 = 8 + 8 + 24 + 2 + 1 + 1 + 1;

/// How much memory this process may still take, and where the figure comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AvailableMemory {
    /// Bytes.
    pub bytes: u64,
    /// What bounds it.
    pub source: MemorySource,
}

/// What bounds the available memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemorySource {
    /// `MemAvailable` of `/proc/meminfo`.
    MemAvailable,
    /// The address-space limit (`ulimit -v`, `RLIMIT_AS`) less what is mapped.
    AddressSpaceLimit,
}

impl fmt::Display for MemorySource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::MemAvailable => "MemAvailable of /proc/meminfo",
            Self::AddressSpaceLimit => {
                "the address-space limit (ulimit -v) less what this process maps"
            }
        })
    }
}

/// Bytes as short text: `1.5 GB`, `340.0 MB`, `12 KB`.
pub fn show_bytes(bytes: u128) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{} KB", bytes.div_ceil(1000))
    }
}

/// The bytes generating the set of `spec` needs at its peak: every trajectory's
/// samples (`trajectories x periods x instants` instants of 45 bytes and
/// `beams` gains of 4 bytes, plus `periods x beams` pilots of 2 x 4 bytes and a noise
/// variance per period), and, while it is written, the largest array the `.npz`
/// writer builds from them (the beam gains, or the positions when there are few
/// beams). Saturates rather than overflows.
pub fn dataset_memory_estimate(spec: &DatasetSpec) -> u128 {
    let n = spec.trajectories as u128;
    let (p, i, q) = (
        spec.periods as u128,
        spec.instants_per_period() as u128,
        spec.beams as u128,
    );
    let instants = p.saturating_mul(i);
    let per_trajectory = TRAJECTORY_OVERHEAD
        .saturating_add(instants.saturating_mul(PER_INSTANT + 4 * q))
        .saturating_add(p.saturating_mul(8 * q + 8));
    let held = n.saturating_mul(per_trajectory);
    let largest_array = n.saturating_mul(instants).saturating_mul((4 * q).max(24));
    held.saturating_add(largest_array)
}

/// Bytes of the npy header and zip entry framing allowed per `.npz` member.
const MEMBER_FRAMING: u128 = 512;
/// Bytes allowed for the `spec_json` member (the spec and the channel source).
const SPEC_JSON_BYTES: u128 = 64 << 10;

/// The bytes of the `.npz` members of `spec`'s set, uncompressed (what
/// `write_npz` writes without compression, and what `read_npz` holds once every
/// member is read): per instant positions (3 x f64), time, offset (f64) and best
/// beam (i64), the beam gains (`beams` x f32), path count, line of sight and its
/// blockage (a byte each); per period the pilots (2 x `beams` x f32) and the noise
/// variance (f64); per trajectory speed, acceleration and heading (f64); plus
/// 64 KiB for `spec_json` and 512 bytes of framing per member. Saturates rather than
/// overflows.
pub fn npz_bytes_estimate(spec: &DatasetSpec) -> u128 {
    let n = spec.trajectories as u128;
    let (p, i, q) = (
        spec.periods as u128,
        spec.instants_per_period() as u128,
        spec.beams as u128,
    );
    let per_instant = (24 + 8 + 8 + 8 + 3u128).saturating_add(q.saturating_mul(4));
    let per_period = q.saturating_mul(8).saturating_add(8);
    let per_trajectory = p
        .saturating_mul(i)
        .saturating_mul(per_instant)
        .saturating_add(p.saturating_mul(per_period))
        .saturating_add(24);
    n.saturating_mul(per_trajectory)
        .saturating_add(SPEC_JSON_BYTES)
        .saturating_add(16 * MEMBER_FRAMING)
}

/// The bytes reading `spec`'s set from its `.npz` file takes at its peak: every
/// member's array ([`npz_bytes_estimate`]), held until the trajectories are cut from
/// them, and the set they are cut into with the raw bytes of the largest member
/// while it is decoded ([`dataset_memory_estimate`]).
pub fn npz_read_estimate(spec: &DatasetSpec) -> u128 {
    npz_bytes_estimate(spec).saturating_add(dataset_memory_estimate(spec))
}

/// The bytes the training samples of `spec`'s set take at their peak, for a model
/// that sees `channels` input channels of `view_beams` beams, as aoba-predict's
/// `WindowSamples` holds them: per trajectory `channels x periods x view_beams`
/// pilots (f32), `periods x view_beams` window beams (usize), `periods x queries`
/// offsets (f32), labels (i64) and best beams (usize), and `periods x queries x
/// view_beams` true gains (f32), held twice while the per-trajectory rows are
/// joined into one array; and per trajectory its index, its switching rule and its
/// place in the batch source's order (8 + 16 + 8 bytes; the batch source takes the
/// pilots, offsets and labels over without copying them). What a trainer adds to the set itself
/// ([`dataset_memory_estimate`]); check it with [`check_memory`] before the
/// samples are built.
pub fn training_samples_estimate(spec: &DatasetSpec, channels: usize, view_beams: usize) -> u128 {
    let n = spec.trajectories as u128;
    let p = spec.periods as u128;
    let k = spec.queries.count() as u128;
    let s = view_beams as u128;
    let pilots = (channels as u128)
        .saturating_mul(p)
        .saturating_mul(s)
        .saturating_mul(4);
    let window_beams = p.saturating_mul(s).saturating_mul(8);
    let queries = p.saturating_mul(k).saturating_mul(4 + 8 + 8);
    let gains = p.saturating_mul(k).saturating_mul(s).saturating_mul(4);
    n.saturating_mul(
        pilots
            .saturating_add(window_beams)
            .saturating_add(queries)
            .saturating_add(gains),
    )
    .saturating_mul(2)
    .saturating_add(n.saturating_mul(8 + 16 + 8))
}

/// `MemAvailable` of a `/proc/meminfo` text, in bytes.
pub fn parse_mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let mut words = line.split_whitespace().skip(1);
    let value: u64 = words.next()?.parse().ok()?;
    match words.next() {
        Some("kB") => value.checked_mul(1024),
        None => Some(value),
        Some(_) => None,
    }
}

/// The soft address-space limit of a `/proc/self/limits` text, in bytes (`None`
/// when unlimited or absent).
pub fn parse_address_space_limit(limits: &str) -> Option<u64> {
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft = line["Max address space".len()..]
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

/// `VmSize` of a `/proc/self/status` text (what the process maps), in bytes.
pub fn parse_vm_size(status: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with("VmSize:"))?;
    let value: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    value.checked_mul(1024)
}

/// The memory this process may still take: the smaller of `MemAvailable` and the
/// address-space limit less what is mapped; `None` where neither can be read (not
/// Linux).
pub fn available_memory() -> Option<AvailableMemory> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let mem = read("/proc/meminfo")
        .as_deref()
        .and_then(parse_mem_available)
        .map(|bytes| AvailableMemory {
            bytes,
            source: MemorySource::MemAvailable,
        });
    let limit = read("/proc/self/limits")
        .as_deref()
        .and_then(parse_address_space_limit)
        .map(|limit| {
            let mapped = read("/proc/self/status")
                .as_deref()
                .and_then(parse_vm_size)
                .unwrap_or(0);
            AvailableMemory {
                bytes: limit.saturating_sub(mapped),
                source: MemorySource::AddressSpaceLimit,
            }
        });
    match (mem, limit) {
        (Some(m), Some(l)) => Some(if l.bytes < m.bytes { l } else { m }),
        (m, l) => m.or(l),
    }
}

/// `Ok` when `needed` bytes fit in `available` (or nothing is known of it), else
/// [`DatasetError::Memory`] naming `what`, the estimate, the memory and `remedy`.
pub fn check_memory_against(
    what: &str,
    needed: u128,
    available: Option<AvailableMemory>,
    remedy: &str,
) -> Result<()> {
    match available {
        Some(a) if needed > a.bytes as u128 => Err(DatasetError::Memory {
            what: what.to_string(),
            needed: show_bytes(needed),
            available: show_bytes(a.bytes as u128),
            basis: a.source.to_string(),
            remedy: remedy.to_string(),
        }),
        _ => Ok(()),
    }
}

/// [`check_memory_against`] the memory available now.
pub fn check_memory(what: &str, needed: u128, remedy: &str) -> Result<()> {
    check_memory_against(what, needed, available_memory(), remedy)
}

/// Refuses the generation of `spec`'s set when its estimate exceeds the memory
/// available now.
pub fn check_dataset_memory(spec: &DatasetSpec) -> Result<()> {
    let what = format!(
        "the {} set of {} trajectories x {} periods x {} instants x {} beams",
        format!("{:?}", spec.kind).to_lowercase(),
        spec.trajectories,
        spec.periods,
        spec.instants_per_period(),
        spec.beams
    );
    check_memory(
        &what,
        dataset_memory_estimate(spec),
        "generate fewer trajectories (--trajectories) or periods (--periods), or free memory",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proc_files_are_parsed() {
        let meminfo =
            "MemTotal:       32000000 kB\nMemFree:  100 kB\nMemAvailable:   22960896 kB\n";
        assert_eq!(parse_mem_available(meminfo), Some(22_960_896 * 1024));
        assert_eq!(parse_mem_available("MemTotal: 5 kB\n"), None);
        let limits = "Limit                     Soft Limit           Hard Limit           Units     \n\
                      Max data size             unlimited            unlimited            bytes     \n\
                      Max address space         614400000            unlimited            bytes     \n";
        assert_eq!(parse_address_space_limit(limits), Some(614_400_000));
        let unlimited =
            "Max address space         unlimited            unlimited            bytes     \n";
        assert_eq!(parse_address_space_limit(unlimited), None);
        assert_eq!(
            parse_vm_size("Name: aoba\nVmSize:\t  123456 kB\n"),
            Some(123_456 * 1024)
        );
    }

    #[test]
    fn a_job_larger_than_the_memory_is_refused_with_both_figures() {
        let available = Some(AvailableMemory {
            bytes: 600_000_000,
            source: MemorySource::AddressSpaceLimit,
        });
        let e = check_memory_against("the test set", 42_000_000_000, available, "do less")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "the test set needs about 42.0 GB of memory, more than the 600.0 MB available \
             (the address-space limit (ulimit -v) less what this process maps): do less"
        );
        assert!(check_memory_against("x", 600_000_000, available, "").is_ok());
        assert!(check_memory_against("x", u128::MAX, None, "").is_ok());
        assert_eq!(show_bytes(1500), "2 KB");
    }

    #[test]
    fn training_samples_count_every_array_twice() {
        let mut spec = DatasetSpec::new(crate::DatasetKind::Train, 20.0, 1);
        spec.trajectories = 100;
        // 10 periods of 9 queries; 5 channels of 11 beams: pilots (f32), window
        // beams (usize), offsets (f32) + labels (i64) + best beams (usize), gains (f32).
        let one = 5 * 10 * 11 * 4 + 10 * 11 * 8 + 10 * 9 * 20 + 10 * 9 * 11 * 4;
        assert_eq!(
            training_samples_estimate(&spec, 5, 11),
            2 * 100 * one + 100 * 32
        );
        spec.trajectories = usize::MAX;
        assert!(training_samples_estimate(&spec, usize::MAX, usize::MAX) > 0);
    }
}
