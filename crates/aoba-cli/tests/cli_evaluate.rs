//! `aoba evaluate` end to end on a tiny data set: its numbers equal `aoba predict`'s
//! on the same run, the KPI files are complete and consistent, RSRP reports need a
//! link budget, and bad protocol options are clear errors.

mod common;

use common::{fail, json, s, scratch, test_set};
use std::path::PathBuf;

/// Run `aoba`, assert it succeeded; its stdout.
fn ok(args: &[&str]) -> String {
    common::ok(args).0
}

#[test]
fn evaluate_writes_kpis_that_agree_with_predict() {
    let root: PathBuf = scratch("evaluate");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let test = root.join("test.npz");
    let snr = root.join("snr.npz");
    test_set(&test, "3", &["--speed", "20"]);
    test_set(&snr, "3", &["--speed", "20", "--snr", "20"]);
    for baseline in ["drift", "ekf"] {
        let out = root.join(baseline);
        let printed = ok(&[
            "evaluate",
            "--baseline",
            baseline,
            "--dataset",
            s(&test),
            "--switching",
            "track-only",
            "--out",
            s(&out),
        ]);
        assert!(printed.contains("Top-1 within 1 dB"), "{printed}");
        let k = json(&out.join("kpis.json"));
        // The same run through `aoba predict`: the same gain and top-1 accuracy.
        let p = ok(&[
            "predict",
            "--baseline",
            baseline,
            "--dataset",
            s(&test),
            "--scan-every",
            "0",
        ]);
        let gain = k["normalized_gain"].as_f64().unwrap();
        let top1 = k["top1_accuracy"].as_f64().unwrap();
        assert!(
            p.contains(&format!("mean normalised gain {gain:.3}")),
            "{p} vs {gain}"
        );
        assert!(
            p.contains(&format!("top-1 accuracy {top1:.3}")),
            "{p} vs {top1}"
        );
        let top_k: Vec<f64> = k["top_k_accuracy"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(top_k.len(), 5);
        assert!((top_k[0] - top1).abs() < 1e-12);
        assert!(top_k.windows(2).all(|w| w[1] >= w[0]), "{top_k:?}");
        // Tracking after one scan: 64 + 9 x 11 beams out of 640 measured.
        let red = k["overhead_reduction"].as_f64().unwrap();
        assert!((red - (1.0 - 163.0 / 640.0)).abs() < 1e-12, "{red}");
        let (p90, p95) = (
            k["bpd_p90_db"].as_f64().unwrap(),
            k["bpd_p95_db"].as_f64().unwrap(),
        );
        assert!(0.0 <= p90 && p90 <= p95, "{p90} {p95}");
        assert_eq!(k["protocol"]["switching"]["kind"], "none");
        // One row per query instant, and a non-decreasing CDF that ends at most at 1.
        let per_tau = std::fs::read_to_string(out.join("kpis_per_tau.csv")).unwrap();
        assert_eq!(per_tau.lines().count(), 1 + 99);
        assert!(per_tau.lines().nth(1).unwrap().starts_with("0.0100,"));
        let cdf: Vec<f64> = std::fs::read_to_string(out.join("bpd_cdf.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect();
        assert!(cdf.windows(2).all(|w| w[1] >= w[0]));
        assert!(*cdf.last().unwrap() <= 1.0 + 1e-12);
        assert!(out.join("bpd_cdf.png").exists() && out.join("bpd_cdf.svg").exists());
    }
    // A folder another live process writes is refused, naming the holder.
    let busy = root.join("busy");
    std::fs::create_dir_all(&busy).unwrap();
    std::fs::write(busy.join(".aoba.lock"), std::process::id().to_string()).unwrap();
    fail(
        &[
            "evaluate",
            "--baseline",
            "hold",
            "--dataset",
            s(&test),
            "--out",
            s(&busy),
        ],
        &std::process::id().to_string(),
    );
    // RSRP reports: the probed beams arrive as 1 dB power reports.
    let out = root.join("rsrp");
    ok(&[
        "evaluate",
        "--baseline",
        "drift",
        "--dataset",
        s(&test),
        "--report",
        "rsrp",
        "--out",
        s(&out),
    ]);
    assert_eq!(
        json(&out.join("kpis.json"))["protocol"]["report"]["kind"],
        "rsrp"
    );
    // A fixed-SNR set has no absolute power, so no dBm.
    fail(
        &[
            "evaluate",
            "--baseline",
            "hold",
            "--dataset",
            s(&snr),
            "--report",
            "rsrp",
            "--out",
            s(&out),
        ],
        "no link budget",
    );
    for (flag, value, needle) in [
        ("--every", "0", "--every 0"),
        ("--tracking-beams", "0", "--tracking-beams 0"),
        ("--tracking-beams", "65", "1..=64"),
        ("--drop-db", "NaN", "--drop-db NaN"),
    ] {
        fail(
            &[
                "evaluate",
                "--baseline",
                "hold",
                "--dataset",
                s(&test),
                flag,
                value,
                "--out",
                s(&out),
            ],
            needle,
        );
    }
    std::fs::remove_dir_all(&root).unwrap();
}
