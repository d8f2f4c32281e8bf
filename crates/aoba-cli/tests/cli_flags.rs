//! Regression tests of issue 29 for the command line: a model runs under the
//! protocol it was trained for or the run stops saying what would work (it
//! used to hold the strongest probed beam under the model's name); a switching
//! rule's setting under another rule is an error (it was ignored); `--out` is
//! checked before any work; and the messages of a hostile-user pass name the
//! flag and say what to pass. Two tiny models are trained once.

mod common;

use common::{fail, json, ok, s, scratch, test_set};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn root() -> PathBuf {
    scratch("flags")
}

/// Train a one-epoch `model` (`track` or `scan`) with `preset` into `out`.
fn train(out: &Path, model: &str, preset: &str) {
    ok(&[
        "train",
        "--epochs",
        "1",
        "--out",
        s(out),
        "--model",
        model,
        "--preset",
        preset,
        "--trajectories",
        "24",
        "--val-trajectories",
        "8",
        "--batch",
        "8",
        "--lr",
        "1e-3",
    ]);
}

/// A tracking and a scanning model (refined), a paper-preset tracking model,
/// and a 2-trajectory test set, made once.
struct Base {
    track: PathBuf,
    scan: PathBuf,
    paper: PathBuf,
    test: PathBuf,
}

fn base() -> &'static Base {
    static BASE: OnceLock<Base> = OnceLock::new();
    BASE.get_or_init(|| {
        let _ = std::fs::remove_dir_all(root());
        let b = Base {
            track: root().join("track"),
            scan: root().join("scan"),
            paper: root().join("paper"),
            test: root().join("test.npz"),
        };
        train(&b.track, "track", "refined");
        train(&b.scan, "scan", "refined");
        train(&b.paper, "track", "paper");
        test_set(&b.test, "2", &[]);
        b
    })
}

/// `aoba evaluate` of `--model model` on the test set into a fresh folder, plus `extra`.
fn evaluate_args<'a>(model: &'a Path, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "evaluate",
        "--model",
        s(model),
        "--dataset",
        s(&base().test),
        "--out",
        s(out),
    ];
    a.extend(extra);
    a
}

#[test]
fn a_model_runs_only_under_the_protocol_it_was_trained_for() {
    let b = base();
    let out = root().join("ev-fit");
    for tb in ["12", "10"] {
        let err = fail(
            &evaluate_args(&b.track, &out, &["--tracking-beams", tb]),
            "was trained for 11 tracking beams",
        );
        assert!(err.contains("run it with --tracking-beams 11"), "{err}");
    }
    ok(&evaluate_args(&b.track, &out, &["--tracking-beams", "11"]));
    let err = fail(
        &evaluate_args(&b.scan, &out, &["--switching", "track-only"]),
        "trained on full scans of all 64 beams",
    );
    assert!(err.contains("--switching scan-every-t"), "{err}");
    let err = fail(
        &[
            "predict",
            "--model",
            s(&b.scan),
            "--dataset",
            s(&b.test),
            "--scan-every",
            "4",
        ],
        "--scan-every 4: the model in",
    );
    assert!(err.contains("pass --scan-every 1"), "{err}");
}

#[test]
fn a_rule_setting_under_another_rule_is_an_error() {
    let b = base();
    let out = root().join("ev-rule");
    let err = fail(
        &evaluate_args(
            &b.track,
            &out,
            &["--switching", "triggered", "--every", "1"],
        ),
        "--every 1 applies to the periodic switching rule only",
    );
    assert!(err.contains("add --switching periodic"), "{err}");
    for flag in [
        ["--drop-db", "3"],
        ["--edge", "false"],
        ["--max-track", "2"],
    ] {
        let err = fail(
            &evaluate_args(&b.track, &out, &flag),
            &format!(
                "{} {} applies to the triggered switching rule only",
                flag[0], flag[1]
            ),
        );
        assert!(err.contains("add --switching triggered"), "{err}");
    }
    // Over the model's own periodic rule, --every applies (it used to be ignored).
    ok(&evaluate_args(&b.track, &out, &["--every", "1"]));
    let k = json(&out.join("kpis.json"));
    assert_eq!(k["protocol"]["switching"]["every"], 1, "{k}");
    assert_eq!(k["overhead"], 1.0, "{k}");
    ok(&evaluate_args(
        &b.track,
        &out,
        &[
            "--switching",
            "triggered",
            "--drop-db",
            "3",
            "--max-track",
            "2",
        ],
    ));
    let k = json(&out.join("kpis.json"));
    assert_eq!(k["protocol"]["switching"]["drop_db"], 3.0, "{k}");
    assert_eq!(k["protocol"]["switching"]["max_track"], 2, "{k}");
}

#[test]
fn messages_name_the_flag_and_say_what_to_pass() {
    let b = base();
    let out = root().join("ev-msg");
    let err = fail(
        &evaluate_args(&b.track, &out, &["--tracking-beams", "1"]),
        "--tracking-beams 1: the uneven strategy keeps J0 = 2 beams behind",
    );
    assert!(
        err.contains("pass --tracking-beams 3 or more, or --strategy even"),
        "{err}"
    );
    let triggered = ["--switching", "triggered", "--drop-db"];
    let mut a = evaluate_args(&b.track, &out, &triggered);
    a.push("-1");
    fail(&a, "--drop-db -1: must be in (0, 60] dB");
    let mut a = evaluate_args(&b.track, &out, &triggered);
    a.push("1e308");
    let err = fail(&a, "--drop-db 1e308: must be in (0, 60] dB");
    assert!(!err.contains("000000"), "{err}");
    fail(
        &[
            "train",
            "--val-trajectories",
            "0",
            "--out",
            s(&root().join("m0")),
        ],
        "--val-trajectories 0: the validation set needs 1..=",
    );
    assert!(!root().join("m0").exists());
}

#[test]
fn an_output_that_cannot_be_written_is_refused_before_any_work() {
    let dir = root().join("outs");
    let file = common::file_in(&dir, "plainfile", b"keep me");
    let under = file.join("x.npz");
    let missing = dir.join("missing.npz");
    let folder_msg = "is a file, and this command writes a folder of results";
    // The data set is missing: the --out error comes first, before anything is read.
    for cmd in [
        vec![
            "evaluate",
            "--baseline",
            "hold",
            "--dataset",
            s(&missing),
            "--out",
            s(&file),
        ],
        vec!["train", "--epochs", "1", "--out", s(&file)],
        vec!["reproduce", "--quick", "--out", s(&file)],
        vec!["benchmark", "--out", s(&file)],
    ] {
        fail(&cmd, &format!("--out {}: {folder_msg}", s(&file)));
    }
    // A million trajectories would take minutes: refused at once.
    fail(
        &[
            "dataset",
            "--kind",
            "test",
            "--trajectories",
            "1000000",
            "--out",
            s(&dir),
        ],
        "--out",
    );
    let big = dir.join("set.npz");
    std::fs::create_dir_all(&big).unwrap();
    fail(
        &[
            "dataset",
            "--kind",
            "test",
            "--trajectories",
            "1000000",
            "--out",
            s(&big),
        ],
        "is a folder, and this command writes one file there",
    );
    fail(
        &[
            "dataset",
            "--kind",
            "test",
            "--trajectories",
            "1000000",
            "--out",
            s(&under),
        ],
        "plainfile is a file, so no folder can be made there",
    );
    fail(
        &[
            "predict",
            "--baseline",
            "hold",
            "--dataset",
            s(&missing),
            "--out",
            s(&dir),
        ],
        "is a folder, and this command writes one file there",
    );
    fail(
        &["trace", "--at", "250,400,2", "--out", s(&dir)],
        "is a folder",
    );
    assert_eq!(std::fs::read(&file).unwrap(), b"keep me");
}

#[test]
fn a_protocol_file_of_another_preset_is_refused_when_the_folder_loads() {
    let b = base();
    let mixed = root().join("mixed");
    std::fs::create_dir_all(&mixed).unwrap();
    for f in ["config.json", "weights.bpk"] {
        std::fs::copy(b.track.join(f), mixed.join(f)).unwrap();
    }
    std::fs::copy(b.paper.join("protocol.json"), mixed.join("protocol.json")).unwrap();
    let out = root().join("ev-mixed");
    let err = fail(
        &evaluate_args(&mixed, &out, &[]),
        "protocol.json: describes another model than config.json beside it",
    );
    assert!(
        err.contains("view.encoding = re-im gives 2 input channels per beam")
            && !err.contains("period 0"),
        "{err}"
    );
    // The run never started: no results were written.
    assert!(!out.join("kpis.json").exists());
}
