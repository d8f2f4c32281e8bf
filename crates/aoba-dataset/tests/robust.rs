//! Hostile settings and files for the data-set crate: every bad number of a
//! spec or of the mobility model is an error naming the field and range
//! (never a panic in the sampler), and a corrupt `.npz` is an error naming
//! the file and member (never an abort), and so are damaged values (NaN
//! pilots, labels that disagree with the gains, no trajectory). Ends with a
//! proptest fuzzer of `read_npz` (fixed seed, bounded cases).

use aoba_channel::UserGrid;
use aoba_channel::{PathGain, PathSource, Scene, Vec3};
use aoba_dataset::{read_npz, write_npz};
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec, MobilityConfig, SpeedProfile};
use num_complex::Complex64;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rand::SeedableRng;
use std::io::{Read, Write};
use std::path::Path;
use std::sync::Arc;

/// One LoS path everywhere: cheap, so sets build in microseconds.
struct Flat;

impl PathSource for Flat {
    fn paths_at(&self, _: Vec3) -> aoba_channel::Result<Vec<PathGain>> {
        Ok(vec![PathGain {
            gain: Complex64::new(1e-4, 0.0),
            aod_az_deg: 10.0,
            aod_zen_deg: 90.0,
            los: true,
        }])
    }
    fn describe(&self) -> String {
        "flat".into()
    }
}

fn grid() -> UserGrid {
    Scene::preset("o1").unwrap().user_grid.unwrap()
}

/// A fresh, empty folder for one test; removed with its files when dropped.
fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("aoba-ds-{name}-"))
        .tempdir()
        .unwrap()
}

fn spec_error(f: impl Fn(&mut DatasetSpec), field: &str) -> String {
    let mut spec = DatasetSpec::new(DatasetKind::Val, 10.0, 1);
    spec.trajectories = 2;
    f(&mut spec);
    DatasetGenerator::new(spec, Arc::new(Flat), grid())
        .err()
        .unwrap_or_else(|| panic!("{field}: not rejected"))
        .to_string()
}

#[test]
fn negative_nan_or_infinite_speed_is_an_error_not_a_panic() {
    // Regression: `aoba scene --trajectories 1 --speed=-5` panicked in the sampler.
    let g = grid();
    let m = MobilityConfig::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for v in [-5.0, f64::NAN, f64::INFINITY, 1e9] {
        let e = m.draw(&g, v, 1.0, &mut rng).unwrap_err().to_string();
        assert!(
            e.contains("speed_mps") && e.contains("[0, 1000] m/s"),
            "{v}: {e}"
        );
    }
    for d in [0.0, -1.0, f64::NAN, 1e9] {
        let e = m.draw(&g, 10.0, d, &mut rng).unwrap_err().to_string();
        assert!(e.contains("duration_s"), "{d}: {e}");
    }
    assert!(m.draw(&g, 10.0, 1.0, &mut rng).is_ok());
}

#[test]
fn grid_values_that_are_not_finite_are_an_error_not_a_panic() {
    // Regression: a NaN first_row_y panicked ("cannot sample empty range").
    let mut g = grid();
    g.first_row_y = f64::NAN;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let e = MobilityConfig::default()
        .draw(&g, 10.0, 1.0, &mut rng)
        .unwrap_err()
        .to_string();
    assert!(e.contains("user grid"), "{e}");
}

#[test]
fn every_spec_number_is_bounded() {
    type Edit = Box<dyn Fn(&mut DatasetSpec)>;
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(|s| s.trajectories = 0), "trajectories"),
        (Box::new(|s| s.trajectories = usize::MAX), "trajectories"),
        (Box::new(|s| s.periods = 10_000_000), "periods"),
        (Box::new(|s| s.period_s = f64::INFINITY), "period_s"),
        (Box::new(|s| s.period_s = 1000.0), "duration"),
        (
            Box::new(|s| s.speeds_mps = vec![10.0, f64::NAN]),
            "speeds_mps[1]",
        ),
        (Box::new(|s| s.speeds_mps = vec![]), "speeds_mps (count)"),
        (
            Box::new(|s| s.spacing_wavelengths = f64::NAN),
            "spacing_wavelengths",
        ),
        (Box::new(|s| s.elements = 1 << 20), "elements"),
        (
            Box::new(|s| {
                s.trajectories = 10_000_000;
                s.periods = 100;
            }),
            "at most 4294967296 beam gains",
        ),
        (
            Box::new(|s| {
                s.mobility.profile = SpeedProfile::UniformAcceleration {
                    max_fraction: f64::NAN,
                }
            }),
            "profile.max_fraction",
        ),
        (
            Box::new(|s| {
                s.mobility.profile = SpeedProfile::RandomAcceleration {
                    std_mps2: 1.0,
                    interval_s: 0.0,
                }
            }),
            "profile.interval_s",
        ),
        (Box::new(|s| s.mobility.max_attempts = 0), "max_attempts"),
        (
            Box::new(|s| s.noise = aoba_channel::NoiseModel::Snr { snr_db: 1e300 }),
            "snr_db",
        ),
    ];
    for (f, field) in cases {
        let e = spec_error(f, field);
        assert!(e.contains(field), "{field}: {e}");
    }
}

fn tiny_set(path: &Path) {
    let mut spec = DatasetSpec::new(DatasetKind::Val, 10.0, 3);
    spec.trajectories = 2;
    spec.periods = 2;
    spec.beams = 4;
    spec.elements = 4;
    let d = DatasetGenerator::new(spec, Arc::new(Flat), grid())
        .unwrap()
        .generate(&|_| {})
        .unwrap();
    write_npz(&d, path, false).unwrap();
}

#[test]
fn damaged_values_are_errors_naming_the_file_and_trajectory() {
    let tmp = scratch("values");
    let dir = tmp.path();
    let path = dir.join("set.npz");
    tiny_set(&path);
    let good = read_npz(&path).unwrap();
    type Damage = fn(&mut aoba_dataset::Dataset);
    let cases: [(&str, Damage, &str); 5] = [
        (
            "nan-pilot",
            |d| d.samples[1].pilots_im[2] = f32::NAN,
            "pilots (trajectory 1)",
        ),
        (
            "inf-gain",
            |d| d.samples[0].beam_gains[5] = f32::INFINITY,
            "beam_gains",
        ),
        ("tau", |d| d.samples[0].tau[3] = f64::NAN, "tau"),
        (
            "label",
            |d| {
                let s = &mut d.samples[1];
                let b = s.best_beam[4] as usize;
                s.beam_gains[4 * s.beams + b] = 0.0;
                s.beam_gains[4 * s.beams + (b + 1) % s.beams] = 1.0;
            },
            "best_beam of trajectory 1, period 0, instant 4",
        ),
        ("empty", |d| d.samples.clear(), "no trajectory"),
    ];
    for (name, damage, needle) in cases {
        let mut d = good.clone();
        damage(&mut d);
        let p = dir.join(format!("{name}.npz"));
        write_npz(&d, &p, false).unwrap();
        let err = read_npz(&p).unwrap_err().to_string();
        assert!(err.contains(needle), "{name}: {err}");
        assert!(err.contains(&p.display().to_string()), "{name}: {err}");
    }
}

/// The members of a zip, in order.
fn unzip(path: &Path) -> Vec<(String, Vec<u8>)> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..z.len())
        .map(|i| {
            let mut f = z.by_index(i).unwrap();
            let mut b = Vec::new();
            f.read_to_end(&mut b).unwrap();
            (f.name().to_string(), b)
        })
        .collect()
}

fn rezip(path: &Path, members: &[(String, Vec<u8>)], deflate: bool) {
    let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let method = if deflate {
        zip::CompressionMethod::Deflated
    } else {
        zip::CompressionMethod::Stored
    };
    let o = zip::write::SimpleFileOptions::default().compression_method(method);
    for (n, b) in members {
        z.start_file(n.as_str(), o).unwrap();
        z.write_all(b).unwrap();
    }
    z.finish().unwrap();
}

#[test]
fn member_claiming_1e11_elements_is_an_error_naming_it() {
    // Regression: "memory allocation of 800000000000 bytes failed".
    let tmp = scratch("huge");
    let dir = tmp.path();
    let path = dir.join("set.npz");
    tiny_set(&path);
    let mut members = unzip(&path);
    let m = members
        .iter_mut()
        .find(|(n, _)| n == "positions.npy")
        .unwrap();
    let header_len = u16::from_le_bytes([m.1[8], m.1[9]]) as usize;
    let data = m.1[10 + header_len..].to_vec();
    m.1 = npy_bytes("<f8", "(100000000000,)", &data);
    rezip(&path, &members, false);
    let e = read_npz(&path).unwrap_err().to_string();
    assert!(e.contains("set.npz (member `positions`)"), "{e}");
    assert!(e.contains("100000000000 elements"), "{e}");
}

/// An npy v1 member with header `descr`, `shape` over `data`.
fn npy_bytes(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let mut h = dict.into_bytes();
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(b' ');
    }
    h.push(b'\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((h.len() as u16).to_le_bytes());
    out.extend(h);
    out.extend(data);
    out
}

#[test]
fn a_failed_write_leaves_no_temporary_file() {
    let tmp = scratch("tmp-left");
    let dir = tmp.path();
    let ok = dir.join("ok.npz");
    tiny_set(&ok);
    let d = read_npz(&ok).unwrap();
    // The target is a non-empty folder: the final rename fails.
    let target = dir.join("set.npz");
    std::fs::create_dir_all(target.join("inside")).unwrap();
    assert!(write_npz(&d, &target, false).is_err());
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(13),
        failure_persistence: None,
        max_shrink_iters: 256,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config(96))]

    /// `read_npz` on a real set with bytes of one member changed (then
    /// zipped again, so the checksums hold) or bytes of the zip changed:
    /// `Ok` or an error, never a panic; an `Ok` set is self-consistent.
    #[test]
    fn read_npz_never_panics(
        member in 0..16usize,
        edits in prop::collection::vec((any::<usize>(), any::<u8>()), 0..6),
        cut in prop::option::weighted(0.1, any::<usize>()),
        zip_edits in prop::collection::vec((any::<usize>(), any::<u8>()), 0..2),
        deflate in any::<bool>(),
    ) {
        let tmp = scratch("fuzz");
        let dir = tmp.path();
        let path = dir.join("set.npz");
        tiny_set(&path);
        let mut members = unzip(&path);
        let k = member % members.len();
        let b = &mut members[k].1;
        for &(i, v) in &edits {
            let n = b.len();
            b[i % n] = v;
        }
        if let Some(c) = cut {
            b.truncate(c % (b.len() + 1));
        }
        rezip(&path, &members, deflate);
        let mut bytes = std::fs::read(&path).unwrap();
        for &(i, v) in &zip_edits {
            let n = bytes.len();
            bytes[i % n] = v;
        }
        std::fs::write(&path, &bytes).unwrap();
        if let Ok(d) = read_npz(&path) {
            for s in &d.samples {
                prop_assert_eq!(s.best_beam.len(), s.periods * s.instants);
                prop_assert!(s.best_beam.iter().all(|&b| (b as usize) < d.spec.beams));
            }
        }
    }
}
