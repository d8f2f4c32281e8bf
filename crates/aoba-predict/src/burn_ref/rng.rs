//! The process-wide lock that makes burn's global backend RNG usable reproducibly.
//!
//! burn's `flex` backend keeps one global RNG (`Device::seed` replaces it); parameter
//! initialisation and dropout draw from it. Its state cannot be read back, so this crate
//! never relies on it surviving a checkpoint: every random burn operation issued by this
//! crate happens inside [`with_backend_seed`], which takes [`BACKEND_RNG_LOCK`], re-seeds the
//! device with a value derived from [`crate::SeedRng`] state, and runs the closure. The state
//! of a run is therefore fully described by `SeedRng` values, which are plain `u64`s.

use std::sync::Mutex;

/// Lock held while this crate seeds burn's global RNG and draws from it, so that two
/// threads of the same process do not interleave their draws.
///
/// Code outside this crate that draws from burn's RNG concurrently (e.g. `Tensor::random`
/// in another thread) can still break reproducibility; it should take this lock too.
pub static BACKEND_RNG_LOCK: Mutex<()> = Mutex::new(());

/// Seeds the backend RNG of `device` with `seed`, then runs `f`, all under
/// [`BACKEND_RNG_LOCK`].
pub fn with_backend_seed<R>(device: &burn::tensor::Device, seed: u64, f: impl FnOnce() -> R) -> R {
    let _guard = BACKEND_RNG_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    device.seed(seed);
    f()
}
