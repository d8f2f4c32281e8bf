//! What a data set is: kind (train / val / test / long), number of
//! trajectories and periods, the query instants inside each period, speeds,
//! seed, mobility, noise and the array/codebook. Serialisable, so every set
//! carries the settings that made it.

use crate::area::AreaRecord;
use crate::blockers::BlockerConfig;
use crate::error::{DatasetError, Result};
use crate::limits::{
    check, check_count, DURATION, ELEMENT_SPACING, MAX_CELLS, MAX_PERIODS, MAX_QUERIES, MAX_SPEEDS,
    MAX_TRAJECTORIES, PERIOD, SPEED,
};
use crate::mobility::MobilityConfig;
use aoba_channel::{CodebookKind, NoiseModel, MAX_BEAMS, MAX_ELEMENTS, MAX_WEIGHTS};
use serde::{Deserialize, Serialize};

/// The four kinds of the paper's protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DatasetKind {
    /// 1 s trajectories, 9 query instants per period at sorted uniform random offsets.
    Train,
    /// Query instants tau = 0.1 .. 0.9.
    Val,
    /// Query instants tau = 0.01 .. 0.99.
    Test,
    /// 4 s trajectories (40 periods), tau = 0.01 .. 0.99.
    Long,
}

impl std::str::FromStr for DatasetKind {
    type Err = DatasetError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "train" => Ok(Self::Train),
            "val" => Ok(Self::Val),
            "test" => Ok(Self::Test),
            "long" => Ok(Self::Long),
            _ => Err(DatasetError::config(
                "kind",
                s,
                "expected train, val, test or long",
            )),
        }
    }
}

impl std::fmt::Display for DatasetKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Train => "train",
            Self::Val => "val",
            Self::Test => "test",
            Self::Long => "long",
        })
    }
}

/// Query instants inside a period, as fractions tau of the period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum QueryInstants {
    /// `count` sorted uniform random offsets in (0, 1), drawn per period.
    RandomSorted {
        /// Instants per period.
        count: usize,
    },
    /// The same offsets in every period.
    Fixed {
        /// Offsets in (0, 1), increasing.
        taus: Vec<f64>,
    },
}

impl QueryInstants {
    /// Offsets `step, 2 step, ..., (n) step`, e.g. `grid(99)` = 0.01 .. 0.99.
    pub fn grid(n: usize) -> Self {
        let step = 1.0 / (n + 1) as f64;
        Self::Fixed {
            taus: (1..=n).map(|k| k as f64 * step).collect(),
        }
    }
    /// Number of instants per period.
    pub fn count(&self) -> usize {
        match self {
            Self::RandomSorted { count } => *count,
            Self::Fixed { taus } => taus.len(),
        }
    }
}

/// Full description of a data set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetSpec {
    /// Kind (sets the defaults below).
    pub kind: DatasetKind,
    /// Number of trajectories.
    pub trajectories: usize,
    /// Alignment periods per trajectory (pilots).
    pub periods: usize,
    /// Alignment period T (s).
    pub period_s: f64,
    /// Query instants per period.
    pub queries: QueryInstants,
    /// Speeds (m/s); trajectory `i` moves at `speeds_mps[i % len]`.
    pub speeds_mps: Vec<f64>,
    /// Seed of every random draw of the set.
    pub seed: u64,
    /// Mobility.
    pub mobility: MobilityConfig,
    /// Pilot noise.
    pub noise: NoiseModel,
    /// Codebook size Q.
    pub beams: usize,
    /// BS antennas M.
    pub elements: usize,
    /// Element spacing in wavelengths.
    pub spacing_wavelengths: f64,
    /// Codebook form.
    pub codebook: CodebookKind,
    /// The user area of a mesh scene the users moved in (scene, source,
    /// settings, counts): filled in by the generator; absent on a box
    /// scene's grid (so an O1 spec reads and writes as before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<AreaRecord>,
    /// Moving blockers (vehicles) that attenuate the paths they cross; none
    /// in the paper's sets (absent from their specs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blockers: Option<BlockerConfig>,
}

impl DatasetSpec {
    /// The paper's defaults for `kind` at one speed.
    pub fn new(kind: DatasetKind, speed_mps: f64, seed: u64) -> Self {
        let (trajectories, periods, queries) = match kind {
            DatasetKind::Train => (10_240, 10, QueryInstants::RandomSorted { count: 9 }),
            DatasetKind::Val => (2_560, 10, QueryInstants::grid(9)),
            DatasetKind::Test => (2_560, 10, QueryInstants::grid(99)),
            DatasetKind::Long => (512, 40, QueryInstants::grid(99)),
        };
        Self {
            kind,
            trajectories,
            periods,
            period_s: 0.1,
            queries,
            speeds_mps: vec![speed_mps],
            seed,
            mobility: MobilityConfig::default(),
            noise: NoiseModel::default(),
            beams: 64,
            elements: 64,
            spacing_wavelengths: 0.5,
            codebook: CodebookKind::Centered,
            area: None,
            blockers: None,
        }
    }

    /// Instants stored per period: the pilot plus the queries.
    pub fn instants_per_period(&self) -> usize {
        1 + self.queries.count()
    }

    /// Duration of a trajectory (s).
    pub fn duration_s(&self) -> f64 {
        self.periods as f64 * self.period_s
    }

    /// Check every field against [`crate::limits`]; the error names the
    /// field, the value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        check_count("trajectories", self.trajectories, 1, MAX_TRAJECTORIES)?;
        check_count("periods", self.periods, 1, MAX_PERIODS)?;
        check("period_s", self.period_s, PERIOD)?;
        check("duration (periods x period_s)", self.duration_s(), DURATION)?;
        check_count("speeds_mps (count)", self.speeds_mps.len(), 1, MAX_SPEEDS)?;
        for (i, &v) in self.speeds_mps.iter().enumerate() {
            check(&format!("speeds_mps[{i}]"), v, SPEED)?;
        }
        match &self.queries {
            QueryInstants::RandomSorted { count } => {
                check_count("queries.count", *count, 1, MAX_QUERIES)?
            }
            QueryInstants::Fixed { taus } => {
                check_count("queries.taus (count)", taus.len(), 1, MAX_QUERIES)?;
                if taus.iter().any(|t| !(*t > 0.0 && *t < 1.0))
                    || taus.windows(2).any(|w| w[1] <= w[0])
                {
                    return Err(DatasetError::config(
                        "queries.taus",
                        format!("{taus:?}"),
                        "need increasing offsets in (0, 1)",
                    ));
                }
            }
        }
        check_count("beams", self.beams, 1, MAX_BEAMS)?;
        check_count("elements", self.elements, 1, MAX_ELEMENTS)?;
        // A DFT codebook of Q beams spans an M-element array's space only when
        // Q >= M (then sum_q |f_q^H h|^2 = Q/M |h|^2): with fewer beams than
        // elements, directions between beams go unseen, and a file whose
        // `elements` was raised over unchanged gains made every codebook model
        // (the EKF's) cost Q x M per step for nothing.
        if self.elements > self.beams {
            return Err(DatasetError::config(
                "elements",
                self.elements,
                format!(
                    "a DFT codebook of {} beams covers an array of at most {} elements \
                     (beams >= elements); set beams to at least elements",
                    self.beams, self.beams
                ),
            ));
        }
        if self.beams * self.elements > MAX_WEIGHTS {
            return Err(DatasetError::config(
                "beams x elements",
                format!("{} x {}", self.beams, self.elements),
                format!("a codebook holds at most {MAX_WEIGHTS} weights"),
            ));
        }
        check(
            "spacing_wavelengths",
            self.spacing_wavelengths,
            ELEMENT_SPACING,
        )?;
        let cells = self.trajectories as u128
            * self.periods as u128
            * self.instants_per_period() as u128
            * self.beams as u128;
        if cells > MAX_CELLS {
            return Err(DatasetError::config(
                "trajectories x periods x instants x beams",
                cells,
                format!("at most {MAX_CELLS} beam gains in one set"),
            ));
        }
        self.noise.validate()?;
        if let Some(b) = &self.blockers {
            b.validate()?;
        }
        Ok(())
    }
}
