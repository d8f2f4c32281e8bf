//! DeepMIMO v4 import: a scenario folder (one `.npz` per matrix, users x
//! paths, NaN for missing paths) used as a path source. A trajectory position
//! takes the paths of the nearest grid user, as the authors did with O1.
//!
//! Files: `{matrix}_t{set:03}_tx{tx:03}_r{rx:03}.npz` (or `{matrix}.npz`),
//! each holding one array. Needed: `rx_pos` (N x 3), `power` (dBW, read as
//! the path gain `10 log10 |alpha|^2` plus `power_offset_db`), `phase`
//! (degrees), `aod_az`, `aod_el` (degrees; zenith with 90 = horizon by
//! default), `delay` (s); optional: `inter` (0 = LoS).

use crate::channel::PathGain;
use crate::error::{ChannelError, Result};
use crate::geometry::Vec3;
use crate::limits::{show, COORDINATE, MAX_DEEPMIMO_PATHS, MAX_DEEPMIMO_USERS, POWER_OFFSET};
use crate::nearest::NearestIndex;
use crate::npz::NpzFile;
use crate::source::PathSource;
use ndarray::ArrayD;
use num_complex::Complex64;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// How `aod_el` is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ElevationConvention {
    /// Zenith angle: 0 = up, 90 = horizon (DeepMIMO's theta).
    #[default]
    Zenith,
    /// Elevation above the horizon: 0 = horizon.
    Elevation,
}

/// Which transmitter / receiver set of the folder to read.
#[derive(Debug, Clone, PartialEq)]
pub struct DeepMimoSelection {
    /// TX set id (`t001` = 1).
    pub tx_set: u32,
    /// TX index within the set (`tx000` = 0).
    pub tx_index: u32,
    /// RX set id (`r000` = 0, the user grid).
    pub rx_set: u32,
    /// Keep at most this many strongest paths per user.
    pub max_paths: usize,
    /// Added to `power` (dB) to get the path gain.
    pub power_offset_db: f64,
    /// Meaning of `aod_el`.
    pub elevation: ElevationConvention,
}

impl Default for DeepMimoSelection {
    fn default() -> Self {
        Self {
            tx_set: 1,
            tx_index: 0,
            rx_set: 0,
            max_paths: 5,
            power_offset_db: 0.0,
            elevation: ElevationConvention::Zenith,
        }
    }
}

impl DeepMimoSelection {
    /// Check the numbers: `max_paths` in 1..=1000, `power_offset_db` finite
    /// and within [`POWER_OFFSET`].
    pub fn validate(&self) -> Result<()> {
        if !(1..=1000).contains(&self.max_paths) {
            return Err(ChannelError::param(
                "max_paths",
                self.max_paths,
                "must be in 1..=1000",
            ));
        }
        if !POWER_OFFSET.contains(self.power_offset_db) {
            return Err(ChannelError::param(
                "power_offset_db",
                show(self.power_offset_db),
                format!("must lie in {POWER_OFFSET}"),
            ));
        }
        Ok(())
    }
}

/// An imported DeepMIMO v4 scenario.
pub struct DeepMimoScenario {
    folder: PathBuf,
    rx_pos: Vec<Vec3>,
    paths: Vec<Vec<PathGain>>,
    index: NearestIndex,
    /// The user the first lookup mapped to (`usize::MAX`: none yet).
    first_user: AtomicUsize,
    /// Whether lookups have mapped to more than one user.
    several_users: AtomicBool,
}

fn err(path: &Path, message: impl Into<String>) -> ChannelError {
    ChannelError::Format {
        path: path.display().to_string(),
        message: message.into(),
    }
}

fn find_matrix(folder: &Path, name: &str, sel: &DeepMimoSelection) -> Option<PathBuf> {
    let code = format!(
        "t{:03}_tx{:03}_r{:03}",
        sel.tx_set, sel.tx_index, sel.rx_set
    );
    [format!("{name}_{code}.npz"), format!("{name}.npz")]
        .into_iter()
        .map(|f| folder.join(f))
        .find(|p| p.is_file())
}

fn read_matrix(
    folder: &Path,
    name: &str,
    sel: &DeepMimoSelection,
    required: bool,
) -> Result<Option<(PathBuf, ArrayD<f64>)>> {
    let Some(path) = find_matrix(folder, name, sel) else {
        if required {
            return Err(err(
                folder,
                format!(
                    "not a DeepMIMO v4 scenario: no `{name}_t{:03}_tx{:03}_r{:03}.npz` (or `{name}.npz`)",
                    sel.tx_set, sel.tx_index, sel.rx_set
                ),
            ));
        }
        return Ok(None);
    };
    let mut z = NpzFile::open(&path)?;
    let names = z.names();
    let key = names
        .iter()
        .find(|n| n.as_str() == name)
        .or(names.first())
        .cloned()
        .ok_or_else(|| err(&path, "empty npz file"))?;
    let a: ArrayD<f64> = z.read(&key)?;
    Ok(Some((path, a)))
}

impl DeepMimoScenario {
    /// Open a scenario folder.
    pub fn open(folder: &Path, sel: &DeepMimoSelection) -> Result<Self> {
        if !folder.is_dir() {
            return Err(err(
                folder,
                "not a folder (expected a DeepMIMO v4 scenario folder)",
            ));
        }
        sel.validate()?;
        let (rx_path, rx) = read_matrix(folder, "rx_pos", sel, true)?
            .ok_or_else(|| err(folder, "no rx_pos matrix"))?;
        if rx.ndim() != 2 || rx.shape()[1] != 3 {
            return Err(err(
                &rx_path,
                format!("rx_pos has shape {:?}, expected [N, 3]", rx.shape()),
            ));
        }
        let n = rx.shape()[0];
        if n == 0 {
            return Err(err(&rx_path, "rx_pos holds no users (shape [0, 3])"));
        }
        if n > MAX_DEEPMIMO_USERS {
            return Err(err(
                &rx_path,
                format!("rx_pos holds {n} users, more than the {MAX_DEEPMIMO_USERS} supported"),
            ));
        }
        let mut mats = HashMap::new();
        let mut width = None;
        for name in ["power", "phase", "aod_az", "aod_el", "delay", "inter"] {
            let Some((p, a)) = read_matrix(folder, name, sel, name != "inter")? else {
                continue;
            };
            if a.ndim() != 2 || a.shape()[0] != n || width.is_some_and(|w| w != a.shape()[1]) {
                return Err(err(
                    &p,
                    format!(
                        "`{name}` has shape {:?}, expected [{n}, paths] like rx_pos{}",
                        a.shape(),
                        width
                            .map(|w| format!(" and the other matrices ({w} paths)"))
                            .unwrap_or_default()
                    ),
                ));
            }
            if a.shape()[1] > MAX_DEEPMIMO_PATHS {
                return Err(err(
                    &p,
                    format!(
                        "`{name}` holds {} paths per user, more than the {MAX_DEEPMIMO_PATHS} supported",
                        a.shape()[1]
                    ),
                ));
            }
            width = Some(a.shape()[1]);
            mats.insert(name, (p, a));
        }
        let get = |m: &str, u: usize, k: usize| mats.get(m).map(|(_, a)| a[[u, k]]);
        let mut rx_pos = Vec::with_capacity(n);
        let mut paths = Vec::with_capacity(n);
        for u in 0..n {
            let pos = Vec3::new(rx[[u, 0]], rx[[u, 1]], rx[[u, 2]]);
            if let Some(v) = pos
                .to_array()
                .into_iter()
                .find(|v| !COORDINATE.contains(*v))
            {
                return Err(err(
                    &rx_path,
                    format!(
                        "rx_pos[{u}] = {:?}: {}",
                        pos.to_array(),
                        COORDINATE.check(v).unwrap_err()
                    ),
                ));
            }
            rx_pos.push(pos);
            let mut list = Vec::new();
            for k in 0..width.unwrap_or(0) {
                let power = get("power", u, k).unwrap_or(f64::NAN);
                if power.is_nan() {
                    continue;
                }
                let vals = [
                    power,
                    get("phase", u, k).unwrap(),
                    get("aod_az", u, k).unwrap(),
                    get("aod_el", u, k).unwrap(),
                ];
                if vals.iter().any(|v| !v.is_finite()) {
                    let (p, _) = &mats["phase"];
                    return Err(err(
                        p,
                        format!("user {u}, path {k}: power is set but phase/angles are not finite"),
                    ));
                }
                let zen = match sel.elevation {
                    ElevationConvention::Zenith => vals[3],
                    ElevationConvention::Elevation => 90.0 - vals[3],
                };
                let amp = 10f64.powf((power + sel.power_offset_db) / 20.0);
                list.push(PathGain {
                    gain: Complex64::from_polar(amp, vals[1].to_radians()),
                    aod_az_deg: vals[2],
                    aod_zen_deg: zen,
                    los: get("inter", u, k).is_some_and(|i| i == 0.0),
                });
            }
            list.sort_by(|a, b| b.gain.norm_sqr().total_cmp(&a.gain.norm_sqr()));
            list.truncate(sel.max_paths);
            paths.push(list);
        }
        let index = NearestIndex::new(&rx_pos).expect("one or more finite users");
        Ok(Self {
            folder: folder.to_path_buf(),
            rx_pos,
            paths,
            index,
            first_user: AtomicUsize::new(usize::MAX),
            several_users: AtomicBool::new(false),
        })
    }

    /// Number of users.
    pub fn users(&self) -> usize {
        self.rx_pos.len()
    }
    /// Position of user `u`.
    pub fn user_position(&self, u: usize) -> Vec3 {
        self.rx_pos[u]
    }
    /// Paths of user `u`, strongest first.
    pub fn user_paths(&self, u: usize) -> &[PathGain] {
        &self.paths[u]
    }

    /// Index of the user nearest to `p` in the horizontal plane (the lowest
    /// index among equally near ones).
    pub fn nearest_user(&self, p: Vec3) -> usize {
        self.index.nearest(p)
    }

    /// Remember which user a lookup mapped to, for [`PathSource::warnings`].
    fn note_user(&self, u: usize) {
        let first = self.first_user.load(Ordering::Relaxed);
        let first = if first == usize::MAX {
            match self.first_user.compare_exchange(
                usize::MAX,
                u,
                Ordering::Relaxed,
                Ordering::Relaxed,
            ) {
                Ok(_) => u,
                Err(prev) => prev,
            }
        } else {
            first
        };
        if first != u && !self.several_users.load(Ordering::Relaxed) {
            self.several_users.store(true, Ordering::Relaxed);
        }
    }
}

impl PathSource for DeepMimoScenario {
    fn paths_at(&self, p: Vec3) -> Result<Vec<PathGain>> {
        if !p.is_finite() {
            return Err(ChannelError::InvalidPosition {
                x: p.x,
                y: p.y,
                z: p.z,
                reason: "not a finite number".into(),
            });
        }
        let u = self.nearest_user(p);
        self.note_user(u);
        Ok(self.paths[u].clone())
    }
    fn warnings(&self) -> Vec<String> {
        let first = self.first_user.load(Ordering::Relaxed);
        if first == usize::MAX || self.several_users.load(Ordering::Relaxed) {
            return Vec::new();
        }
        if self.users() == 1 {
            return vec![format!(
                "the DeepMIMO scenario {} has a single user: every position took its paths",
                self.folder.display()
            )];
        }
        let q = self.rx_pos[first];
        vec![format!(
            "every position took the paths of one DeepMIMO user ({first} at x {}, y {} of {} users): \
             the trajectories probably lie outside the scenario's users; check that the scene's \
             user grid matches {}",
            q.x,
            q.y,
            self.users(),
            self.folder.display()
        )]
    }
    fn describe(&self) -> String {
        format!(
            "DeepMIMO v4 scenario {} ({} users, nearest-user paths)",
            self.folder.display(),
            self.users()
        )
    }
    fn fingerprint(&self) -> String {
        // The paths as loaded (after the selection), not the folder's name.
        let mut crc = crc32fast::Hasher::new();
        for p in &self.rx_pos {
            for v in p.to_array() {
                crc.update(&v.to_le_bytes());
            }
        }
        for paths in &self.paths {
            crc.update(&(paths.len() as u64).to_le_bytes());
            for g in paths {
                for v in [g.gain.re, g.gain.im, g.aod_az_deg, g.aod_zen_deg] {
                    crc.update(&v.to_le_bytes());
                }
                crc.update(&[u8::from(g.los)]);
            }
        }
        format!(
            "DeepMIMO: {} users, paths crc32 {:08x}",
            self.users(),
            crc.finalize()
        )
    }
}
