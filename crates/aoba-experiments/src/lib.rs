//! # aoba-experiments
//!
//! The paper's experiments: the methods compared, their evaluation on data
//! sets through the alignment protocol, figures (PNG/SVG) and tables (CSV),
//! and the `reproduce` job.

#![deny(missing_docs)]

pub mod baseline;
pub mod cache_key;
pub mod evaluate;
pub mod kpi_files;
pub mod kpis;
pub mod learned;
pub mod methods;
pub mod model_dir;
pub mod output;
pub mod plot;
pub mod predictions;
pub mod reproduce;
pub mod source;
pub mod trace_report;
pub mod training;
