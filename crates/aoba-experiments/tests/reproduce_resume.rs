//! A `reproduce` killed in the middle of its evaluations resumes: the rows it
//! finished come from `OUT/cache/eval`, the rest are evaluated, and the
//! results are those of a run never interrupted, to the bit. A finished run
//! leaves no evaluations behind, and a cut evaluation file is not used.

use aoba_channel::{PathSource, Scene, TraceConfig, Tracer};
use aoba_experiments::{reproduce, NoModels, ReproduceConfig, Setting};
use std::sync::{Arc, Mutex};

fn setting() -> Setting {
    let scene = Scene::preset("o1").unwrap();
    let grid = scene.user_grid.clone().unwrap();
    let source: Arc<dyn PathSource> =
        Arc::new(Tracer::new(Arc::new(scene), 1, TraceConfig::default()).unwrap());
    Setting {
        motion: aoba_experiments::Motion::default(),
        description: source.describe(),
        source,
        users: grid.into(),
    }
}

/// Every row as JSON (the numbers and intervals `results.json` gets).
fn rows(r: &aoba_experiments::ReproduceOutput) -> Vec<String> {
    r.results
        .iter()
        .map(|row| serde_json::to_string(row).unwrap())
        .collect()
}

#[test]
fn a_reproduce_killed_mid_evaluation_resumes_with_the_same_numbers() {
    let setting = setting();
    let cfg = ReproduceConfig {
        speeds_mps: vec![20.0],
        test_trajectories: 3,
        long_trajectories: 2,
        bootstrap_resamples: 50,
        ..ReproduceConfig::quick()
    };
    let base = std::env::temp_dir().join(format!("aoba-resume-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (whole, cut) = (base.join("whole"), base.join("cut"));
    let quiet = |_: &str| {};
    let reference = reproduce(&setting, &NoModels, &cfg, &whole, &quiet).unwrap();
    assert!(
        !whole.join("cache/eval").exists(),
        "a finished run keeps no evaluations"
    );

    // Killed after its fourth row: a panic from the log, as a kill would leave it.
    let seen = Mutex::new(0usize);
    let killer = |line: &str| {
        if line.contains(" gain ") {
            let mut n = seen.lock().unwrap();
            *n += 1;
            if *n == 4 {
                panic!("killed");
            }
        }
    };
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        reproduce(&setting, &NoModels, &cfg, &cut, &killer)
    }));
    assert!(killed.is_err());
    let kept = std::fs::read_dir(cut.join("cache/eval")).unwrap().count();
    assert_eq!(kept, 4, "the four finished evaluations are kept");

    // A cut file is reported and evaluated again, never used.
    let mut files: Vec<_> = std::fs::read_dir(cut.join("cache/eval"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let bytes = std::fs::read(&files[0]).unwrap();
    std::fs::write(&files[0], &bytes[..bytes.len() / 2]).unwrap();

    let log = Mutex::new(Vec::<String>::new());
    let keep = |line: &str| log.lock().unwrap().push(line.to_string());
    let resumed = reproduce(&setting, &NoModels, &cfg, &cut, &keep).unwrap();
    let log = log.into_inner().unwrap();
    assert!(
        log.iter()
            .any(|l| l.contains("3 of") && l.contains("were an interrupted run's")),
        "{log:#?}"
    );
    assert!(
        log.iter()
            .any(|l| l.contains("not reused") && l.contains("evaluating again")),
        "{log:#?}"
    );
    assert_eq!(rows(&resumed), rows(&reference));
    assert!(!cut.join("cache/eval").exists());
    let _ = std::fs::remove_dir_all(&base);
}
