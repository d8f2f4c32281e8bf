//! Data-set tests: kinematics and region of the trajectories, determinism,
//! labels, pilot noise against the link budget, and the npz round trip
//! (through numpy when it is installed).

use aoba_channel::narrowband_channel;
use aoba_channel::{LinkBudget, NoiseModel, PathSource, Scene, TraceConfig, Tracer, Vec3};
use aoba_dataset::{read_npz, write_npz};
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec, MobilityConfig, SpeedProfile};
use rand::SeedableRng;
use std::sync::Arc;

fn setup() -> (Arc<Scene>, Arc<Tracer>) {
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    (scene, tracer)
}

fn generator(kind: DatasetKind, n: usize, seed: u64) -> DatasetGenerator {
    let (scene, tracer) = setup();
    let mut spec = DatasetSpec::new(kind, 20.0, seed);
    spec.trajectories = n;
    DatasetGenerator::new(spec, tracer, scene.user_grid.clone().unwrap()).unwrap()
}

#[test]
fn trajectories_stay_inside_and_follow_the_kinematics() {
    let scene = Scene::preset("o1").unwrap();
    let grid = scene.user_grid.unwrap();
    let cfg = MobilityConfig::default();
    let (xb, yb) = grid.region(100, 900);
    let (xs, ys) = grid.region(200, 800);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for k in 0..500 {
        let v = [5.0, 30.0][k % 2];
        let t = cfg.draw(&grid, v, 4.0, &mut rng).unwrap();
        assert!(t.accel_mps2 >= 0.0 && t.accel_mps2 <= 0.2 * v);
        let p0 = t.position(0.0);
        assert!(p0.x >= xs[0] && p0.x <= xs[1] && p0.y >= ys[0] && p0.y <= ys[1]);
        for ms in (0..=4000).step_by(50) {
            let tt = ms as f64 * 1e-3;
            let p = t.position(tt);
            assert!(
                p.x >= xb[0] - 1e-9
                    && p.x <= xb[1] + 1e-9
                    && p.y >= yb[0] - 1e-9
                    && p.y <= yb[1] + 1e-9
            );
            let d = v * tt + 0.5 * t.accel_mps2 * tt * tt;
            let want = p0 + Vec3::new(t.heading_rad.cos() * d, t.heading_rad.sin() * d, 0.0);
            assert!((p - want).norm() < 1e-9);
            assert!((p.z - 2.0).abs() < 1e-12);
        }
    }
    // Constant speed and snapping.
    let cfg = MobilityConfig {
        profile: SpeedProfile::Constant,
        snap_to_grid: true,
        ..MobilityConfig::default()
    };
    let t = cfg.draw(&grid, 10.0, 1.0, &mut rng).unwrap();
    assert_eq!(t.accel_mps2, 0.0);
    let p = t.position(0.37);
    let col = (p.x - grid.first_column_x) / grid.spacing;
    assert!((col - col.round()).abs() < 1e-9);
    // Random acceleration keeps speed >= 0: distance never decreases.
    let cfg = MobilityConfig {
        profile: SpeedProfile::RandomAcceleration {
            std_mps2: 3.0,
            interval_s: 0.1,
        },
        ..MobilityConfig::default()
    };
    let t = cfg.draw(&grid, 5.0, 1.0, &mut rng).unwrap();
    let ds: Vec<f64> = (0..=1000).map(|ms| t.distance(ms as f64 * 1e-3)).collect();
    assert!(ds.windows(2).all(|w| w[1] >= w[0] - 1e-12));
    assert!((ds[1000] - 5.0).abs() > 1e-6, "the speed did vary");
}

#[test]
fn same_seed_same_set_other_seed_differs() {
    let a = generator(DatasetKind::Train, 6, 11)
        .generate(&|_| {})
        .unwrap();
    let b = generator(DatasetKind::Train, 6, 11)
        .generate(&|_| {})
        .unwrap();
    let c = generator(DatasetKind::Train, 6, 12)
        .generate(&|_| {})
        .unwrap();
    assert_eq!(a, b);
    assert_ne!(a.samples[0].positions, c.samples[0].positions);
    // A batch drawn on the fly equals the same trajectories of the full set.
    let g = generator(DatasetKind::Train, 6, 11);
    assert_eq!(g.batch(2..5).unwrap(), a.samples[2..5].to_vec());
    // Training offsets: sorted, in (0, 1), pilot at 0.
    for s in &a.samples {
        for p in 0..s.periods {
            let taus = &s.tau[s.at(p, 0)..s.at(p, 0) + s.instants];
            assert_eq!(taus[0], 0.0);
            assert!(taus[1..].windows(2).all(|w| w[1] >= w[0]));
            assert!(taus[1..].iter().all(|&t| t > 0.0 && t < 1.0));
        }
    }
}

#[test]
fn best_beam_is_the_argmax_of_the_gains() {
    let d = generator(DatasetKind::Test, 4, 5)
        .generate(&|_| {})
        .unwrap();
    let s0 = &d.samples[0];
    assert_eq!((s0.periods, s0.instants, s0.beams), (10, 100, 64));
    assert!((s0.tau[s0.at(0, 99)] - 0.99).abs() < 1e-12);
    for s in &d.samples {
        for p in 0..s.periods {
            for i in 0..s.instants {
                let g = s.gains(p, i);
                let best = s.best_beam[s.at(p, i)] as usize;
                assert!(g.iter().all(|&x| x <= g[best]));
                assert_eq!(s.normalized_gain(p, i, best), 1.0);
            }
        }
    }
}

#[test]
fn pilot_noise_matches_the_link_budget() {
    let (scene, tracer) = setup();
    // A weak link budget so noise is visible: 0 dBm transmit power.
    let lb = LinkBudget {
        tx_power_dbm: 0.0,
        ..LinkBudget::default()
    };
    let mut spec = DatasetSpec::new(DatasetKind::Val, 10.0, 9);
    spec.trajectories = 40;
    spec.noise = NoiseModel::LinkBudget(lb);
    let g = DatasetGenerator::new(spec, tracer.clone(), scene.user_grid.clone().unwrap()).unwrap();
    let d = g.generate(&|_| {}).unwrap();
    let var = lb.noise_variance();
    let (mut sum, mut n) = (0.0, 0usize);
    for s in &d.samples {
        for p in 0..s.periods {
            assert_eq!(s.noise_variance[p], var);
            let pos = Vec3::from(s.positions[s.at(p, 0)]);
            let h = narrowband_channel(&tracer.paths_at(pos).unwrap(), g.ula());
            let resp = g.codebook().responses(&h);
            let (re, im) = s.pilots(p);
            for q in 0..s.beams {
                let e = num_complex::Complex64::new(
                    re[q] as f64 - resp[q].re,
                    im[q] as f64 - resp[q].im,
                );
                sum += e.norm_sqr();
                n += 1;
            }
        }
    }
    let ratio = sum / n as f64 / var;
    assert!(
        (ratio - 1.0).abs() < 0.05,
        "measured / budget noise power = {ratio}"
    );
}

#[test]
fn npz_round_trip() {
    let d = generator(DatasetKind::Val, 3, 21)
        .generate(&|_| {})
        .unwrap();
    let tmp = tempfile::Builder::new()
        .prefix("aoba-npz-")
        .tempdir()
        .unwrap();
    let dir = tmp.path();
    let path = dir.join("val.npz");
    write_npz(&d, &path, true).unwrap();
    let back = read_npz(&path).unwrap();
    assert_eq!(back, d);
    // Reading a file that is not a data set names the file.
    std::fs::write(dir.join("junk.npz"), b"not a zip").unwrap();
    let e = read_npz(&dir.join("junk.npz")).unwrap_err().to_string();
    assert!(e.contains("junk.npz"), "{e}");

    let script = format!(
        r#"
import json, numpy as np
d = np.load({path:?})
n, p, i, q = 3, 10, 10, 64
assert d["positions"].shape == (n, p, i, 3) and d["positions"].dtype == np.float64
assert d["beam_gains"].shape == (n, p, i, q) and d["beam_gains"].dtype == np.float32
assert d["best_beam"].shape == (n, p, i) and d["best_beam"].dtype == np.int64
assert d["pilots_re"].shape == (n, p, q) and d["pilots_im"].dtype == np.float32
assert d["los"].dtype == np.bool_
assert (d["beam_gains"].argmax(axis=-1) == d["best_beam"]).all()
assert np.allclose(d["tau"][0, 0, 1:], np.arange(1, 10) / 10)
spec = json.loads(bytes(d["spec_json"]).decode())
assert spec["spec"]["kind"] == "val", spec
print("numpy ok", d["times_s"][0, 1, 0])
"#,
        path = path.to_str().unwrap()
    );
    match std::process::Command::new("python3")
        .arg("-c")
        .arg(&script)
        .output()
    {
        Ok(out) if String::from_utf8_lossy(&out.stderr).contains("No module named 'numpy'") => {
            eprintln!("skipping the numpy check: numpy is not installed");
        }
        Ok(out) => {
            assert!(
                out.status.success(),
                "numpy check failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let s = String::from_utf8_lossy(&out.stdout);
            assert!(s.starts_with("numpy ok 0.1"), "{s}");
        }
        Err(e) => eprintln!("skipping the numpy check: python3 not runnable ({e})"),
    }
}

#[test]
fn bad_settings_are_named() {
    let (scene, tracer) = setup();
    let mut spec = DatasetSpec::new(DatasetKind::Test, 10.0, 1);
    spec.speeds_mps = vec![-1.0];
    let e = DatasetGenerator::new(spec, tracer.clone(), scene.user_grid.clone().unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("speeds_mps"), "{e}");
    let mut spec = DatasetSpec::new(DatasetKind::Test, 10.0, 1);
    spec.mobility.bound_rows = [100, 5000];
    let e = DatasetGenerator::new(spec, tracer, scene.user_grid.clone().unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("rows"), "{e}");
}
