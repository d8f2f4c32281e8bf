//! Data sets as `.npz` files numpy reads (`np.load`), written atomically
//! (synced temporary file + rename, [`write_atomic_with`]). Layout (N
//! trajectories, P periods, I instants per period = pilot + queries, Q beams):
//!
//! | array | shape | dtype |
//! |---|---|---|
//! | `positions` | N, P, I, 3 | f64 (m) |
//! | `times_s` | N, P, I | f64 |
//! | `tau` | N, P, I | f64 (fraction of T; 0 = pilot) |
//! | `best_beam` | N, P, I | i64 |
//! | `beam_gains` | N, P, I, Q | f32, noise-free `\|h^T f_q\|^2` (channel units) |
//! | `num_paths` | N, P, I | u8 |
//! | `los` | N, P, I | bool |
//! | `los_blocked` | N, P, I | bool, the LoS crossed by a blocker (false in files without it) |
//! | `pilots_re`, `pilots_im` | N, P, Q | f32, noisy pilot of each period start |
//! | `noise_variance` | N, P | f64 |
//! | `speed_mps`, `accel_mps2`, `heading_rad` | N | f64 |
//! | `spec_json` | bytes | u8, the `DatasetSpec` as JSON plus the channel source |

use crate::error::{DatasetError, Result};
use crate::sample::{Dataset, TrajectorySample};
use crate::spec::DatasetSpec;
use aoba_channel::outdir::write_atomic_with;
use aoba_channel::NpzFile;
use ndarray::{ArrayD, IxDyn};
use ndarray_npy::{NpzWriter, ReadableElement};
use std::io::{Seek, SeekFrom, Write};
use std::path::Path;

/// One array of a data set's `.npz` file, in its numpy dtype.
#[derive(Debug, Clone, PartialEq)]
pub enum NpzArray {
    /// `float64`.
    F64(ArrayD<f64>),
    /// `float32`.
    F32(ArrayD<f32>),
    /// `int64`.
    I64(ArrayD<i64>),
    /// `uint8` (and the bytes of `spec_json`).
    U8(ArrayD<u8>),
    /// `bool`.
    Bool(ArrayD<bool>),
}

fn shaped<T>(name: &str, shape: &[usize], data: Vec<T>) -> Result<ArrayD<T>> {
    ArrayD::from_shape_vec(IxDyn(shape), data).map_err(|e| DatasetError::Shape {
        array: name.to_string(),
        message: e.to_string(),
    })
}

fn gather<T: Clone>(d: &Dataset, f: impl Fn(&TrajectorySample) -> &[T]) -> Vec<T> {
    d.samples
        .iter()
        .flat_map(|s| f(s).iter().cloned())
        .collect()
}

/// Write `d` to `path` (compressed with deflate when `compress`) atomically
/// ([`write_atomic_with`]: a synced temporary sibling renamed on success and
/// removed on failure, the folder synced).
pub fn write_npz(d: &Dataset, path: &Path, compress: bool) -> Result<()> {
    write_atomic_with(path, |file| write_members(d, file, path, compress))
}

/// Write every array of `d` into `out` (the temporary file of `path`). The zip
/// writer is finished explicitly and its error returned; after the first failed
/// write [`Quiet`] swallows what follows, so the writer dropped on that error path
/// has nothing left to fail on (it used to print `ZipWriter drop failed: Io(..)`
/// before the real error).
fn write_members<W: Write + Seek>(d: &Dataset, out: W, path: &Path, compress: bool) -> Result<()> {
    let out = Quiet::new(out);
    let mut w = if compress {
        NpzWriter::new_compressed(out)
    } else {
        NpzWriter::new(out)
    };
    for_each_npz_array(d, |name, a| {
        let written = match &a {
            NpzArray::F64(a) => w.add_array(name, a),
            NpzArray::F32(a) => w.add_array(name, a),
            NpzArray::I64(a) => w.add_array(name, a),
            NpzArray::U8(a) => w.add_array(name, a),
            NpzArray::Bool(a) => w.add_array(name, a),
        };
        written.map_err(|e| DatasetError::file(path, format!("writing `{name}`: {}", npz_cause(e))))
    })
    .map_err(|e| match e {
        DatasetError::Shape { .. } => DatasetError::file(path, e),
        other => other,
    })?;
    w.finish().map_err(|e| {
        DatasetError::file(path, format!("finishing the archive: {}", npz_cause(e)))
    })?;
    Ok(())
}

/// The cause of an npz write error in the user's words: the I/O error itself
/// (`No space left on device (os error 28)`) rather than its debug form.
fn npz_cause(e: ndarray_npy::WriteNpzError) -> String {
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(&e);
    while let Some(c) = cause {
        if let Some(io) = c.downcast_ref::<std::io::Error>() {
            return io.to_string();
        }
        cause = c.source();
    }
    e.to_string()
}

/// A writer that passes everything to `inner` until the first error, then
/// accepts and discards the rest (tracking the position so seeks agree): the
/// first error is the one reported, and a zip writer dropped after it
/// finishes into nothing instead of printing a second error of its own.
struct Quiet<W> {
    inner: W,
    failed: bool,
    pos: u64,
    len: u64,
}

impl<W> Quiet<W> {
    fn new(inner: W) -> Self {
        Self {
            inner,
            failed: false,
            pos: 0,
            len: 0,
        }
    }
    fn fail<T>(&mut self, e: std::io::Error) -> std::io::Result<T> {
        self.failed = true;
        Err(e)
    }
}

impl<W: Write> Write for Quiet<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = if self.failed {
            buf.len()
        } else {
            match self.inner.write(buf) {
                Ok(n) => n,
                Err(e) => return self.fail(e),
            }
        };
        self.pos += n as u64;
        self.len = self.len.max(self.pos);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        if self.failed {
            return Ok(());
        }
        match self.inner.flush() {
            Ok(()) => Ok(()),
            Err(e) => self.fail(e),
        }
    }
}

impl<W: Seek> Seek for Quiet<W> {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        if !self.failed {
            match self.inner.seek(to) {
                Ok(p) => self.pos = p,
                Err(e) => return self.fail(e),
            }
        } else {
            let base = match to {
                SeekFrom::Start(n) => Some(n),
                SeekFrom::Current(d) => self.pos.checked_add_signed(d),
                SeekFrom::End(d) => self.len.checked_add_signed(d),
            };
            self.pos = base.unwrap_or(0);
        }
        self.len = self.len.max(self.pos);
        Ok(self.pos)
    }
}

/// Every array of `d`'s `.npz` file, named as there and in file order (the
/// table above), handed to `visit` one at a time so that only one copy is
/// in memory beside the set. [`write_npz`] writes these; the Python package
/// returns them as numpy arrays.
pub fn for_each_npz_array(
    d: &Dataset,
    mut visit: impl FnMut(&'static str, NpzArray) -> Result<()>,
) -> Result<()> {
    let n = d.samples.len();
    let (p, i, q) = (d.spec.periods, d.spec.instants_per_period(), d.spec.beams);
    let pos: Vec<f64> = d
        .samples
        .iter()
        .flat_map(|s| s.positions.iter().flat_map(|x| x.iter().copied()))
        .collect();
    let f64s = |name, shape: &[usize], v: Vec<f64>| -> Result<NpzArray> {
        Ok(NpzArray::F64(shaped(name, shape, v)?))
    };
    visit("positions", f64s("positions", &[n, p, i, 3], pos)?)?;
    visit(
        "times_s",
        f64s("times_s", &[n, p, i], gather(d, |s| &s.times_s))?,
    )?;
    visit("tau", f64s("tau", &[n, p, i], gather(d, |s| &s.tau))?)?;
    let best: Vec<i64> = gather(d, |s| &s.best_beam)
        .into_iter()
        .map(i64::from)
        .collect();
    visit(
        "best_beam",
        NpzArray::I64(shaped("best_beam", &[n, p, i], best)?),
    )?;
    visit(
        "beam_gains",
        NpzArray::F32(shaped(
            "beam_gains",
            &[n, p, i, q],
            gather(d, |s| &s.beam_gains),
        )?),
    )?;
    visit(
        "num_paths",
        NpzArray::U8(shaped(
            "num_paths",
            &[n, p, i],
            gather(d, |s| &s.num_paths),
        )?),
    )?;
    visit(
        "los",
        NpzArray::Bool(shaped("los", &[n, p, i], gather(d, |s| &s.los))?),
    )?;
    visit(
        "los_blocked",
        NpzArray::Bool(shaped(
            "los_blocked",
            &[n, p, i],
            gather(d, |s| &s.los_blocked),
        )?),
    )?;
    visit(
        "pilots_re",
        NpzArray::F32(shaped(
            "pilots_re",
            &[n, p, q],
            gather(d, |s| &s.pilots_re),
        )?),
    )?;
    visit(
        "pilots_im",
        NpzArray::F32(shaped(
            "pilots_im",
            &[n, p, q],
            gather(d, |s| &s.pilots_im),
        )?),
    )?;
    visit(
        "noise_variance",
        f64s("noise_variance", &[n, p], gather(d, |s| &s.noise_variance))?,
    )?;
    let per = |f: fn(&TrajectorySample) -> f64| d.samples.iter().map(f).collect::<Vec<f64>>();
    visit("speed_mps", f64s("speed_mps", &[n], per(|s| s.speed_mps))?)?;
    visit(
        "accel_mps2",
        f64s("accel_mps2", &[n], per(|s| s.accel_mps2))?,
    )?;
    visit(
        "heading_rad",
        f64s("heading_rad", &[n], per(|s| s.heading_rad))?,
    )?;
    let meta = serde_json::json!({ "spec": d.spec, "source": d.source, "format": 1 });
    let bytes = serde_json::to_vec(&meta).expect("spec serialises");
    visit(
        "spec_json",
        NpzArray::U8(shaped("spec_json", &[bytes.len()], bytes)?),
    )
}

fn read<T: ReadableElement>(
    r: &mut NpzFile,
    path: &Path,
    name: &str,
    shape: &[usize],
) -> Result<Vec<T>> {
    let a: ArrayD<T> = r.read(name)?;
    let per_beam = matches!(name, "beam_gains" | "pilots_re" | "pilots_im");
    if per_beam && a.ndim() == shape.len() && a.shape().last() != shape.last() {
        return Err(DatasetError::file(
            path,
            format!(
                "spec_json.spec.beams is {}, but `{name}` holds {} beams per instant (shape {:?}): \
                 the spec does not describe these arrays",
                shape.last().unwrap_or(&0),
                a.shape().last().unwrap_or(&0),
                a.shape()
            ),
        ));
    }
    if a.shape() != shape {
        return Err(DatasetError::file(
            path,
            format!(
                "array `{name}` has shape {:?}, expected {shape:?}",
                a.shape()
            ),
        ));
    }
    Ok(into_vec(a))
}

/// The elements of `a` in row-major order: its own buffer when the array is stored so
/// (every member [`write_npz`] writes), an element-by-element copy otherwise (a
/// Fortran-order member). Walking ndarray's iterator over a 650 MB `beam_gains` member
/// took most of the time of reading a paper-scale test set.
fn into_vec<T>(a: ArrayD<T>) -> Vec<T> {
    if !a.is_standard_layout() {
        return a.into_iter().collect();
    }
    let len = a.len();
    let (mut v, offset) = a.into_raw_vec_and_offset();
    let start = offset.unwrap_or(0);
    v.truncate(start + len);
    v.drain(..start);
    v
}

/// Read a data set written by [`write_npz`]. Every member's claimed size is
/// checked against the file before it is read ([`NpzFile`]), and the spec
/// is validated, so a corrupt file is an error naming the file and member; so are
/// the values ([`Dataset::check_values`]: finite numbers, labels that agree with
/// the gains, at least one trajectory) and their agreement with each other and
/// the spec ([`Dataset::check_consistency`]: times against the period, query
/// instants against the spec, gains against the paths, noise against the noise
/// model).
pub fn read_npz(path: &Path) -> Result<Dataset> {
    let mut r = NpzFile::open(path)?;
    let meta_bytes: ArrayD<u8> = r
        .read("spec_json")
        .map_err(|e| DatasetError::file(path, format!("not an aoba data set ({e})")))?;
    let meta: serde_json::Value = serde_json::from_slice(meta_bytes.as_slice().unwrap_or(&[]))
        .map_err(|e| DatasetError::file(path, format!("spec_json: {e}")))?;
    let spec: DatasetSpec = serde_json::from_value(meta["spec"].clone())
        .map_err(|e| DatasetError::file(path, format!("spec_json.spec: {e}")))?;
    spec.validate()
        .map_err(|e| DatasetError::file(path, format!("spec_json.spec: {e}")))?;
    let source = meta["source"].as_str().unwrap_or("").to_string();
    // Before the large members: refuse a set whose arrays and trajectories do not
    // fit in the memory left, instead of aborting on an allocation midway.
    crate::memory::check_memory(
        &format!(
            "reading {} ({} trajectories x {} periods x {} instants x {} beams)",
            path.display(),
            spec.trajectories,
            spec.periods,
            spec.instants_per_period(),
            spec.beams
        ),
        crate::memory::npz_read_estimate(&spec),
        "free memory, raise the memory limit (ulimit -v), or use a set of fewer trajectories",
    )?;
    let speed: Vec<f64> = {
        let a: ArrayD<f64> = r.read("speed_mps")?;
        into_vec(a)
    };
    let n = speed.len();
    let (p, i, q) = (spec.periods, spec.instants_per_period(), spec.beams);
    let positions: Vec<f64> = read(&mut r, path, "positions", &[n, p, i, 3])?;
    let times: Vec<f64> = read(&mut r, path, "times_s", &[n, p, i])?;
    let tau: Vec<f64> = read(&mut r, path, "tau", &[n, p, i])?;
    let best: Vec<i64> = read(&mut r, path, "best_beam", &[n, p, i])?;
    let gains: Vec<f32> = read(&mut r, path, "beam_gains", &[n, p, i, q])?;
    let num_paths: Vec<u8> = read(&mut r, path, "num_paths", &[n, p, i])?;
    let los: Vec<bool> = read(&mut r, path, "los", &[n, p, i])?;
    // Written since the blockers came; older files have none blocked.
    let los_blocked: Vec<bool> = if r.names().iter().any(|m| m == "los_blocked") {
        read(&mut r, path, "los_blocked", &[n, p, i])?
    } else {
        vec![false; n * p * i]
    };
    let pre: Vec<f32> = read(&mut r, path, "pilots_re", &[n, p, q])?;
    let pim: Vec<f32> = read(&mut r, path, "pilots_im", &[n, p, q])?;
    let nv: Vec<f64> = read(&mut r, path, "noise_variance", &[n, p])?;
    let accel: Vec<f64> = read(&mut r, path, "accel_mps2", &[n])?;
    let heading: Vec<f64> = read(&mut r, path, "heading_rad", &[n])?;
    if let Some(b) = best.iter().find(|&&b| b < 0 || b as usize >= q) {
        return Err(DatasetError::file(
            path,
            format!("best_beam {b} outside 0..{q}"),
        ));
    }
    let (pi, piq, pq) = (p * i, p * i * q, p * q);
    let samples = (0..n)
        .map(|k| TrajectorySample {
            index: k,
            speed_mps: speed[k],
            accel_mps2: accel[k],
            heading_rad: heading[k],
            periods: p,
            instants: i,
            beams: q,
            times_s: times[k * pi..(k + 1) * pi].to_vec(),
            tau: tau[k * pi..(k + 1) * pi].to_vec(),
            positions: positions[k * pi * 3..(k + 1) * pi * 3]
                .chunks(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
            beam_gains: gains[k * piq..(k + 1) * piq].to_vec(),
            best_beam: best[k * pi..(k + 1) * pi]
                .iter()
                .map(|&b| b as u16)
                .collect(),
            num_paths: num_paths[k * pi..(k + 1) * pi].to_vec(),
            los: los[k * pi..(k + 1) * pi].to_vec(),
            los_blocked: los_blocked[k * pi..(k + 1) * pi].to_vec(),
            pilots_re: pre[k * pq..(k + 1) * pq].to_vec(),
            pilots_im: pim[k * pq..(k + 1) * pq].to_vec(),
            noise_variance: nv[k * p..(k + 1) * p].to_vec(),
        })
        .collect();
    let d = Dataset {
        spec,
        source,
        samples,
    };
    d.check_values().map_err(|e| DatasetError::file(path, e))?;
    d.check_consistency()
        .map_err(|e| DatasetError::file(path, e))?;
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::{into_vec, write_members};
    use crate::sample::{Dataset, TrajectorySample};
    use crate::spec::{DatasetKind, DatasetSpec};
    use ndarray::{s, Array2, ShapeBuilder};
    use std::io::{Seek, SeekFrom, Write};
    use std::path::Path;

    /// A one-trajectory set of 1 period x 10 instants x 2 beams (values unchecked).
    fn tiny() -> Dataset {
        let mut spec = DatasetSpec::new(DatasetKind::Val, 10.0, 1);
        (spec.trajectories, spec.periods, spec.beams, spec.elements) = (1, 1, 2, 2);
        let (i, q) = (spec.instants_per_period(), spec.beams);
        let sample = TrajectorySample {
            index: 0,
            speed_mps: 10.0,
            accel_mps2: 0.0,
            heading_rad: 0.0,
            periods: 1,
            instants: i,
            beams: q,
            times_s: vec![0.0; i],
            tau: vec![0.0; i],
            positions: vec![[0.0; 3]; i],
            beam_gains: vec![1.0; i * q],
            best_beam: vec![0; i],
            num_paths: vec![1; i],
            los: vec![true; i],
            los_blocked: vec![false; i],
            pilots_re: vec![0.0; q],
            pilots_im: vec![0.0; q],
            noise_variance: vec![0.0],
        };
        Dataset {
            spec,
            source: "test".into(),
            samples: vec![sample],
        }
    }

    /// A disk that fills after `room` bytes, counting the calls that reach it after
    /// its first failed write.
    struct Full {
        room: usize,
        written: usize,
        pos: u64,
        /// A write failed: the disk is full.
        full: bool,
        calls_after_full: usize,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.full || self.written + buf.len() > self.room {
                self.calls_after_full += usize::from(self.full);
                self.full = true;
                return Err(std::io::Error::new(
                    std::io::ErrorKind::StorageFull,
                    "the test disk is full",
                ));
            }
            self.written += buf.len();
            self.pos += buf.len() as u64;
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Full {
        fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
            self.calls_after_full += usize::from(self.full);
            if let SeekFrom::Start(n) = to {
                self.pos = n;
            }
            Ok(self.pos)
        }
    }

    #[test]
    fn a_full_disk_is_one_error_and_the_dropped_zip_writer_touches_nothing_after_it() {
        // Regression: `ZipWriter drop failed: Io(..)` was printed before the real
        // error, by the zip writer dropped on the error path finishing into the
        // full file again.
        for room in [0, 100, 2000] {
            let mut disk = Full {
                room,
                written: 0,
                pos: 0,
                full: false,
                calls_after_full: 0,
            };
            let e = write_members(&tiny(), &mut disk, Path::new("x.npz"), false)
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("x.npz: writing `"), "{room}: {e}");
            assert!(e.ends_with(": the test disk is full"), "{room}: {e}");
            assert!(disk.full, "{room}: {e}");
            assert_eq!(disk.calls_after_full, 0, "{room}: {e}");
        }
    }

    #[test]
    fn writing_into_dev_full_names_the_file_and_the_full_disk() {
        let Ok(file) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
            return; // Not on this platform.
        };
        let e = write_members(&tiny(), file, Path::new("set.npz"), true)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("set.npz: ") && e.contains("No space left on device"),
            "{e}"
        );
        assert!(!e.contains("Io(") && !e.contains("npy file"), "{e}");
    }

    #[test]
    fn into_vec_gives_row_major_order_for_every_layout() {
        let want: Vec<i32> = (0..12).collect();
        let c = Array2::from_shape_vec((3, 4), want.clone()).unwrap();
        assert_eq!(into_vec(c.clone().into_dyn()), want);
        // Fortran order: the same logical array, another buffer order.
        let mut f = Array2::zeros((3, 4).f());
        f.assign(&c);
        assert!(!f.is_standard_layout());
        assert_eq!(into_vec(f.into_dyn()), want);
        // An owned array whose first element is not the buffer's first.
        let mut tail = c.into_dyn();
        tail.slice_collapse(s![1.., ..]);
        assert_eq!(into_vec(tail), want[4..].to_vec());
    }
}
