//! One module per subcommand.

pub mod bench;
pub mod benchmark;
pub mod dataset;
pub mod evaluate;
pub mod predict;
pub mod reproduce;
pub mod scene;
pub mod trace;
pub mod train;
