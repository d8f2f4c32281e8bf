//! Regression tests of issue 13 for `aoba train`, `aoba predict` and `aoba
//! reproduce`: damaged model files and checkpoints, learning rates and batch
//! sizes out of range, dishonest resumes, output-folder locks, stale
//! temporary files, out-of-range protocol files, damaged data sets and a
//! model whose output is NaN. One tiny model is trained once and copied.

mod common;

use aoba_dataset::{read_npz, write_npz};
use aoba_predict::FileSum;
use common::{aoba, fail, s, scratch, test_set};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Run `aoba`, assert it succeeded; its stderr.
fn ok(args: &[&str]) -> String {
    common::ok(args).1
}

fn root() -> PathBuf {
    scratch("model-rel")
}

const TINY: [&str; 10] = [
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

fn train_args<'a>(out: &'a Path, epochs: &'a str, resume: bool) -> Vec<&'a str> {
    let mut a = vec!["train", "--epochs", epochs, "--out", s(out)];
    if resume {
        a.push("--resume");
    }
    a.extend(TINY);
    a
}

/// The model (1 epoch) and a 2-trajectory test set, made once.
fn base() -> &'static (PathBuf, PathBuf) {
    static BASE: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    BASE.get_or_init(|| {
        let _ = std::fs::remove_dir_all(root());
        let model = root().join("base");
        ok(&train_args(&model, "1", false));
        let test = root().join("test.npz");
        test_set(&test, "2", &[]);
        (model, test)
    })
}

/// A copy of the base model in a folder of its own.
fn copy(name: &str) -> PathBuf {
    let from = &base().0;
    let to = root().join(name);
    std::fs::create_dir_all(&to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
    to
}

fn flip_middle(path: &Path) {
    let mut b = std::fs::read(path).unwrap();
    let i = b.len() / 2;
    b[i] ^= 0x40;
    std::fs::write(path, b).unwrap();
}

/// A process id that no running process has.
fn dead_pid() -> u32 {
    (4_000_000..)
        .find(|p| !Path::new(&format!("/proc/{p}")).exists())
        .unwrap()
}

#[test]
fn damaged_weights_or_checkpoint_are_errors_naming_the_file() {
    let test = &base().1;
    let m = copy("flip-weights");
    flip_middle(&m.join("weights.bpk"));
    let err = fail(
        &["predict", "--model", s(&m), "--dataset", s(test)],
        "weights.bpk: checksum mismatch",
    );
    assert!(err.contains(s(&m)), "{err}");
    let m = copy("flip-checkpoint");
    flip_middle(&m.join("checkpoint.bin"));
    let err = fail(&train_args(&m, "2", true), "checkpoint.bin");
    assert!(err.contains("checksum mismatch"), "{err}");
    // Caught before any data is generated.
    assert!(!err.contains("generating"), "{err}");
}

#[test]
fn learning_rates_and_batch_sizes_out_of_range_are_refused_before_any_data() {
    for lr in ["NaN", "-1", "0", "1e30", "inf"] {
        let out = root().join(format!("lr-{lr}"));
        let lr_arg = format!("--lr={lr}");
        let err = fail(
            &["train", "--epochs", "1", "--out", s(&out), &lr_arg],
            "--lr",
        );
        assert!(
            err.contains("(0, 1]") && !err.contains("generating"),
            "{err}"
        );
        assert!(!out.exists(), "--lr {lr} left {}", out.display());
    }
    let out = root().join("batch-0");
    fail(
        &["train", "--epochs", "1", "--out", s(&out), "--batch", "0"],
        "--batch 0",
    );
    assert!(!out.exists());
    let help = String::from_utf8_lossy(&aoba(&["train", "--help"]).stdout).into_owned();
    assert!(help.contains("only --epochs"), "{help}");
}

#[test]
fn resume_with_other_settings_or_without_checkpoint_is_an_error_naming_it() {
    // A finished run: its protocol.json pins the recipe and is not rewritten.
    let m = copy("resume-finished");
    let protocol = std::fs::read(m.join("protocol.json")).unwrap();
    let mut args = train_args(&m, "2", true);
    args.extend(["--strategy", "even"]);
    fail(&args, "view.strategy.kind");
    assert_eq!(std::fs::read(m.join("protocol.json")).unwrap(), protocol);
    // A killed run (checkpoint only): the checkpoint pins the settings.
    let m = copy("resume-killed");
    for f in ["protocol.json", "weights.bpk", "config.json"] {
        std::fs::remove_file(m.join(f)).unwrap();
    }
    let mut args = train_args(&m, "2", true);
    args.extend(["--speed", "20"]);
    let err = fail(&args, "train_set.speeds_mps");
    assert!(err.contains("checkpoint.bin"), "{err}");
    let mut args = train_args(&m, "2", true);
    args.truncate(args.len() - 2);
    args.extend(["--lr", "2e-3"]);
    fail(&args, "`lr`: expected 0.002, found 0.001");
    // The same settings with more epochs resume.
    ok(&train_args(&m, "2", true));
    // No checkpoint: an error, and curve.csv is left as it was.
    let m = copy("resume-none");
    std::fs::remove_file(m.join("checkpoint.bin")).unwrap();
    let curve = std::fs::read(m.join("curve.csv")).unwrap();
    fail(&train_args(&m, "2", true), "holds no checkpoint.bin");
    assert_eq!(std::fs::read(m.join("curve.csv")).unwrap(), curve);
}

#[test]
fn a_live_lock_is_refused_and_a_dead_one_taken_over() {
    let me = std::process::id();
    let m = copy("locked");
    std::fs::write(m.join(".aoba.lock"), format!("{me}\n")).unwrap();
    let err = fail(&train_args(&m, "2", true), &format!("PID {me}"));
    assert!(err.contains(s(&m)), "{err}");
    assert_eq!(
        std::fs::read_to_string(m.join(".aoba.lock"))
            .unwrap()
            .trim(),
        me.to_string()
    );
    // reproduce refuses at once too.
    let out = root().join("reproduce-locked");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join(".aoba.lock"), format!("{me}\n")).unwrap();
    fail(
        &["reproduce", "--no-models", "--out", s(&out)],
        &format!("PID {me}"),
    );
    // A dead holder's lock and temporary file are cleaned up.
    let dead = dead_pid();
    std::fs::write(m.join(".aoba.lock"), format!("{dead}\n")).unwrap();
    let stale = m.join(format!(".weights.bpk.{dead}.tmp"));
    std::fs::write(&stale, b"half").unwrap();
    let err = ok(&train_args(&m, "2", true));
    assert!(
        err.contains(&format!("locked by PID {dead}, which is no longer running")),
        "{err}"
    );
    assert!(!stale.exists(), "{err}");
    assert!(!m.join(".aoba.lock").exists(), "the lock outlived the run");
}

#[test]
fn out_of_range_protocol_files_and_damaged_sets_are_errors() {
    let (_, test) = base();
    let m = copy("protocol-every-0");
    let path = m.join("protocol.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    v["aligner"]["switching"] = serde_json::json!({"kind": "periodic", "every": 0});
    std::fs::write(&path, serde_json::to_vec(&v).unwrap()).unwrap();
    fail(
        &["predict", "--model", s(&m), "--dataset", s(test)],
        "`aligner.switching.every` = 0: allowed >= 1",
    );
    let good = read_npz(test).unwrap();
    let write = |name: &str, f: &dyn Fn(&mut aoba_dataset::Dataset)| {
        let mut d = good.clone();
        f(&mut d);
        let p = root().join(name);
        write_npz(&d, &p, false).unwrap();
        p
    };
    let nan = write("nan.npz", &|d| d.samples[0].pilots_re[3] = f32::NAN);
    fail(
        &["predict", "--baseline", "hold", "--dataset", s(&nan)],
        "non-finite value in pilots",
    );
    let zero = write("zero.npz", &|d| d.samples.clear());
    fail(
        &["predict", "--baseline", "hold", "--dataset", s(&zero)],
        "no trajectory",
    );
    let label = write("label.npz", &|d| {
        let s = &mut d.samples[0];
        s.best_beam[1] = ((s.best_beam[1] as usize + 7) % s.beams) as u16;
    });
    fail(
        &["predict", "--model", s(&base().0), "--dataset", s(&label)],
        "labels and gains disagree",
    );
}

#[test]
fn a_model_whose_output_is_nan_is_an_error_naming_its_folder() {
    // Regression: the strongest beam was held and the run looked fine. The weights are
    // now refused when they are read, naming the folder, the file and the tensor.
    let m = copy("nan-model");
    let weights = m.join("weights.bpk");
    let mut b = std::fs::read(&weights).unwrap();
    // The tail of the burnpack is tensor data: make it NaN, and record the new
    // checksum so that the file passes as intact.
    let n = b.len();
    for i in ((n - 4096) / 4 * 4..n - 3).step_by(4) {
        b[i..i + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    }
    std::fs::write(&weights, &b).unwrap();
    let path = m.join("config.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    v["weights"] = serde_json::to_value(FileSum::of(&b)).unwrap();
    std::fs::write(&path, serde_json::to_vec(&v).unwrap()).unwrap();
    let err = fail(
        &["predict", "--model", s(&m), "--dataset", s(&base().1)],
        "holds NaN at element",
    );
    assert!(err.contains("weights.bpk: tensor `"), "{err}");
    assert!(
        err.contains(&format!("the model in {}", m.display())),
        "{err}"
    );
}
