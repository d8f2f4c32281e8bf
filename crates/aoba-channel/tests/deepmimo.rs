//! DeepMIMO v4 import on a small fixture made by
//! `tools/deepmimo/make_v4_fixture.py` (its docstring gives every value).

mod common;

use aoba_channel::narrowband_channel;
use aoba_channel::{DeepMimoScenario, DeepMimoSelection};
use aoba_channel::{PathSource, Ula, Vec3};
use common::scratch;
use num_complex::Complex64;
use std::path::{Path, PathBuf};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/deepmimo_v4_small")
}

#[test]
fn reads_users_paths_and_nan_padding() {
    let sel = DeepMimoSelection {
        max_paths: 25,
        ..DeepMimoSelection::default()
    };
    let s = DeepMimoScenario::open(&fixture(), &sel).unwrap();
    assert_eq!(s.users(), 12);
    for u in 0..12 {
        let paths = s.user_paths(u);
        assert_eq!(paths.len(), 1 + u % 3, "user {u}: NaN paths are dropped");
        for (k, p) in paths.iter().enumerate() {
            let power = -80.0 - 6.0 * k as f64 - u as f64;
            let want = Complex64::from_polar(
                10f64.powf(power / 20.0),
                (30.0 * k as f64 + 7.0 * u as f64).to_radians(),
            );
            assert!((p.gain - want).norm() < 1e-12 * want.norm());
            assert!((p.aod_az_deg - (-40.0 + 10.0 * k as f64 + u as f64)).abs() < 1e-12);
            assert!((p.aod_zen_deg - (90.0 + 2.0 * k as f64)).abs() < 1e-12);
            assert_eq!(p.los, k == 0);
        }
    }
    // Truncation to the strongest paths.
    let s5 = DeepMimoScenario::open(
        &fixture(),
        &DeepMimoSelection {
            max_paths: 1,
            ..sel
        },
    )
    .unwrap();
    assert!(s5.user_paths(2).len() == 1 && s5.user_paths(2)[0].los);
}

#[test]
fn nearest_user_and_channel() {
    let s = DeepMimoScenario::open(&fixture(), &DeepMimoSelection::default()).unwrap();
    // User u at (100 + 0.5 c, 200 + 0.5 r).
    assert_eq!(s.nearest_user(Vec3::new(100.0, 200.0, 2.0)), 0);
    assert_eq!(s.nearest_user(Vec3::new(101.4, 200.6, 2.0)), 4 + 3);
    assert_eq!(
        s.nearest_user(Vec3::new(150.0, 150.0, 2.0)),
        3,
        "far away: the corner user"
    );
    assert_eq!(s.nearest_user(Vec3::new(100.74, 200.99, 2.0)), 2 * 4 + 1);
    let ula = Ula::default();
    let p = Vec3::new(100.5, 200.5, 2.0); // user 5
    let h = narrowband_channel(&s.paths_at(p).unwrap(), &ula);
    let mut want = vec![Complex64::new(0.0, 0.0); 64];
    for k in 0..(1 + 5 % 3) {
        let power = -80.0 - 6.0 * k as f64 - 5.0;
        let g = Complex64::from_polar(
            10f64.powf(power / 20.0),
            (30.0 * k as f64 + 35.0).to_radians(),
        );
        let az = (-40.0 + 10.0 * k as f64 + 5.0f64).to_radians();
        let zen = (90.0 + 2.0 * k as f64).to_radians();
        for (m, w) in want.iter_mut().enumerate() {
            *w += g * Complex64::from_polar(
                1.0,
                std::f64::consts::PI * m as f64 * zen.sin() * az.sin(),
            );
        }
    }
    for (a, b) in h.iter().zip(&want) {
        assert!((a - b).norm() < 1e-12);
    }
}

#[test]
fn not_a_scenario_and_wrong_shapes_are_clear_errors() {
    let e = DeepMimoScenario::open(
        Path::new("/nonexistent-folder"),
        &DeepMimoSelection::default(),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        e.contains("/nonexistent-folder") && e.contains("not a folder"),
        "{e}"
    );
    let empty_dir = scratch("dm-empty");
    let empty = empty_dir.path();
    let e = DeepMimoScenario::open(empty, &DeepMimoSelection::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("not a DeepMIMO v4 scenario") && e.contains("rx_pos"),
        "{e}"
    );
    // Copy the fixture and replace `power` with a matrix of the wrong shape.
    let bad_dir = scratch("dm-bad");
    let bad = bad_dir.path();
    for f in std::fs::read_dir(fixture()).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, bad.join(f.file_name().unwrap())).unwrap();
    }
    std::fs::copy(
        bad.join("tx_pos_t001_tx000_r000.npz"),
        bad.join("power_t001_tx000_r000.npz"),
    )
    .unwrap();
    let e = DeepMimoScenario::open(bad, &DeepMimoSelection::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("power_t001_tx000_r000.npz") && e.contains("shape [1, 3]"),
        "{e}"
    );
}
