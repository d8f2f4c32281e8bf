//! Output folders written as a whole: [`OutputFolder`] stages a run's files in
//! a hidden folder inside the output folder, and only at
//! [`OutputFolder::commit`] moves them into place, removes the files of an
//! older run that this one did not write, and writes the manifest
//! [`MANIFEST_FILE`] last. A folder holds one run's files exactly when its
//! manifest is there ([`read_manifest`]); a run that fails, panics or is killed
//! before its commit leaves the older run's files and manifest untouched (a
//! killed one also leaves its staging folder, which the next run removes).
//!
//! The output folder is never replaced whole: it holds its lock
//! ([`super::OutputLock`]) and may hold the user's own files. Staging inside it
//! keeps every rename on one file system (so each is atomic) and needs no
//! permission on the folder's parent.

use super::atomic::{write_atomic, WriteError};
use super::pid::pid_alive;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The manifest of a complete output folder: JSON naming the files of the run
/// that wrote it, written after all of them.
pub const MANIFEST_FILE: &str = ".aoba-manifest.json";

/// Prefix of the staging folders, `.aoba-staging.PID`.
const STAGING_PREFIX: &str = ".aoba-staging.";

fn err(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
    move |error| WriteError {
        path: path.to_path_buf(),
        error,
    }
}

/// The files of the run that completed `dir` (as its manifest lists them), or
/// `None` when `dir` has no readable manifest: it was never completed, or a
/// run was stopped while moving its files in.
pub fn read_manifest(dir: &Path) -> Option<Vec<String>> {
    let bytes = std::fs::read(dir.join(MANIFEST_FILE)).ok()?;
    let v: serde_json::Value = serde_json::from_slice(&bytes).ok()?;
    if v["complete"] != serde_json::Value::Bool(true) {
        return None;
    }
    v["files"]
        .as_array()?
        .iter()
        .map(|f| f.as_str().map(str::to_string))
        .collect()
}

/// A run's files, staged until committed into their output folder.
#[derive(Debug)]
pub struct OutputFolder {
    dir: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl OutputFolder {
    /// Creates `dir` if needed and a fresh staging folder inside it (first
    /// removing the staging folders that dead runs left there). Write the
    /// run's files into [`OutputFolder::staging`], then [`OutputFolder::commit`].
    ///
    /// # Errors
    /// A [`WriteError`] naming `dir` or the staging folder when either cannot
    /// be created (the folder is not writable).
    pub fn stage(dir: &Path) -> Result<Self, WriteError> {
        std::fs::create_dir_all(dir).map_err(err(dir))?;
        remove_stale_staging(dir);
        let staging = dir.join(format!("{STAGING_PREFIX}{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(err(&staging))?;
        }
        // Named by the folder the user gave, not by the hidden staging folder.
        std::fs::create_dir(&staging).map_err(err(dir))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// The output folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The staging folder the run writes its files into (plain files, no
    /// sub-folders).
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// Moves the staged files into the output folder: its manifest is removed
    /// first (the folder reads as incomplete from then on), each file is synced
    /// and renamed into place, the files the older manifest lists that this
    /// run did not write are removed, and the new manifest is written last.
    /// Returns the files, in name order.
    ///
    /// # Errors
    /// A [`WriteError`] naming the file or folder at fault; the output folder
    /// then has no manifest (the staged files not yet moved stay staged, and the
    /// next run removes them).
    pub fn commit(mut self) -> Result<Vec<String>, WriteError> {
        let mut names = Vec::new();
        for entry in std::fs::read_dir(&self.staging).map_err(err(&self.staging))? {
            let entry = entry.map_err(err(&self.staging))?;
            let path = entry.path();
            if !entry.file_type().map_err(err(&path))?.is_file() {
                return Err(err(&path)(std::io::Error::other(
                    "only plain files can be staged in an output folder",
                )));
            }
            File::open(&path)
                .and_then(|f| f.sync_all())
                .map_err(err(&path))?;
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
        names.sort();
        let older = read_manifest(&self.dir).unwrap_or_default();
        let manifest = self.dir.join(MANIFEST_FILE);
        match std::fs::remove_file(&manifest) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(err(&manifest)(e)),
            _ => {}
        }
        for name in &names {
            let to = self.dir.join(name);
            std::fs::rename(self.staging.join(name), &to).map_err(err(&to))?;
        }
        for stale in older.iter().filter(|n| !names.contains(n)) {
            // Only a plain name of this folder that the older run wrote.
            let plain = Path::new(stale).file_name() == Some(std::ffi::OsStr::new(stale));
            if plain && stale != MANIFEST_FILE && !stale.starts_with(STAGING_PREFIX) {
                let path = self.dir.join(stale);
                match std::fs::remove_file(&path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(err(&path)(e))
                    }
                    _ => {}
                }
            }
        }
        let json = serde_json::json!({ "complete": true, "files": names });
        write_atomic(
            &manifest,
            serde_json::to_string_pretty(&json)
                .expect("a list of names serialises")
                .as_bytes(),
        )?;
        self.committed = true;
        let _ = std::fs::remove_dir(&self.staging);
        Ok(names)
    }
}

impl Drop for OutputFolder {
    fn drop(&mut self) {
        if !self.committed {
            // A failed or abandoned run: the output folder keeps the older run.
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// Removes the staging folders in `dir` whose run is dead.
fn remove_stale_staging(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(STAGING_PREFIX))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if !pid_alive(pid) && entry.file_type().is_ok_and(|t| t.is_dir()) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .filter(|e| e.file_type().unwrap().is_file())
            .map(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                (name, std::fs::read(e.path()).unwrap())
            })
            .collect();
        v.sort();
        v
    }

    /// A run writing `names` (each file holding `text`) into `dir`, committed.
    fn run(dir: &Path, names: &[&str], text: &str) -> Vec<String> {
        let f = OutputFolder::stage(dir).unwrap();
        for n in names {
            std::fs::write(f.staging().join(n), text).unwrap();
        }
        f.commit().unwrap()
    }

    #[test]
    fn an_interrupted_run_leaves_the_older_folder_untouched() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path().join("evaluation");
        run(&d, &["kpis.json", "bpd_cdf.csv", "bpd_cdf.png"], "old");
        std::fs::write(d.join("notes.txt"), "the user's").unwrap();
        let before = files(&d);
        assert_eq!(
            read_manifest(&d).unwrap(),
            ["bpd_cdf.csv", "bpd_cdf.png", "kpis.json"]
        );
        // A new run stages its first file, then stops (an error, a panic, or the
        // process killed: the staging folder left behind as kill -9 leaves it).
        let f = OutputFolder::stage(&d).unwrap();
        std::fs::write(f.staging().join("kpis.json"), "new").unwrap();
        let staging = f.staging().to_path_buf();
        std::mem::forget(f);
        assert_eq!(files(&d), before, "the older run's files changed");
        assert!(read_manifest(&d).is_some());
        // Dropped without a commit: the same, and nothing staged is left.
        let f = OutputFolder::stage(&d).unwrap();
        std::fs::write(f.staging().join("kpis.json"), "new").unwrap();
        drop(f);
        assert_eq!(files(&d), before);
        assert!(
            !staging.exists(),
            "a run's own leftover staging folder stays"
        );
    }

    #[test]
    fn a_commit_replaces_the_older_runs_files_and_keeps_the_users() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path().join("out");
        run(&d, &["a.csv", "old-only.png"], "old");
        std::fs::write(d.join("notes.txt"), "the user's").unwrap();
        // A dead run's staging folder is removed by the next run.
        let dead = d.join(format!("{STAGING_PREFIX}4999999"));
        std::fs::create_dir(&dead).unwrap();
        std::fs::write(dead.join("a.csv"), "half").unwrap();
        assert_eq!(run(&d, &["a.csv", "b.csv"], "new"), ["a.csv", "b.csv"]);
        let names: Vec<String> = files(&d).into_iter().map(|f| f.0).collect();
        assert_eq!(names, [MANIFEST_FILE, "a.csv", "b.csv", "notes.txt"]);
        assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap(), "new");
        assert_eq!(read_manifest(&d).unwrap(), ["a.csv", "b.csv"]);
        assert!(!dead.exists());
        let left: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .filter(|e| e.file_type().unwrap().is_dir())
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }

    #[test]
    fn a_commit_that_cannot_move_its_files_leaves_the_older_run() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path().join("out");
        run(&d, &["a.csv"], "old");
        // A sub-folder cannot be staged: the commit stops before moving anything.
        let f = OutputFolder::stage(&d).unwrap();
        std::fs::create_dir(f.staging().join("sub")).unwrap();
        let e = f.commit().unwrap_err();
        assert!(e.to_string().contains("only plain files"), "{e}");
        assert_eq!(read_manifest(&d).unwrap(), ["a.csv"]);
        assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap(), "old");
    }
}
