//! One module per subcommand.

pub mod bench;
pub mod dataset;
pub mod evaluate;
pub mod predict;
pub mod reproduce;
pub mod scene;
pub mod trace;
pub mod train;

/// The native training engine runs on the CPU only.
fn check_engine(engine: aoba_predict::TrainEngine, device: &str) -> anyhow::Result<()> {
    if engine == aoba_predict::TrainEngine::Native && device != "cpu" {
        anyhow::bail!("--engine native trains on the CPU; --device {device} needs --engine burn");
    }
    Ok(())
}
