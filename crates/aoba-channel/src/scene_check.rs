//! The one validation layer of a scene: every field of a [`Scene`] is
//! checked here (finite, in range, bounded where it drives work), and the
//! first problem is returned naming the field, the value and the allowed
//! range. `Scene::from_toml_str` and the presets go through it.

use crate::error::{ChannelError, Result};
use crate::geometry::Vec3;
use crate::limits::{
    check_count, Limit, BUILDING_HEIGHT, COORDINATE, GRID_HEIGHT_ABOVE_GROUND, GRID_SPACING,
    MATERIAL_A, MATERIAL_C, MATERIAL_EXPONENT, MAX_BASE_STATIONS, MAX_BUILDINGS, MAX_GRID_SIDE,
    MAX_GRID_USERS, MAX_MATERIALS,
};
use crate::scene::{Scene, UserGrid};
use std::collections::HashSet;

/// Collects the checks of one scene, all reporting against `origin`.
struct Checker<'a> {
    origin: &'a str,
}

impl Checker<'_> {
    fn fail(&self, field: impl Into<String>, message: impl Into<String>) -> ChannelError {
        ChannelError::scene(self.origin, field, message)
    }
    fn num(&self, field: impl Into<String>, v: f64, limit: Limit) -> Result<()> {
        limit.check(v).map_err(|m| self.fail(field, m))
    }
    fn count(&self, field: &str, n: usize, hi: usize) -> Result<()> {
        check_count(n as u64, 0, hi as u64).map_err(|m| self.fail(field, m))
    }
    /// A `[min, max]` pair of coordinates with `min < max`.
    fn span(&self, field: String, r: [f64; 2]) -> Result<()> {
        self.num(format!("{field}[0]"), r[0], COORDINATE)?;
        self.num(format!("{field}[1]"), r[1], COORDINATE)?;
        if !(r[0] < r[1]) {
            return Err(self.fail(field, format!("{r:?}: need [min, max] with min < max")));
        }
        Ok(())
    }
}

impl Scene {
    /// Check every field; the first problem is returned, naming the field,
    /// the value and the allowed range.
    pub fn validate(&self, origin: &str) -> Result<()> {
        let c = Checker { origin };
        c.span("ground.x".into(), self.ground.x)?;
        c.span("ground.y".into(), self.ground.y)?;
        c.num("ground.z", self.ground.z, COORDINATE)?;
        c.count("materials", self.materials.len(), MAX_MATERIALS)?;
        for (i, m) in self.materials.iter().enumerate() {
            let f = format!("materials[{i}] ({})", m.name);
            c.num(format!("{f}.a"), m.a, MATERIAL_A)?;
            c.num(format!("{f}.b"), m.b, MATERIAL_EXPONENT)?;
            c.num(format!("{f}.c"), m.c, MATERIAL_C)?;
            c.num(format!("{f}.d"), m.d, MATERIAL_EXPONENT)?;
        }
        let has_material = |name: &str| self.material(name).is_some();
        if !has_material(&self.ground.material) {
            return Err(c.fail(
                "ground.material",
                format!("unknown material `{}`", self.ground.material),
            ));
        }
        c.count("buildings", self.buildings.len(), MAX_BUILDINGS)?;
        let mut names = HashSet::new();
        for (i, b) in self.buildings.iter().enumerate() {
            let f = format!("buildings[{i}] ({})", b.name);
            c.span(format!("{f}.x"), b.x)?;
            c.span(format!("{f}.y"), b.y)?;
            c.num(format!("{f}.height"), b.height, BUILDING_HEIGHT)?;
            if !has_material(&b.material) {
                return Err(c.fail(
                    format!("{f}.material"),
                    format!("unknown material `{}`", b.material),
                ));
            }
            if !names.insert(b.name.as_str()) {
                return Err(c.fail(f, "duplicate building name"));
            }
        }
        c.count("base_stations", self.base_stations.len(), MAX_BASE_STATIONS)?;
        let mut ids = HashSet::new();
        for (i, bs) in self.base_stations.iter().enumerate() {
            let f = format!("base_stations[{i}] (id {})", bs.id);
            if !ids.insert(bs.id) {
                return Err(c.fail(f, "duplicate id"));
            }
            for (k, v) in bs.position.iter().enumerate() {
                c.num(format!("{f}.position[{k}]"), *v, COORDINATE)?;
            }
            let p = Vec3::from(bs.position);
            if p.z <= self.ground.z {
                return Err(c.fail(
                    format!("{f}.position[2]"),
                    format!("{} is not above the ground (z = {})", p.z, self.ground.z),
                ));
            }
            if let Some(b) = self.building_containing(p) {
                return Err(c.fail(
                    format!("{f}.position"),
                    format!("lies inside building `{}`", b.name),
                ));
            }
        }
        if let Some(g) = &self.user_grid {
            self.validate_grid(&c, g)?;
        }
        Ok(())
    }

    fn validate_grid(&self, c: &Checker, g: &UserGrid) -> Result<()> {
        c.num("user_grid.first_row_y", g.first_row_y, COORDINATE)?;
        c.num("user_grid.first_column_x", g.first_column_x, COORDINATE)?;
        c.num("user_grid.spacing", g.spacing, GRID_SPACING)?;
        let side = |f: &str, n: u32| {
            check_count(n as u64, 1, MAX_GRID_SIDE as u64).map_err(|m| c.fail(f, m))
        };
        side("user_grid.rows", g.rows)?;
        side("user_grid.columns", g.columns)?;
        let users = g.rows as u64 * g.columns as u64;
        if users > MAX_GRID_USERS {
            return Err(c.fail(
                "user_grid",
                format!(
                    "rows x columns = {users} users is outside the allowed range 1..={MAX_GRID_USERS}"
                ),
            ));
        }
        c.num(
            "user_grid.height",
            g.height - self.ground.z,
            GRID_HEIGHT_ABOVE_GROUND,
        )
        .map_err(|_| {
            c.fail(
                "user_grid.height",
                format!(
                    "{} must lie in ({z}, {z} + 10000] m (above the ground at z = {z})",
                    g.height,
                    z = self.ground.z
                ),
            )
        })?;
        // Every user must stand on the ground, or no path reaches the set.
        let (xr, yr) = g.region(1, g.rows);
        let inside = |v: [f64; 2], r: [f64; 2]| {
            let tol = 1e-9 * (r[1] - r[0]).abs().max(1.0);
            v[0] >= r[0] - tol && v[1] <= r[1] + tol
        };
        if !inside(xr, self.ground.x) {
            return Err(c.fail(
                "user_grid",
                format!(
                    "columns span x {}..{} m (first_column_x + (columns - 1) x spacing), outside the ground's x range {:?}",
                    xr[0], xr[1], self.ground.x
                ),
            ));
        }
        if !inside(yr, self.ground.y) {
            return Err(c.fail(
                "user_grid",
                format!(
                    "rows span y {}..{} m (first_row_y + (rows - 1) x spacing), outside the ground's y range {:?}",
                    yr[0], yr[1], self.ground.y
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o1() -> Scene {
        Scene::preset("o1").unwrap()
    }

    fn grid_error(f: impl Fn(&mut UserGrid)) -> String {
        let mut s = o1();
        f(s.user_grid.as_mut().unwrap());
        s.validate("t.toml").unwrap_err().to_string()
    }

    #[test]
    fn non_finite_grid_values_name_field_value_and_range() {
        // Regression: these panicked in mobility ("cannot sample empty range").
        let e = grid_error(|g| g.first_row_y = f64::NAN);
        assert!(
            e.contains("user_grid.first_row_y") && e.contains("NaN"),
            "{e}"
        );
        assert!(e.contains("[-1e6, 1e6] m"), "{e}");
        let e = grid_error(|g| g.first_column_x = f64::NAN);
        assert!(e.contains("user_grid.first_column_x"), "{e}");
        let e = grid_error(|g| g.spacing = f64::INFINITY);
        assert!(e.contains("user_grid.spacing") && e.contains("inf"), "{e}");
        assert!(e.contains("(0, 1000] m"), "{e}");
        let e = grid_error(|g| g.height = f64::NAN);
        assert!(e.contains("user_grid.height"), "{e}");
    }

    #[test]
    fn grids_that_leave_the_ground_are_errors() {
        // Regression: these wrote a data set with no paths anywhere.
        let e = grid_error(|g| g.spacing = 1e10);
        assert!(e.contains("user_grid.spacing") && e.contains("1e10"), "{e}");
        let e = grid_error(|g| {
            g.rows = u32::MAX;
            g.columns = u32::MAX;
        });
        assert!(
            e.contains("user_grid.rows") && e.contains("4294967295"),
            "{e}"
        );
        let e = grid_error(|g| g.spacing = 10.0);
        assert!(e.contains("outside the ground's x range"), "{e}");
        let e = grid_error(|g| g.first_row_y = 800.0);
        assert!(e.contains("outside the ground's y range"), "{e}");
        let e = grid_error(|g| g.first_column_x = 1000.0);
        assert!(e.contains("outside the ground's x range"), "{e}");
        let e = grid_error(|g| g.height = -1.0);
        assert!(e.contains("above the ground"), "{e}");
        let e = grid_error(|g| g.rows = 0);
        assert!(e.contains("user_grid.rows") && e.contains("1..="), "{e}");
    }

    #[test]
    fn every_numeric_field_is_checked() {
        let bad = |f: &dyn Fn(&mut Scene), field: &str| {
            let mut s = o1();
            f(&mut s);
            let e = s.validate("t").unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        };
        bad(&|s| s.ground.x = [0.0, f64::INFINITY], "ground.x[1]");
        bad(&|s| s.ground.y = [5.0, 1.0], "ground.y");
        bad(&|s| s.ground.z = f64::NAN, "ground.z");
        bad(&|s| s.buildings[2].height = 1e9, ").height: 1e9 is outside");
        bad(
            &|s| s.buildings[0].x = [f64::NAN, 1.0],
            ").x[0]: NaN is outside",
        );
        bad(&|s| s.base_stations[1].position[0] = 1e300, "position[0]");
        bad(&|s| s.base_stations[1].position[2] = -1.0, "position[2]");
        bad(
            &|s| {
                s.materials.push(crate::material::Material {
                    name: "m".into(),
                    a: 1.0,
                    b: f64::NAN,
                    c: 0.0,
                    d: 0.0,
                })
            },
            "(m).b: NaN is outside",
        );
        o1().validate("t").unwrap();
    }

    #[test]
    fn no_base_stations_says_so() {
        let mut s = o1();
        s.base_stations.clear();
        s.validate("t").unwrap();
        let e = s.base_station(1).unwrap_err().to_string();
        assert!(e.ends_with("(it has: no base stations)"), "{e}");
    }
}
