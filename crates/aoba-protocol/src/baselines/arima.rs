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
//!
//! The forecast is a pure function of the series, and trajectories share
//! short series often (a user's first pilots, users on the same street at the
//! same speed), so a predictor and its clones keep the forecasts in one table
//! (`Forecasts`): a fit is done once per distinct series, and the beams are
//! those of a fresh fit, bit for bit.

use crate::aligner::{BeamPredictor, PredictionContext};
use crate::stage::Genie;
use aoba_arima::AutoArima;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Distinct series whose forecasts are kept (each at most the window's 10
/// beams: a few hundred bytes), after which new ones are fitted but not kept.
const MAX_KEPT_FORECASTS: usize = 1 << 20;

/// The one-step forecasts of the series fitted so far, shared by a predictor
/// and its clones.
#[derive(Debug, Default)]
struct Forecasts(Mutex<HashMap<Vec<usize>, f64>>);

/// The one-step forecast of `y` (the beams of `series`), or `now` where the
/// fit fails or is not finite: from `kept` when this series was fitted before.
fn forecast_of(kept: &Forecasts, series: &[usize], y: &[f64], now: f64) -> f64 {
    let kept = &kept.0;
    if let Some(next) = kept.lock().ok().and_then(|m| m.get(series).copied()) {
        return next;
    }
    let next = match AutoArima::default().fit(y) {
        Ok(fit) => fit
            .forecast(1)
            .first()
            .copied()
            .filter(|v| v.is_finite())
            .unwrap_or(now),
        Err(_) => now,
    };
    if let Ok(mut m) = kept.lock() {
        if m.len() < MAX_KEPT_FORECASTS {
            m.insert(series.to_vec(), next);
        }
    }
    next
}

/// The ARIMA predictor. Its clones share the forecasts fitted so far.
#[derive(Debug, Clone)]
pub struct ArimaPredictor {
    /// Pilots in the series (the paper's window: 10).
    pub window: usize,
    kept: Arc<Forecasts>,
}

impl Default for ArimaPredictor {
    fn default() -> Self {
        Self {
            window: 10,
            kept: Arc::default(),
        }
    }
}

/// Beams at offsets `taus` from a series of past beams (last = now), with the
/// forecasts in `kept`.
fn beams_with(kept: &Forecasts, series: &[usize], taus: &[f64], q: usize) -> Vec<usize> {
    let now = *series.last().expect("non-empty series") as f64;
    let y: Vec<f64> = series.iter().map(|&b| b as f64).collect();
    if y.len() < 3 || y.iter().all(|&v| v == now) {
        return vec![now as usize; taus.len()];
    }
    let next = forecast_of(kept, series, &y, now);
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
        beams_with(&self.kept, &series, ctx.taus, ctx.beams)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arima_beams(series: &[usize], taus: &[f64], q: usize) -> Vec<usize> {
        beams_with(&Forecasts::default(), series, taus, q)
    }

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

    #[test]
    fn a_kept_forecast_is_the_fresh_fits_to_the_bit() {
        let series = [5usize, 9, 12, 14, 19, 21, 26];
        let y: Vec<f64> = series.iter().map(|&b| b as f64).collect();
        let fresh = AutoArima::default().fit(&y).unwrap().forecast(1)[0];
        let kept = Forecasts::default();
        let first = forecast_of(&kept, &series, &y, 26.0);
        let again = forecast_of(&kept, &series, &y, 26.0);
        assert_eq!(kept.0.lock().unwrap().len(), 1);
        assert_eq!(first.to_bits(), fresh.to_bits());
        assert_eq!(again.to_bits(), fresh.to_bits());
        // Another series is fitted for itself.
        let other = [5usize, 9, 12, 14, 19, 21, 25];
        let yo: Vec<f64> = other.iter().map(|&b| b as f64).collect();
        let fo = AutoArima::default().fit(&yo).unwrap().forecast(1)[0];
        assert_eq!(
            forecast_of(&kept, &other, &yo, 25.0).to_bits(),
            fo.to_bits()
        );
        assert_eq!(kept.0.lock().unwrap().len(), 2);
    }
}
