//! Scene model: buildings as boxes over a flat ground, materials, base
//! stations and an optional user grid; loaded from TOML (the schema the
//! built-in presets use) and validated with errors that name the field.

use crate::error::{ChannelError, Result};
use crate::geometry::{Aabb, Vec3};
use crate::limits::MAX_DISTANCE_OUTSIDE_SCENE_M;
use crate::material::Material;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The ground plane: horizontal at height `z`, a rectangle of extent `x`, `y`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ground {
    /// Height of the ground (m).
    #[serde(default)]
    pub z: f64,
    /// Material name.
    #[serde(default = "default_material")]
    pub material: String,
    /// Extent along x `[min, max]`.
    pub x: [f64; 2],
    /// Extent along y `[min, max]`.
    pub y: [f64; 2],
}

/// A building: a box from the ground up to `height` over an axis-aligned footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Building {
    /// Name (shown in errors and in exported scenes).
    pub name: String,
    /// Footprint along x `[min, max]`.
    pub x: [f64; 2],
    /// Footprint along y `[min, max]`.
    pub y: [f64; 2],
    /// Height above the ground (m).
    pub height: f64,
    /// Material name.
    #[serde(default = "default_material")]
    pub material: String,
}

/// A base station (a single array reference point).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseStation {
    /// Identifier, as in DeepMIMO (BS1 = 1).
    pub id: u32,
    /// Position of the array's first element (m).
    pub position: [f64; 3],
}

/// A regular grid of users (DeepMIMO's "user grid"), rows along y.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UserGrid {
    /// Name, e.g. `UG1`.
    pub name: String,
    /// y of row 1.
    pub first_row_y: f64,
    /// Number of rows.
    pub rows: u32,
    /// x of column 1.
    pub first_column_x: f64,
    /// Number of users per row.
    pub columns: u32,
    /// Spacing between rows and between columns (m).
    pub spacing: f64,
    /// Height of the users (m).
    pub height: f64,
}

impl UserGrid {
    /// y coordinate of a 1-based row.
    pub fn row_y(&self, row: f64) -> f64 {
        self.first_row_y + (row - 1.0) * self.spacing
    }
    /// x coordinate of a 1-based column.
    pub fn column_x(&self, column: f64) -> f64 {
        self.first_column_x + (column - 1.0) * self.spacing
    }
    /// The xy rectangle covered by rows `r0..=r1` and all columns.
    pub fn region(&self, r0: u32, r1: u32) -> ([f64; 2], [f64; 2]) {
        (
            [self.column_x(1.0), self.column_x(self.columns as f64)],
            [self.row_y(r0 as f64), self.row_y(r1 as f64)],
        )
    }
}

/// A complete scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Scene name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The ground.
    pub ground: Ground,
    /// Materials defined by the scene (the built-in ITU ones are always there).
    #[serde(default)]
    pub materials: Vec<Material>,
    /// Buildings.
    #[serde(default)]
    pub buildings: Vec<Building>,
    /// Base stations.
    #[serde(default)]
    pub base_stations: Vec<BaseStation>,
    /// Optional user grid.
    #[serde(default)]
    pub user_grid: Option<UserGrid>,
}

fn default_material() -> String {
    "concrete".to_string()
}

const PRESETS: &[(&str, &str)] = &[("o1", include_str!("../scenes/o1.toml"))];

impl Scene {
    /// Names of the built-in presets.
    pub fn preset_names() -> Vec<&'static str> {
        PRESETS.iter().map(|(n, _)| *n).collect()
    }

    /// A built-in preset by name (`o1`).
    pub fn preset(name: &str) -> Result<Scene> {
        let (_, text) = PRESETS.iter().find(|(n, _)| *n == name).ok_or_else(|| {
            ChannelError::UnknownScenario(name.to_string(), Self::preset_names().join(", "))
        })?;
        Scene::from_toml_str(text, &format!("preset `{name}`"))
    }

    /// A preset name or, failing that, a path to a scene TOML file.
    pub fn load(name_or_path: &str) -> Result<Scene> {
        if PRESETS.iter().any(|(n, _)| *n == name_or_path) {
            return Scene::preset(name_or_path);
        }
        let p = Path::new(name_or_path);
        if p.exists() || name_or_path.ends_with(".toml") {
            return Scene::from_file(p);
        }
        Err(ChannelError::UnknownScenario(
            name_or_path.to_string(),
            format!(
                "{}; or give a path to a scene .toml file",
                Self::preset_names().join(", ")
            ),
        ))
    }

    /// Load and validate a scene TOML file (of at most
    /// [`crate::limits::MAX_SCENE_TOML_BYTES`]).
    pub fn from_file(path: &Path) -> Result<Scene> {
        let text = crate::limits::read_capped_text(
            path,
            crate::limits::MAX_SCENE_TOML_BYTES,
            "scene file",
        )
        .map_err(|error| ChannelError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Scene::from_toml_str(&text, &path.display().to_string())
    }

    /// Parse and validate scene TOML; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scene> {
        let scene: Scene = toml::from_str(text).map_err(|e| {
            let span = e
                .span()
                .map(|s| {
                    let before = text.get(..s.start.min(text.len())).unwrap_or(text);
                    let line = before.lines().count().max(1);
                    format!("line {line}")
                })
                .unwrap_or_else(|| "toml".to_string());
            ChannelError::scene(origin, span, e.message().to_string())
        })?;
        scene.validate(origin)?;
        Ok(scene)
    }

    /// The scene as TOML (the same schema `from_toml_str` reads).
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("scene serialises")
    }

    /// A material by name: the scene's own first, then the built-in ones.
    pub fn material(&self, name: &str) -> Option<Material> {
        self.materials
            .iter()
            .find(|m| m.name == name)
            .cloned()
            .or_else(|| Material::builtin().into_iter().find(|m| m.name == name))
    }

    /// A base station by id, or an error listing the available ids.
    pub fn base_station(&self, id: u32) -> Result<&BaseStation> {
        self.base_stations
            .iter()
            .find(|b| b.id == id)
            .ok_or_else(|| ChannelError::UnknownBaseStation {
                id,
                scene: self.name.clone(),
                available: if self.base_stations.is_empty() {
                    "no base stations".to_string()
                } else {
                    self.base_stations
                        .iter()
                        .map(|b| b.id.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                },
            })
    }

    /// The box of a building.
    pub fn building_box(&self, b: &Building) -> Aabb {
        Aabb::new(
            Vec3::new(b.x[0], b.y[0], self.ground.z),
            Vec3::new(b.x[1], b.y[1], self.ground.z + b.height),
        )
    }

    /// The building whose interior holds `p`, if any.
    pub fn building_containing(&self, p: Vec3) -> Option<&Building> {
        self.buildings
            .iter()
            .find(|b| self.building_box(b).contains_strict(p, 0.0))
    }

    /// Check that `p` is a usable receiver position: finite, above the
    /// ground, at most [`MAX_DISTANCE_OUTSIDE_SCENE_M`] outside the scene's
    /// bounding box, not inside a building.
    pub fn check_position(&self, p: Vec3) -> Result<()> {
        let bad = |reason: &str| ChannelError::InvalidPosition {
            x: p.x,
            y: p.y,
            z: p.z,
            reason: reason.to_string(),
        };
        if !p.is_finite() {
            return Err(bad("not a finite number"));
        }
        if p.z <= self.ground.z {
            return Err(bad("at or below the ground"));
        }
        let bb = self.bounds();
        let m = MAX_DISTANCE_OUTSIDE_SCENE_M;
        let out = |v: f64, lo: f64, hi: f64| v < lo - m || v > hi + m;
        if out(p.x, bb.min.x, bb.max.x) || out(p.y, bb.min.y, bb.max.y) || p.z > bb.max.z + m {
            return Err(bad(&format!(
                "more than {m} m outside the scene (x {}..{}, y {}..{}, z up to {} m)",
                bb.min.x, bb.max.x, bb.min.y, bb.max.y, bb.max.z
            )));
        }
        if let Some(b) = self.building_containing(p) {
            return Err(ChannelError::InsideBuilding {
                x: p.x,
                y: p.y,
                z: p.z,
                building: b.name.clone(),
            });
        }
        Ok(())
    }

    /// Bounding box of the ground and all buildings.
    pub fn bounds(&self) -> Aabb {
        let g = &self.ground;
        let mut bb = Aabb::new(
            Vec3::new(g.x[0], g.y[0], g.z),
            Vec3::new(g.x[1], g.y[1], g.z),
        );
        for b in &self.buildings {
            bb = bb.union(&self.building_box(b));
        }
        bb
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn o1_preset_loads_and_matches_facts() {
        let s = Scene::preset("o1").unwrap();
        assert_eq!(s.base_stations.len(), 18);
        let bs3 = s.base_station(3).unwrap();
        assert_eq!(bs3.position, [235.5, 489.5, 6.0]);
        assert_eq!(s.buildings.len(), 30);
        let g = s.user_grid.as_ref().unwrap();
        assert_eq!((g.rows, g.columns), (2751, 181));
        assert!((g.row_y(100.0) - 312.8).abs() < 1e-9);
        // Round trip through TOML.
        let again = Scene::from_toml_str(&s.to_toml_string(), "roundtrip").unwrap();
        assert_eq!(again, s);
    }

    #[test]
    fn errors_name_the_field() {
        let s = Scene::preset("o1").unwrap();
        let mut bad = s.clone();
        bad.buildings[4].height = -3.0;
        let e = bad.validate("t").unwrap_err().to_string();
        assert!(e.contains("buildings[4]") && e.contains("height"), "{e}");
        let mut bad = s.clone();
        bad.buildings[0].material = "cheese".into();
        let e = bad.validate("t").unwrap_err().to_string();
        assert!(e.contains("cheese"), "{e}");
        let e = Scene::from_toml_str("name = 3", "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.toml"), "{e}");
        let e = s.base_station(99).unwrap_err().to_string();
        assert!(e.contains("99") && e.contains("18"), "{e}");
        let e = s
            .check_position(Vec3::new(200.0, 320.0, 2.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("inside building `S1`"), "{e}");
    }
}
