//! Bad input to `aoba trace` and `aoba scene`: each gives a clear error that
//! names what is wrong, a non-zero exit code and no panic.

use std::process::{Command, Output};

fn aoba(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aoba"))
        .args(args)
        .output()
        .expect("runs")
}

fn expect_error(args: &[&str], needle: &str) {
    let out = aoba(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "args {args:?}: stderr {err}");
    assert!(
        err.contains(needle),
        "args {args:?}: expected `{needle}` in: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

fn temp(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("aoba-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn unreadable_positions_file() {
    expect_error(
        &["trace", "--positions", "/nonexistent/pos.csv"],
        "/nonexistent/pos.csv",
    );
}

#[test]
fn malformed_positions_file() {
    let p = temp("bad.csv", "250,400,2\n250;401;2\n");
    let s = p.to_str().unwrap();
    expect_error(&["trace", "--positions", s], &format!("{s}:2"));
}

#[test]
fn position_inside_a_building() {
    expect_error(&["trace", "--at", "200,320,2"], "inside building `S1`");
}

#[test]
fn unknown_base_station() {
    expect_error(
        &["trace", "--bs", "42", "--at", "250,400,2"],
        "unknown base station 42",
    );
}

#[test]
fn unknown_scenario_and_invalid_scene_file() {
    expect_error(
        &["trace", "--scenario", "o2", "--at", "250,400,2"],
        "unknown scenario `o2`",
    );
    let p = temp(
        "scene.toml",
        "name = \"x\"\n[ground]\nx = [0.0, 10.0]\ny = [0.0, 10.0]\n[[buildings]]\nname = \"A\"\nx = [1.0, 2.0]\ny = [1.0, 2.0]\nheight = 0.0\n",
    );
    let s = p.to_str().unwrap();
    expect_error(
        &["trace", "--scenario", s, "--at", "5,5,2"],
        "buildings[0] (A).height",
    );
    let p = temp("broken.toml", "name = \"x\"\n[ground\n");
    let s = p.to_str().unwrap();
    expect_error(&["scene", "--scenario", s], "broken.toml");
}

#[test]
fn trace_json_has_the_documented_fields() {
    let out = aoba(&[
        "trace",
        "--at",
        "250,420,2",
        "--at",
        "260,330,2",
        "--codebook",
        "paper",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let pos = v["positions"].as_array().unwrap();
    assert_eq!(pos.len(), 2);
    for p in pos {
        let gains = p["beam_gains"].as_array().unwrap();
        assert_eq!(gains.len(), 64);
        let best = p["best_beam"].as_u64().unwrap() as usize;
        assert!((gains[best].as_f64().unwrap() - 1.0).abs() < 1e-12);
        let first = &p["paths"][0];
        for k in [
            "interactions",
            "delay_s",
            "aod_az_deg",
            "aod_zen_deg",
            "aoa_az_deg",
            "aoa_zen_deg",
            "gain_re",
            "gain_im",
            "power_db",
        ] {
            assert!(!first[k].is_null(), "missing {k}");
        }
    }
    assert_eq!(v["generator"]["codebook"], "paper");
}
