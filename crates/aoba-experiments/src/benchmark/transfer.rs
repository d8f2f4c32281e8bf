//! The learned models of one suite with, beside them, the tracker trained on
//! another suite's data ([`LearnedModels::transfer_tracking`]), seed by seed.

use crate::methods::Factory;
use crate::reproduce::LearnedModels;
use anyhow::{bail, Result};
use aoba_protocol::CandidateStrategy;

const UNEVEN: CandidateStrategy = aoba_protocol::PAPER_STRATEGY;

/// `own`'s models, plus `other`'s uneven tracker as the transfer row.
pub(super) struct Transfer<'a> {
    own: &'a dyn LearnedModels,
    other: &'a dyn LearnedModels,
    label: String,
    /// Seeds 1.. (each without further seeds).
    rest: Vec<Transfer<'a>>,
}

impl<'a> Transfer<'a> {
    /// Pair `own` and `other` seed by seed; both must have the same seeds.
    pub(super) fn new(
        own: &'a dyn LearnedModels,
        other: &'a dyn LearnedModels,
        label: &str,
    ) -> Result<Self> {
        if own.seeds() != other.seeds() {
            bail!(
                "the transferred models have {} seeds, this suite's {}",
                other.seeds(),
                own.seeds()
            );
        }
        let mut rest = Vec::new();
        for k in 1..own.seeds() {
            match (own.seed(k), other.seed(k)) {
                (Some(o), Some(t)) => rest.push(Transfer {
                    own: o,
                    other: t,
                    label: label.into(),
                    rest: Vec::new(),
                }),
                _ => bail!("seed {k} is missing from the models"),
            }
        }
        Ok(Self {
            own,
            other,
            label: label.into(),
            rest,
        })
    }
}

impl LearnedModels for Transfer<'_> {
    fn tracking(&self, s: CandidateStrategy) -> Option<Factory> {
        self.own.tracking(s)
    }
    fn scanning(&self) -> Option<Factory> {
        self.own.scanning()
    }
    fn lstm(&self) -> Option<Factory> {
        self.own.lstm()
    }
    fn lstm_tracking(&self) -> Option<Factory> {
        self.own.lstm_tracking()
    }
    fn paper_tracking(&self) -> Option<Factory> {
        self.own.paper_tracking()
    }
    fn transfer_tracking(&self) -> Option<(String, Factory)> {
        Some((self.label.clone(), self.other.tracking(UNEVEN)?))
    }
    fn describe(&self) -> Vec<String> {
        let mut d = self.own.describe();
        d.push(format!(
            "transfer row: the uneven tracking ODE-LSTM trained on {}",
            self.label
        ));
        d
    }
    fn seeds(&self) -> usize {
        1 + self.rest.len()
    }
    fn seed(&self, k: usize) -> Option<&dyn LearnedModels> {
        k.checked_sub(1)
            .and_then(|i| self.rest.get(i))
            .map(|t| t as &dyn LearnedModels)
    }
}
