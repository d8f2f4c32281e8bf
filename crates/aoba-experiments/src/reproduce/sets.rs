//! The test sets of `reproduce`: 1 s and 4 s per speed, generated once and
//! cached under a key of everything that shaped them (the [`Setting`] and the
//! spec).

use super::config::ReproduceConfig;
use crate::cache_key::cache_key;
use crate::setting::Setting;
use anyhow::Result;
use aoba_dataset::{read_npz, write_npz};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use std::path::{Path, PathBuf};

fn set_seed(cfg: &ReproduceConfig, kind: DatasetKind, speed: f64) -> u64 {
    cfg.seed * 1000 + (speed * 10.0) as u64 + if kind == DatasetKind::Long { 500 } else { 0 }
}

/// Where [`test_set`] caches the set of `spec` in `cache`: the file name carries
/// the [`cache_key`] of the setting and spec, so a set made from another source
/// (scene, base station, DeepMIMO folder) or spec is never reused.
pub fn test_set_path(setting: &Setting, spec: &DatasetSpec, cache: &Path) -> PathBuf {
    cache.join(format!(
        "{}_{}mps_{}_{}.npz",
        spec.kind,
        spec.speeds_mps.first().copied().unwrap_or(f64::NAN),
        spec.trajectories,
        cache_key(setting, spec)
    ))
}

/// The spec of the test set of `kind` at `speed` (before the generator adds the
/// user area): its seed, the run's trajectory count, the setting's motion.
pub(super) fn test_spec(
    setting: &Setting,
    cfg: &ReproduceConfig,
    kind: DatasetKind,
    speed: f64,
) -> DatasetSpec {
    let mut spec = DatasetSpec::new(kind, speed, set_seed(cfg, kind, speed));
    spec.trajectories = if kind == DatasetKind::Long {
        cfg.long_trajectories
    } else {
        cfg.test_trajectories
    };
    setting.motion.apply(&mut spec);
    spec
}

/// A test set: loaded from the cache or generated and cached.
pub fn test_set(
    setting: &Setting,
    cfg: &ReproduceConfig,
    kind: DatasetKind,
    speed: f64,
    cache: &Path,
) -> Result<Dataset> {
    let spec = test_spec(setting, cfg, kind, speed);
    let path = test_set_path(setting, &spec, cache);
    // The generator's spec records the user area, if any.
    let gen = DatasetGenerator::new(spec, setting.source.clone(), setting.users.clone())?;
    if let Ok(d) = read_npz(&path) {
        if d.spec == *gen.spec() {
            return Ok(d);
        }
    }
    let d = gen.generate(&|_| {})?;
    write_npz(&d, &path, false)?;
    Ok(d)
}
