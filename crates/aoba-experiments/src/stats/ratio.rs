//! A ratio metric kept per unit (trajectory): the numerator and denominator of
//! each, so that the metric of any set of units is the ratio of their sums.

use anyhow::{bail, ensure, Result};

/// The numerator and denominator of a ratio metric, one pair per trajectory:
/// a mean gain is (gain summed over the trajectory's instants, its instants),
/// an accuracy (hits, instants), an overhead (beams probed, Q x periods). A plain
/// per-trajectory mean has denominators 1.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RatioSamples {
    /// Numerator of each trajectory.
    pub num: Vec<f64>,
    /// Denominator of each trajectory.
    pub den: Vec<f64>,
}

impl RatioSamples {
    /// Add one trajectory.
    pub fn push(&mut self, num: f64, den: f64) {
        self.num.push(num);
        self.den.push(den);
    }

    /// Trajectories held.
    pub fn len(&self) -> usize {
        self.num.len()
    }

    /// True when no trajectory is held.
    pub fn is_empty(&self) -> bool {
        self.num.is_empty()
    }

    /// An error unless there is at least one trajectory, as many numerators as
    /// denominators, and every value is finite.
    pub fn check(&self) -> Result<()> {
        ensure!(!self.is_empty(), "no trajectories");
        ensure!(
            self.num.len() == self.den.len(),
            "{} numerators but {} denominators",
            self.num.len(),
            self.den.len()
        );
        if let Some(i) =
            (0..self.len()).find(|&i| !(self.num[i].is_finite() && self.den[i].is_finite()))
        {
            bail!(
                "trajectory {i}: numerator {} over denominator {} is not finite",
                self.num[i],
                self.den[i]
            );
        }
        Ok(())
    }

    /// The metric over all trajectories: the sum of numerators over the sum of
    /// denominators (an error when that is not a finite number).
    pub fn value(&self) -> Result<f64> {
        self.check()?;
        let v = self.num.iter().sum::<f64>() / self.den.iter().sum::<f64>();
        ensure!(v.is_finite(), "the ratio of sums is {v}");
        Ok(v)
    }

    /// The mean over seeds of the same trajectories: numerators averaged, the
    /// denominators (which must agree, trajectory by trajectory) kept, so that the
    /// ratio of sums is the mean of the seeds' ratios.
    pub fn mean_over_seeds(seeds: &[&RatioSamples]) -> Result<RatioSamples> {
        let Some(first) = seeds.first() else {
            bail!("no seeds to average");
        };
        for (k, s) in seeds.iter().enumerate() {
            s.check()?;
            ensure!(
                s.den == first.den,
                "seed {k} has other denominators than seed 0 (not the same trajectories?)"
            );
        }
        let n = seeds.len() as f64;
        let num = (0..first.len())
            .map(|i| seeds.iter().map(|s| s.num[i]).sum::<f64>() / n)
            .collect();
        Ok(RatioSamples {
            num,
            den: first.den.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_value_is_the_ratio_of_sums_not_the_mean_of_ratios() {
        let mut s = RatioSamples::default();
        s.push(1.0, 1.0);
        s.push(0.0, 3.0);
        assert_eq!(s.value().unwrap(), 0.25);
    }

    #[test]
    fn nan_and_empty_are_errors() {
        assert!(RatioSamples::default().value().is_err());
        let mut s = RatioSamples::default();
        s.push(f64::NAN, 1.0);
        assert!(s.value().unwrap_err().to_string().contains("not finite"));
        let mut z = RatioSamples::default();
        z.push(0.0, 0.0);
        assert!(z.value().is_err());
    }

    #[test]
    fn the_seed_mean_averages_numerators_over_equal_denominators() {
        let a = RatioSamples {
            num: vec![1.0, 2.0],
            den: vec![2.0, 2.0],
        };
        let b = RatioSamples {
            num: vec![2.0, 1.0],
            den: vec![2.0, 2.0],
        };
        let m = RatioSamples::mean_over_seeds(&[&a, &b]).unwrap();
        assert_eq!(m.num, vec![1.5, 1.5]);
        assert_eq!(
            m.value().unwrap(),
            (a.value().unwrap() + b.value().unwrap()) / 2.0
        );
        let c = RatioSamples {
            num: vec![1.0, 2.0],
            den: vec![1.0, 2.0],
        };
        assert!(RatioSamples::mean_over_seeds(&[&a, &c]).is_err());
    }
}
