//! `aoba.dataset(...)` and `aoba.Dataset`: a train / val / test / long set made
//! as `aoba dataset` makes it (same spec from the same arguments, so the same
//! numbers for the same seed), read from or written to `.npz`, and seen from
//! Python as a read-only mapping of numpy arrays named as in the `.npz` file.

use crate::errors::{value_error, OrPy};
use crate::interrupt::interruptible;
use crate::scene::Scene;
use aoba_channel::CodebookKind;
use aoba_dataset::BlockerConfig;
use aoba_dataset::{for_each_npz_array, read_npz, write_npz, DatasetGenerator, NpzArray};
use aoba_experiments::{
    moved, DatasetOptions, Motion, ProfileChoice, ScenarioOptions, SourceChoice,
};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// A data set: trajectories with their channels, labels and pilots.
#[pyclass(frozen, module = "aoba", mapping)]
pub struct Dataset {
    pub(crate) set: Arc<aoba_dataset::Dataset>,
    /// The file it came from, or a description of how it was made (named in errors).
    pub(crate) label: String,
    /// The arrays of its `.npz` file, read-only.
    arrays: Py<PyDict>,
}

impl Dataset {
    pub(crate) fn new(py: Python<'_>, set: aoba_dataset::Dataset, label: String) -> PyResult<Self> {
        // A signal that came while the set was read or made is raised here, and
        // numpy's array module is imported where its failure (a Ctrl-C during
        // the import) is an exception: the numpy crate loads its array API on
        // the first array and panics when that import fails.
        py.check_signals()?;
        numpy::get_array_module(py)?;
        let arrays = PyDict::new(py);
        let mut failed = None;
        for_each_npz_array(&set, |name, a| {
            let made = match a {
                NpzArray::F64(a) => {
                    crate::numpy_in::read_only(a.into_pyarray(py)).map(Bound::into_any)
                }
                NpzArray::F32(a) => {
                    crate::numpy_in::read_only(a.into_pyarray(py)).map(Bound::into_any)
                }
                NpzArray::I64(a) => {
                    crate::numpy_in::read_only(a.into_pyarray(py)).map(Bound::into_any)
                }
                NpzArray::U8(a) => {
                    crate::numpy_in::read_only(a.into_pyarray(py)).map(Bound::into_any)
                }
                NpzArray::Bool(a) => {
                    crate::numpy_in::read_only(a.into_pyarray(py)).map(Bound::into_any)
                }
            };
            if let Err(e) = made.and_then(|a| arrays.set_item(name, a)) {
                failed.get_or_insert(e);
            }
            Ok(())
        })
        .or_py()?;
        if let Some(e) = failed {
            return Err(e);
        }
        Ok(Self {
            set: Arc::new(set),
            label,
            arrays: arrays.unbind(),
        })
    }

    /// The path named in errors of methods run on this set.
    pub(crate) fn path(&self) -> PathBuf {
        PathBuf::from(&self.label)
    }
}

#[pymethods]
impl Dataset {
    /// Read a `.npz` file written by `aoba dataset` (or `Dataset.save`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let set = py.detach(|| read_npz(&path)).or_py()?;
        Self::new(py, set, path.display().to_string())
    }

    /// Write the set as `.npz` (atomically), as `aoba dataset --out` does.
    #[pyo3(signature = (path, compress=false))]
    fn save(&self, py: Python<'_>, path: PathBuf, compress: bool) -> PyResult<()> {
        if path.extension().and_then(|e| e.to_str()) != Some("npz") {
            return Err(value_error(format!(
                "{}: the file name must end in .npz",
                path.display()
            )));
        }
        let set = self.set.clone();
        py.detach(|| write_npz(&set, &path, compress)).or_py()
    }

    /// The array names, in file order.
    fn keys<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        self.arrays
            .bind(py)
            .keys()
            .cast_into::<PyList>()
            .map_err(Into::into)
    }

    /// A new dict of every array (the arrays themselves are shared and read-only).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.arrays.bind(py).copy()
    }

    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.arrays.bind(py).get_item(name)?.ok_or_else(|| {
            pyo3::exceptions::PyKeyError::new_err(format!(
                "{name}: no such array (the arrays are {})",
                self.arrays.bind(py).keys()
            ))
        })
    }

    fn __contains__(&self, py: Python<'_>, name: &str) -> PyResult<bool> {
        self.arrays.bind(py).contains(name)
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.arrays.bind(py).len()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.keys(py)?.as_any().try_iter().map(Bound::into_any)
    }

    /// The set's spec (what `spec_json` holds) as a dict.
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.set.spec).or_py()?;
        py.import("json")?.call_method1("loads", (json,))
    }

    /// Number of trajectories.
    #[getter]
    fn trajectories(&self) -> usize {
        self.set.samples.len()
    }

    fn __repr__(&self) -> String {
        let s = &self.set.spec;
        format!(
            "Dataset({} {} trajectories, {} periods x {} instants, {} beams, from {})",
            self.set.samples.len(),
            s.kind,
            s.periods,
            s.instants_per_period(),
            s.beams,
            self.label
        )
    }
}

/// The speeds argument: one number or a list of them.
#[derive(FromPyObject)]
pub enum Speeds {
    /// One speed.
    One(f64),
    /// Several; trajectory i uses speed i mod count.
    Many(Vec<f64>),
}

/// The scenario argument: what `--scenario` takes, or a [`Scene`] (with its
/// base stations and setup).
#[derive(FromPyObject)]
pub enum ScenarioArg {
    /// A loaded scene.
    Scene(Py<Scene>),
    /// `o1`, a TOML or XML file, `sionna:NAME`.
    Name(String),
}

impl ScenarioArg {
    /// The scenario options that load it, with base station `bs`.
    pub(crate) fn options(&self, py: Python<'_>, bs: u32) -> ScenarioOptions {
        let mut o = match self {
            Self::Scene(s) => s.bind(py).get().options.clone(),
            Self::Name(n) => ScenarioOptions {
                scenario: n.clone(),
                ..ScenarioOptions::default()
            },
        };
        o.bs = bs;
        o
    }
}

/// Make a data set, as `aoba dataset` does with the same options (the
/// defaults are its defaults).
#[pyfunction]
#[pyo3(signature = (kind, speed, trajectories=None, seed=1, *, periods=None, scenario=ScenarioArg::Name("o1".into()), bs=1, max_paths=5, max_order=3, profile="authors", snap=false, snr_db=None, noiseless=false, tx_power_dbm=30.0, codebook="centered", deepmimo=None, mobility="straight", blockers=0))]
#[allow(clippy::too_many_arguments)]
pub fn dataset(
    py: Python<'_>,
    kind: &str,
    speed: Speeds,
    trajectories: Option<usize>,
    seed: u64,
    periods: Option<usize>,
    scenario: ScenarioArg,
    bs: u32,
    max_paths: usize,
    max_order: usize,
    profile: &str,
    snap: bool,
    snr_db: Option<f64>,
    noiseless: bool,
    tx_power_dbm: f64,
    codebook: &str,
    deepmimo: Option<PathBuf>,
    mobility: &str,
    blockers: usize,
) -> PyResult<Dataset> {
    let motion = Motion::named(mobility, blockers, BlockerConfig::default().radius_m).or_py()?;
    if snr_db.is_some() && noiseless {
        return Err(value_error("snr_db and noiseless=True exclude each other"));
    }
    let speeds_mps = match speed {
        Speeds::One(v) => vec![v],
        Speeds::Many(v) => v,
    };
    let spec = DatasetOptions {
        kind: kind.parse().or_py()?,
        speeds_mps,
        trajectories,
        periods,
        seed,
        profile: profile.parse::<ProfileChoice>().map_err(value_error)?,
        snap,
        snr_db,
        noiseless,
        tx_power_dbm,
        codebook: codebook
            .parse::<CodebookKind>()
            .map_err(|e| value_error(format!("codebook: {e}")))?,
    }
    .spec();
    let mut spec = spec;
    motion.apply(&mut spec);
    spec.validate().or_py()?;
    let source = SourceChoice {
        scenario: scenario.options(py, bs),
        deepmimo,
        max_paths,
        max_order,
    };
    let label = format!("aoba.dataset({}, seed {seed})", spec.kind);
    // Ctrl-C sets `cancel`: the generator stops at its next trajectory and
    // `KeyboardInterrupt` is raised.
    let cancel = AtomicBool::new(false);
    let set = interruptible(py, &cancel, || -> anyhow::Result<_> {
        let (site, setting) = source.build_site()?;
        let setting = moved(&site, setting, motion)?;
        let gen = DatasetGenerator::new(spec, setting.source, setting.users)?;
        Ok(gen.generate_with(&|_| {}, &cancel)?)
    })?
    .or_py()?;
    Dataset::new(py, set, label)
}

/// A data set argument: a [`Dataset`] or the path of a `.npz` file.
#[derive(FromPyObject)]
pub enum DatasetArg {
    /// A set in memory.
    Set(Py<Dataset>),
    /// A `.npz` file.
    Path(PathBuf),
}

impl DatasetArg {
    /// The set and the name errors give it.
    pub(crate) fn resolve(self, py: Python<'_>) -> PyResult<(Arc<aoba_dataset::Dataset>, PathBuf)> {
        match self {
            Self::Set(d) => {
                let d = d.bind(py).get();
                Ok((d.set.clone(), d.path()))
            }
            Self::Path(p) => {
                let set = py.detach(|| read_npz(&p)).or_py()?;
                Ok((Arc::new(set), p))
            }
        }
    }
}
