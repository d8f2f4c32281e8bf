//! Run a method over every trajectory of a data set through the protocol, and
//! reduce the runs against ground truth: the accumulated [`Metrics`], or the
//! mean normalised gain of each period. The trajectories run in lockstep, in
//! batches spread over the threads (a learned model then runs each period's
//! users as one batch); [`RunOrder::OneByOne`] runs them one at a time, the
//! reference that gives the same numbers.

use crate::methods::Method;
use anyhow::Result;
use aoba_dataset::Dataset;
use aoba_protocol::{
    lockstep_predictor, BeamAligner, Genie, LockstepAligner, Metrics, RunRecord, SampleEnvironment,
    SampleGenie,
};
use rayon::prelude::*;

/// How the trajectories of a set go through the protocol; both give the same
/// numbers, to the bit, when a method's factory makes independent predictors.
/// One whose instances share a state (a predictor written in Python: one
/// object for every trajectory) needs `OneByOne`, where each trajectory runs
/// whole before the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RunOrder {
    /// In lockstep batches spread over the threads (the default).
    #[default]
    Lockstep,
    /// One at a time through [`BeamAligner`], each with its own predictor: the
    /// reference.
    OneByOne,
}

/// The most trajectories of one lockstep batch.
const MAX_BATCH: usize = 64;

/// Run `method` on every trajectory of `set` (`seed` drives the
/// power-measurement noise) and return `reduce` of each run and its ground
/// truth, in trajectory order, run in `order`. A method
/// that cannot run as made is refused before the first trajectory
/// ([`Method::check`]).
fn each_run<T: Send>(
    method: &Method,
    set: &Dataset,
    seed: u64,
    order: RunOrder,
    reduce: impl Fn(&RunRecord, &SampleGenie) -> T + Sync,
) -> Result<Vec<T>> {
    method.check(set.spec.beams)?;
    let genie_needed = method.uses_genie();
    if order == RunOrder::OneByOne {
        return set
            .samples
            .par_iter()
            .map(|s| -> Result<T> {
                let mut predictor = (method.factory)();
                let mut env = SampleEnvironment::new(s, seed);
                let genie = SampleGenie(s);
                let g: Option<&dyn Genie> = if genie_needed { Some(&genie) } else { None };
                let run = BeamAligner::new(method.aligner.clone(), predictor.as_mut())
                    .run(&mut env, g)?;
                Ok(reduce(&run, &genie))
            })
            .collect();
    }
    // Batches small enough that every thread gets a few, large enough for the
    // engine's products; a trajectory's record does not depend on its batch.
    let threads = rayon::current_num_threads().max(1);
    let batch = set.samples.len().div_ceil(4 * threads).clamp(1, MAX_BATCH);
    in_batches(method, set, seed, batch, reduce)
}

/// The lockstep runs of [`each_run`] in batches of `batch` trajectories (the
/// last one smaller), spread over the threads; `method` already checked.
fn in_batches<T: Send>(
    method: &Method,
    set: &Dataset,
    seed: u64,
    batch: usize,
    reduce: impl Fn(&RunRecord, &SampleGenie) -> T + Sync,
) -> Result<Vec<T>> {
    let genie_needed = method.uses_genie();
    let parts: Vec<Vec<T>> = set
        .samples
        .par_chunks(batch)
        .map(|chunk| -> Result<Vec<T>> {
            let factory = method.factory.clone();
            let mut predictor = lockstep_predictor(move || factory());
            let mut envs: Vec<SampleEnvironment> = chunk
                .iter()
                .map(|s| SampleEnvironment::new(s, seed))
                .collect();
            let truths: Vec<SampleGenie> = chunk.iter().map(SampleGenie).collect();
            let genies: Vec<&dyn Genie> = if genie_needed {
                truths.iter().map(|g| g as &dyn Genie).collect()
            } else {
                Vec::new()
            };
            let runs = LockstepAligner::new(method.aligner.clone(), predictor.as_mut())
                .run(&mut envs, &genies)?;
            Ok(runs
                .iter()
                .zip(&truths)
                .map(|(r, g)| reduce(r, g))
                .collect())
        })
        .collect::<Result<_>>()?;
    Ok(parts.into_iter().flatten().collect())
}

/// Metrics of `method` on `set`; `seed` drives the power-measurement noise.
pub fn evaluate(method: &Method, set: &Dataset, seed: u64) -> Result<Metrics> {
    Ok(merge_all(&evaluate_per_trajectory(method, set, seed)?))
}

/// The [`Metrics`] of `method` on each trajectory of `set`, in the set's order
/// (`seed` as in [`evaluate`]); [`merge_all`] of them is [`evaluate`]'s, to the bit.
pub fn evaluate_per_trajectory(method: &Method, set: &Dataset, seed: u64) -> Result<Vec<Metrics>> {
    evaluate_in_order(method, set, seed, RunOrder::Lockstep)
}

/// [`evaluate_per_trajectory`] with the trajectories run in `order`.
pub fn evaluate_in_order(
    method: &Method,
    set: &Dataset,
    seed: u64,
    order: RunOrder,
) -> Result<Vec<Metrics>> {
    each_run(method, set, seed, order, metrics_of)
}

fn metrics_of(run: &RunRecord, genie: &SampleGenie) -> Metrics {
    let mut m = Metrics::default();
    m.add(run, genie);
    m
}

/// [`evaluate_per_trajectory`] in lockstep batches of exactly `batch`
/// trajectories (the last one smaller), whatever the thread count: the tests'
/// way to put many users in one batch on a small set.
#[cfg(test)]
pub(crate) fn evaluate_in_batches(
    method: &Method,
    set: &Dataset,
    seed: u64,
    batch: usize,
) -> Result<Vec<Metrics>> {
    method.check(set.spec.beams)?;
    in_batches(method, set, seed, batch.max(1), metrics_of)
}

/// `parts` merged in order into one accumulator.
pub fn merge_all(parts: &[Metrics]) -> Metrics {
    let mut total = Metrics::default();
    for p in parts {
        total.merge(p);
    }
    total
}

/// Mean normalised gain of each period of `method` on `set` (averaged over
/// the period's instants and the trajectories); `seed` as in [`evaluate`].
pub fn gain_per_period(method: &Method, set: &Dataset, seed: u64) -> Result<Vec<f64>> {
    gain_per_period_in_order(method, set, seed, RunOrder::Lockstep)
}

/// [`gain_per_period`] with the trajectories run in `order`.
pub fn gain_per_period_in_order(
    method: &Method,
    set: &Dataset,
    seed: u64,
    order: RunOrder,
) -> Result<Vec<f64>> {
    // Per run, the gains of each period's instants; summed below in
    // trajectory, then instant order.
    let runs = each_run(method, set, seed, order, instant_gains)?;
    Ok(mean_per_period(&runs, set.spec.periods))
}

/// [`evaluate_in_order`] and [`gain_per_period_in_order`] from the same runs
/// (one evaluation instead of two), with the same numbers as each.
pub fn evaluate_with_periods_in_order(
    method: &Method,
    set: &Dataset,
    seed: u64,
    order: RunOrder,
) -> Result<(Vec<Metrics>, Vec<f64>)> {
    let both = each_run(method, set, seed, order, |run, genie| {
        (metrics_of(run, genie), instant_gains(run, genie))
    })?;
    let (metrics, gains): (Vec<Metrics>, Vec<_>) = both.into_iter().unzip();
    Ok((metrics, mean_per_period(&gains, set.spec.periods)))
}

/// The normalised gain of every instant of every period of `run`.
fn instant_gains(run: &RunRecord, genie: &SampleGenie) -> Vec<Vec<f64>> {
    run.periods
        .iter()
        .enumerate()
        .map(|(n, per)| {
            per.beams
                .iter()
                .enumerate()
                .map(|(k, &b)| genie.normalized_gain(n, k, b))
                .collect::<Vec<f64>>()
        })
        .collect()
}

/// The mean over runs and instants of each of `periods` periods, summed in
/// trajectory, then instant order.
fn mean_per_period(runs: &[Vec<Vec<f64>>], periods: usize) -> Vec<f64> {
    let mut sums = vec![0.0; periods];
    let mut count = vec![0usize; periods];
    for run in runs {
        for (n, gains) in run.iter().enumerate() {
            for g in gains {
                sums[n] += g;
                count[n] += 1;
            }
        }
    }
    sums.iter()
        .zip(&count)
        .map(|(s, &c)| s / c.max(1) as f64)
        .collect()
}
