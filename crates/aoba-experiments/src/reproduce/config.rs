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
    /// How the trajectories of each set run (the same numbers either way; the
    /// one-by-one reference is there to time and check the lockstep batches).
    /// Written only when not the default.
    #[serde(default, skip_serializing_if = "is_lockstep", with = "run_order")]
    pub run_order: crate::RunOrder,
}

fn is_lockstep(order: &crate::RunOrder) -> bool {
    *order == crate::RunOrder::Lockstep
}

/// `run_order` as `"lockstep"` or `"one_by_one"`.
mod run_order {
    use crate::RunOrder;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(order: &RunOrder, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(match order {
            RunOrder::Lockstep => "lockstep",
            RunOrder::OneByOne => "one_by_one",
        })
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<RunOrder, D::Error> {
        match String::deserialize(d)?.as_str() {
            "lockstep" => Ok(RunOrder::Lockstep),
            "one_by_one" => Ok(RunOrder::OneByOne),
            other => Err(serde::de::Error::custom(format!(
                "run_order `{other}`: expected `lockstep` or `one_by_one`"
            ))),
        }
    }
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
            run_order: crate::RunOrder::Lockstep,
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
        // The run order is written only when it is the reference's, and read back.
        assert!(quick.get("run_order").is_none());
        let one = ReproduceConfig {
            run_order: crate::RunOrder::OneByOne,
            ..ReproduceConfig::quick()
        };
        let v = serde_json::to_value(&one).unwrap();
        assert_eq!(v["run_order"], "one_by_one");
        assert_eq!(serde_json::from_value::<ReproduceConfig>(v).unwrap(), one);
        let mut bad = serde_json::to_value(&one).unwrap();
        bad["run_order"] = "sideways".into();
        let e = serde_json::from_value::<ReproduceConfig>(bad).unwrap_err();
        assert!(e.to_string().contains("run_order `sideways`"), "{e}");
    }
}
