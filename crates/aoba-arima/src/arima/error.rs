//! Error type of the ARIMA baseline.

use thiserror::Error;

/// Why an ARIMA fit could not produce a model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ArimaError {
    /// The input series was empty.
    #[error("the input series is empty")]
    EmptySeries,
    /// The input series contained NaN or infinite values.
    #[error("the input series contains non-finite values")]
    NonFiniteInput,
    /// After differencing a single observation is left and the model has an
    /// intercept (e.g. two distinct values, `d = 1`): statsmodels' starting
    /// values fail there with an `IndexError` that pmdarima does not catch,
    /// so `auto_arima` raises.
    #[error("the differenced series has a single observation; pmdarima's auto_arima raises here")]
    TooShort,
    /// Every candidate model failed to fit or had a non-finite (or, after the
    /// near-unit-root test, infinite) information criterion. pmdarima raises
    /// `ValueError("Could not successfully fit a viable ARIMA model ...")`
    /// in this situation.
    #[error("could not successfully fit a viable ARIMA model to the input data")]
    NoViableModel,
}
