//! Output folders: the lock refuses a live holder and takes over a dead
//! one's, and the stale temporary files of dead writers are removed while
//! those of live ones and every other file stay (issue 13).

mod common;

use aoba_channel::outdir::{remove_stale_temps, temp_path, LockError, OutputLock, LOCK_FILE};
use common::scratch;

/// A process id that no running process has.
fn dead_pid() -> u32 {
    (4_000_000..)
        .find(|p| !std::path::Path::new(&format!("/proc/{p}")).exists())
        .unwrap()
}

#[test]
fn a_live_holder_is_refused_naming_folder_and_pid() {
    let tmp = scratch("outdir-live");
    let d = tmp.path();
    let me = std::process::id();
    std::fs::write(d.join(LOCK_FILE), format!("{me}\n")).unwrap();
    let err = OutputLock::acquire(d).unwrap_err();
    assert!(
        matches!(err, LockError::Held { pid, .. } if pid == me),
        "{err}"
    );
    let msg = err.to_string();
    assert!(msg.contains(&d.display().to_string()), "{msg}");
    assert!(msg.contains(&format!("PID {me}")), "{msg}");
    // The holder's lock is left alone.
    assert_eq!(
        std::fs::read_to_string(d.join(LOCK_FILE)).unwrap().trim(),
        me.to_string()
    );
}

#[test]
fn a_dead_holder_is_taken_over_and_the_lock_released_on_drop() {
    let tmp = scratch("outdir-dead");
    let d = tmp.path();
    let dead = dead_pid();
    std::fs::write(d.join(LOCK_FILE), format!("{dead}\n")).unwrap();
    {
        let lock = OutputLock::acquire(d).unwrap();
        assert_eq!(lock.taken_over(), Some(dead));
        let held = std::fs::read_to_string(d.join(LOCK_FILE)).unwrap();
        assert_eq!(held.trim(), std::process::id().to_string());
        // While held, a second acquisition is refused.
        assert!(matches!(
            OutputLock::acquire(d),
            Err(LockError::Held { .. })
        ));
    }
    assert!(!d.join(LOCK_FILE).exists());
    // Free again, and no private files are left.
    let lock = OutputLock::acquire(d).unwrap();
    assert_eq!(lock.taken_over(), None);
    drop(lock);
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0);
}

#[test]
fn a_lock_without_pid_is_an_error_naming_it() {
    let tmp = scratch("outdir-garbage");
    let d = tmp.path();
    std::fs::write(d.join(LOCK_FILE), "not a pid").unwrap();
    let err = OutputLock::acquire(d).unwrap_err();
    assert!(matches!(err, LockError::Unreadable { .. }), "{err}");
    assert!(err.to_string().contains(LOCK_FILE), "{err}");
}

#[test]
fn only_dead_writers_temporary_files_are_removed() {
    let tmp = scratch("outdir-temps");
    let d = tmp.path();
    let dead = dead_pid();
    let sub = d.join("figures");
    std::fs::create_dir_all(&sub).unwrap();
    let stale = [
        d.join(format!(".set.npz.{dead}.tmp")),
        sub.join(format!(".fig5a.{dead}.tmp.png")),
    ];
    let live = temp_path(&d.join("results.json"));
    let kept = [
        live.clone(),
        d.join("results.json"),
        d.join(format!("set.npz.{dead}.tmp")),
        d.join(format!(".notes.{dead}.tmp.a.b")),
    ];
    for f in stale.iter().chain(&kept) {
        std::fs::write(f, b"x").unwrap();
    }
    let mut removed = remove_stale_temps(d, 1);
    removed.sort();
    let mut want = stale.to_vec();
    want.sort();
    assert_eq!(removed, want);
    for f in &kept {
        assert!(f.exists(), "{} was removed", f.display());
    }
    // Depth 0 does not look into sub-folders.
    let deep = sub.join(format!(".x.{dead}.tmp"));
    std::fs::write(&deep, b"x").unwrap();
    assert!(remove_stale_temps(d, 0).is_empty());
    assert!(deep.exists());
}
