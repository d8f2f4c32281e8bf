//! The `.npz` size estimate the disk check of `aoba dataset` compares with the
//! free space (issue 29): never below the file `write_npz` writes uncompressed,
//! and above it by no more than the allowance for `spec_json` and the framing;
//! the read estimate holds the members and the set together.

use aoba_channel::{Scene, TraceConfig, Tracer};
use aoba_dataset::{
    dataset_memory_estimate, npz_bytes_estimate, npz_read_estimate, write_npz, DatasetGenerator,
    DatasetKind, DatasetSpec,
};
use std::sync::Arc;

#[test]
fn the_npz_estimate_bounds_the_written_file_closely() {
    let mut spec = DatasetSpec::new(DatasetKind::Train, 20.0, 1);
    spec.trajectories = 6;
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    let d = DatasetGenerator::new(spec.clone(), tracer, scene.user_grid.clone().unwrap())
        .unwrap()
        .generate(&|_| {})
        .unwrap();
    let dir = std::env::temp_dir().join(format!("aoba-npz-bytes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("train.npz");
    write_npz(&d, &path, false).unwrap();
    let written = std::fs::metadata(&path).unwrap().len() as u128;
    let _ = std::fs::remove_dir_all(&dir);
    let estimate = npz_bytes_estimate(&spec);
    assert!(estimate >= written, "estimate {estimate} < file {written}");
    // The allowance: 64 KiB of spec_json and 512 bytes of framing for 16 members.
    assert!(
        estimate - written < (64 << 10) + 16 * 512,
        "estimate {estimate} vs file {written}"
    );
    // Per trajectory the members grow exactly with the arrays.
    let mut twice = spec.clone();
    twice.trajectories = 12;
    let per_trajectory = npz_bytes_estimate(&twice) - estimate;
    // 10 periods x 10 instants x (24 + 8 + 8 + 8 + 3 + 64 x 4), 10 x (64 x 8 + 8), 24.
    assert_eq!(per_trajectory, 6 * (100 * 307 + 10 * 520 + 24));
    assert_eq!(
        npz_read_estimate(&spec),
        estimate + dataset_memory_estimate(&spec)
    );
}
