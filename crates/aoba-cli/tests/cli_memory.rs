//! Regression tests of issue 29 for memory and disk: under an address-space
//! limit (`ulimit -v`, set here with `setrlimit(RLIMIT_AS)` before the binary
//! starts) a job too big for it ends with exit code 1 and a message, never an
//! abort (exit 134, a core dump); and `aoba dataset` refuses, before the
//! generation, an `--out` whose disk cannot hold the set.
#![cfg(target_os = "linux")]

mod common;

use common::{s, scratch};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Command, Output};

/// Run `aoba` with `args` under an address-space limit of `limit` bytes.
fn aoba_limited(args: &[&str], limit: u64) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aoba"));
    cmd.args(args);
    // SAFETY: between fork and exec only setrlimit (async-signal-safe) runs.
    unsafe {
        cmd.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: limit as libc::rlim_t,
                rlim_max: limit as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) == 0 {
                Ok(())
            } else {
                Err(std::io::Error::last_os_error())
            }
        });
    }
    cmd.output().expect("runs")
}

/// Asserts `out` ended with exit code 1, by no signal, and its stderr; returns it.
fn failed_cleanly(out: &Output, what: &str) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.signal(), None, "{what} was killed: {err}");
    assert_eq!(out.status.code(), Some(1), "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    err
}

/// The widest scene picture (10000 pixels: a 444 MB canvas) is not checked
/// against the memory first, so under a 250 MB limit its allocation fails: the
/// catch-all of the binary reports it (exit 1), where it used to abort (134).
#[test]
fn an_allocation_past_the_limit_is_an_error_not_an_abort() {
    let dir = scratch("memory").join("scene");
    std::fs::create_dir_all(&dir).unwrap();
    let prefix = dir.join("wide");
    let out = aoba_limited(
        &["scene", "--width", "10000", "--out", s(&prefix)],
        250 << 20,
    );
    let err = failed_cleanly(&out, "scene --width 10000");
    assert!(
        err.contains(
            "error: out of memory: could not allocate 444000000 bytes (the machine's memory \
             or `ulimit -v` is exhausted); run a smaller job (fewer --trajectories) or free \
             memory"
        ),
        "{err}"
    );
    assert!(!prefix.with_extension("png").exists());
}

/// Free bytes of the file system holding `dir`.
fn free_bytes(dir: &std::path::Path) -> u64 {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).unwrap();
    // SAFETY: `c` is a NUL-terminated path, `st` a zeroed statvfs the call fills.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    assert_eq!(unsafe { libc::statvfs(c.as_ptr(), &mut st) }, 0);
    st.f_bavail * st.f_frsize
}

/// A set of 67000 test trajectories (about 20.9 GB as an npz) is refused
/// before any work: by the disk check where the scratch disk has less room, else
/// by the memory check under a 1 GB address-space limit; either way at once,
/// with exit code 1, and no file is left.
#[test]
fn a_set_too_big_for_the_disk_or_the_memory_is_refused_before_the_work() {
    let dir = scratch("memory").join("big");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("big.npz");
    let args = [
        "dataset",
        "--kind",
        "test",
        "--trajectories",
        "67000",
        "--out",
        s(&file),
    ];
    let out = aoba_limited(&args, 1 << 30);
    let err = failed_cleanly(&out, "dataset --trajectories 67000");
    let free = free_bytes(&dir);
    let room = format!(
        "--out {}: the test set of 67000 trajectories x 10 periods x 100 instants x 64 beams \
         needs about 20.9 GB, but {} has only",
        file.display(),
        dir.display()
    );
    let memory = "the test set of 67000 trajectories x 10 periods x 100 instants x 64 beams \
                  needs about";
    if free < 20_000_000_000 {
        assert!(err.contains(&room), "{err}");
        assert!(err.contains("free; free some space, choose a folder on another disk, or generate fewer trajectories (--trajectories) or periods (--periods)"), "{err}");
    } else {
        assert!(err.contains(memory), "{err}");
        if free > 22_000_000_000 {
            assert!(err.contains("of memory, more than the"), "{err}");
        }
    }
    assert!(!file.exists());
}
