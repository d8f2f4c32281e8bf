//! One module per subcommand.

pub mod bench;
pub mod dataset;
pub mod reproduce;
pub mod scene;
pub mod trace;
