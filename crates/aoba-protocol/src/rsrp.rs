//! Pilots as a UE reports them: L1-RSRP in dBm, quantised to 7 bits over the
//! reporting range of 3GPP's AI/ML beam-management study, [-140, -44] dBm in
//! 1 dB steps. Values outside the range are clamped to it, never dropped.
//!
//! A pilot `y` is kept in channel units (divided by `sqrt(P_tx)`, see
//! `aoba_channel::noisy_pilots`), so its received power over the band is `|y|^2 P_tx`.
//! RSRP is the power per resource element, so with `N_RE = B / Δf` subcarriers
//! `RSRP = 10 log10 |y|^2 + P_tx[dBm] - 10 log10 N_RE` (Δf = 120 kHz, FR2 numerology 3).
//! A predictor fed reports sees, per probed beam, the real amplitude that the quantised
//! report stands for: the power survives to 1 dB, the phase is gone.

use aoba_channel::NoiseModel;
use num_complex::Complex32;
use serde::{Deserialize, Serialize};

/// Lowest reportable RSRP (dBm).
pub const RSRP_MIN_DBM: f64 = -140.0;
/// Highest reportable RSRP (dBm).
pub const RSRP_MAX_DBM: f64 = -44.0;
/// Quantisation step (dB).
pub const RSRP_STEP_DB: f64 = 1.0;
/// Bits of one report (97 levels fit in 7 bits).
pub const RSRP_BITS: u32 = 7;
/// Subcarrier spacing of the reference signal (Hz): FR2, numerology 3.
pub const SUBCARRIER_SPACING_HZ: f64 = 120e3;

/// What the base station receives of each probed beam.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PilotReport {
    /// The complex pilot (the paper's input).
    #[default]
    Complex,
    /// A 7-bit L1-RSRP report per beam.
    Rsrp {
        /// Base-station transmit power (dBm) that turns channel units into dBm.
        tx_power_dbm: f64,
        /// Resource elements the band's power spreads over, `B / Δf`.
        resource_elements: f64,
    },
}

impl PilotReport {
    /// RSRP reports for a data set with noise model `noise`: the transmit power of
    /// its link budget. `None` for a set whose noise has no absolute power
    /// (a fixed SNR or no noise), where dBm are undefined.
    pub fn rsrp_for(noise: &NoiseModel) -> Option<Self> {
        match noise {
            NoiseModel::LinkBudget(b) => Some(Self::Rsrp {
                tx_power_dbm: b.tx_power_dbm,
                resource_elements: (b.bandwidth_hz / SUBCARRIER_SPACING_HZ).max(1.0),
            }),
            _ => None,
        }
    }

    /// The pilots as reported: unchanged for [`PilotReport::Complex`], the amplitude of
    /// the quantised RSRP otherwise (NaN stays NaN).
    pub fn apply(&self, pilots: Vec<Complex32>) -> Vec<Complex32> {
        match *self {
            Self::Complex => pilots,
            Self::Rsrp {
                tx_power_dbm,
                resource_elements,
            } => {
                // dBm of a pilot = 10 log10 |y|^2 + offset.
                let offset = tx_power_dbm - 10.0 * resource_elements.log10();
                pilots
                    .into_iter()
                    .map(|y| {
                        let code = rsrp_code(rsrp_dbm(y, offset));
                        let amp = code
                            .map_or(f64::NAN, |c| 10f64.powf((rsrp_of_code(c) - offset) / 20.0));
                        Complex32::new(amp as f32, 0.0)
                    })
                    .collect()
            }
        }
    }

    /// Short name for tables: `complex` or `rsrp`.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Complex => "complex",
            Self::Rsrp { .. } => "rsrp",
        }
    }
}

/// Power of pilot `y` (channel units) in dBm, `10 log10 |y|^2 + offset_db` with
/// `offset_db = P_tx[dBm] - 10 log10 N_RE` (`-inf` for a zero pilot).
pub fn rsrp_dbm(y: Complex32, offset_db: f64) -> f64 {
    10.0 * (y.norm_sqr() as f64).log10() + offset_db
}

/// The 7-bit report of an RSRP: `round((clamp(rsrp, -140, -44) + 140) / 1 dB)`, 0..=96.
/// `None` for NaN.
pub fn rsrp_code(rsrp_dbm: f64) -> Option<u8> {
    if rsrp_dbm.is_nan() {
        return None;
    }
    let c = rsrp_dbm.clamp(RSRP_MIN_DBM, RSRP_MAX_DBM);
    Some(((c - RSRP_MIN_DBM) / RSRP_STEP_DB).round() as u8)
}

/// The RSRP (dBm) a report code stands for.
pub fn rsrp_of_code(code: u8) -> f64 {
    RSRP_MIN_DBM + code as f64 * RSRP_STEP_DB
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_clamp_at_the_range_edges_and_round_inside() {
        assert_eq!(rsrp_code(-140.0), Some(0));
        assert_eq!(rsrp_code(-44.0), Some(96));
        // Below and above the range: clamped to the edge codes, never dropped.
        assert_eq!(rsrp_code(-170.3), Some(0));
        assert_eq!(rsrp_code(f64::NEG_INFINITY), Some(0));
        assert_eq!(rsrp_code(-20.0), Some(96));
        assert_eq!(rsrp_code(f64::INFINITY), Some(96));
        // 1 dB steps, to the nearest.
        assert_eq!(rsrp_code(-100.4), Some(40));
        assert_eq!(rsrp_code(-100.6), Some(39));
        assert_eq!(rsrp_code(f64::NAN), None);
        // The top code fits the report size.
        assert!(u32::from(rsrp_code(RSRP_MAX_DBM).unwrap()) < 1 << RSRP_BITS);
        assert_eq!(rsrp_of_code(40), -100.0);
    }

    #[test]
    fn reports_keep_power_to_half_a_decibel_and_drop_the_phase() {
        let tx = 30.0;
        // |y|^2 = 1e-13 -> -130 + 30 = -100 dBm exactly; then -100.3 dBm.
        let a = 1e-13f64.sqrt() as f32;
        let b = (10f64.powf(-13.03)).sqrt() as f32;
        let r = PilotReport::Rsrp {
            tx_power_dbm: tx,
            resource_elements: 1.0,
        }
        .apply(vec![
            Complex32::new(0.0, a),
            Complex32::new(-b * 0.6, b * 0.8),
            Complex32::new(0.0, 0.0),
            Complex32::new(1.0, 0.0),
        ]);
        assert!((rsrp_dbm(r[0], tx) + 100.0).abs() < 1e-4);
        assert_eq!(r[0].im, 0.0);
        assert!(r[0].re > 0.0);
        assert!((rsrp_dbm(r[1], tx) + 100.0).abs() < 1e-4);
        // A zero pilot reports the floor; a huge one the ceiling.
        assert!((rsrp_dbm(r[2], tx) - RSRP_MIN_DBM).abs() < 1e-4);
        assert!((rsrp_dbm(r[3], tx) - RSRP_MAX_DBM).abs() < 1e-4);
        let nan = PilotReport::Rsrp {
            tx_power_dbm: tx,
            resource_elements: 1.0,
        }
        .apply(vec![Complex32::new(f32::NAN, 0.0)]);
        assert!(nan[0].re.is_nan());
        // 100 resource elements: 20 dB less per element.
        let per_re = PilotReport::Rsrp {
            tx_power_dbm: tx,
            resource_elements: 100.0,
        }
        .apply(vec![Complex32::new(0.0, 1e-4)]);
        // |y|^2 = 1e-8 -> -80 + 30 - 20 = -70 dBm per element, reported exactly.
        assert!((rsrp_dbm(per_re[0], tx - 20.0) + 70.0).abs() < 1e-4);
        assert!(nan[0].re.is_nan());
        let c = vec![Complex32::new(0.3, -0.2)];
        assert_eq!(PilotReport::Complex.apply(c.clone()), c);
    }
}
