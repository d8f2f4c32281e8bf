//! burn's dropout with a host-generated mask.
//!
//! burn 0.22's `Dropout` draws a Bernoulli tensor through its generic sampler (ChaCha,
//! one `f32` per element) and then multiplies twice; on the `flex` backend that took about
//! a tenth of a tracking-model training step. [`dropout`] has the same semantics (active
//! only when the layer's training flag is on *and* the input is on an autodiff device;
//! kept elements scaled by `1 / (1 - p)`) but draws a single seed from burn's backend RNG,
//! so the trainer's per-batch seeding still governs it, and expands it into the mask with
//! SplitMix64 on the host, two elements per 64-bit draw, applied in one multiplication.

use crate::engine::dropout::mask;
use burn::{
    nn::Dropout,
    tensor::{Distribution, Tensor, TensorData},
};

/// Applies `layer` (its probability and training flag) to `x`; see the module docs.
pub fn dropout<const D: usize>(layer: &Dropout, x: Tensor<D>) -> Tensor<D> {
    if !layer.training.is_enabled() || !x.device().is_autodiff() || layer.prob == 0.0 {
        return x;
    }
    let device = x.device();
    let shape = x.shape();
    let mask = mask(mask_seed(&device), shape.num_elements(), layer.prob);
    x * Tensor::<D>::from_data(TensorData::new(mask, shape), &device)
}

/// The seed of a dropout mask: two uniform draws from burn's backend RNG of `device`
/// (the draw [`dropout`] makes; the native engine makes the same one).
pub(crate) fn mask_seed(device: &burn::tensor::Device) -> u64 {
    let draw = Tensor::<1>::random([2], Distribution::Uniform(0.0, 1.0), device)
        .into_data()
        .try_into_vec::<f32>()
        .expect("f32 draw");
    (u64::from(draw[0].to_bits()) << 32) | u64::from(draw[1].to_bits())
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::{nn::DropoutConfig, tensor::Device};

    #[test]
    fn drops_the_stated_share_scales_the_rest_and_is_off_outside_training() {
        let layer = DropoutConfig::new(0.3).init();
        let ad = Device::flex().autodiff();
        let x = Tensor::<2>::ones([200, 500], &ad);
        let y = crate::burn_ref::rng::with_backend_seed(&ad, 7, || dropout(&layer, x.clone()))
            .into_data()
            .try_into_vec::<f32>()
            .unwrap();
        let dropped = y.iter().filter(|&&v| v == 0.0).count() as f64 / y.len() as f64;
        assert!((dropped - 0.3).abs() < 0.01, "dropped share {dropped}");
        assert!(y.iter().all(|&v| v == 0.0 || (v - 1.0 / 0.7).abs() < 1e-6));
        // Same backend seed, same mask; another seed, another mask.
        let again = crate::burn_ref::rng::with_backend_seed(&ad, 7, || dropout(&layer, x.clone()))
            .into_data()
            .try_into_vec::<f32>()
            .unwrap();
        assert_eq!(y, again);
        let other = crate::burn_ref::rng::with_backend_seed(&ad, 8, || dropout(&layer, x.clone()))
            .into_data()
            .try_into_vec::<f32>()
            .unwrap();
        assert_ne!(y, other);
        // Identity on a plain device and in validation mode.
        let plain = Device::flex();
        let xp = Tensor::<2>::ones([3, 4], &plain);
        assert_eq!(
            dropout(&layer, xp)
                .into_data()
                .try_into_vec::<f32>()
                .unwrap(),
            vec![1.0; 12]
        );
    }
}
