//! Bad input to `aoba trace` and `aoba scene`: each gives a clear error that
//! names what is wrong, a non-zero exit code and no panic.

mod common;

use common::{aoba, fail, file_in, scratch};

/// Write `text` to `name` in this process's scratch folder.
fn temp(name: &str, text: &str) -> std::path::PathBuf {
    file_in(&scratch("test"), name, text.as_bytes())
}

#[test]
fn unreadable_positions_file() {
    fail(
        &["trace", "--positions", "/nonexistent/pos.csv"],
        "/nonexistent/pos.csv",
    );
}

#[test]
fn malformed_positions_file() {
    let p = temp("bad.csv", "250,400,2\n250;401;2\n");
    let s = p.to_str().unwrap();
    fail(&["trace", "--positions", s], &format!("{s}:2"));
}

#[test]
fn position_inside_a_building() {
    fail(&["trace", "--at", "200,320,2"], "inside building `S1`");
}

#[test]
fn unknown_base_station() {
    fail(
        &["trace", "--bs", "42", "--at", "250,400,2"],
        "unknown base station 42",
    );
}

#[test]
fn unknown_scenario_and_invalid_scene_file() {
    fail(
        &["trace", "--scenario", "o2", "--at", "250,400,2"],
        "unknown scenario `o2`",
    );
    let p = temp(
        "scene.toml",
        "name = \"x\"\n[ground]\nx = [0.0, 10.0]\ny = [0.0, 10.0]\n[[buildings]]\nname = \"A\"\nx = [1.0, 2.0]\ny = [1.0, 2.0]\nheight = 0.0\n",
    );
    let s = p.to_str().unwrap();
    fail(
        &["trace", "--scenario", s, "--at", "5,5,2"],
        "buildings[0] (A).height",
    );
    let p = temp("broken.toml", "name = \"x\"\n[ground\n");
    let s = p.to_str().unwrap();
    fail(&["scene", "--scenario", s], "broken.toml");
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

/// A reader that closes the pipe early (`aoba trace ... | head -1`) ends the
/// command quietly, as SIGPIPE ends other Unix tools, instead of a panic
/// "failed printing to stdout: Broken pipe".
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let positions: String = (0..4000)
        .map(|i| format!("{},100,1.5\n", 300.0 + 0.05 * i as f64))
        .collect();
    let p = temp("many.csv", &positions);
    let mut child = Command::new(env!("CARGO_BIN_EXE_aoba"))
        .args([
            "trace",
            "--format",
            "csv",
            "--positions",
            p.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("aoba starts");
    let mut first = [0u8; 16];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .expect("some output");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("aoba ends");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    assert!(!stderr.contains("Broken pipe"), "stderr: {stderr}");
}
