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
use crate::source::PathSource;
use ndarray::ArrayD;
use ndarray_npy::NpzReader;
use num_complex::Complex64;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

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

/// An imported DeepMIMO v4 scenario.
pub struct DeepMimoScenario {
    folder: PathBuf,
    rx_pos: Vec<Vec3>,
    paths: Vec<Vec<PathGain>>,
    cell: f64,
    buckets: HashMap<(i64, i64), Vec<u32>>,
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
    let f = std::fs::File::open(&path).map_err(|source| ChannelError::Io {
        path: path.clone(),
        source,
    })?;
    let mut z = NpzReader::new(f).map_err(|e| err(&path, format!("not an npz file: {e}")))?;
    let names = z.names().map_err(|e| err(&path, e.to_string()))?;
    let key = names
        .iter()
        .find(|n| n.trim_end_matches(".npy") == name)
        .or(names.first())
        .cloned()
        .ok_or_else(|| err(&path, "empty npz file"))?;
    let a: ArrayD<f64> = z
        .by_name(&key)
        .map_err(|e| err(&path, format!("array `{key}`: {e} (expected float64)")))?;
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
        let (rx_path, rx) = read_matrix(folder, "rx_pos", sel, true)?.expect("required");
        if rx.ndim() != 2 || rx.shape()[1] != 3 {
            return Err(err(
                &rx_path,
                format!("rx_pos has shape {:?}, expected [N, 3]", rx.shape()),
            ));
        }
        let n = rx.shape()[0];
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
            width = Some(a.shape()[1]);
            mats.insert(name, (p, a));
        }
        let get = |m: &str, u: usize, k: usize| mats.get(m).map(|(_, a)| a[[u, k]]);
        let mut rx_pos = Vec::with_capacity(n);
        let mut paths = Vec::with_capacity(n);
        for u in 0..n {
            let pos = Vec3::new(rx[[u, 0]], rx[[u, 1]], rx[[u, 2]]);
            if !pos.is_finite() {
                return Err(err(&rx_path, format!("rx_pos[{u}] is not finite")));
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
        // Bucket users on a 2-D grid for nearest-user lookups.
        let (mut lo, mut hi) = (
            Vec3::new(f64::INFINITY, f64::INFINITY, 0.0),
            Vec3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0),
        );
        for p in &rx_pos {
            lo = Vec3::new(lo.x.min(p.x), lo.y.min(p.y), 0.0);
            hi = Vec3::new(hi.x.max(p.x), hi.y.max(p.y), 0.0);
        }
        let area = ((hi.x - lo.x) * (hi.y - lo.y)).max(1e-6);
        let cell = (area / n.max(1) as f64).sqrt().max(1e-3) * 2.0;
        let mut buckets: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        for (u, p) in rx_pos.iter().enumerate() {
            buckets
                .entry(((p.x / cell).floor() as i64, (p.y / cell).floor() as i64))
                .or_default()
                .push(u as u32);
        }
        Ok(Self {
            folder: folder.to_path_buf(),
            rx_pos,
            paths,
            cell,
            buckets,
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

    /// Index of the user nearest to `p` in the horizontal plane.
    pub fn nearest_user(&self, p: Vec3) -> usize {
        let (cx, cy) = (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        );
        let mut best = (f64::INFINITY, 0usize);
        for ring in 0i64.. {
            for dx in -ring..=ring {
                for dy in -ring..=ring {
                    if dx.abs() != ring && dy.abs() != ring {
                        continue;
                    }
                    for &u in self
                        .buckets
                        .get(&(cx + dx, cy + dy))
                        .map(Vec::as_slice)
                        .unwrap_or(&[])
                    {
                        let q = self.rx_pos[u as usize];
                        let d = (q.x - p.x).powi(2) + (q.y - p.y).powi(2);
                        if d < best.0 || (d == best.0 && (u as usize) < best.1) {
                            best = (d, u as usize);
                        }
                    }
                }
            }
            // Every user outside this ring is at least `ring * cell` away.
            if best.0.is_finite() && best.0.sqrt() <= ring as f64 * self.cell {
                break;
            }
            if ring > 1_000_000 {
                break;
            }
        }
        best.1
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
        Ok(self.paths[self.nearest_user(p)].clone())
    }
    fn describe(&self) -> String {
        format!(
            "DeepMIMO v4 scenario {} ({} users, nearest-user paths)",
            self.folder.display(),
            self.users()
        )
    }
}
