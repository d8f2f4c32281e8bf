//! Data-set files whose members disagree with each other or with their spec
//! are refused when read (issue 29): a period that the times do not step by,
//! query instants that are not the spec's, gains that are all zero where there
//! are paths, a spec whose array or codebook does not describe the data, noise
//! that is not the spec's. Every set the generator writes reads back.

use aoba_channel::{NoiseModel, PathGain, PathSource, Scene, UserGrid, Vec3};
use aoba_dataset::{read_npz, write_npz, Dataset};
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec};
use num_complex::Complex64;
use std::io::{Read, Write};
use std::path::Path;
use std::sync::Arc;

/// Two paths everywhere (a LoS and a reflection), or none at all.
struct Two(bool);

impl PathSource for Two {
    fn paths_at(&self, p: Vec3) -> aoba_channel::Result<Vec<PathGain>> {
        if !self.0 {
            return Ok(Vec::new());
        }
        Ok(vec![
            PathGain {
                gain: Complex64::new(1e-4, 0.0),
                aod_az_deg: p.x.rem_euclid(60.0) - 30.0,
                aod_zen_deg: 90.0,
                los: true,
            },
            PathGain {
                gain: Complex64::new(0.0, 3e-5),
                aod_az_deg: 40.0,
                aod_zen_deg: 90.0,
                los: false,
            },
        ])
    }
    fn describe(&self) -> String {
        "two".into()
    }
}

fn grid() -> UserGrid {
    Scene::preset("o1").unwrap().user_grid.unwrap()
}

fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("aoba-consistency-{name}-"))
        .tempdir()
        .unwrap()
}

fn set(kind: DatasetKind, noise: NoiseModel, paths: bool) -> Dataset {
    generator(kind, noise, paths).generate(&|_| {}).unwrap()
}

/// The generator of [`set`]'s set.
fn generator(kind: DatasetKind, noise: NoiseModel, paths: bool) -> DatasetGenerator {
    let mut spec = DatasetSpec::new(kind, 10.0, 5);
    spec.trajectories = 3;
    spec.periods = 3;
    spec.beams = 8;
    spec.elements = 8;
    spec.speeds_mps = vec![10.0, 15.0];
    spec.noise = noise;
    DatasetGenerator::new(spec, Arc::new(Two(paths)), grid()).unwrap()
}

/// `d` damaged by `f`, written and read back: the error.
fn refused(dir: &Path, name: &str, d: &Dataset, f: impl Fn(&mut Dataset)) -> String {
    let mut d = d.clone();
    f(&mut d);
    let p = dir.join(format!("{name}.npz"));
    write_npz(&d, &p, false).unwrap();
    let e = read_npz(&p)
        .err()
        .unwrap_or_else(|| panic!("{name}: read back without complaint"))
        .to_string();
    assert!(e.contains(&p.display().to_string()), "{name}: {e}");
    e
}

#[test]
fn every_set_the_generator_writes_reads_back() {
    let tmp = scratch("ok");
    let noises = [
        NoiseModel::default(),
        NoiseModel::Snr { snr_db: 10.0 },
        NoiseModel::Noiseless,
    ];
    for kind in [DatasetKind::Train, DatasetKind::Val, DatasetKind::Test] {
        for noise in noises {
            {
                let d = set(kind, noise, true);
                let p = tmp.path().join(format!("{kind}.npz"));
                write_npz(&d, &p, true).unwrap();
                let back = read_npz(&p).unwrap_or_else(|e| panic!("{kind} {noise:?}: {e}"));
                assert_eq!(back.samples, d.samples);
            }
        }
    }
}

#[test]
fn a_period_the_times_do_not_step_by_is_refused() {
    // Regression: spec period_s 0.05 over times_s stepping by 0.1 was read, and the
    // EKF scored 0.8925 instead of 0.8628.
    let tmp = scratch("period");
    let d = set(DatasetKind::Val, NoiseModel::default(), true);
    let e = refused(tmp.path(), "period", &d, |d| d.spec.period_s = 0.05);
    assert!(
        e.contains("times_s and spec.period_s disagree at trajectory 0, period 0, instant 1")
            && e.contains(
                "times_s is 0.01 s, but (period + tau) x period_s = (0 + 0.1) x 0.05 s = 0.005 s"
            ),
        "{e}"
    );
    assert!(e.contains("write the set again with `aoba dataset`"), "{e}");
}

#[test]
fn query_instants_that_are_not_the_specs_are_refused() {
    let tmp = scratch("tau");
    // Fixed instants (0.1 .. 0.9) replaced by a constant 0.5.
    let val = set(DatasetKind::Val, NoiseModel::default(), true);
    let constant = |d: &mut Dataset| {
        for s in &mut d.samples {
            let period_s = d.spec.period_s;
            for (j, t) in s.tau.iter_mut().enumerate() {
                if j % s.instants != 0 {
                    *t = 0.5;
                    s.times_s[j] = ((j / s.instants) as f64 + 0.5) * period_s;
                }
            }
        }
    };
    let e = refused(tmp.path(), "val", &val, constant);
    assert!(
        e.contains("tau and spec.queries disagree at trajectory 0, period 0, instant 1")
            && e.contains("tau = 0.1"),
        "{e}"
    );
    // Random sorted instants that repeat.
    let train = set(DatasetKind::Train, NoiseModel::default(), true);
    let e = refused(tmp.path(), "train", &train, constant);
    assert!(
        e.contains("instant 2") && e.contains("strictly increasing offsets in (0, 1)"),
        "{e}"
    );
    // A pilot away from the period start.
    let e = refused(tmp.path(), "pilot", &val, |d| d.samples[1].tau[0] = 0.5);
    assert!(
        e.contains("trajectory 1, period 0, instant 0") && e.contains("pilot at tau = 0"),
        "{e}"
    );
}

#[test]
fn a_set_without_any_signal_is_refused() {
    // Regression: beam_gains, num_paths and los all zeroed read back (each instant
    // then says "no path"), and evaluate reported gain 0.000, Top-1 0.755 and a
    // beam-power difference of 100 dB.
    let tmp = scratch("silent");
    let d = set(DatasetKind::Val, NoiseModel::default(), true);
    let e = refused(tmp.path(), "silent", &d, |d| {
        for s in &mut d.samples {
            s.beam_gains.iter_mut().for_each(|g| *g = 0.0);
            s.best_beam.iter_mut().for_each(|b| *b = 0);
            s.num_paths.iter_mut().for_each(|n| *n = 0);
            s.los.iter_mut().for_each(|l| *l = false);
            s.los_blocked.iter_mut().for_each(|l| *l = false);
            s.pilots_re.iter_mut().for_each(|z| *z = 0.0);
            s.pilots_im.iter_mut().for_each(|z| *z = 0.0);
        }
    });
    assert!(
        e.contains("no instant of the 3 trajectories has a path, so every beam gain is 0"),
        "{e}"
    );
    // Nor does the generator make such a set: users out of coverage are an error.
    let e = generator(DatasetKind::Val, NoiseModel::Snr { snr_db: 10.0 }, false)
        .generate(&|_| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no instant of the 3 trajectories has a path"),
        "{e}"
    );
}

#[test]
fn gains_all_zero_where_there_are_paths_are_refused() {
    // Regression: all-zero beam_gains read back; the report showed gain 0.000
    // next to Top-1 1.000.
    let tmp = scratch("zero");
    let d = set(DatasetKind::Val, NoiseModel::Snr { snr_db: 10.0 }, true);
    let e = refused(tmp.path(), "zero", &d, |d| {
        for s in &mut d.samples {
            s.beam_gains.iter_mut().for_each(|g| *g = 0.0);
            s.best_beam.iter_mut().for_each(|b| *b = 0);
        }
    });
    assert!(
        e.contains("beam_gains and num_paths disagree at trajectory 0, period 0, instant 0")
            && e.contains("every beam gain is 0, but the instant has 2 path(s)"),
        "{e}"
    );
}

#[test]
fn counts_speeds_and_noise_that_are_not_the_specs_are_refused() {
    let tmp = scratch("spec");
    let d = set(DatasetKind::Val, NoiseModel::Snr { snr_db: 10.0 }, true);
    let e = refused(tmp.path(), "count", &d, |d| d.spec.trajectories = 4);
    assert!(
        e.contains("the spec says 4 trajectories, but the arrays hold 3"),
        "{e}"
    );
    let e = refused(tmp.path(), "speed", &d, |d| d.samples[1].speed_mps = 12.0);
    assert!(
        e.contains("speed_mps[1] = 12") && e.contains("15 m/s"),
        "{e}"
    );
    let e = refused(tmp.path(), "noise", &d, |d| {
        d.samples[2].noise_variance[1] *= 2.0
    });
    assert!(
        e.contains("noise_variance and spec.noise disagree at trajectory 2, period 1"),
        "{e}"
    );
    let quiet = set(DatasetKind::Val, NoiseModel::Noiseless, true);
    let e = refused(tmp.path(), "pilot", &quiet, |d| {
        d.samples[0].pilots_re[3] += 1.0
    });
    assert!(
        e.contains("pilots_re/pilots_im and beam_gains disagree") && e.contains("beam 3"),
        "{e}"
    );
}

#[test]
fn an_array_larger_than_the_codebook_is_refused() {
    // Regression: `elements: 65535` over unchanged data made `evaluate --baseline
    // ekf` take over 60 s (0.27 s for the file as written).
    let tmp = scratch("elements");
    let d = set(DatasetKind::Val, NoiseModel::default(), true);
    let e = refused(tmp.path(), "elements", &d, |d| d.spec.elements = 65535);
    assert!(
        e.contains("spec_json.spec: invalid elements = 65535")
            && e.contains("a DFT codebook of 8 beams covers an array of at most 8 elements"),
        "{e}"
    );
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

fn rezip(path: &Path, members: &[(String, Vec<u8>)]) {
    let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let o = zip::write::SimpleFileOptions::default();
    for (n, b) in members {
        z.start_file(n.as_str(), o).unwrap();
        z.write_all(b).unwrap();
    }
    z.finish().unwrap();
}

#[test]
fn a_spec_with_another_beam_count_than_the_gains_is_refused() {
    let tmp = scratch("beams");
    let p = tmp.path().join("beams.npz");
    write_npz(
        &set(DatasetKind::Val, NoiseModel::default(), true),
        &p,
        false,
    )
    .unwrap();
    let mut members = unzip(&p);
    let spec = members
        .iter_mut()
        .find(|(n, _)| n == "spec_json.npy")
        .unwrap();
    // The JSON is the member's payload after the npy header; one digit for another,
    // so the header's length stays right.
    let at = spec
        .1
        .windows(9)
        .position(|w| w == b"\"beams\":8")
        .expect("the spec names its beams");
    spec.1[at + 8] = b'9';
    rezip(&p, &members);
    let e = read_npz(&p).unwrap_err().to_string();
    assert!(
        e.contains("spec_json.spec.beams is 9, but `beam_gains` holds 8 beams per instant"),
        "{e}"
    );
}
