//! The mean gain per period (Fig. 6a) is the one of the sequential loop
//! `reproduce` used before it shared `evaluate`'s parallel runs: bit for bit.

use aoba_channel::{Scene, TraceConfig, Tracer, Ula};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_experiments::{
    ekf, evaluate_in_order, evaluate_with_periods_in_order, gain_per_period, merge_all, Method,
    RunOrder,
};
use aoba_protocol::{
    AlignerConfig, BeamAligner, Genie, SampleEnvironment, SampleGenie, SwitchingRule,
};
use std::sync::Arc;

/// The former loop: trajectories in order, gains summed as they come.
fn sequential(m: &Method, set: &Dataset, seed: u64) -> Vec<f64> {
    let p = set.spec.periods;
    let mut sums = vec![0.0; p];
    let mut count = vec![0usize; p];
    let genie_needed = m.uses_genie();
    for s in &set.samples {
        let mut pred = (m.factory)();
        let mut env = SampleEnvironment::new(s, seed);
        let genie = SampleGenie(s);
        let g: Option<&dyn Genie> = if genie_needed { Some(&genie) } else { None };
        let r = BeamAligner::new(m.aligner.clone(), pred.as_mut())
            .run(&mut env, g)
            .unwrap();
        for (n, per) in r.periods.iter().enumerate() {
            for (k, &b) in per.beams.iter().enumerate() {
                sums[n] += genie.normalized_gain(n, k, b);
                count[n] += 1;
            }
        }
    }
    sums.iter()
        .zip(&count)
        .map(|(s, &c)| s / c.max(1) as f64)
        .collect()
}

#[test]
fn gain_per_period_equals_the_sequential_loop_bit_for_bit() {
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    let mut spec = DatasetSpec::new(DatasetKind::Long, 20.0, 5);
    spec.trajectories = 6;
    let gen = DatasetGenerator::new(spec, tracer, scene.user_grid.clone().unwrap()).unwrap();
    let set = gen.generate(&|_| {}).unwrap();
    let m = ekf(
        gen.codebook().clone(),
        Ula::default(),
        set.spec.period_s,
        AlignerConfig {
            switching: SwitchingRule::Periodic { every: 4 },
            ..AlignerConfig::default()
        },
    );
    let shared = gain_per_period(&m, &set, 7).unwrap();
    let former = sequential(&m, &set, 7);
    assert_eq!(shared.len(), set.spec.periods);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&shared), bits(&former));
    assert!(
        shared.iter().all(|g| *g > 0.0 && *g <= 1.0 + 1e-12),
        "{shared:?}"
    );
    // One evaluation for both (what the 4 s experiment does at the focus speed):
    // the same metrics and gains as the two separate ones, in either run order.
    for order in [RunOrder::Lockstep, RunOrder::OneByOne] {
        let (metrics, gains) = evaluate_with_periods_in_order(&m, &set, 7, order).unwrap();
        assert_eq!(bits(&gains), bits(&former), "{order:?}");
        let alone = merge_all(&evaluate_in_order(&m, &set, 7, order).unwrap());
        let both = merge_all(&metrics);
        assert_eq!(both.mean_gain().to_bits(), alone.mean_gain().to_bits());
        assert_eq!(both.overhead().to_bits(), alone.overhead().to_bits());
        assert_eq!(both.accuracy().to_bits(), alone.accuracy().to_bits());
    }
}
