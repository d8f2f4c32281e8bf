//! The Hyndman–Khandakar stepwise order search exactly as pmdarima's
//! `_StepwiseFitWrapper` runs it for a non-seasonal model: four starting
//! models, an intercept-free null model, then neighbour moves on `(p, q)`
//! and a final intercept toggle, repeated while a move improves the AIC.

use std::collections::HashMap;

use super::fit::{fit_model, FittedModel};
use super::statespace::ArimaSpec;

/// One model tried by the search.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Order and intercept.
    pub spec: ArimaSpec,
    /// The fitted model, `None` if fitting failed.
    pub fit: Option<FittedModel>,
    /// Information criterion used for ranking (infinity if the fit failed or
    /// was rejected by the root test).
    pub ic: f64,
}

/// Settings of the stepwise search (already clamped by the caller).
#[derive(Debug, Clone, Copy)]
pub struct StepwiseSettings {
    /// Starting AR order.
    pub p: usize,
    /// Differencing order.
    pub d: usize,
    /// Starting MA order.
    pub q: usize,
    /// Largest AR order.
    pub max_p: usize,
    /// Largest MA order.
    pub max_q: usize,
    /// Whether the search starts with an intercept.
    pub with_intercept: bool,
    /// Largest number of models to fit (pmdarima: 100).
    pub max_steps: usize,
    /// Iteration limit of each likelihood optimisation.
    pub maxiter: usize,
}

struct Search<'a> {
    y: &'a [f64],
    d: usize,
    maxiter: usize,
    with_intercept: bool,
    k: usize,
    tried: HashMap<(usize, usize, bool), usize>,
    candidates: Vec<Candidate>,
    best: Option<usize>,
}

impl Search<'_> {
    /// pmdarima's `_do_fit`: fits a new model and reports whether it became
    /// the best one so far.
    fn do_fit(&mut self, p: usize, q: usize, constant: Option<bool>) -> bool {
        let constant = constant.unwrap_or(self.with_intercept);
        if self.tried.contains_key(&(p, q, constant)) {
            return false;
        }
        self.k += 1;
        let spec = ArimaSpec {
            p,
            d: self.d,
            q,
            intercept: constant,
        };
        let fit = fit_model(self.y, spec, self.maxiter);
        let ic = fit.as_ref().map_or(f64::INFINITY, FittedModel::ranked_ic);
        self.tried.insert((p, q, constant), self.candidates.len());
        self.candidates.push(Candidate { spec, fit, ic });
        if ic.is_infinite() || ic.is_nan() {
            return false;
        }
        let idx = self.candidates.len() - 1;
        match self.best {
            None => {
                self.best = Some(idx);
                true
            }
            Some(b) if ic < self.candidates[b].ic => {
                self.best = Some(idx);
                true
            }
            _ => false,
        }
    }
}

/// Runs the stepwise search on `y`; returns every model tried, in order.
pub fn stepwise_search(y: &[f64], s: &StepwiseSettings) -> Vec<Candidate> {
    let mut st = Search {
        y,
        d: s.d,
        maxiter: s.maxiter,
        with_intercept: s.with_intercept,
        k: 0,
        tried: HashMap::new(),
        candidates: Vec::new(),
        best: None,
    };
    let (mut p, mut q) = (s.p, s.q);
    let (max_p, max_q, max_k) = (s.max_p, s.max_q, s.max_steps);

    st.do_fit(p, q, None);
    if st.do_fit(0, 0, None) {
        p = 0;
        q = 0;
    }
    if max_p > 0 && st.do_fit(1, 0, None) {
        p = 1;
        q = 0;
    }
    if max_q > 0 && st.do_fit(0, 1, None) {
        p = 0;
        q = 1;
    }
    if st.with_intercept && st.do_fit(0, 0, Some(false)) {
        p = 0;
        q = 0;
    }

    let mut start_k = 0;
    while start_k < st.k && st.k < max_k {
        start_k = st.k;
        // (the seasonal moves of pmdarima are no-ops without seasonality)
        if p > 0 && st.k < max_k && st.do_fit(p - 1, q, None) {
            p -= 1;
            continue;
        }
        if q > 0 && st.k < max_k && st.do_fit(p, q - 1, None) {
            q -= 1;
            continue;
        }
        if p < max_p && st.k < max_k && st.do_fit(p + 1, q, None) {
            p += 1;
            continue;
        }
        if q < max_q && st.k < max_k && st.do_fit(p, q + 1, None) {
            q += 1;
            continue;
        }
        if q > 0 && p > 0 && st.k < max_k && st.do_fit(p - 1, q - 1, None) {
            q -= 1;
            p -= 1;
            continue;
        }
        if q < max_q && p > 0 && st.k < max_k && st.do_fit(p - 1, q + 1, None) {
            q += 1;
            p -= 1;
            continue;
        }
        if q > 0 && p < max_p && st.k < max_k && st.do_fit(p + 1, q - 1, None) {
            q -= 1;
            p += 1;
            continue;
        }
        if q < max_q && p < max_p && st.k < max_k && st.do_fit(p + 1, q + 1, None) {
            q += 1;
            p += 1;
            continue;
        }
        let toggled = !st.with_intercept;
        if st.k < max_k && st.do_fit(p, q, Some(toggled)) {
            st.with_intercept = toggled;
            continue;
        }
    }
    st.candidates
}

/// Index of the candidate pmdarima returns: the smallest finite information
/// criterion (ties go to the earliest fitted model; pmdarima breaks them by
/// fit time).
pub fn select_best(candidates: &[Candidate]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, c) in candidates.iter().enumerate() {
        if c.fit.is_none() || !c.ic.is_finite() {
            continue;
        }
        match best {
            Some(b) if candidates[b].ic <= c.ic => {}
            _ => best = Some(i),
        }
    }
    best
}
