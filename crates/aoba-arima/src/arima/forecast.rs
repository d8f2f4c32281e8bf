//! Point forecasts of a selected model and the beam-index convenience used
//! by the aoba baseline (forecast, clip to `[0, Q - 1]`, round).

use super::auto::{ArimaFit, AutoArima};

impl ArimaFit {
    /// State-space point forecasts for the `steps` periods after the sample
    /// (pmdarima's `predict(n_periods=steps)`).
    pub fn forecast(&self, steps: usize) -> Vec<f64> {
        self.model.forecast(&self.y, steps)
    }
}

/// Rounds half to even, like `numpy.round`.
fn round_half_even(x: f64) -> f64 {
    x.round_ties_even()
}

/// Clips forecasts to `[0, q_beams - 1]` and rounds them half to even
/// (`np.round(np.clip(f, 0, Q - 1))`); non-finite values become `fallback`.
pub fn forecasts_to_beams(forecast: &[f64], q_beams: usize, fallback: usize) -> Vec<usize> {
    let hi = q_beams.saturating_sub(1) as f64;
    forecast
        .iter()
        .map(|&f| {
            if f.is_finite() {
                round_half_even(f.clamp(0.0, hi)) as usize
            } else {
                fallback.min(q_beams.saturating_sub(1))
            }
        })
        .collect()
}

/// The ARIMA beam-prediction baseline: fits [`AutoArima::default`] to the
/// recent best-beam indices, forecasts `steps` pilots ahead and maps the
/// forecasts to beam indices in `0..q_beams`.
///
/// Never panics. When no model can be fitted (pmdarima would raise) the
/// last observed beam is repeated; an empty history gives beam 0.
pub fn forecast_beams(series_of_beams: &[usize], steps: usize, q_beams: usize) -> Vec<usize> {
    let last = series_of_beams
        .last()
        .copied()
        .unwrap_or(0)
        .min(q_beams.saturating_sub(1));
    let y: Vec<f64> = series_of_beams.iter().map(|&b| b as f64).collect();
    match AutoArima::default().fit(&y) {
        Ok(fit) => forecasts_to_beams(&fit.forecast(steps), q_beams, last),
        Err(_) => vec![last; steps],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beams_are_clipped_and_rounded_half_even() {
        let f = [-3.0, 0.5, 1.5, 2.4999, 62.7, 80.0, f64::NAN];
        assert_eq!(forecasts_to_beams(&f, 64, 7), vec![0, 0, 2, 2, 63, 63, 7]);
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        assert_eq!(forecast_beams(&[], 3, 64), vec![0, 0, 0]);
        assert_eq!(forecast_beams(&[5], 2, 64).len(), 2);
        assert_eq!(forecast_beams(&[5, 6], 2, 64).len(), 2);
        assert_eq!(forecast_beams(&[63; 10], 4, 64).len(), 4);
    }
}
