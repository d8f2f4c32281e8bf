//! Throughput and latency measurements (run with `cargo run --release --example bench`).
//!
//! - training: samples/s of forward + loss + backward + Adam step at batch 32, P = 10
//!   pilots, K = 9 queries (median over timed steps);
//! - inference: single-user latency of a prediction at 99 instants after a 10-pilot window
//!   (median over runs).

use aoba_predict::burn::optim::{AdamConfig, GradientsParams};
use aoba_predict::loss::query_cross_entropy;
use aoba_predict::*;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn batch(beams: usize, b: usize, p: usize, k: usize, seed: u64) -> HostBatch {
    let mut rng = SeedRng::new(seed);
    let pilots = (0..b * 2 * p * beams)
        .map(|_| rng.normal() as f32)
        .collect();
    let mut offsets = Vec::new();
    for _ in 0..b * p {
        let mut t: Vec<f32> = (0..k).map(|_| rng.next_f32()).collect();
        t.sort_by(|a, b| a.partial_cmp(b).unwrap());
        offsets.extend(t);
    }
    let labels = (0..b * p * k)
        .map(|_| rng.below(beams as u64) as i64)
        .collect();
    HostBatch::new(pilots, [b, 2, p, beams], offsets, labels, k).unwrap()
}

fn train_speed<C: PredictorConfig>(name: &str, cfg: &C, beams: usize, steps: usize) {
    let device = cpu_device().autodiff();
    let mut model = init_seeded(cfg, &device, 1);
    let mut optim = AdamConfig::new().init();
    let hb = batch(beams, 32, 10, 9, 2);
    let mut times = Vec::new();
    for step in 0..steps + 2 {
        let t0 = Instant::now();
        let (x, o, y) = hb.to_tensors(&device);
        let loss = query_cross_entropy(model.forward_queries(x, o), y);
        let _ = loss.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optim.step(1e-4, model, grads);
        if step >= 2 {
            times.push(t0.elapsed().as_secs_f64());
        }
    }
    let m = median(times);
    println!(
        "train  {name:<22} {:>8.1} ms/step  {:>8.0} samples/s",
        m * 1e3,
        32.0 / m
    );
}

fn infer_latency<C: PredictorConfig>(name: &str, cfg: &C, beams: usize, runs: usize) {
    let device = cpu_device();
    let pred = SingleUserPredictor::new(init_seeded(cfg, &device, 1), &device);
    let hb = batch(beams, 1, 10, 1, 3);
    let offsets: Vec<f32> = (1..=99).map(|i| i as f32 / 100.0).collect();
    let mut times = Vec::new();
    for r in 0..runs + 3 {
        let t0 = Instant::now();
        let p = pred.predict(&hb.pilots, 10, &offsets).unwrap();
        assert_eq!(p.beams.len(), 99);
        if r >= 3 {
            times.push(t0.elapsed().as_secs_f64());
        }
    }
    println!(
        "infer  {name:<22} {:>8.3} ms / 99 instants (median of {runs})",
        median(times) * 1e3
    );
}

fn main() {
    let steps: usize = std::env::var("BENCH_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(15);
    train_speed(
        "ode-lstm tracking S=11",
        &OdeLstmConfig::tracking(),
        11,
        steps,
    );
    train_speed(
        "ode-lstm scanning Q=64",
        &OdeLstmConfig::scanning(),
        64,
        steps,
    );
    train_speed(
        "lstm tracking S=11",
        &LstmBaselineConfig::tracking(),
        11,
        steps,
    );
    train_speed(
        "lstm scanning Q=64",
        &LstmBaselineConfig::scanning(),
        64,
        steps,
    );
    infer_latency("ode-lstm tracking S=11", &OdeLstmConfig::tracking(), 11, 50);
    infer_latency("ode-lstm scanning Q=64", &OdeLstmConfig::scanning(), 64, 50);
    infer_latency(
        "lstm tracking S=11",
        &LstmBaselineConfig::tracking(),
        11,
        50,
    );
    infer_latency(
        "lstm scanning Q=64",
        &LstmBaselineConfig::scanning(),
        64,
        50,
    );
}
