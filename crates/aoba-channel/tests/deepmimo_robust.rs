//! DeepMIMO import on awkward scenarios (no users, one user, one row of
//! users, users far from the trajectories) and hostile `.npz` files: each is
//! a clear error or a fast, exact answer, never a hang or an abort.

mod common;

use aoba_channel::{DeepMimoScenario, DeepMimoSelection};
use aoba_channel::{PathSource, Vec3};
use common::{npy_bytes, scratch, write_npz_member, write_scenario};
use std::time::{Duration, Instant};

fn open(dir: &std::path::Path) -> Result<DeepMimoScenario, String> {
    DeepMimoScenario::open(dir, &DeepMimoSelection::default()).map_err(|e| e.to_string())
}

#[test]
fn no_users_is_an_error() {
    // Regression: zero users made the nearest-user search run without end.
    let tmp = scratch("dm-none");
    let dir = tmp.path();
    write_scenario(dir, &[], 2);
    let e = open(dir).err().unwrap();
    assert!(e.contains("rx_pos") && e.contains("no users"), "{e}");
}

#[test]
fn one_user_or_one_row_answers_at_once() {
    // Regression: one user, or users on one line (no area), hung the search.
    let tmp = scratch("dm-one");
    let dir = tmp.path();
    write_scenario(dir, &[[10.0, 20.0, 2.0]], 2);
    let s = open(dir).unwrap();
    let t = Instant::now();
    for k in 0..1000 {
        let p = Vec3::new(250.0 + k as f64, 400.0, 2.0);
        assert_eq!(s.nearest_user(p), 0);
        s.paths_at(p).unwrap();
    }
    assert!(t.elapsed() < Duration::from_secs(5));
    let w = s.warnings();
    assert!(w.len() == 1 && w[0].contains("single user"), "{w:?}");

    let tmp = scratch("dm-row");
    let dir = tmp.path();
    let row: Vec<[f64; 3]> = (0..500)
        .map(|i| [100.0 + 0.2 * i as f64, 300.0, 2.0])
        .collect();
    write_scenario(dir, &row, 2);
    let s = open(dir).unwrap();
    assert_eq!(s.nearest_user(Vec3::new(100.0, 0.0, 2.0)), 0);
    assert_eq!(s.nearest_user(Vec3::new(150.09, 1e5, 2.0)), 250);
    assert_eq!(s.nearest_user(Vec3::new(1e5, 300.0, 2.0)), 499);
    assert!(s.warnings().is_empty(), "no lookups mapped yet");
    s.paths_at(Vec3::new(100.0, 300.0, 2.0)).unwrap();
    s.paths_at(Vec3::new(199.8, 300.0, 2.0)).unwrap();
    assert!(s.warnings().is_empty(), "two users were used");
}

#[test]
fn far_positions_are_fast_and_warned_about() {
    // Regression: the 12-user fixture took 40 s for 2 trajectories on o1,
    // whose user grid lies far from the fixture's users, and said nothing.
    let fixture =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/deepmimo_v4_small");
    let s = open(&fixture).unwrap();
    let t = Instant::now();
    for k in 0..20_000 {
        let p = Vec3::new(239.0 + (k % 181) as f64 * 0.2, 293.0 + k as f64 * 0.02, 2.0);
        assert_eq!(s.paths_at(p).unwrap().len(), s.user_paths(11).len());
    }
    assert!(t.elapsed() < Duration::from_secs(5));
    let w = s.warnings();
    assert!(
        w.len() == 1 && w[0].contains("one DeepMIMO user (11 "),
        "{w:?}"
    );
}

#[test]
fn users_beyond_the_coordinate_bound_are_an_error() {
    let tmp = scratch("dm-far");
    let dir = tmp.path();
    write_scenario(dir, &[[0.0, 0.0, 2.0], [1e300, 0.0, 2.0]], 1);
    let e = open(dir).err().unwrap();
    assert!(e.contains("rx_pos[1]") && e.contains("1e300"), "{e}");
}

#[test]
fn npy_header_claiming_1e11_elements_is_an_error_not_an_abort() {
    // Regression: "memory allocation of 800000000000 bytes failed".
    let tmp = scratch("dm-huge");
    let dir = tmp.path();
    write_scenario(dir, &[[0.0, 0.0, 2.0]], 1);
    let bytes = npy_bytes("<f8", "(100000000000, 3)", &[0u8; 24]);
    write_npz_member(
        &dir.join("rx_pos_t001_tx000_r000.npz"),
        "rx_pos.npy",
        &bytes,
    );
    let e = open(dir).err().unwrap();
    assert!(
        e.contains("rx_pos_t001_tx000_r000.npz") && e.contains("member `rx_pos`"),
        "{e}"
    );
    assert!(e.contains("300000000000 elements"), "{e}");
}

#[test]
fn bad_selection_is_an_error() {
    let fixture =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/deepmimo_v4_small");
    for sel in [
        DeepMimoSelection {
            max_paths: 0,
            ..DeepMimoSelection::default()
        },
        DeepMimoSelection {
            power_offset_db: f64::NAN,
            ..DeepMimoSelection::default()
        },
    ] {
        let e = DeepMimoScenario::open(&fixture, &sel)
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("max_paths") || e.contains("power_offset_db"),
            "{e}"
        );
    }
}
