//! Element-wise activations tuned for burn's `flex` CPU backend.
//!
//! In burn 0.22.1, `flex` evaluates `tanh` at about 15 ns per element (scalar `libm`), four
//! to five times slower than `exp`; in the ODE function it dominated training time. For
//! tensors of at least [`FAST_TANH_MIN_ELEMENTS`] elements, [`tanh`] therefore computes
//! `(e - 1) / (e + 1)` with `e = exp(2 clamp(x, -15, 15))`, which is tanh to within about
//! 1e-7 absolute in f32 (the clamp changes the value by less than 2e-13 and keeps the
//! backward pass free of inf/inf). Smaller tensors (single-user inference) use the
//! built-in, whose per-call overhead is lower.

use burn::tensor::Tensor;

/// Tensors with fewer elements than this use burn's built-in `tanh`.
pub const FAST_TANH_MIN_ELEMENTS: usize = 2048;

/// Hyperbolic tangent (differentiable); see the module documentation.
pub fn tanh<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    if x.shape().num_elements() < FAST_TANH_MIN_ELEMENTS {
        return burn::tensor::activation::tanh(x);
    }
    tanh_exp(x)
}

/// `tanh` through one `exp`, for any size (the large-tensor path of [`tanh`]).
pub fn tanh_exp<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    let e = x.clamp(-15.0, 15.0).mul_scalar(2.0).exp();
    (e.clone().sub_scalar(1.0)) / e.add_scalar(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{Device, TensorData};

    #[test]
    fn tanh_exp_matches_builtin_in_value_and_gradient() {
        let device = Device::flex().autodiff();
        let xs: Vec<f32> = (0..4001)
            .map(|i| (i as f32 - 2000.0) * 0.01)
            .chain([-100.0, 60.0, 1e-6, -1e-6])
            .collect();
        let n = xs.len();
        let x = Tensor::<1>::from_data(TensorData::new(xs.clone(), [n]), &device).require_grad();
        let ours = tanh(x.clone());
        let theirs = burn::tensor::activation::tanh(x.clone());
        let a = ours.to_data().try_into_vec::<f32>().unwrap();
        let b = theirs.to_data().try_into_vec::<f32>().unwrap();
        for i in 0..n {
            assert!(
                (a[i] - b[i]).abs() < 2e-7,
                "tanh({}) = {} vs {}",
                xs[i],
                a[i],
                b[i]
            );
        }
        let ga = x
            .grad(&ours.sum().backward())
            .unwrap()
            .into_data()
            .try_into_vec::<f32>()
            .unwrap();
        let gb = x
            .grad(&theirs.sum().backward())
            .unwrap()
            .into_data()
            .try_into_vec::<f32>()
            .unwrap();
        for i in 0..n {
            assert!(ga[i].is_finite());
            assert!(
                (ga[i] - gb[i]).abs() < 1e-6,
                "tanh'({}) = {} vs {}",
                xs[i],
                ga[i],
                gb[i]
            );
        }
    }
}
