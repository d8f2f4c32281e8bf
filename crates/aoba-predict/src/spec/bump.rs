//! The bump head's input channels and initial values (the physics encoding's layout,
//! shared by the burn module, the native engine and the pilot encoder).

/// Input channel of the beam positions.
pub const POSITION_CHANNEL: usize = 2;
/// Input channel of the fractional peak.
pub const PEAK_CHANNEL: usize = 3;
/// Input channel of the drift.
pub const DRIFT_CHANNEL: usize = 4;
/// Gain of the drift channel (drift per period, units of `Q - 1` beams, times this).
pub const DRIFT_GAIN: f32 = 8.0;
/// Initial width: `exp(log_kappa) * d^2` is about 2 for one beam of a 64-beam codebook.
pub const INITIAL_LOG_KAPPA: f32 = 9.0;
/// Initial height: `ln 2`, about 2.2 logits below the centre one beam away.
pub const INITIAL_LOG_ALPHA: f32 = std::f32::consts::LN_2;
