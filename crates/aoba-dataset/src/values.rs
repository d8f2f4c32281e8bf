//! The values of a data set read from a file, checked: every pilot, offset,
//! gain, noise variance, time and position finite (offsets in [0, 1), gains
//! and variances >= 0), and every `best_beam` label the arg-max of its
//! instant's `beam_gains`. A file whose numbers were damaged or edited fails
//! here, naming the trajectory, rather than scoring a model on wrong truth.

use crate::error::{DatasetError, Result};
use crate::sample::{Dataset, TrajectorySample};

/// `x` written compactly for a message: at most 12 decimals with trailing
/// zeros dropped (`0.01`, not `0.010000000000000002`), in exponent form when
/// `|x|` >= 1e6 or < 1e-4 (`1e308`, not 309 digits).
pub fn compact(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 {
        return format!("{x}");
    }
    if !(1e-4..1e6).contains(&a) {
        return format!("{x:e}");
    }
    let s = format!("{x:.12}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn non_finite(what: &str, s: &TrajectorySample) -> DatasetError {
    DatasetError::NonFinite {
        what: what.into(),
        trajectory: s.index,
    }
}

fn check_sample(s: &TrajectorySample) -> Result<()> {
    let finite32 = |v: &[f32]| v.iter().all(|x| x.is_finite());
    let finite64 = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !finite32(&s.pilots_re) || !finite32(&s.pilots_im) {
        return Err(non_finite("pilots", s));
    }
    if !s.tau.iter().all(|t| (0.0..1.0).contains(t)) {
        return Err(non_finite("tau (or outside [0, 1))", s));
    }
    if !s.beam_gains.iter().all(|g| g.is_finite() && *g >= 0.0) {
        return Err(non_finite("beam_gains (or negative)", s));
    }
    if !s.noise_variance.iter().all(|v| v.is_finite() && *v >= 0.0) {
        return Err(non_finite("noise_variance (or negative)", s));
    }
    if !finite64(&s.times_s) || !s.positions.iter().all(|p| finite64(p)) {
        return Err(non_finite("times_s or positions", s));
    }
    for (j, (gains, &label)) in s.beam_gains.chunks(s.beams).zip(&s.best_beam).enumerate() {
        let max = gains.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let label = label as usize;
        if gains.get(label).is_none_or(|&g| g < max) {
            let best = gains.iter().position(|&g| g == max).unwrap_or(0);
            return Err(DatasetError::Label {
                trajectory: s.index,
                period: j / s.instants,
                instant: j % s.instants,
                label,
                best,
            });
        }
    }
    Ok(())
}

impl Dataset {
    /// Checks the values of every trajectory (see the module documentation); the
    /// error names the first trajectory at fault. A set without trajectories is an
    /// error too.
    pub fn check_values(&self) -> Result<()> {
        if self.samples.is_empty() {
            return Err(DatasetError::config(
                "trajectories",
                0,
                "the set holds no trajectory",
            ));
        }
        self.samples.iter().try_for_each(check_sample)
    }
}

#[cfg(test)]
mod tests {
    use super::compact;

    #[test]
    fn huge_and_tiny_numbers_are_written_in_exponent_form() {
        assert_eq!(compact(1e300), "1e300");
        assert_eq!(compact(-1e308), "-1e308");
        assert_eq!(compact(2.5e-7), "2.5e-7");
        assert_eq!(compact(0.1 + 0.2), "0.3");
        assert_eq!(compact(20.0), "20");
        assert_eq!(compact(0.0), "0");
        assert_eq!(compact(f64::NAN), "NaN");
    }
}
