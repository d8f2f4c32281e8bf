//! Run a method over every trajectory of a data set (in parallel) through
//! the protocol and accumulate the metrics against ground truth.

use crate::methods::Method;
use anyhow::Result;
use aoba_dataset::Dataset;
use aoba_protocol::{BeamAligner, Genie, Metrics, SampleEnvironment, SampleGenie};
use rayon::prelude::*;

/// Metrics of `method` on `set`; `seed` drives the power-measurement noise.
pub fn evaluate(method: &Method, set: &Dataset, seed: u64) -> Result<Metrics> {
    let genie_needed = method.uses_genie();
    let parts: Vec<Metrics> = set
        .samples
        .par_iter()
        .map(|s| -> Result<Metrics> {
            let mut predictor = (method.factory)();
            let mut env = SampleEnvironment::new(s, seed);
            let genie = SampleGenie(s);
            let g: Option<&dyn Genie> = if genie_needed { Some(&genie) } else { None };
            let run =
                BeamAligner::new(method.aligner.clone(), predictor.as_mut()).run(&mut env, g)?;
            let mut m = Metrics::default();
            m.add(&run, &genie);
            Ok(m)
        })
        .collect::<Result<_>>()?;
    let mut total = Metrics::default();
    for p in &parts {
        total.merge(p);
    }
    Ok(total)
}
