//! The argument parsing shared across commands: a bad value of a flag parsed by
//! a library type names the flag and the value, `--help` lists the values, and
//! the model names are one set across `aoba train` and `aoba bench` (the old
//! spelling still accepted).

mod common;

use common::{aoba, ok};

/// Run `aoba`, assert clap rejected the arguments (exit 2) with a message that
/// names every one of `needles`.
fn rejected(args: &[&str], needles: &[&str]) {
    let out = aoba(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "args {args:?}: stderr {err}");
    for n in needles {
        assert!(err.contains(n), "args {args:?}: expected `{n}` in: {err}");
    }
}

#[test]
fn a_bad_value_names_the_flag_and_the_value() {
    let eval = ["evaluate", "--baseline", "hold", "--dataset", "x.npz"];
    for (flag, value) in [
        ("--strategy", "sideways"),
        ("--switching", "sometimes"),
        ("--report", "rumour"),
        ("--centre", "middle"),
    ] {
        let mut args = eval.to_vec();
        args.extend([flag, value]);
        rejected(&args, &[flag, value]);
    }
    rejected(
        &["train", "--out", "x", "--strategy", "sideways"],
        &["--strategy", "sideways"],
    );
    rejected(
        &["dataset", "--out", "x.npz", "--profile", "wobbly"],
        &["--profile", "wobbly"],
    );
    rejected(
        &["train", "--out", "x", "--model", "gru"],
        &["--model", "gru"],
    );
    rejected(&["bench", "infer", "--model", "gru"], &["--model", "gru"]);
    rejected(
        &["evaluate", "--baseline", "psychic", "--dataset", "x.npz"],
        &["--baseline", "psychic", "window-oracle"],
    );
    rejected(
        &["train", "--out", "x", "--preset", "fancy"],
        &["--preset", "fancy", "refined"],
    );
    rejected(
        &["train", "--out", "x", "--encoding", "polar"],
        &["--encoding", "polar", "re-im"],
    );
    rejected(
        &["trace", "--at", "0,0,1.5", "--format", "xml"],
        &["--format", "xml", "csv"],
    );
    rejected(
        &["scene", "--fill", "plaid"],
        &["--fill", "plaid", "material"],
    );
}

#[test]
fn help_lists_the_values_of_library_parsed_flags() {
    let (help, _) = ok(&["evaluate", "--help"]);
    for v in [
        "even",
        "uneven",
        "interleaved",
        "track-only",
        "scan-every-t",
        "periodic",
        "adaptive",
        "triggered",
        "complex",
        "rsrp",
    ] {
        assert!(help.contains(&format!("`{v}`")), "{v} not in: {help}");
    }
    let (help, _) = ok(&["dataset", "--help"]);
    for v in ["authors", "constant", "random"] {
        assert!(help.contains(&format!("`{v}`")), "{v} not in: {help}");
    }
}

#[test]
fn model_names_are_one_set_with_the_old_spelling_an_alias() {
    for cmd in [
        &["train", "--help"][..],
        &["bench", "train", "--help"],
        &["bench", "infer", "--help"],
    ] {
        let (help, _) = ok(cmd);
        for m in ["track", "scan", "lstm", "lstm-track", "`lstm-scan`"] {
            assert!(help.contains(m), "{cmd:?}: {m} not in: {help}");
        }
    }
    for name in ["lstm", "lstm-scan"] {
        let (out, _) = ok(&[
            "bench",
            "infer",
            "--model",
            name,
            "--engine",
            "native",
            "--instants",
            "1",
            "--runs",
            "1",
        ]);
        assert!(out.contains("lstm scanning Q=64"), "{name}: {out}");
    }
}
