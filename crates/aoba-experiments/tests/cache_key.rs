//! `reproduce`'s caches are keyed on everything that shapes a set or a model
//! (issue 13): a set or model made for base station 1 is never reused for
//! base station 3, nor for an edited scene of the same name, nor another spec.

use aoba_channel::{PathSource, Scene, TraceConfig, Tracer};
use aoba_dataset::{Dataset, DatasetKind, DatasetSpec};
use aoba_experiments::{cache_key, models_dir, test_set, test_set_path, ReproduceConfig, Setting};
use std::path::Path;
use std::sync::Arc;

fn setting(scene: Scene, bs: u32) -> Setting {
    let grid = scene.user_grid.clone().unwrap();
    let source: Arc<dyn PathSource> =
        Arc::new(Tracer::new(Arc::new(scene), bs, TraceConfig::default()).unwrap());
    Setting {
        description: source.describe(),
        source,
        grid,
    }
}

fn o1() -> Scene {
    Scene::preset("o1").unwrap()
}

fn empty(spec: &DatasetSpec) -> Dataset {
    Dataset {
        spec: spec.clone(),
        source: String::new(),
        samples: Vec::new(),
    }
}

#[test]
fn keys_differ_by_base_station_scene_content_and_spec() {
    let (bs1, bs3) = (setting(o1(), 1), setting(o1(), 3));
    let spec = DatasetSpec::new(DatasetKind::Test, 10.0, 7);
    assert_eq!(cache_key(&bs1, &spec), cache_key(&setting(o1(), 1), &spec));
    assert_ne!(cache_key(&bs1, &spec), cache_key(&bs3, &spec));
    let cache = Path::new("cache");
    assert_ne!(
        test_set_path(&bs1, &spec, cache),
        test_set_path(&bs3, &spec, cache)
    );
    let mut edited = o1();
    edited.buildings[0].height += 1.0;
    assert_ne!(
        cache_key(&bs1, &spec),
        cache_key(&setting(edited, 1), &spec)
    );
    let other = DatasetSpec::new(DatasetKind::Test, 10.0, 8);
    assert_ne!(cache_key(&bs1, &spec), cache_key(&bs1, &other));
    let (train, val) = (empty(&spec), empty(&other));
    assert_ne!(
        models_dir(&bs1, &train, &val, Path::new("models")),
        models_dir(&bs3, &train, &val, Path::new("models"))
    );
}

#[test]
fn a_test_set_cached_for_bs_1_is_not_reused_for_bs_3() {
    let cache = std::env::temp_dir().join(format!("aoba-cache-key-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    std::fs::create_dir_all(&cache).unwrap();
    let cfg = ReproduceConfig {
        test_trajectories: 2,
        ..ReproduceConfig::quick()
    };
    let (bs1, bs3) = (setting(o1(), 1), setting(o1(), 3));
    let a = test_set(&bs1, &cfg, DatasetKind::Test, 10.0, &cache).unwrap();
    let b = test_set(&bs3, &cfg, DatasetKind::Test, 10.0, &cache).unwrap();
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 2);
    assert_ne!(a.samples[0].beam_gains, b.samples[0].beam_gains);
    // The same setting again reads its own file back.
    let again = test_set(&bs3, &cfg, DatasetKind::Test, 10.0, &cache).unwrap();
    assert_eq!(again.samples, b.samples);
    std::fs::remove_dir_all(&cache).unwrap();
}
