//! # aoba-experiments
//!
//! The paper's experiments: the methods compared, their evaluation on data
//! sets through the alignment protocol, figures (PNG/SVG) and tables (CSV),
//! and the `reproduce` job; and the jobs behind the `aoba` subcommands
//! (predictions, KPI files, training curves, traces), so the command line
//! only parses arguments and prints.
//!
//! Every module is private; what the crate offers is the list below.
//!
//! - Methods: [`Method`] (a predictor [`Factory`] under an aligner
//!   configuration) and its constructors [`oracle`], [`window_oracle`],
//!   [`scan_every_period`], [`hold_last_beam`], [`ekf`], [`drift`], [`arima`];
//!   the classical baselines by name, [`Baseline`]; a trained model folder,
//!   [`load_fitting_model`] and [`model_method`]; one already loaded,
//!   [`check_fit`] and [`native_method`].
//! - Evaluation: [`evaluate`] (the [`Metrics`](aoba_protocol::Metrics) of a
//!   method on a set), [`gain_per_period`], the industry KPIs ([`KpiSummary`],
//!   [`per_instant_rows`], [`bpd_cdf`], [`legend`]), the files of `aoba evaluate`
//!   ([`evaluate_method`], [`write_kpi_files`]) and the table of `aoba predict`
//!   ([`predict`]); the protocol a user names over a method's own
//!   ([`ProtocolOptions`]).
//! - `reproduce`: [`reproduce`] with its [`ReproduceConfig`], [`Setting`] and
//!   [`LearnedModels`] (trained by [`train_models`] after a [`TrainPlan`],
//!   once per training seed), its caches ([`cache_key`], [`test_set`],
//!   [`models_dir`]) and its rows ([`ResultRow`], each with its per-trajectory
//!   values, [`TrajectoryValues`]).
//! - Intervals: the per-trajectory [`Metrics`](aoba_protocol::Metrics) of a
//!   method ([`evaluate_per_trajectory`], merged by [`merge_all`]), a ratio
//!   metric per trajectory ([`RatioSamples`]), and the percentile bootstrap over
//!   trajectories ([`Bootstrap`]: [`Bootstrap::interval`] and the paired
//!   [`Bootstrap::paired_difference`] of two rows, an [`Interval`] and its
//!   [`Verdict`]).
//! - Scenarios: what `--scenario` names ([`Scenario`]: `o1`, a box scene
//!   TOML, a Mitsuba/Sionna RT `.xml`, `sionna:NAME`), a mesh scene's
//!   setup ([`MeshSetup`]: base stations, users, ground), and the two
//!   resolved into a [`Site`] (from [`ScenarioOptions`]) with its
//!   [`SceneTracer`]; the array's azimuth ([`RotatedSource`]).
//! - Channels and training: [`SourceChoice`] (ray tracer or DeepMIMO), a set
//!   by its options ([`DatasetOptions`]),
//!   [`training_sets`], [`write_curve`], traces ([`write_trace`]) and the
//!   measurements of `aoba bench` ([`trace_throughput`], [`dataset_generation_time`]).
//! - Output: figures ([`line_chart`], the scene's top view [`render`] or
//!   [`render_mesh`]) and
//!   CSV tables written atomically ([`write_csv`], through
//!   `aoba_channel::outdir::write_atomic`).

#![deny(missing_docs)]

mod baseline;
mod bench;
mod benchmark;
mod cache_key;
mod dataset_options;
mod epoch_log;
mod evaluate;
mod kpi_files;
mod kpis;
mod learned;
mod methods;
mod model_dir;
mod motion;
mod output;
mod plot;
mod predictions;
mod protocol_options;
mod reproduce;
mod rotated;
mod scenario;
mod setting;
mod setup;
mod site;
mod source;
mod stats;
mod streets;
mod trace_report;
mod training;

pub use baseline::Baseline;
pub use bench::{dataset_generation_time, trace_throughput, TraceBench};
pub use benchmark::{benchmark, default_suites, BenchmarkConfig, Suite, SuiteResults};
pub use cache_key::cache_key;
pub use dataset_options::{DatasetOptions, ProfileChoice};
pub use evaluate::{
    evaluate, evaluate_in_order, evaluate_per_trajectory, evaluate_with_periods_in_order,
    gain_per_period, gain_per_period_in_order, merge_all, RunOrder,
};
pub use kpi_files::{
    evaluate_method, evaluate_method_in_order, write_kpi_files, Evaluation, KpiFile,
};
pub use kpis::{bpd_cdf, legend, per_instant_rows, KpiSummary, PER_INSTANT_HEADER};
pub use learned::{models_dir, train_models, training_seed, Recipe, TrainPlan, TrainedModels};
pub use methods::{
    arima, drift, ekf, hold_last_beam, oracle, scan_every_period, window_oracle, Factory, Method,
};
pub use model_dir::{check_fit, load_fitting_model, model_method, native_method};
pub use motion::Motion;
pub use output::write_csv;
pub use plot::{
    ensure_font, example_trajectories, line_chart, mesh_picture_size, mesh_view, picture_size,
    render, render_mesh, Chart, MeshFill, MeshOverlay, Overlay, Series, MAX_HEIGHT, WIDTH_RANGE,
};
pub use predictions::{predict, PredictionRow, Predictions, Runner, PREDICTIONS_HEADER};
pub use protocol_options::{
    ProtocolOptions, ReportChoice, SwitchingChoice, DEFAULT_DROP_DB, DEFAULT_EDGE, DEFAULT_EVERY,
    DEFAULT_MAX_TRACK,
};
pub use reproduce::{
    reproduce, test_set, test_set_path, triggered_rules, LearnedModels, NoModels, ReproduceConfig,
    ReproduceOutput, ResultRow, Scale,
};
pub use rotated::{rotate_azimuth, rotate_paths, RotatedSource};
pub use scenario::Scenario;
pub use setting::Setting;
pub use setup::{
    check_base_station, MeshSetup, Region, SetupBaseStation, UsersSetup, AZIMUTH, DEFAULT_RADIUS_M,
};
pub use site::{ScenarioOptions, SceneTracer, Site, SiteBaseStation, SiteScene};
pub use source::{describe_users, SourceChoice};
pub use stats::{
    Bootstrap, Interval, RatioSamples, RowIntervals, TrajectoryValues, Verdict, DEFAULT_RESAMPLES,
};
pub use streets::{moved, street_area, STREET_MARGIN_M, STREET_SPACING_M};
pub use trace_report::{write_trace, TraceFormat, TraceSetup};
pub use training::{training_sets, write_curve, TrainingSets};
