//! burn models with reproducible initial weights ([`init_seeded`]).

use super::rng::with_backend_seed;
use crate::burn_ref::beam_model::BeamModelConfig;
use crate::rng::{derive_seed, INIT_SEED_PART};
use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};

struct Materialize;

impl ModuleVisitor for Materialize {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// Builds a model whose initial weights are a function of `seed` only: the same as
/// [`crate::Network::init`]'s for the same seed.
///
/// burn initialises parameters lazily from its global backend RNG; this seeds that RNG and
/// forces every parameter to initialise while it holds the lock around that RNG (see
/// [`with_backend_seed`](crate::with_backend_seed)).
pub fn init_seeded<C: BeamModelConfig>(config: &C, device: &Device, seed: u64) -> C::Model {
    with_backend_seed(device, derive_seed(seed, &[INIT_SEED_PART]), || {
        let model = config.init(device);
        model.visit(&mut Materialize);
        model
    })
}
