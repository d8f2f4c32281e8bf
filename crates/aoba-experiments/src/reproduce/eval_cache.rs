//! The finished evaluations of a `reproduce` run, kept in `OUT/cache/eval/` so
//! that a run killed in the middle of its evaluations resumes where it
//! stopped. A row's evaluation on a set is stored under a key of everything
//! that shaped it (the setting and the set's spec, the experiment and speed,
//! each seed's method name and protocol, the measurement seed, and for a
//! learned row the checksums of the models' weights), with a CRC-32 of its
//! contents; a file whose key or checksum does not match is not used (the run
//! says so and evaluates again). A run that finishes removes them: they serve
//! resuming, never a later run.

use crate::cache_key::cache_key;
use crate::setting::Setting;
use anyhow::{Context, Result};
use aoba_dataset::Dataset;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The largest evaluation file read back (a 2,560-trajectory row is ~1 MB).
const MAX_EVAL_BYTES: u64 = 256 << 20;

/// Where finished evaluations are kept, and what identifies this run's models.
pub(super) struct EvalCache {
    dir: PathBuf,
    /// Checksums of the learned models' weights; `None`: learned rows are not
    /// kept (their models cannot be told apart).
    models: Option<String>,
}

/// Everything that shapes one evaluation.
#[derive(Serialize)]
struct What<'a> {
    version: &'static str,
    experiment: &'a str,
    speed_bits: u64,
    spec: &'a aoba_dataset::DatasetSpec,
    trajectories: usize,
    seed: u64,
    periods: bool,
    methods: Vec<(String, String)>,
    models: Option<&'a str>,
}

/// A stored evaluation: its key, the CRC-32 of `measured`'s JSON, and it.
#[derive(Serialize, Deserialize)]
struct Stored {
    key: String,
    crc32: u32,
    measured: serde_json::Value,
}

/// One evaluation's place in the cache.
pub(super) struct Slot {
    path: PathBuf,
    key: String,
}

impl EvalCache {
    /// The evaluations under `cache/eval`, for models whose weights are
    /// `models` (see [`super::LearnedModels::fingerprint`]).
    pub fn new(cache: &Path, models: Option<String>) -> Self {
        Self {
            dir: cache.join("eval"),
            models,
        }
    }

    /// Where `row` evaluated on `set` for `experiment` at `speed` is kept, or
    /// `None` for a learned row of models that cannot be told apart.
    #[allow(clippy::too_many_arguments)]
    pub fn slot(
        &self,
        setting: &Setting,
        experiment: &str,
        row: &super::lineup::Row,
        set: &Dataset,
        speed: f64,
        seed: u64,
        periods: bool,
    ) -> Option<Slot> {
        if row.learned && self.models.is_none() {
            return None;
        }
        let what = What {
            version: env!("CARGO_PKG_VERSION"),
            experiment,
            speed_bits: speed.to_bits(),
            spec: &set.spec,
            trajectories: set.samples.len(),
            seed,
            periods,
            methods: row
                .seeds
                .iter()
                .map(|m| (m.name.clone(), format!("{:?}", m.aligner)))
                .collect(),
            models: self.models.as_deref().filter(|_| row.learned),
        };
        let key = cache_key(setting, &what);
        let name: String = experiment
            .chars()
            .chain(std::iter::once('_'))
            .chain(row.method().name.chars())
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .take(60)
            .collect();
        Some(Slot {
            path: self.dir.join(format!("{name}_{speed}mps_{key}.json")),
            key,
        })
    }
}

impl Slot {
    /// The stored evaluation, if there is one whose key and checksum match; a
    /// file that does not is reported through `log` and left to be replaced.
    pub fn load<T: DeserializeOwned>(&self, log: &(dyn Fn(&str) + Sync)) -> Option<T> {
        if !self.path.exists() {
            return None;
        }
        match self.read() {
            Ok(m) => Some(m),
            Err(e) => {
                log(&format!(
                    "  {}: not reused ({e:#}); evaluating again",
                    self.path.display()
                ));
                None
            }
        }
    }

    fn read<T: DeserializeOwned>(&self) -> Result<T> {
        let bytes = aoba_channel::limits::read_capped(&self.path, MAX_EVAL_BYTES, "an evaluation")?;
        let stored: Stored = serde_json::from_slice(&bytes).context("not an evaluation file")?;
        anyhow::ensure!(
            stored.key == self.key,
            "key {} where {} was expected",
            stored.key,
            self.key
        );
        let text = serde_json::to_vec(&stored.measured)?;
        let crc = crc32fast::hash(&text);
        anyhow::ensure!(
            crc == stored.crc32,
            "checksum {crc:08x} where the file says {:08x}: the file was changed or cut",
            stored.crc32
        );
        serde_json::from_value(stored.measured).context("the evaluation does not read back")
    }

    /// Keeps `measured` (written atomically).
    pub fn store<T: Serialize>(&self, measured: &T) -> Result<()> {
        let dir = self.path.parent().expect("a file in cache/eval");
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let value = serde_json::to_value(measured)?;
        let crc32 = crc32fast::hash(&serde_json::to_vec(&value)?);
        let stored = Stored {
            key: self.key.clone(),
            crc32,
            measured: value,
        };
        aoba_channel::outdir::write_atomic(&self.path, &serde_json::to_vec(&stored)?)
            .with_context(|| format!("writing {}", self.path.display()))?;
        Ok(())
    }
}
