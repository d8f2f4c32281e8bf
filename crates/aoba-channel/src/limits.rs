//! Bounds on every number the channel crate accepts from outside (scene
//! TOML, positions, tracer settings, DeepMIMO folders), the helper that
//! checks one, so an error names the value and the allowed range, and
//! [`read_capped`], the one way a file of bounded size is read. A bound
//! above exists wherever a value drives work or memory.

use std::fmt;
use std::io::Read;
use std::path::Path;

/// Largest absolute coordinate of anything in a scene, of a receiver
/// position or of a DeepMIMO user (m): 1000 km.
pub const MAX_COORDINATE_M: f64 = 1e6;
/// How far outside the scene's bounding box a receiver may lie (m).
pub const MAX_DISTANCE_OUTSIDE_SCENE_M: f64 = 1e4;
/// Most buildings in a scene (each adds faces to the image tree). The
/// tracer's work grows with the buildings to the power of the reflection
/// order, so a scene traced beyond order 1 is held to
/// [`max_buildings_for_order`].
pub const MAX_BUILDINGS: usize = 10_000;
/// Most buildings a scene may have to be traced up to each reflection
/// order 0..=6 (the tracer's highest). The box tracer's image tree grows
/// about as buildings^order; measured on a grid of buildings in a debug
/// build, each bound takes about a second or less at its order (order 2:
/// 3,000 buildings took 0.7 s, 10,000 over two minutes in a denser layout;
/// order 3: 500 took 1 s, 3,000 took 38 s and 3.2 GB; order 6: 30, the O1
/// preset, took 1.2 s, 100 took 16 s).
pub const MAX_BUILDINGS_BY_ORDER: [usize; 7] =
    [MAX_BUILDINGS, MAX_BUILDINGS, 2_000, 500, 100, 60, 30];
/// Most bytes of a scene TOML file: 512 bytes for each building the limits
/// allow, 128 for each base station, 256 for each material, and 64 KiB
/// (a building takes about 100 bytes; the O1 preset, 5 KiB, holds 30). A file of
/// far more buildings than [`MAX_BUILDINGS`] is refused by its size before it
/// is parsed: parsing takes about 4 KiB of memory per building, and the
/// smallest building entry is about 45 bytes, so this bounds the parse to
/// well under 1 GB.
pub const MAX_SCENE_TOML_BYTES: u64 = (MAX_BUILDINGS as u64) * 512
    + (MAX_BASE_STATIONS as u64) * 128
    + (MAX_MATERIALS as u64) * 256
    + (64 << 10);
/// Most bytes of a positions CSV file: 256 MiB (a position is about 30
/// bytes, so some 9 million positions).
pub const MAX_POSITIONS_FILE_BYTES: u64 = 256 << 20;
/// Most base stations in a scene.
pub const MAX_BASE_STATIONS: usize = 10_000;
/// Most materials a scene defines.
pub const MAX_MATERIALS: usize = 1_000;
/// Most rows, and most columns, of a user grid.
pub const MAX_GRID_SIDE: u32 = 1_000_000;
/// Most users of a user grid (rows x columns).
pub const MAX_GRID_USERS: u64 = 100_000_000;
/// Most users a DeepMIMO scenario may hold.
pub const MAX_DEEPMIMO_USERS: usize = 50_000_000;
/// Most paths per user a DeepMIMO matrix may hold.
pub const MAX_DEEPMIMO_PATHS: usize = 10_000;

/// Coordinates (m).
pub const COORDINATE: Limit = Limit::closed(-MAX_COORDINATE_M, MAX_COORDINATE_M, "m");
/// Building heights (m).
pub const BUILDING_HEIGHT: Limit = Limit::above(0.0, 1e4, "m");
/// User-grid spacing (m).
pub const GRID_SPACING: Limit = Limit::above(0.0, 1e3, "m");
/// User height above the ground (m).
pub const GRID_HEIGHT_ABOVE_GROUND: Limit = Limit::above(0.0, 1e4, "m above the ground");
/// ITU-R P.2040 permittivity coefficient `a`.
pub const MATERIAL_A: Limit = Limit::above(0.0, 1e6, "");
/// ITU-R P.2040 exponents `b`, `d`.
pub const MATERIAL_EXPONENT: Limit = Limit::closed(-10.0, 10.0, "");
/// ITU-R P.2040 conductivity coefficient `c` (S/m).
pub const MATERIAL_C: Limit = Limit::closed(0.0, 1e8, "S/m");
/// Carrier frequency (Hz): 100 MHz to 1 THz.
pub const FREQUENCY: Limit = Limit::closed(1e8, 1e12, "Hz");
/// Length, width and height of a moving blocker (m): a bus is 12 m long,
/// nothing that drives along a street is over 50 m.
pub const BLOCKER_SIZE: Limit = Limit::above(0.0, 50.0, "m");
/// Edge of the tracer's cache cells (m).
pub const CELL_SIZE: Limit = Limit::closed(1e-3, 1e4, "m");
/// DeepMIMO `power_offset_db` (dB).
pub const POWER_OFFSET: Limit = Limit::closed(-1e3, 1e3, "dB");

/// A range of allowed values: `[lo, hi]`, or `(lo, hi]` when `lo_open`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Lower end.
    pub lo: f64,
    /// Whether `lo` itself is excluded.
    pub lo_open: bool,
    /// Upper end (included).
    pub hi: f64,
    /// Unit shown in messages (may be empty).
    pub unit: &'static str,
}

impl Limit {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            unit,
        }
    }
    /// `(lo, hi]`.
    pub const fn above(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: true,
            hi,
            unit,
        }
    }
    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        let lo_ok = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        v.is_finite() && lo_ok && v <= self.hi
    }
    /// `Ok` when inside, else a message naming `v` and the range.
    pub fn check(&self, v: f64) -> Result<(), String> {
        if self.contains(v) {
            Ok(())
        } else {
            Err(format!("{} is outside the allowed range {self}", show(v)))
        }
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.lo_open { "(" } else { "[" };
        write!(f, "{open}{}, {}]", show(self.lo), show(self.hi))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A number as short text: plain when moderate, else in `e` notation
/// (`1e300`, not 301 digits).
pub fn show(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e5).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Most buildings a scene may have to be traced up to reflection order
/// `max_order`: [`MAX_BUILDINGS_BY_ORDER`] (its last entry beyond order 6).
pub fn max_buildings_for_order(max_order: usize) -> usize {
    let last = MAX_BUILDINGS_BY_ORDER.len() - 1;
    MAX_BUILDINGS_BY_ORDER[max_order.min(last)]
}

/// The bytes of the file `path`, refused when it holds more than
/// `max_bytes`: its length is checked first, and the read stops after
/// `max_bytes + 1` bytes (a device such as `/dev/zero`, or a file that
/// grows while it is read, has no length to trust). `what` names the file
/// in the message (`"scene file"`). A file too long is an error of kind
/// [`std::io::ErrorKind::FileTooLarge`] whose message says how long it is,
/// the limit and `what`; other errors are those of opening and reading it.
pub fn read_capped(path: &Path, max_bytes: u64, what: &str) -> std::io::Result<Vec<u8>> {
    refuse_pipes(path, what)?;
    let file = std::fs::File::open(path)?;
    let len = file.metadata()?.len();
    let too_big = |n: u64| {
        std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!(
                "{n} bytes or more, more than the limit of {max_bytes} bytes for a {what}: \
                 is it the right file?"
            ),
        )
    };
    if len > max_bytes {
        return Err(too_big(len));
    }
    let mut bytes = Vec::new();
    // The length of a regular file is a hint for the first allocation, no
    // more (it is at most `max_bytes`); a device's 0 reserves nothing.
    bytes
        .try_reserve_exact(len as usize)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::OutOfMemory, e.to_string()))?;
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// A FIFO or a socket in place of a file would block the open (or the read)
/// until some other process writes: refused at once, as an error of kind
/// [`std::io::ErrorKind::InvalidInput`] naming `what`.
fn refuse_pipes(path: &Path, what: &str) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let kind = std::fs::metadata(path)?.file_type();
        if kind.is_fifo() || kind.is_socket() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "a named pipe or socket, not a {what}: reading it would wait for a writer; \
                     name the file itself"
                ),
            ));
        }
    }
    #[cfg(not(unix))]
    let _ = (path, what);
    Ok(())
}

/// [`read_capped`], as UTF-8 text (an error of kind
/// [`std::io::ErrorKind::InvalidData`] when it is not).
pub fn read_capped_text(path: &Path, max_bytes: u64, what: &str) -> std::io::Result<String> {
    String::from_utf8(read_capped(path, max_bytes, what)?).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not valid UTF-8 text: {}", e.utf8_error()),
        )
    })
}

/// `Ok` when `lo <= n <= hi`, else a message naming `n` and the range.
pub fn check_count(n: u64, lo: u64, hi: u64) -> Result<(), String> {
    if (lo..=hi).contains(&n) {
        Ok(())
    } else {
        Err(format!("{n} is outside the allowed range {lo}..={hi}"))
    }
}

// ---- triangle-mesh scenes (Mitsuba XML with PLY/OBJ meshes) ----

/// Most bytes of a Mitsuba scene XML file: 64 MiB (Sionna's San Francisco,
/// 4,735 shapes, is 1 MiB).
pub const MAX_SCENE_XML_BYTES: u64 = 64 << 20;
/// Most XML nodes (elements, text, comments) of a scene file.
pub const MAX_SCENE_XML_NODES: u32 = 5_000_000;
/// Most bytes of one mesh file (PLY or OBJ): 1 GiB.
pub const MAX_MESH_FILE_BYTES: u64 = 1 << 30;
/// Most bytes of all the mesh files of one scene together: 4 GiB.
pub const MAX_MESH_TOTAL_BYTES: u64 = 4 << 30;
/// Most shapes of a mesh scene.
pub const MAX_SHAPES: usize = 100_000;
/// Most triangles of a mesh scene, after polygons are split into triangles
/// (Sionna's San Francisco has 268,041).
pub const MAX_MESH_TRIANGLES: usize = 5_000_000;
/// Most vertices of a mesh scene.
pub const MAX_MESH_VERTICES: usize = 15_000_000;
/// Most corners of one polygon of a mesh file.
pub const MAX_POLYGON_VERTICES: usize = 1_000;
/// Slab thickness of a radio material (m). Sionna also accepts 0, a slab
/// that reflects nothing (and 0/0 at grazing incidence); it is refused here.
pub const MATERIAL_THICKNESS: Limit = Limit::above(0.0, 1e3, "m");
/// Relative permittivity of a fixed-law radio material (Sionna requires >= 1).
pub const MATERIAL_PERMITTIVITY: Limit = Limit::closed(1.0, 1e6, "");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_reject_nan_inf_and_out_of_range() {
        for v in [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -1.0,
            1e3 + 1.0,
        ] {
            assert!(GRID_SPACING.check(v).is_err(), "{v}");
        }
        assert!(GRID_SPACING.check(1e3).is_ok());
        assert!(GRID_SPACING.check(0.2).is_ok());
        assert!(COORDINATE.check(-1e6).is_ok());
        let e = GRID_SPACING.check(1e10).unwrap_err();
        assert_eq!(e, "1e10 is outside the allowed range (0, 1000] m");
        assert_eq!(
            COORDINATE.check(1e300).unwrap_err(),
            "1e300 is outside the allowed range [-1e6, 1e6] m"
        );
        assert!(check_count(0, 1, 5).unwrap_err().contains("1..=5"));
        assert!(check_count(5, 1, 5).is_ok());
    }

    #[test]
    fn read_capped_refuses_long_files_and_endless_devices() {
        let dir = std::env::temp_dir().join(format!("aoba-read-capped-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("ten.txt");
        std::fs::write(&f, b"0123456789").unwrap();
        assert_eq!(read_capped(&f, 10, "test file").unwrap(), b"0123456789");
        let e = read_capped(&f, 9, "test file").unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::FileTooLarge);
        assert!(
            e.to_string()
                .contains("10 bytes or more, more than the limit of 9 bytes for a test file"),
            "{e}"
        );
        // Regression: /dev/zero (a length of 0, endless) was read until
        // memory ran out.
        let zero = Path::new("/dev/zero");
        if zero.exists() {
            let e = read_capped(zero, 1000, "test file").unwrap_err();
            assert_eq!(e.kind(), std::io::ErrorKind::FileTooLarge, "{e}");
            assert!(e.to_string().contains("1001 bytes or more"), "{e}");
        }
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        let e = read_capped_text(&f, 10, "test file").unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
        // Regression: a FIFO in place of config.json made `aoba evaluate` wait
        // for a writer forever.
        #[cfg(unix)]
        {
            let fifo = dir.join("fifo");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                let e = read_capped(&fifo, 10, "model configuration").unwrap_err();
                assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput, "{e}");
                assert!(
                    e.to_string()
                        .contains("a named pipe or socket, not a model configuration"),
                    "{e}"
                );
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn building_limit_falls_with_the_order() {
        assert_eq!(max_buildings_for_order(1), MAX_BUILDINGS);
        assert!(max_buildings_for_order(2) < MAX_BUILDINGS);
        for order in 2..=6 {
            assert!(max_buildings_for_order(order) < max_buildings_for_order(order - 1));
        }
        // The O1 preset (30 buildings) is traced up to order 6.
        assert_eq!(max_buildings_for_order(6), 30);
        assert_eq!(max_buildings_for_order(60), 30);
    }
}
