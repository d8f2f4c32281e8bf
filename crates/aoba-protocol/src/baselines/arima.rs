//! ARIMA baseline (FACTS §6): pmdarima-compatible `auto_arima` (crate
//! `aoba-arima`) on the series of strongest measured beams of the last
//! `window` alignment stages. The fit's one-step forecast is the beam at the
//! next pilot; inside the period the beam moves linearly from the current
//! measured beam to that forecast (tau = 0 .. 1), clipped and rounded.
//! (The authors "forecast 99 steps of the best-beam index series"; with one
//! value per pilot, 99 steps would reach 9.9 s ahead, so we read the series
//! at the pilot rate and interpolate within the period.) A series shorter
//! than 3 pilots, or constant, holds the current beam: pmdarima fits a
//! zero-mean (0,0,0) model to a constant series and would forecast beam 0.

use crate::aligner::{BeamPredictor, PredictionContext};
use crate::stage::Genie;
use aoba_arima::AutoArima;

/// The ARIMA predictor.
#[derive(Debug, Clone)]
pub struct ArimaPredictor {
    /// Pilots in the series (the paper's window: 10).
    pub window: usize,
}

impl Default for ArimaPredictor {
    fn default() -> Self {
        Self { window: 10 }
    }
}

/// Beams at offsets `taus` from a series of past beams (last = now).
pub fn arima_beams(series: &[usize], taus: &[f64], q: usize) -> Vec<usize> {
    let now = *series.last().expect("non-empty series") as f64;
    let y: Vec<f64> = series.iter().map(|&b| b as f64).collect();
    if y.len() < 3 || y.iter().all(|&v| v == now) {
        return vec![now as usize; taus.len()];
    }
    let next = match AutoArima::default().fit(&y) {
        Ok(fit) => fit
            .forecast(1)
            .first()
            .copied()
            .filter(|v| v.is_finite())
            .unwrap_or(now),
        Err(_) => now,
    };
    taus.iter()
        .map(|&t| (now + t * (next - now)).round().clamp(0.0, (q - 1) as f64) as usize)
        .collect()
}

impl BeamPredictor for ArimaPredictor {
    fn name(&self) -> String {
        "ARIMA".into()
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        let start = ctx.stages.len().saturating_sub(self.window);
        let series: Vec<usize> = ctx.stages[start..]
            .iter()
            .map(|s| s.strongest_beam())
            .collect();
        arima_beams(&series, ctx.taus, ctx.beams)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extrapolates_a_steady_climb_and_holds_a_single_point() {
        let series = [20, 21, 22, 23, 24, 25, 26, 27, 28, 29];
        let b = arima_beams(&series, &[0.01, 0.5, 0.99], 64);
        assert_eq!(b[0], 29);
        assert!(b[2] >= 29 && b[2] <= 31, "{b:?}");
        assert_eq!(arima_beams(&[7], &[0.5], 64), vec![7]);
        // Never outside the codebook.
        assert!(arima_beams(&[60, 61, 62, 63, 63, 63, 63, 63, 63, 63], &[0.99], 64)[0] <= 63);
    }
}
