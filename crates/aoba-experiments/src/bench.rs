//! The measurements of `aoba bench trace` (ray-tracing throughput on random
//! positions of a scene's user grid) and `aoba bench dataset` (data-set
//! generation speed); the command prints them.

use anyhow::{bail, Result};
use aoba_channel::UserGrid;
use aoba_channel::{PathSource, Scene, TraceConfig, Tracer, Vec3};
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_predict::bench::median;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// What [`trace_throughput`] measured (times in seconds).
#[derive(Debug, Clone)]
pub struct TraceBench {
    /// Face sequences of the image tree.
    pub tree_size: usize,
    /// Time to build the tracer.
    pub build_s: f64,
    /// Paths found over all positions (all, untruncated).
    pub paths: usize,
    /// The first, multi-threaded pass (fills the per-cell candidate cache).
    pub cold_s: f64,
    /// Median of the warm single-threaded passes.
    pub single_s: f64,
    /// Median of the warm multi-threaded passes.
    pub multi_s: f64,
}

/// Time tracing `n` random positions (rows 100..900 of the user grid of
/// `scene`, drawn from `seed`) from base station `bs` at reflection order
/// `max_order`: once cold, then `repeats` (>= 1) warm passes on one thread and
/// on all.
pub fn trace_throughput(
    scene: Arc<Scene>,
    bs: u32,
    max_order: usize,
    n: usize,
    repeats: usize,
    seed: u64,
) -> Result<TraceBench> {
    let Some(ug) = scene.user_grid.clone() else {
        bail!(
            "scene `{}` has no user grid to draw positions from",
            scene.name
        );
    };
    let (xr, yr) = ug.region(100.min(ug.rows), 900.min(ug.rows));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let pts: Vec<Vec3> = (0..n)
        .map(|_| {
            Vec3::new(
                rng.random_range(xr[0]..=xr[1]),
                rng.random_range(yr[0]..=yr[1]),
                ug.height,
            )
        })
        .collect();
    let cfg = TraceConfig {
        max_order,
        ..TraceConfig::default()
    };
    let t = Instant::now();
    let tracer = Tracer::new(scene, bs, cfg)?;
    let build_s = t.elapsed().as_secs_f64();
    // First pass fills the per-cell candidate cache.
    let t = Instant::now();
    let paths: usize = pts.par_iter().map(|&p| tracer.trace_all(p).len()).sum();
    let cold_s = t.elapsed().as_secs_f64();
    let mut single = Vec::new();
    let mut multi = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        let s: usize = pts.iter().map(|&p| tracer.trace_all(p).len()).sum();
        single.push(t.elapsed().as_secs_f64());
        std::hint::black_box(s);
        let t = Instant::now();
        let s: usize = pts.par_iter().map(|&p| tracer.trace_all(p).len()).sum();
        multi.push(t.elapsed().as_secs_f64());
        std::hint::black_box(s);
    }
    Ok(TraceBench {
        tree_size: tracer.tree_size(),
        build_s,
        paths,
        cold_s,
        single_s: median(single),
        multi_s: median(multi),
    })
}

/// The median time (s) to generate a set of `kind` with `n` trajectories at
/// `speed_mps` from `source` on `grid`, over `repeats` (>= 1) sets of seeds
/// 1000, 1001, ...
pub fn dataset_generation_time(
    source: &Arc<dyn PathSource>,
    grid: &UserGrid,
    kind: DatasetKind,
    n: usize,
    speed_mps: f64,
    repeats: usize,
) -> Result<f64> {
    let mut times = Vec::new();
    for r in 0..repeats {
        let mut spec = DatasetSpec::new(kind, speed_mps, 1000 + r as u64);
        spec.trajectories = n;
        let gen = DatasetGenerator::new(spec.clone(), source.clone(), grid.clone())?;
        let t = Instant::now();
        std::hint::black_box(gen.generate(&|_| {})?);
        times.push(t.elapsed().as_secs_f64());
    }
    Ok(median(times))
}
