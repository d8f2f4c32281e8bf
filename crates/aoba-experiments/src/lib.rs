//! # aoba-experiments
//!
//! The paper's experiments: the methods compared, their evaluation on data
//! sets through the alignment protocol, figures (PNG/SVG) and tables (CSV),
//! and the `reproduce` job.

#![deny(missing_docs)]

pub mod cache_key;
pub mod evaluate;
pub mod kpis;
pub mod learned;
pub mod methods;
pub mod output;
pub mod plot;
pub mod reproduce;
