//! Helpers the CLI tests share: running the `aoba` binary and checking that
//! it succeeded, or failed cleanly with a message; scratch folders and files;
//! path arguments; tiny test sets; JSON files.

// Each test binary uses its own subset.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run `aoba` with `args`.
pub fn aoba(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aoba"))
        .args(args)
        .output()
        .expect("runs")
}

/// Run `aoba`, assert it succeeded; its stdout and stderr.
pub fn ok(args: &[&str]) -> (String, String) {
    let out = aoba(args);
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(out.status.success(), "args {args:?}: stderr {se}");
    (so, se)
}

/// Run `aoba`, assert it failed with exit code 1, a stderr that contains
/// `needle` and no panic; its stderr.
pub fn fail(args: &[&str], needle: &str) -> String {
    let out = aoba(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "args {args:?}: stderr {err}");
    assert!(
        err.contains(needle),
        "args {args:?}: expected `{needle}` in: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// A scratch folder of this test process, `aoba-cli-NAME-PID` under the
/// temporary directory (not created). The tests of one process share these folders,
/// so none is removed when a test ends; instead the first call removes those of test
/// processes that have ended ([`sweep_ended`]).
pub fn scratch(name: &str) -> PathBuf {
    sweep_ended();
    std::env::temp_dir().join(format!("aoba-cli-{name}-{}", std::process::id()))
}

/// Removes, once per process, the `aoba-cli-*-PID` scratch folders whose process has
/// ended (no `/proc/PID`; only where `/proc` exists), so runs do not pile up folders.
fn sweep_ended() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if !Path::new("/proc/self").exists() {
            return;
        }
        let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
            return;
        };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let Some(rest) = name.strip_prefix("aoba-cli-") else {
                continue;
            };
            let Some(pid) = rest.rsplit('-').next().and_then(|p| p.parse::<u32>().ok()) else {
                continue;
            };
            if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
    });
}

/// Write `bytes` to the file `name` in `dir` (created); its path.
pub fn file_in(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// `p` as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The JSON document in the file `p`.
pub fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Generate a test set of `trajectories` trajectories at `path` with `aoba
/// dataset` (o1, base station 1), plus the options `extra`.
pub fn test_set(path: &Path, trajectories: &str, extra: &[&str]) {
    let mut args = vec![
        "dataset",
        "--kind",
        "test",
        "--trajectories",
        trajectories,
        "--out",
        s(path),
    ];
    args.extend(extra);
    ok(&args);
}
