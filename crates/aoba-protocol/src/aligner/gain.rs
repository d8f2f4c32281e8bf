//! What the switching rule learns at the end of a period, from its last
//! query instant: the adaptive rule's gain (the genie's normalised gain, or
//! the measured power on the data beam over the stage's strongest pilot) and
//! the triggered rule's observation.

use crate::stage::{Environment, Genie, Mode, Stage};
use crate::switching::{GainSource, PeriodObservation, SwitchingRule};

/// The last query instant of period `n`, the beams used in the period and
/// the power of the strongest pilot of the period's stage.
#[derive(Debug, Clone, Copy)]
pub(super) struct LastInstant<'a> {
    /// Period index.
    pub n: usize,
    /// Beam used at each query instant.
    pub beams: &'a [usize],
    /// Strongest pilot power of the period's stage.
    pub stage_power: f64,
}

impl LastInstant<'_> {
    /// The last query instant.
    fn k(&self) -> usize {
        self.beams.len().saturating_sub(1)
    }

    /// The data beam at the last query instant.
    fn beam(&self) -> usize {
        self.beams[self.k()]
    }

    /// Power measured on the data beam over the stage's strongest pilot.
    fn fade(&self, env: &mut dyn Environment) -> f64 {
        let p = env.data_power(self.n, self.k(), self.beam());
        p / self.stage_power.max(1e-300)
    }
}

/// The gain fed to `rule` (NaN, never recorded, for rules other than adaptive
/// or for a genie gain without a genie).
pub(super) fn switching_gain(
    rule: &SwitchingRule,
    genie: Option<&dyn Genie>,
    env: &mut dyn Environment,
    at: LastInstant<'_>,
) -> f64 {
    match (rule, genie) {
        (
            SwitchingRule::Adaptive {
                gain: GainSource::Genie,
            },
            Some(g),
        ) => g.normalized_gain(at.n, at.k(), at.beam()),
        (
            SwitchingRule::Adaptive {
                gain: GainSource::Measured,
            },
            _,
        ) => at.fade(env),
        _ => f64::NAN,
    }
}

/// What the triggered rule sees of a period whose stage was `stage`.
pub(super) fn observation(
    mode: Mode,
    stage: &Stage,
    env: &mut dyn Environment,
    at: LastInstant<'_>,
) -> PeriodObservation {
    let i = stage.strongest_index();
    PeriodObservation {
        mode,
        power_ratio: at.fade(env),
        on_edge: i == 0 || i + 1 == stage.probed.len(),
    }
}
