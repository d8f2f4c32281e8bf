//! Loss and accuracy over query instants.
//!
//! The loss is the authors' one: cross-entropy of the logits against the candidate-relative
//! label at every query instant, summed over the `K` instants and `P` periods, averaged over
//! the batch: `L = (1/B) sum_b sum_p sum_k -log softmax(z[b,p,k])[y[b,p,k]]`.

use burn::tensor::activation::log_softmax;
use burn::tensor::{Int, Tensor};

/// Cross-entropy summed over periods and query instants, averaged over the batch.
///
/// `logits` `[B, P, K, N]`, `labels` `[B, P, K]` with values in `0..N`. Returns a
/// one-element tensor (differentiable).
pub fn query_cross_entropy(logits: Tensor<4>, labels: Tensor<3, Int>) -> Tensor<1> {
    let [b, p, k, _] = logits.dims();
    assert_eq!(
        labels.dims(),
        [b, p, k],
        "query_cross_entropy: labels shape mismatch"
    );
    let logp = log_softmax(logits, 3);
    let picked = logp.gather(3, labels.unsqueeze_dim::<4>(3)); // [B, P, K, 1]
    picked.sum().neg().div_scalar(b as f64)
}

/// Number of query instants whose arg-max logit equals the label, and the number of
/// instants. Reads the tensors back to the host.
pub fn top1_counts(logits: Tensor<4>, labels: Tensor<3, Int>) -> (usize, usize) {
    let pred = logits.detach().argmax(3).squeeze_dim::<3>(3);
    let total = labels.dims().iter().product();
    let correct: i64 = pred.equal(labels).int().sum().into_scalar::<i64>();
    (correct as usize, total)
}

/// Row-wise softmax probabilities over the last axis, `[.., N]`.
pub fn probabilities<const D: usize>(logits: Tensor<D>) -> Tensor<D> {
    burn::tensor::activation::softmax(logits, D - 1)
}
