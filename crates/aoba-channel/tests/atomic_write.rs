//! Atomic writes: a file appears whole or not at all. A writer that fails or
//! panics leaves neither the target nor a temporary file, and an existing
//! target keeps its old contents; a successful one leaves only the target.

mod common;

use aoba_channel::outdir::{
    temp_path, temp_path_keeping_extension, write_atomic, write_atomic_at, write_atomic_with,
    WriteError,
};
use common::scratch;
use std::io::Write;
use std::path::Path;

fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The error of the writers in these tests.
#[derive(Debug)]
enum TestError {
    Write(WriteError),
    Writer(&'static str),
}

impl From<WriteError> for TestError {
    fn from(e: WriteError) -> Self {
        Self::Write(e)
    }
}

#[test]
fn bytes_are_written_whole_into_a_new_folder() {
    let tmp = scratch("atomic-bytes");
    let d = tmp.path();
    let target = d.join("sub").join("results.json");
    write_atomic(&target, b"{\"a\": 1}\n").unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"{\"a\": 1}\n");
    write_atomic(&target, b"2").unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"2");
    assert_eq!(names(&d.join("sub")), ["results.json"]);
}

#[test]
fn a_failing_writer_leaves_no_target_and_no_temporary_file() {
    let tmp = scratch("atomic-fail");
    let d = tmp.path();
    let target = d.join("set.npz");
    let err = write_atomic_with(&target, |f| -> Result<(), TestError> {
        f.write_all(b"half of it").unwrap();
        assert!(temp_path(&target).exists(), "written to the temporary file");
        assert!(!target.exists(), "the target appears only when complete");
        Err(TestError::Writer("disk full"))
    })
    .unwrap_err();
    assert!(matches!(err, TestError::Writer("disk full")), "{err:?}");
    assert!(names(d).is_empty(), "{:?}", names(d));
}

#[test]
fn a_failing_writer_keeps_the_old_file() {
    let tmp = scratch("atomic-keep");
    let d = tmp.path();
    let target = d.join("fig.png");
    std::fs::write(&target, b"old").unwrap();
    let err = write_atomic_at(&target, |tmp| -> Result<(), TestError> {
        assert_eq!(tmp, temp_path_keeping_extension(&target));
        std::fs::write(tmp, b"new, but broken").unwrap();
        Err(TestError::Writer("encoder failed"))
    })
    .unwrap_err();
    assert!(matches!(err, TestError::Writer(_)), "{err:?}");
    assert_eq!(std::fs::read(&target).unwrap(), b"old");
    assert_eq!(names(d), ["fig.png"]);
}

#[test]
fn a_panicking_writer_leaves_no_temporary_file() {
    let tmp = scratch("atomic-panic");
    let d = tmp.path();
    let target = d.join("model.json");
    let caught = std::panic::catch_unwind(|| {
        let _ = write_atomic_with(&target, |f| -> Result<(), WriteError> {
            f.write_all(b"partial").unwrap();
            panic!("writer bug");
        });
    });
    assert!(caught.is_err());
    assert!(names(d).is_empty(), "{:?}", names(d));
}

#[test]
fn writers_return_their_value_and_leave_only_the_target() {
    let tmp = scratch("atomic-value");
    let d = tmp.path();
    let n = write_atomic_with(&d.join("a.bin"), |f| -> Result<usize, WriteError> {
        f.write_all(&[1, 2, 3]).unwrap();
        Ok(3)
    })
    .unwrap();
    assert_eq!(n, 3);
    let len = write_atomic_at(&d.join("b.svg"), |tmp| -> Result<u64, WriteError> {
        std::fs::write(tmp, b"<svg/>").unwrap();
        Ok(std::fs::metadata(tmp).unwrap().len())
    })
    .unwrap();
    assert_eq!(len, 6);
    assert_eq!(std::fs::read(d.join("a.bin")).unwrap(), [1, 2, 3]);
    assert_eq!(std::fs::read(d.join("b.svg")).unwrap(), b"<svg/>");
    assert_eq!(names(d), ["a.bin", "b.svg"]);
}

#[test]
fn a_path_writer_that_writes_nothing_is_an_error_naming_the_temporary_file() {
    let tmp = scratch("atomic-nothing");
    let d = tmp.path();
    let target = d.join("fig.png");
    // The writer's own error type carries the atomic writer's errors.
    let err = write_atomic_at(&target, |_| -> Result<(), TestError> { Ok(()) }).unwrap_err();
    let TestError::Write(err) = err else {
        panic!("{err:?}")
    };
    assert_eq!(err.path, temp_path_keeping_extension(&target));
    assert!(err.to_string().contains(".fig."), "{err}");
    assert!(names(d).is_empty());
}

#[test]
fn an_unwritable_folder_is_an_error_naming_it() {
    let tmp = scratch("atomic-blocked");
    let d = tmp.path();
    let file = d.join("plain");
    std::fs::write(&file, b"x").unwrap();
    // A folder below a plain file cannot be created.
    let err = write_atomic(&file.join("x.json"), b"1").unwrap_err();
    assert_eq!(err.path, file);
}
