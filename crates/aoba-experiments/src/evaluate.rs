//! Run a method over every trajectory of a data set (in parallel) through
//! the protocol, and reduce the runs against ground truth: the accumulated
//! [`Metrics`], or the mean normalised gain of each period.

use crate::methods::Method;
use anyhow::Result;
use aoba_dataset::Dataset;
use aoba_protocol::{BeamAligner, Genie, Metrics, RunRecord, SampleEnvironment, SampleGenie};
use rayon::prelude::*;

/// Run `method` on every trajectory of `set` (in parallel; `seed` drives the
/// power-measurement noise) and return `reduce` of each run and its ground
/// truth, in trajectory order. A method that cannot run as made is refused
/// before the first trajectory ([`Method::check`]).
fn each_run<T: Send>(
    method: &Method,
    set: &Dataset,
    seed: u64,
    reduce: impl Fn(&RunRecord, &SampleGenie) -> T + Sync,
) -> Result<Vec<T>> {
    method.check(set.spec.beams)?;
    let genie_needed = method.uses_genie();
    set.samples
        .par_iter()
        .map(|s| -> Result<T> {
            let mut predictor = (method.factory)();
            let mut env = SampleEnvironment::new(s, seed);
            let genie = SampleGenie(s);
            let g: Option<&dyn Genie> = if genie_needed { Some(&genie) } else { None };
            let run =
                BeamAligner::new(method.aligner.clone(), predictor.as_mut()).run(&mut env, g)?;
            Ok(reduce(&run, &genie))
        })
        .collect()
}

/// Metrics of `method` on `set`; `seed` drives the power-measurement noise.
pub fn evaluate(method: &Method, set: &Dataset, seed: u64) -> Result<Metrics> {
    Ok(merge_all(&evaluate_per_trajectory(method, set, seed)?))
}

/// The [`Metrics`] of `method` on each trajectory of `set`, in the set's order
/// (`seed` as in [`evaluate`]); [`merge_all`] of them is [`evaluate`]'s, to the bit.
pub fn evaluate_per_trajectory(method: &Method, set: &Dataset, seed: u64) -> Result<Vec<Metrics>> {
    each_run(method, set, seed, |run, genie| {
        let mut m = Metrics::default();
        m.add(run, genie);
        m
    })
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
    // Per run, the gains of each period's instants; summed below in
    // trajectory, then instant order.
    let runs = each_run(method, set, seed, |run, genie| {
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
            .collect::<Vec<_>>()
    })?;
    let p = set.spec.periods;
    let mut sums = vec![0.0; p];
    let mut count = vec![0usize; p];
    for run in &runs {
        for (n, gains) in run.iter().enumerate() {
            for g in gains {
                sums[n] += g;
                count[n] += 1;
            }
        }
    }
    Ok(sums
        .iter()
        .zip(&count)
        .map(|(s, &c)| s / c.max(1) as f64)
        .collect())
}
