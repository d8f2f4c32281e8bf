//! The memory check before a data set is generated: a set far larger than any
//! machine's memory (within every other limit) is refused with the estimate and the
//! memory, before one trajectory is drawn; the estimate grows with each dimension.

use aoba_channel::{Scene, TraceConfig, Tracer};
use aoba_dataset::{
    available_memory, dataset_memory_estimate, DatasetError, DatasetGenerator, DatasetKind,
    DatasetSpec,
};
use std::sync::Arc;

fn spec(trajectories: usize) -> DatasetSpec {
    let mut spec = DatasetSpec::new(DatasetKind::Train, 20.0, 1);
    spec.trajectories = trajectories;
    spec
}

#[test]
fn the_estimate_counts_every_array_of_the_set() {
    // Train: 10 periods of a pilot and 9 queries, 64 beams.
    let one = spec(1);
    let (p, i, q) = (10u128, 10u128, 64u128);
    let arrays = p * i * (45 + 4 * q) + p * (8 * q + 8) + p * i * 4 * q;
    let e = dataset_memory_estimate(&one);
    assert!(e >= arrays && e < arrays + 1024, "{e} vs {arrays}");
    assert_eq!(dataset_memory_estimate(&spec(1000)), 1000 * e);
    let mut longer = one.clone();
    longer.periods = 20;
    assert!(dataset_memory_estimate(&longer) > 19 * e / 10);
}

#[test]
fn a_set_larger_than_the_memory_is_refused_before_it_is_generated() {
    // Regression: `aoba dataset --kind train --trajectories 6000000` passed
    // validation and needed about 42 GB; under `ulimit -v 600000` a set of 200000
    // aborted. This one is within every count limit and needs about 160 GB.
    let mut big = spec(10_000_000);
    big.periods = 21;
    big.beams = 2;
    big.elements = 2; // a codebook of 2 beams covers at most 2 elements
    let needed = dataset_memory_estimate(&big);
    assert!(needed > 150_000_000_000, "{needed}");
    let Some(available) = available_memory() else {
        return; // Not Linux: nothing is known of the memory, nothing is refused.
    };
    assert!(
        (available.bytes as u128) < needed,
        "this machine has {} bytes: the test would generate the set",
        available.bytes
    );
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    let generator = DatasetGenerator::new(big, tracer, scene.user_grid.clone().unwrap()).unwrap();
    let progress = std::sync::atomic::AtomicUsize::new(0);
    let e = generator
        .generate(&|done| progress.store(done, std::sync::atomic::Ordering::Relaxed))
        .unwrap_err();
    assert!(matches!(e, DatasetError::Memory { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.starts_with(
            "the train set of 10000000 trajectories x 21 periods x 10 instants x 2 beams needs about"
        ) && text.contains("GB of memory, more than the")
            && text.contains("--trajectories"),
        "{text}"
    );
    assert_eq!(progress.into_inner(), 0, "trajectories were drawn first");
}
