//! Lockstep evaluation equals one-by-one evaluation on every method of the
//! run: every row of the 1 s table, Fig. 4 and the 4 s table, with untrained
//! native models of every kind in the learned rows (the batching of the engine
//! is what is tested, not the training), on small O1 sets, in the default
//! batches and with every trajectory in one batch. What is compared is what
//! `results.json` takes from the runs (the beams' gains, hits, overheads); a
//! change of the last bit of a probability that moves no beam passes here, and
//! `aoba-predict/tests/native_batch.rs` checks the engine's bits.

use super::lineup::{Lineup, Row};
use super::models::LearnedModels;
use super::ReproduceConfig;
use crate::evaluate::evaluate_in_batches;
use crate::methods::Factory;
use crate::{evaluate_in_order, evaluate_per_trajectory, KpiSummary, RunOrder};
use aoba_channel::{Scene, TraceConfig, Tracer};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_predict::bridge::{protocol_predictor, ModelConfig, ModelKind, ModelRecipe, Preset};
use aoba_predict::Network;
use aoba_protocol::{CandidateStrategy, Metrics};
use std::sync::Arc;

/// Untrained native models of every recipe the run uses.
struct Untrained;

fn factory(recipe: ModelRecipe, seed: u64) -> Factory {
    let native = match recipe.config() {
        ModelConfig::OdeLstm(c) => Network::init(&c, seed).unwrap().native(),
        ModelConfig::Lstm(c) => Network::init(&c, seed).unwrap().native(),
    }
    .unwrap();
    let view = recipe.view();
    let name = recipe.describe();
    Arc::new(move || Box::new(protocol_predictor(native.clone(), view, name.clone()).batched()))
}

impl LearnedModels for Untrained {
    fn tracking(&self, strategy: CandidateStrategy) -> Option<Factory> {
        let recipe = ModelRecipe::new(ModelKind::Track, Preset::Refined).with_strategy(strategy);
        Some(factory(recipe, 1))
    }
    fn scanning(&self) -> Option<Factory> {
        Some(factory(
            ModelRecipe::new(ModelKind::Scan, Preset::Refined),
            2,
        ))
    }
    fn lstm(&self) -> Option<Factory> {
        Some(factory(
            ModelRecipe::new(ModelKind::Lstm, Preset::Refined),
            3,
        ))
    }
    fn lstm_tracking(&self) -> Option<Factory> {
        Some(factory(
            ModelRecipe::new(ModelKind::LstmTrack, Preset::Refined),
            4,
        ))
    }
    fn paper_tracking(&self) -> Option<Factory> {
        Some(factory(
            ModelRecipe::new(ModelKind::Track, Preset::Paper),
            5,
        ))
    }
    fn describe(&self) -> Vec<String> {
        Vec::new()
    }
}

fn set(kind: DatasetKind, trajectories: usize) -> Dataset {
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    let mut spec = DatasetSpec::new(kind, 20.0, 11);
    spec.trajectories = trajectories;
    let gen = DatasetGenerator::new(spec, tracer, scene.user_grid.clone().unwrap()).unwrap();
    gen.generate(&|_| {}).unwrap()
}

/// Every number `results.json` takes from a method's runs, as bits.
fn key(parts: &[Metrics]) -> Vec<Vec<u64>> {
    parts
        .iter()
        .map(|x| {
            let k = KpiSummary::of(x);
            let mut v = vec![
                x.mean_gain().to_bits(),
                x.accuracy().to_bits(),
                x.overhead().to_bits(),
                x.spectral_efficiency().to_bits(),
                k.bpd_mean_db.to_bits(),
                k.dba.to_bits(),
            ];
            v.extend(k.top_k_accuracy.iter().map(|a| a.to_bits()));
            v.extend(x.gain_per_instant().iter().map(|a| a.to_bits()));
            v
        })
        .collect()
}

fn same(rows: &[Row], set: &Dataset) -> usize {
    for row in rows {
        let m = row.method();
        let alone = evaluate_in_order(m, set, 5, RunOrder::OneByOne).unwrap();
        // The default batches, and every trajectory in one batch (so that the
        // engine's groups of users are full: 8 on AVX-512, 4 on AVX2).
        let default = evaluate_per_trajectory(m, set, 5).unwrap();
        let one_batch = evaluate_in_batches(m, set, 5, set.samples.len()).unwrap();
        for (how, lockstep) in [("default batches", default), ("one batch", one_batch)] {
            assert_eq!(lockstep.len(), set.samples.len(), "{}", m.name);
            assert!(
                key(&lockstep) == key(&alone),
                "{} ({how}): lockstep and one-by-one runs differ",
                m.name
            );
        }
    }
    rows.len()
}

#[test]
fn lockstep_batches_give_every_method_its_one_by_one_numbers_bit_for_bit() {
    let cfg = ReproduceConfig::quick();
    let models = Untrained;
    let lineup = Lineup::new(&cfg, &models).unwrap();
    // Eleven trajectories: in one batch, a full group of 8 users and one of 3.
    let one_second = set(DatasetKind::Test, 11);
    let mut rows = lineup.one_second();
    for st in [
        CandidateStrategy::Even,
        CandidateStrategy::Uneven { j0: 2 },
        CandidateStrategy::Interleaved,
    ] {
        rows.extend(lineup.candidates(st));
    }
    let learned = rows.iter().filter(|r| r.learned).count();
    assert!(learned >= 8, "{learned} learned rows");
    let compared = same(&rows, &one_second);
    // The 4 s rows (switching rules over 40 periods).
    let long = set(DatasetKind::Long, 9);
    let compared = compared + same(&lineup.long(), &long);
    assert!(compared >= 30, "{compared} rows");
}
