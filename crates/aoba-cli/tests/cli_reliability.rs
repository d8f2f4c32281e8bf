//! Regression tests of issue 13 for `aoba trace`, `aoba scene`, `aoba
//! dataset` and `aoba bench trace`: each hostile input is a clear error
//! (exit 1, no panic) or a right, loud result.

mod common;

use common::{fail, file_in, ok, scratch};
use std::path::PathBuf;

fn dir() -> PathBuf {
    let d = scratch("rel");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn temp(name: &str, bytes: &[u8]) -> String {
    file_in(&dir(), name, bytes).to_str().unwrap().to_string()
}

/// o1 with one `[user_grid]` line replaced.
fn o1_with(key: &str, value: &str) -> String {
    let (o1, _) = ok(&["scene", "--toml"]);
    let (head, tail) = o1.split_once("[user_grid]").unwrap();
    let line = tail
        .lines()
        .find(|l| l.starts_with(&format!("{key} =")))
        .unwrap();
    format!(
        "{head}[user_grid]{}",
        tail.replace(line, &format!("{key} = {value}"))
    )
}

/// A wall between the base station and (90, 50, 2): no path at order 0.
const WALL: &str = "name = \"wall\"\n[ground]\nx = [0.0, 100.0]\ny = [0.0, 100.0]\n\
[[buildings]]\nname = \"W\"\nx = [40.0, 60.0]\ny = [0.0, 100.0]\nheight = 50.0\n\
[[base_stations]]\nid = 1\nposition = [10.0, 50.0, 10.0]\n";

#[test]
fn absurd_positions_are_errors_naming_the_value_or_line() {
    let e = fail(&["trace", "--at", "1e300,1e300,1e300"], "--at");
    assert!(e.contains("allowed range"), "{e}");
    fail(&["trace", "--at", "5e5,400,2"], "outside the scene");
    let f = temp("far.csv", b"250,400,2\n250,4e5,2\n");
    fail(&["trace", "--positions", &f], &format!("{f}:2"));
    fail(
        &["scene", "--paths-to", "nan,1,2", "--out", &temp("x", b"")],
        "--paths-to",
    );
}

#[test]
fn invalid_utf8_says_so_once() {
    let f = temp("bin.csv", b"250,400,2\n\xff\xfe\n");
    let e = fail(&["trace", "--positions", &f], "valid UTF-8");
    assert_eq!(e.matches("valid UTF-8").count(), 1, "{e}");
}

#[test]
fn positions_without_paths_are_kept_in_csv_and_json() {
    let scene = temp("wall.toml", WALL.as_bytes());
    let args = |fmt: &'static str| {
        vec![
            "trace",
            "--scenario",
            scene.as_str(),
            "--max-order",
            "0",
            "--at",
            "20,50,2",
            "--at",
            "90,50,2",
            "--format",
            fmt,
        ]
    };
    let (csv, err) = ok(&args("csv"));
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 3, "{csv}");
    assert!(rows[1].starts_with("0,20,50,2,0,LoS,"), "{csv}");
    assert_eq!(rows[2], "1,90,50,2,,,,,,,,,,,");
    assert_eq!(rows[2].split(',').count(), rows[0].split(',').count());
    assert!(err.contains("1 of 2 positions have no path"), "{err}");
    let (json, err) = ok(&args("json"));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["positions"].as_array().unwrap().len(), 2);
    assert!(v["positions"][1]["paths"].as_array().unwrap().is_empty());
    assert!(err.contains("1 of 2 positions have no path"), "{err}");
}

#[test]
fn streamed_json_to_a_file_equals_stdout() {
    let out = dir().join("trace.json");
    let at = ["--at", "250,420,2", "--at", "260,330,2"];
    let (stdout, _) = ok(&[&["trace"][..], &at[..]].concat());
    ok(&[&["trace", "--out", out.to_str().unwrap()][..], &at[..]].concat());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), stdout);
    // Nothing is left beside the output.
    let leftovers: Vec<_> = std::fs::read_dir(dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".trace."))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn scene_trajectories_with_bad_speed_are_errors_not_panics() {
    let out = dir().join("pic");
    let out = out.to_str().unwrap();
    for v in ["--speed=-5", "--speed=NaN", "--speed=inf", "--duration=-1"] {
        fail(
            &["scene", "--trajectories", "1", v, "--out", out],
            "must lie in",
        );
    }
    fail(&["scene", "--width", "5", "--out", out], "--width 5");
}

#[test]
fn non_finite_or_absurd_grids_are_errors_naming_the_field() {
    for (key, value, field) in [
        ("first_row_y", "nan", "user_grid.first_row_y"),
        ("first_column_x", "nan", "user_grid.first_column_x"),
        ("spacing", "inf", "user_grid.spacing"),
        ("spacing", "1e10", "user_grid.spacing"),
        ("rows", "4294967295", "user_grid.rows"),
    ] {
        let scene = temp(
            &format!("grid-{key}-{value}.toml"),
            o1_with(key, value).as_bytes(),
        );
        let out = dir().join("set.npz");
        fail(
            &[
                "dataset",
                "--scenario",
                &scene,
                "--trajectories",
                "1",
                "--out",
                out.to_str().unwrap(),
            ],
            field,
        );
    }
}

#[test]
fn scene_without_base_stations_says_so() {
    let scene = temp(
        "nobs.toml",
        b"name = \"empty\"\n[ground]\nx = [0.0, 10.0]\ny = [0.0, 10.0]\n",
    );
    fail(
        &["trace", "--scenario", &scene, "--at", "5,5,2"],
        "(it has: no base stations)",
    );
}

#[test]
fn bench_trace_rejects_zero_positions() {
    fail(&["bench", "trace", "--positions", "0"], "--positions 0");
}

#[test]
fn deepmimo_far_from_the_grid_is_fast_and_warned_about() {
    // Regression: 40 s for 2 trajectories, every position mapped to one
    // user without a word.
    let fixture = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../aoba-channel/tests/fixtures/deepmimo_v4_small"
    );
    let out = dir().join("dm.npz");
    let t = std::time::Instant::now();
    let (_, err) = ok(&[
        "dataset",
        "--deepmimo",
        fixture,
        "--kind",
        "val",
        "--trajectories",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(t.elapsed().as_secs() < 20, "took {:?}", t.elapsed());
    assert!(
        err.contains("warning: every position took the paths of one DeepMIMO user"),
        "{err}"
    );
}
