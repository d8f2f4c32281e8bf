//! `aoba.evaluate` and `aoba.run`: a predictor (a trained `Model`, a baseline,
//! or any Python object with `predict(view)`) through the real `BeamAligner`
//! on a data set, under the protocol named by keyword (the options of
//! `aoba evaluate`, laid over the predictor's own protocol). `evaluate` gives
//! the metrics of `kpis.json`; `run` gives the rows of `aoba predict`'s CSV.
//!
//! Rust predictors run in parallel with the GIL released. A Python predictor
//! runs one trajectory after another on one worker thread, which takes the
//! GIL for each call; the metrics are summed in trajectory order either way,
//! so both give the same numbers. Meanwhile the calling thread looks for a
//! signal every [`crate::interrupt::SIGNAL_POLL`]: on Ctrl-C every predictor stops at its next
//! period and `KeyboardInterrupt` is raised.

use crate::baselines::Baseline;
use crate::dataset::DatasetArg;
use crate::errors::{to_py, value_error, OrPy};
use crate::interrupt::interruptible;
use crate::model::Model;
use crate::predictor::{PythonEngine, Raised};
use anyhow::Context;
use aoba_dataset::Dataset;
use aoba_experiments::ProtocolOptions;
use aoba_experiments::{check_fit, evaluate_method_in_order, native_method, predict, RunOrder};
use aoba_experiments::{Method, Runner};
use aoba_predict::bridge::{protocol_predictor, PilotView};
use aoba_predict::{PredictError, Prediction, UserPredictor};
use aoba_protocol::{
    AlignerConfig, BeamPredictor, Genie, PredictionContext, Ranking, SwitchingRule,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Lays one keyword's value over the options.
type SetKeyword = fn(&mut ProtocolOptions, &Bound<'_, PyAny>) -> PyResult<()>;

/// The protocol keywords `evaluate` and `run` take (`**protocol`), each laid
/// over [`ProtocolOptions::default`] (the defaults of `aoba evaluate`). A
/// switching rule's own setting (`every`; `drop_db`, `edge`, `max_track`) under
/// another rule is an error, as on the command line.
const PROTOCOL_KEYWORDS: [(&str, SetKeyword); 11] = [
    ("strategy", |o, v| named_value(v).map(|x| o.strategy = x)),
    ("tracking_beams", |o, v| {
        v.extract().map(|x| o.tracking_beams = x)
    }),
    ("centre", |o, v| named_value(v).map(|x| o.centre = x)),
    ("keep_paths_db", |o, v| {
        v.extract().map(|x| o.keep_paths_db = x)
    }),
    ("switching", |o, v| named_value(v).map(|x| o.switching = x)),
    ("every", |o, v| v.extract().map(|x| o.every = x)),
    ("drop_db", |o, v| v.extract().map(|x| o.drop_db = x)),
    ("edge", |o, v| v.extract().map(|x| o.edge = x)),
    ("max_track", |o, v| v.extract().map(|x| o.max_track = x)),
    ("report", |o, v| {
        let name = named_value(v)?.ok_or_else(|| value_error("expected a name, not None"))?;
        o.report = name;
        Ok(())
    }),
    ("genie_candidates", |o, v| {
        v.extract().map(|x| o.genie_candidates = x)
    }),
];

/// The protocol options of the keywords `protocol` of `function`: an unknown
/// keyword is a `TypeError` that lists the known ones, a bad value a
/// `ValueError` or `TypeError` that names the keyword.
fn options(function: &str, protocol: Option<&Bound<'_, PyDict>>) -> PyResult<ProtocolOptions> {
    let mut o = ProtocolOptions::default();
    let Some(protocol) = protocol else {
        return Ok(o);
    };
    for (key, value) in protocol.iter() {
        let key: String = key.extract()?;
        let Some((_, set)) = PROTOCOL_KEYWORDS.iter().find(|(name, _)| *name == key) else {
            let names: Vec<&str> = PROTOCOL_KEYWORDS.iter().map(|(name, _)| *name).collect();
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "{function}() got an unexpected keyword argument '{key}' (its protocol \
                 keywords: {})",
                names.join(", ")
            )));
        };
        set(&mut o, &value).map_err(|e| {
            let py = value.py();
            PyErr::from_type(
                e.get_type(py),
                format!("{function}(): {key}: {}", e.value(py)),
            )
        })?;
    }
    Ok(o)
}

/// A keyword's value that names a choice (`None` stays `None`), parsed.
fn named_value<T: std::str::FromStr<Err = String>>(v: &Bound<'_, PyAny>) -> PyResult<Option<T>> {
    if v.is_none() {
        return Ok(None);
    }
    let name: String = v.extract()?;
    name.parse().map(Some).map_err(value_error)
}

/// The view a Python predictor gets under `aligner`: all Q beams when every
/// period scans, else the S candidate beams of the tracking strategy.
fn python_view(aligner: &AlignerConfig, q: usize) -> PilotView {
    match aligner.switching {
        SwitchingRule::AlwaysScan => PilotView::scanning(q),
        _ => PilotView::tracking(aligner.tracking_beams, aligner.strategy),
    }
}

/// What runs: a method of the Rust crates, or a Python object.
enum Predictor {
    Rust(Method),
    Python {
        object: Arc<Py<PyAny>>,
        name: String,
        aligner: AlignerConfig,
        view: PilotView,
    },
}

impl Predictor {
    fn resolve(
        predictor: &Bound<'_, PyAny>,
        name: Option<String>,
        set: &Dataset,
        path: &Path,
        options: &ProtocolOptions,
    ) -> PyResult<Self> {
        if let Ok(model) = predictor.cast::<Model>() {
            let m = model.get();
            check_fit(&m.protocol.view, &m.dir, path, set.spec.beams).or_py()?;
            let mut m = native_method(m.native.clone(), &m.protocol, m.kind, &m.dir);
            options.apply(set, path, &mut m.aligner).or_py()?;
            return Ok(Self::Rust(named(m, name)));
        }
        if let Ok(b) = predictor.cast::<Baseline>() {
            let mut m = b.get().method(&set.spec)?;
            options.apply(set, path, &mut m.aligner).or_py()?;
            return Ok(Self::Rust(named(m, name)));
        }
        if !predictor.hasattr("predict")? {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "predictor: {} has no predict(view) method (pass an aoba.Model, an \
                 aoba.baselines predictor, or an object with predict(view))",
                predictor.repr()?
            )));
        }
        let mut aligner = AlignerConfig::default();
        options.apply(set, path, &mut aligner).or_py()?;
        let view = python_view(&aligner, set.spec.beams);
        let name = match name {
            Some(n) => n,
            None => predictor
                .getattr("name")
                .and_then(|n| n.extract::<String>())
                .or_else(|_| {
                    predictor
                        .get_type()
                        .name()
                        .and_then(|n| n.extract::<String>())
                })?,
        };
        Ok(Self::Python {
            object: Arc::new(predictor.clone().unbind()),
            name,
            aligner,
            view,
        })
    }

    /// The method, its predictors stopping once `stop` is set; a Python
    /// predictor's keeps what it raises in `raised`.
    fn method(&self, raised: &Raised, stop: &Stop) -> Method {
        let mut m = self.plain_method(raised);
        let (inner, stop) = (m.factory.clone(), stop.clone());
        m.factory = Arc::new(move || {
            Box::new(Stoppable {
                inner: inner(),
                stop: stop.clone(),
                stopped: false,
            })
        });
        m
    }

    fn plain_method(&self, raised: &Raised) -> Method {
        match self {
            Self::Rust(m) => m.clone(),
            Self::Python {
                object,
                name,
                aligner,
                view,
            } => {
                let (object, view, n, raised) =
                    (object.clone(), *view, name.clone(), raised.clone());
                Method::new(
                    name.clone(),
                    Arc::new(move || {
                        let engine = PythonEngine::new(
                            object.clone(),
                            view.beams(),
                            view.channels(),
                            raised.clone(),
                        );
                        Box::new(protocol_predictor(engine, view, n.clone()))
                    }),
                    aligner.clone(),
                )
            }
        }
    }

    fn is_python(&self) -> bool {
        matches!(self, Self::Python { .. })
    }
}

/// An engine inside the models' protocol wrapper: the engine, its view, its
/// name and the model folder it came from.
type Engine = (
    Box<dyn UserPredictor>,
    PilotView,
    String,
    Option<std::path::PathBuf>,
);

fn named(mut m: Method, name: Option<String>) -> Method {
    if let Some(n) = name {
        m.name = n;
    }
    m
}

/// Set when the run is to stop (Ctrl-C); every predictor of the run reads it.
type Stop = Arc<AtomicBool>;

/// Why a stopped predictor gave no prediction.
const STOPPED: &str = "interrupted (KeyboardInterrupt)";

/// A predictor that fails at its next period once `stop` is set, which ends its run.
struct Stoppable {
    inner: Box<dyn BeamPredictor>,
    stop: Stop,
    stopped: bool,
}

impl Stoppable {
    /// True (and the predictor failed) once the run is to stop.
    fn halt(&mut self) -> bool {
        self.stopped |= self.stop.load(Ordering::Relaxed);
        self.stopped
    }
}

impl BeamPredictor for Stoppable {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn reset(&mut self) {
        self.inner.reset()
    }
    fn needs_genie(&self) -> bool {
        self.inner.needs_genie()
    }
    fn predict(&mut self, ctx: &PredictionContext, genie: Option<&dyn Genie>) -> Vec<usize> {
        if self.halt() {
            let held = ctx.stages.last().map_or(0, |s| s.strongest_beam());
            return vec![held; ctx.taus.len()];
        }
        self.inner.predict(ctx, genie)
    }
    fn rank(&mut self, ctx: &PredictionContext, genie: Option<&dyn Genie>) -> Vec<Ranking> {
        if self.halt() {
            let held = ctx.stages.last().map_or(0, |s| s.strongest_beam());
            return vec![Ranking::around(held, ctx.beams); ctx.taus.len()];
        }
        self.inner.rank(ctx, genie)
    }
    fn failure(&self) -> Option<String> {
        if self.stopped {
            return Some(STOPPED.into());
        }
        self.inner.failure()
    }
    fn unfit(&self, config: &AlignerConfig, beams: usize) -> Option<String> {
        self.inner.unfit(config, beams)
    }
}

/// An engine that fails once `stop` is set (inside the models' wrapper, whose
/// failure ends the run).
struct StoppableEngine {
    inner: Box<dyn UserPredictor>,
    stop: Stop,
}

impl StoppableEngine {
    fn check(&self) -> Result<(), PredictError> {
        if self.stop.load(Ordering::Relaxed) {
            return Err(PredictError::Engine(STOPPED.into()));
        }
        Ok(())
    }
}

impl UserPredictor for StoppableEngine {
    fn num_beams(&self) -> usize {
        self.inner.num_beams()
    }
    fn predict(
        &self,
        pilots: &[f32],
        p: usize,
        offsets: &[f32],
    ) -> Result<Prediction, PredictError> {
        self.check()?;
        self.inner.predict(pilots, p, offsets)
    }
    fn predict_in_view(
        &self,
        pilots: &[f32],
        p: usize,
        offsets: &[f32],
        view_beams: &[usize],
    ) -> Result<Prediction, PredictError> {
        self.check()?;
        self.inner.predict_in_view(pilots, p, offsets, view_beams)
    }
    fn reset(&mut self) {
        self.inner.reset()
    }
}

/// Run `job` with the GIL released: on one worker thread for a Python
/// predictor, on rayon's pool otherwise, watching for Ctrl-C meanwhile
/// ([`interruptible`]: it sets `stop`, the run stops at its next period, and
/// the signal's exception, `KeyboardInterrupt`, is raised). Otherwise it
/// raises again what the Python predictor raised, if it did.
fn detached<T: Send>(
    py: Python<'_>,
    python: bool,
    raised: &Raised,
    stop: &Stop,
    job: impl FnOnce() -> anyhow::Result<T> + Send,
) -> PyResult<T> {
    let out = interruptible(py, stop, move || {
        if python {
            rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .context("starting the worker thread of a Python predictor")
                .and_then(|pool| pool.install(job))
        } else {
            job()
        }
    })?;
    if let Some(e) = raised.lock().unwrap_or_else(|p| p.into_inner()).take() {
        return Err(e);
    }
    out.map_err(to_py)
}

/// Metrics of `predictor` on `dataset` through the protocol, as the dict of
/// `aoba evaluate`'s `kpis.json`.
#[pyfunction]
#[pyo3(signature = (dataset, predictor, *, seed=0, name=None, **protocol))]
pub fn evaluate<'py>(
    py: Python<'py>,
    dataset: DatasetArg,
    predictor: &Bound<'py, PyAny>,
    seed: u64,
    name: Option<String>,
    protocol: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let opts = options("evaluate", protocol)?;
    let (set, path) = dataset.resolve(py)?;
    if set.samples.is_empty() {
        return Err(value_error(format!(
            "{}: the data set has no trajectories",
            path.display()
        )));
    }
    let p = Predictor::resolve(predictor, name, &set, &path, &opts)?;
    let (raised, stop) = (Raised::default(), Stop::default());
    let method = p.method(&raised, &stop);
    method.check(set.spec.beams).or_py()?;
    // A Python predictor is one object for every trajectory: its trajectories
    // run one after the other, never interleaved in lockstep batches.
    let order = if p.is_python() {
        RunOrder::OneByOne
    } else {
        RunOrder::Lockstep
    };
    let file = detached(py, p.is_python(), &raised, &stop, || {
        Ok(evaluate_method_in_order(&method, &set, &path, seed, order)?.file)
    })?;
    let json = serde_json::to_string(&file).map_err(|e| value_error(e.to_string()))?;
    py.import("json")?.call_method1("loads", (json,))
}

/// The predictions of `predictor` on `dataset` (all trajectories, or the
/// indices in `trajectories`), one row per period and query instant, as the
/// columns of `aoba predict --out`'s CSV (a dict of numpy arrays).
#[pyfunction]
#[pyo3(signature = (dataset, predictor, *, trajectories=None, name=None, **protocol))]
pub fn run<'py>(
    py: Python<'py>,
    dataset: DatasetArg,
    predictor: &Bound<'py, PyAny>,
    trajectories: Option<Vec<usize>>,
    name: Option<String>,
    protocol: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options("run", protocol)?;
    let (set, path) = dataset.resolve(py)?;
    let n = set.samples.len();
    let indices = trajectories.unwrap_or_else(|| (0..n).collect());
    if let Some(i) = indices.iter().find(|&&i| i >= n) {
        return Err(value_error(format!(
            "trajectories: {i} is not a trajectory of {} ({n} trajectories)",
            path.display()
        )));
    }
    let (raised, stop) = (Raised::default(), Stop::default());
    let p = Predictor::resolve(predictor, name, &set, &path, &opts)?;
    let method = p.method(&raised, &stop);
    method.check(set.spec.beams).or_py()?;
    // Models and Python predictors run with their probabilities, baselines
    // through their method.
    let engine: Option<Engine> = match (&p, predictor.cast::<Model>()) {
        (_, Ok(m)) => {
            let m = m.get();
            Some((
                Box::new(m.native.clone()),
                m.protocol.view,
                m.kind.to_string(),
                Some(m.dir.clone()),
            ))
        }
        (
            Predictor::Python {
                object, name, view, ..
            },
            _,
        ) => Some((
            Box::new(PythonEngine::new(
                object.clone(),
                view.beams(),
                view.channels(),
                raised.clone(),
            )),
            *view,
            name.clone(),
            None,
        )),
        _ => None,
    };
    let rows = detached(py, p.is_python(), &raised, &stop, || {
        let mut runner = match engine {
            Some((engine, view, name, dir)) => {
                let engine: Box<dyn UserPredictor> = Box::new(StoppableEngine {
                    inner: engine,
                    stop: stop.clone(),
                });
                let wrapped = protocol_predictor(engine, view, name);
                Runner::Model(match dir {
                    Some(dir) => wrapped.from_folder(&dir),
                    None => wrapped,
                })
            }
            None => Runner::Baseline((method.factory)()),
        };
        Ok(predict(&mut runner, &method.aligner, &set, &indices, &path)?.rows)
    })?;
    let out = PyDict::new(py);
    let col = |f: fn(&aoba_experiments::PredictionRow) -> i64| {
        PyArray1::from_vec(py, rows.iter().map(f).collect())
    };
    out.set_item("trajectory", col(|r| r.trajectory as i64))?;
    out.set_item("period", col(|r| r.period as i64))?;
    let modes = PyList::new(py, rows.iter().map(|r| format!("{:?}", r.mode)))?;
    out.set_item(
        "mode",
        py.import("numpy")?.call_method1("asarray", (modes,))?,
    )?;
    out.set_item(
        "tau",
        PyArray1::from_vec(py, rows.iter().map(|r| r.tau).collect()),
    )?;
    out.set_item("predicted_beam", col(|r| r.predicted_beam as i64))?;
    out.set_item(
        "probability",
        PyArray1::from_vec(py, rows.iter().map(|r| r.probability).collect()),
    )?;
    out.set_item("best_beam", col(|r| r.best_beam as i64))?;
    out.set_item(
        "normalized_gain",
        PyArray1::from_vec(py, rows.iter().map(|r| r.normalized_gain).collect()),
    )?;
    Ok(out)
}
