//! `aoba train`, `aoba predict` and `aoba bench train|infer` end to end on a
//! tiny run: the files a model directory holds, resuming, refusing to
//! overwrite, a beam-count mismatch, and the benchmark lines.

mod common;

use common::{aoba, fail, ok, s, scratch, test_set};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = scratch(&format!("train-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn train_resume_refuse_and_predict() {
    let root = dir("run");
    let model = root.join("model");
    let tiny = [
        "--model",
        "track",
        "--trajectories",
        "24",
        "--val-trajectories",
        "8",
        "--batch",
        "8",
        "--lr",
        "1e-3",
    ];
    let mut args = vec!["train", "--epochs", "1", "--out", s(&model)];
    args.extend(tiny);
    let (_, err) = ok(&args);
    assert!(err.contains("epoch   1/1"), "{err}");
    for f in [
        "config.json",
        "weights.bpk",
        "checkpoint.bin",
        "protocol.json",
        "curve.csv",
        "curve.png",
    ] {
        assert!(model.join(f).exists(), "{f} missing");
    }
    let weights = std::fs::read(model.join("weights.bpk")).unwrap();

    // A second run into the same directory is refused and changes nothing.
    fail(&args, "already holds a model");
    assert_eq!(std::fs::read(model.join("weights.bpk")).unwrap(), weights);

    // --resume continues from the checkpoint to 2 epochs.
    let mut more = vec!["train", "--epochs", "2", "--resume", "--out", s(&model)];
    more.extend(tiny);
    let (_, err) = ok(&more);
    assert!(
        err.contains("epoch   2/2") && !err.contains("epoch   1/2"),
        "{err}"
    );
    let curve = std::fs::read_to_string(model.join("curve.csv")).unwrap();
    assert_eq!(curve.lines().count(), 3, "{curve}");

    // Predict on a small test set; the CSV has one row per query instant.
    let test = root.join("test.npz");
    test_set(&test, "2", &[]);
    let csv = root.join("pred.csv");
    let (out, _) = ok(&[
        "predict",
        "--model",
        s(&model),
        "--dataset",
        s(&test),
        "--out",
        s(&csv),
    ]);
    assert!(out.contains("gain"), "{out}");
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert!(rows.starts_with("trajectory,period,mode,tau,predicted_beam"));
    let n = rows.lines().count() - 1;
    assert!(n > 0 && n.is_multiple_of(2 * 99), "{n} rows");

    // The burn engine gives the same per-instant beams as the native one.
    let csv_burn = root.join("pred-burn.csv");
    ok(&[
        "predict",
        "--model",
        s(&model),
        "--dataset",
        s(&test),
        "--engine",
        "burn",
        "--out",
        s(&csv_burn),
    ]);
    let beams = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| l.split(',').nth(4).unwrap().to_string())
            .collect()
    };
    let (a, b) = (beams(&csv), beams(&csv_burn));
    let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
    assert!(same + 2 >= a.len(), "{same} of {} rows agree", a.len());

    // The model folder's protocol.json names the recipe; without it, a clear error.
    let protocol = std::fs::read_to_string(model.join("protocol.json")).unwrap();
    assert!(
        protocol.contains("\"recipe\"") && protocol.contains("\"view\""),
        "{protocol}"
    );
    let bare = root.join("bare");
    std::fs::create_dir_all(&bare).unwrap();
    for f in ["config.json", "weights.bpk"] {
        std::fs::copy(model.join(f), bare.join(f)).unwrap();
    }
    fail(
        &["predict", "--model", s(&bare), "--dataset", s(&test)],
        "protocol.json: missing",
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn corrupt_checkpoint_is_a_clear_error_and_is_kept() {
    let root = dir("corrupt");
    std::fs::create_dir_all(&root).unwrap();
    let ck = root.join("checkpoint.bin");
    std::fs::write(&ck, b"not a checkpoint").unwrap();
    fail(
        &[
            "train",
            "--trajectories",
            "8",
            "--val-trajectories",
            "4",
            "--epochs",
            "1",
            "--resume",
            "--out",
            s(&root),
        ],
        "not an aoba checkpoint",
    );
    assert_eq!(std::fs::read(&ck).unwrap(), b"not a checkpoint");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn bench_train_and_infer_print_their_figures() {
    let (out, _) = ok(&["bench", "train", "--model", "track", "--steps", "1"]);
    for tag in ["train ", "train-native "] {
        let line = out.lines().find(|l| l.starts_with(tag)).unwrap();
        assert!(
            line.contains("ode-lstm tracking S=11") && line.ends_with("samples/s"),
            "{out}"
        );
    }
    let (out, _) = ok(&["bench", "infer", "--model", "track", "--runs", "3"]);
    assert!(
        out.lines()
            .any(|l| l.starts_with("infer ") && l.contains("ms / 99 instants")),
        "{out}"
    );
    assert!(out.lines().any(|l| l.starts_with("infer-native ")), "{out}");
    fail(&["bench", "infer", "--instants", "0"], "--instants");
}

#[test]
fn unknown_or_unbuilt_device_is_a_clear_error() {
    let out = dir("device");
    fail(
        &["train", "--device", "tpu", "--out", s(&out)],
        "unknown device `tpu`",
    );
    #[cfg(not(feature = "wgpu"))]
    fail(
        &["reproduce", "--device", "wgpu", "--out", s(&out)],
        "--features wgpu",
    );
    fail(
        &[
            "train",
            "--engine",
            "native",
            "--device",
            "wgpu",
            "--out",
            s(&out),
        ],
        "--engine native trains on the CPU",
    );
    assert!(
        !out.exists(),
        "nothing is written before the device is known"
    );
}

/// The mean normalised gain `aoba predict` prints.
fn printed_gain(out: &str) -> f64 {
    let i = out.find("gain ").expect("a gain") + 5;
    out[i..].split(',').next().unwrap().trim().parse().unwrap()
}

#[test]
fn baselines_through_predict() {
    let root = dir("baselines");
    std::fs::create_dir_all(&root).unwrap();
    let test = root.join("test.npz");
    test_set(&test, "3", &["--speed", "20"]);
    let gain = |baseline: &str, every: &str| {
        let (out, _) = ok(&[
            "predict",
            "--baseline",
            baseline,
            "--dataset",
            s(&test),
            "--scan-every",
            every,
        ]);
        (printed_gain(&out), out)
    };
    // Scanning every period, the window oracle is the oracle.
    let (g, out) = gain("window-oracle", "1");
    assert!((g - 1.0).abs() < 1e-9, "{out}");
    assert!(out.contains("overhead 1.000"), "{out}");
    // Tracking after one scan: 64 + 9 x 11 beams out of 640.
    let (hold, out) = gain("hold", "0");
    assert!(out.contains("overhead 0.255"), "{out}");
    // At 20 m/s the beam moves several beams per period: carrying the peak along
    // at the measured drift beats holding it.
    let (drift, _) = gain("drift", "0");
    assert!(drift > hold + 0.05, "drift {drift} vs hold {hold}");
    // Neither a model nor a baseline: a usage error naming what is missing.
    let out = aoba(&["predict", "--dataset", s(&test)]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("--model"), "{err}");
    std::fs::remove_dir_all(&root).unwrap();
}
