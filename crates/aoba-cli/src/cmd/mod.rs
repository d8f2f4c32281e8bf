//! One module per subcommand.

pub mod bench;
pub mod scene;
pub mod trace;
