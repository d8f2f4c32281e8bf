//! The sizes and settings of a `reproduce` run ([`ReproduceConfig`]) and its
//! scale ([`Scale`]), both written into `results.json` and `report.md`.

use serde::{Deserialize, Serialize};

/// How big a `reproduce` run is; serialised as `"quick"` or `"full"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Reduced sizes that finish in minutes on 2 cores.
    Quick,
    /// The paper's scale.
    Full,
}

impl std::fmt::Display for Scale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Quick => "quick",
            Self::Full => "full",
        })
    }
}

/// Sizes and settings of a reproduce run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReproduceConfig {
    /// Quick or full.
    pub scale: Scale,
    /// Speeds (m/s).
    pub speeds_mps: Vec<f64>,
    /// Test trajectories (1 s) per speed.
    pub test_trajectories: usize,
    /// Long trajectories (4 s) per speed.
    pub long_trajectories: usize,
    /// The speed of the per-instant figures (Fig. 5a, 6a).
    pub focus_speed_mps: f64,
    /// Base seed; every set and model derives its seed from it.
    pub seed: u64,
    /// Tracking beams S.
    pub tracking_beams: usize,
    /// Periodic switching: a scan every this many periods.
    pub periodic_every: usize,
    /// Resamples of the percentile bootstrap behind every 95% interval (absent in
    /// older files: 2,000).
    #[serde(default = "default_resamples")]
    pub bootstrap_resamples: usize,
}

fn default_resamples() -> usize {
    crate::stats::DEFAULT_RESAMPLES
}

impl ReproduceConfig {
    /// Reduced sizes that finish in minutes on 2 cores.
    pub fn quick() -> Self {
        Self {
            scale: Scale::Quick,
            speeds_mps: vec![5.0, 10.0, 15.0, 20.0, 25.0, 30.0],
            test_trajectories: 48,
            long_trajectories: 16,
            focus_speed_mps: 10.0,
            seed: 2024,
            tracking_beams: aoba_protocol::PAPER_TRACKING_BEAMS,
            periodic_every: aoba_protocol::PAPER_SCAN_EVERY,
            bootstrap_resamples: default_resamples(),
        }
    }
    /// The paper's scale (2,560 test trajectories per speed).
    pub fn full() -> Self {
        Self {
            scale: Scale::Full,
            test_trajectories: 2560,
            long_trajectories: 512,
            ..Self::quick()
        }
    }
}

impl ReproduceConfig {
    /// The bootstrap of every interval of the run: its resamples, 95%, and a seed
    /// derived from the run's.
    pub fn bootstrap(&self) -> crate::stats::Bootstrap {
        crate::stats::Bootstrap {
            resamples: self.bootstrap_resamples,
            ..crate::stats::Bootstrap::new(self.seed.wrapping_mul(31).wrapping_add(0xB007))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_serialises_as_the_strings_results_json_always_had() {
        let quick = serde_json::to_value(ReproduceConfig::quick()).unwrap();
        assert_eq!(quick["scale"], "quick");
        let full = serde_json::to_value(ReproduceConfig::full()).unwrap();
        assert_eq!(full["scale"], "full");
        assert_eq!(Scale::Quick.to_string(), "quick");
        assert_eq!(Scale::Full.to_string(), "full");
        let back: ReproduceConfig = serde_json::from_value(full.clone()).unwrap();
        assert_eq!(back, ReproduceConfig::full());
        // Files written before the intervals read with 2,000 resamples.
        let mut old = full;
        old.as_object_mut().unwrap().remove("bootstrap_resamples");
        let back: ReproduceConfig = serde_json::from_value(old).unwrap();
        assert_eq!(back.bootstrap_resamples, 2000);
    }
}
