//! The folder of `aoba evaluate` is written as a whole (issue 29): a run stopped
//! before its commit leaves an older run's files untouched, a committed run
//! replaces them and lists its own in the folder's manifest, and the spectral
//! efficiency of a noiseless set is an explained absence, not a `null` from an
//! infinity.

use aoba_channel::outdir::{read_manifest, OutputFolder, MANIFEST_FILE};
use aoba_channel::{NoiseModel, PathGain, PathSource, Scene, Vec3};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_experiments::{evaluate_method, write_kpi_files, Baseline};
use num_complex::Complex64;
use std::path::Path;
use std::sync::Arc;

/// One LoS path whose direction follows the user.
struct Los;

impl PathSource for Los {
    fn paths_at(&self, p: Vec3) -> aoba_channel::Result<Vec<PathGain>> {
        Ok(vec![PathGain {
            gain: Complex64::new(1e-5, 0.0),
            aod_az_deg: (p.x * 0.5).rem_euclid(100.0) - 50.0,
            aod_zen_deg: 90.0,
            los: true,
        }])
    }
    fn describe(&self) -> String {
        "los".into()
    }
}

fn set(noise: NoiseModel) -> Dataset {
    let mut spec = DatasetSpec::new(DatasetKind::Val, 20.0, 2);
    spec.trajectories = 4;
    spec.periods = 3;
    spec.beams = 16;
    spec.elements = 16;
    spec.noise = noise;
    let grid = Scene::preset("o1").unwrap().user_grid.unwrap();
    DatasetGenerator::new(spec, Arc::new(Los), grid)
        .unwrap()
        .generate(&|_| {})
        .unwrap()
}

fn evaluate_into(out: &Path, set: &Dataset, baseline: Baseline) {
    let m = baseline
        .method(&set.spec, baseline.default_aligner())
        .unwrap();
    let e = evaluate_method(&m, set, Path::new("set.npz"), 0).unwrap();
    write_kpi_files(out, &e, set).unwrap();
}

/// Every plain file of `dir` with its bytes, in name order.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// A fresh scratch folder, removed with its files when dropped.
struct Scratch(std::path::PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("aoba-evalfolder-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn an_interrupted_evaluation_leaves_the_older_one_whole() {
    // Regression: kill -9 during `evaluate --out D` over an older result left the
    // new kpis.json beside the old bpd_cdf.*, nothing marking the folder mixed.
    let tmp = Scratch::new("interrupted");
    let out = tmp.path().join("evaluation");
    let noisy = set(NoiseModel::default());
    evaluate_into(&out, &noisy, Baseline::Hold);
    let manifest = read_manifest(&out).expect("a committed folder has its manifest");
    assert_eq!(
        manifest,
        [
            "bpd_cdf.csv",
            "bpd_cdf.png",
            "bpd_cdf.svg",
            "kpis.json",
            "kpis_per_tau.csv"
        ]
    );
    let before = files(&out);
    // A second run that stops after staging its KPIs (its files written, no
    // commit, the staging folder left as a killed process leaves it).
    let run = OutputFolder::stage(&out).unwrap();
    std::fs::write(run.staging().join("kpis.json"), b"{\"method\": \"new\"}").unwrap();
    std::mem::forget(run);
    assert_eq!(files(&out), before, "the older evaluation changed");
    assert_eq!(json(&out.join("kpis.json"))["method"], "hold last beam");
    // The next run completes: its files, its manifest, no staging folder left.
    evaluate_into(&out, &noisy, Baseline::Ekf);
    assert_eq!(read_manifest(&out).unwrap(), manifest);
    assert_ne!(json(&out.join("kpis.json"))["method"], "hold last beam");
    let dirs: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| e.file_type().unwrap().is_dir())
        .map(|e| e.file_name())
        .collect();
    assert!(dirs.is_empty(), "{dirs:?}");
    assert!(out.join(MANIFEST_FILE).is_file());
}

#[test]
fn spectral_efficiency_is_a_number_with_noise_and_an_explained_absence_without() {
    // Regression: `spectral_efficiency: null` for noiseless sets, an infinite SNR
    // serialised as null without a word.
    let tmp = Scratch::new("se");
    let noisy = tmp.path().join("noisy");
    evaluate_into(
        &noisy,
        &set(NoiseModel::Snr { snr_db: 10.0 }),
        Baseline::Hold,
    );
    let k = json(&noisy.join("kpis.json"));
    let se = k["spectral_efficiency"]
        .as_f64()
        .expect("a number with noise");
    // At 10 dB on the best beam, log2(1 + 10) = 3.46 bit/s/Hz at most.
    assert!(se > 0.5 && se <= 3.4595, "{se}");
    assert!(k.get("spectral_efficiency_note").is_none(), "{k}");
    let quiet = tmp.path().join("noiseless");
    evaluate_into(&quiet, &set(NoiseModel::Noiseless), Baseline::Hold);
    let k = json(&quiet.join("kpis.json"));
    assert!(k["spectral_efficiency"].is_null(), "{k}");
    let note = k["spectral_efficiency_note"].as_str().unwrap();
    assert!(
        note.starts_with("no value: 108 of 108 instants have noiseless pilots (an infinite SNR)"),
        "{note}"
    );
}
