//! A data set a user asks for by its options: the kind, the speeds, the sizes,
//! the seed, the speed profile, the noise and the codebook, turned into the
//! [`DatasetSpec`] the generator takes. `aoba dataset` and the Python package's
//! `aoba.dataset` share it, so the same options give the same set.

use aoba_channel::{CodebookKind, LinkBudget, NoiseModel};
use aoba_dataset::{DatasetKind, DatasetSpec, SpeedProfile};

/// A speed profile by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProfileChoice {
    /// Acceleration drawn once, uniform in (0, 0.2 v) (the authors').
    #[default]
    Authors,
    /// Constant speed.
    Constant,
    /// Acceleration redrawn every 100 ms, normal with std 0.2 v m/s^2.
    Random,
}

impl std::str::FromStr for ProfileChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "authors" => Ok(Self::Authors),
            "constant" => Ok(Self::Constant),
            "random" => Ok(Self::Random),
            other => Err(format!(
                "profile `{other}`: expected authors, constant or random"
            )),
        }
    }
}

/// The options of `aoba dataset` that shape the set (its defaults are the
/// command's).
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetOptions {
    /// Kind of set.
    pub kind: DatasetKind,
    /// Speeds (m/s); trajectory i uses speed i mod count.
    pub speeds_mps: Vec<f64>,
    /// Number of trajectories (default: the paper's for the kind).
    pub trajectories: Option<usize>,
    /// Periods per trajectory (default: the kind's).
    pub periods: Option<usize>,
    /// Seed of every random draw.
    pub seed: u64,
    /// Speed profile.
    pub profile: ProfileChoice,
    /// Snap positions to the user grid (as the authors did).
    pub snap: bool,
    /// Fixed SNR on the best beam (dB) instead of the link budget.
    pub snr_db: Option<f64>,
    /// No pilot noise (ignored when `snr_db` is given).
    pub noiseless: bool,
    /// Transmit power (dBm) of the link budget.
    pub tx_power_dbm: f64,
    /// Codebook form.
    pub codebook: CodebookKind,
}

impl DatasetOptions {
    /// The spec these options ask for (not yet validated: `DatasetSpec::validate`
    /// names what is out of range; an empty speed list is caught there).
    pub fn spec(&self) -> DatasetSpec {
        let first_speed = self.speeds_mps.first().copied().unwrap_or(f64::NAN);
        let mut spec = DatasetSpec::new(self.kind, first_speed, self.seed);
        spec.speeds_mps = self.speeds_mps.clone();
        if let Some(n) = self.trajectories {
            spec.trajectories = n;
        }
        if let Some(p) = self.periods {
            spec.periods = p;
        }
        spec.mobility.snap_to_grid = self.snap;
        spec.mobility.profile = match self.profile {
            ProfileChoice::Authors => SpeedProfile::default(),
            ProfileChoice::Constant => SpeedProfile::Constant,
            ProfileChoice::Random => SpeedProfile::RandomAcceleration {
                std_mps2: 0.2 * first_speed,
                interval_s: 0.1,
            },
        };
        spec.noise = match (self.snr_db, self.noiseless) {
            (Some(snr_db), _) => NoiseModel::Snr { snr_db },
            (None, true) => NoiseModel::Noiseless,
            (None, false) => NoiseModel::LinkBudget(LinkBudget {
                tx_power_dbm: self.tx_power_dbm,
                ..LinkBudget::default()
            }),
        };
        spec.codebook = self.codebook;
        spec
    }
}
