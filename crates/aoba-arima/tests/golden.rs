//! Agreement with pmdarima / statsmodels on the golden fixture written by
//! `tools/make_arima_fixtures.py` (`tests/fixtures/arima_golden.json`).

use aoba_arima::{
    forecasts_to_beams, kpss_ndiffs, kpss_pvalue, kpss_statistic, loglike, start_params, ArimaSpec,
    AutoArima,
};
use serde_json::Value;
use std::sync::OnceLock;

/// Required fraction of series whose selected order and intercept match.
const MIN_ORDER_AGREEMENT: f64 = 0.95;
/// Forecast tolerance where the order matches: `|ours - pm| <= TOL * max(1, |pm|)`.
const FORECAST_REL_TOL: f64 = 1e-3;
const STEPS: usize = 99;
const Q_BEAMS: usize = 64;

fn fixture() -> &'static Value {
    static FX: OnceLock<Value> = OnceLock::new();
    FX.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/arima_golden.json"
        );
        serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("json")
    })
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn cases() -> &'static [Value] {
    fixture()["cases"].as_array().expect("cases")
}

/// Outcome of one auto_arima comparison.
struct Outcome {
    name: String,
    /// pmdarima's selected model converged (L-BFGS-B stopped on its own
    /// tolerances, not on the 50-iteration cap), so the reference is well
    /// determined.
    converged: bool,
    order_match: bool,
    detail: String,
    forecast_err: Option<f64>,
    beams_equal: Option<bool>,
}

/// Whether the trace entry of pmdarima's selected model reports convergence.
fn pm_selected_converged(pm: &Value) -> bool {
    if pm.get("error").is_some() {
        return true;
    }
    let order = &pm["order"];
    let int = &pm["with_intercept"];
    pm["trace"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| &t["order"] == order && &t["with_intercept"] == int)
        .is_some_and(|t| t["converged"].as_bool().unwrap_or(false))
}

fn compare(variant: &str, seasonal: bool) -> Vec<Outcome> {
    let auto = AutoArima {
        seasonal,
        ..AutoArima::default()
    };
    cases()
        .iter()
        .map(|case| {
            let name = case["name"].as_str().unwrap().to_string();
            let y = f64s(&case["y"]);
            let pm = &case[variant];
            let ours = auto.fit(&y);
            let converged = pm_selected_converged(pm);
            if pm.get("error").is_some() {
                return Outcome {
                    converged,
                    order_match: ours.is_err(),
                    detail: format!(
                        "pmdarima raised; ours: {:?}",
                        ours.as_ref().map(|f| f.order())
                    ),
                    name,
                    forecast_err: None,
                    beams_equal: None,
                };
            }
            let po = f64s(&pm["order"]);
            let pm_order = (po[0] as usize, po[1] as usize, po[2] as usize);
            let pm_int = pm["with_intercept"].as_bool().unwrap();
            let pm_aic = pm["aic"].as_f64().unwrap();
            let fit = match ours {
                Ok(fit) => fit,
                Err(e) => {
                    return Outcome {
                        converged,
                        name,
                        order_match: false,
                        detail: format!("ours failed ({e}); pm {pm_order:?}"),
                        forecast_err: None,
                        beams_equal: None,
                    }
                }
            };
            let order_match = fit.order() == pm_order && fit.with_intercept() == pm_int;
            let detail = format!(
                "ours {:?} int={} aic={:.6}; pm {:?} int={} aic={:.6}",
                fit.order(),
                fit.with_intercept(),
                fit.aic(),
                pm_order,
                pm_int,
                pm_aic
            );
            let (forecast_err, beams_equal) = if order_match {
                let fc = fit.forecast(STEPS);
                let pfc = f64s(&pm["forecast"]);
                let err = fc
                    .iter()
                    .zip(&pfc)
                    .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
                    .fold(0.0, f64::max);
                let last = *y.last().unwrap() as usize;
                let beams = forecasts_to_beams(&fc, Q_BEAMS, last);
                let pbeams: Vec<usize> = pm["beams"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_u64().unwrap() as usize)
                    .collect();
                (Some(err), Some(beams == pbeams))
            } else {
                (None, None)
            };
            Outcome {
                converged,
                name,
                order_match,
                detail,
                forecast_err,
                beams_equal,
            }
        })
        .collect()
}

fn outcomes(seasonal: bool) -> &'static [Outcome] {
    static NS: OnceLock<Vec<Outcome>> = OnceLock::new();
    static S1: OnceLock<Vec<Outcome>> = OnceLock::new();
    if seasonal {
        S1.get_or_init(|| compare("seasonal_m1", true))
    } else {
        NS.get_or_init(|| compare("nonseasonal", false))
    }
}

fn check_orders(seasonal: bool) {
    let out = outcomes(seasonal);
    let matched = out.iter().filter(|o| o.order_match).count();
    let frac = matched as f64 / out.len() as f64;
    println!(
        "seasonal={seasonal}: selected order and intercept match for {matched}/{} series ({:.1}%)",
        out.len(),
        100.0 * frac
    );
    for o in out.iter().filter(|o| !o.order_match) {
        println!("  miss {}: {}", o.name, o.detail);
    }
    assert!(
        frac >= MIN_ORDER_AGREEMENT,
        "order agreement {frac:.3} < {MIN_ORDER_AGREEMENT}"
    );
}

fn check_forecasts(seasonal: bool) {
    let out = outcomes(seasonal);
    let (mut worst_conv, mut worst_other) = (0.0f64, 0.0f64);
    let (mut n_conv, mut n_other) = (0, 0);
    for o in out {
        let Some(err) = o.forecast_err else { continue };
        if o.converged {
            n_conv += 1;
            worst_conv = worst_conv.max(err);
            assert!(
                err <= FORECAST_REL_TOL,
                "{}: forecast relative error {err:.3e} ({})",
                o.name,
                o.detail
            );
        } else {
            n_other += 1;
            worst_other = worst_other.max(err);
            println!(
                "  capped reference {}: forecast relative error {err:.3e}",
                o.name
            );
        }
    }
    println!(
        "seasonal={seasonal}: worst forecast relative error where the order matches: \
         {worst_conv:.3e} over {n_conv} converged references, {worst_other:.3e} over {n_other} \
         references stopped by the 50-iteration cap"
    );
}

fn check_beams(seasonal: bool) {
    let out = outcomes(seasonal);
    let compared: Vec<&Outcome> = out.iter().filter(|o| o.beams_equal.is_some()).collect();
    let differs = |o: &&&Outcome| o.beams_equal == Some(false);
    let bad_conv: Vec<&str> = compared
        .iter()
        .filter(|o| o.converged)
        .filter(differs)
        .map(|o| o.name.as_str())
        .collect();
    let bad_other: Vec<&str> = compared
        .iter()
        .filter(|o| !o.converged)
        .filter(differs)
        .map(|o| o.name.as_str())
        .collect();
    println!(
        "seasonal={seasonal}: 99-step beam sequences identical for {}/{} order-matched series \
         (differing, all with a capped reference: {bad_other:?})",
        compared.len() - bad_conv.len() - bad_other.len(),
        compared.len()
    );
    assert!(
        bad_conv.is_empty(),
        "beam sequences differ for {bad_conv:?}"
    );
}

#[test]
fn ndiffs_match_for_all_series() {
    for case in cases() {
        let y = f64s(&case["y"]);
        let want = case["ndiffs"].as_u64().unwrap() as usize;
        assert_eq!(kpss_ndiffs(&y, 0.05, 2), want, "{}", case["name"]);
    }
}

#[test]
fn kpss_statistics_match_statsmodels_and_pmdarima() {
    for k in fixture()["kpss"].as_array().unwrap() {
        let x = f64s(&k["x"]);
        let lags = k["lags"].as_u64().unwrap() as usize;
        let stat = kpss_statistic(&x, lags);
        let want = k["stat"].as_f64().unwrap();
        assert!(
            (stat - want).abs() <= 1e-10 * want.abs().max(1.0),
            "{}: {stat} vs {want}",
            k["name"]
        );
        let p = kpss_pvalue(stat);
        assert!(
            (p - k["pvalue"].as_f64().unwrap()).abs() < 1e-12,
            "{}",
            k["name"]
        );
        assert_eq!(
            p < 0.05,
            k["should_diff"].as_bool().unwrap(),
            "{}",
            k["name"]
        );
    }
}

#[test]
fn loglike_start_params_and_forecasts_match_statsmodels() {
    let ll = &fixture()["loglike"];
    let y = f64s(&ll["y"]);
    for c in ll["cases"].as_array().unwrap() {
        let o = f64s(&c["order"]);
        let spec = ArimaSpec {
            p: o[0] as usize,
            d: o[1] as usize,
            q: o[2] as usize,
            intercept: c["trend"].as_bool().unwrap(),
        };
        let params = f64s(&c["params"]);
        let llf = loglike(&spec, &params, &y);
        let want = c["llf"].as_f64().unwrap();
        assert!(
            (llf - want).abs() <= 1e-9 * want.abs(),
            "{spec:?}: {llf} vs {want}"
        );
        for (a, b) in start_params(&spec, &y).iter().zip(f64s(&c["start_params"])) {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{spec:?} start: {a} vs {b}"
            );
        }
        let ss = aoba_arima::StateSpace::new(&spec, &params);
        let fc = ss.forecast(&ss.filter(&y).unwrap().state, 10);
        for (a, b) in fc.iter().zip(f64s(&c["forecast10"])) {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{spec:?} forecast: {a} vs {b}"
            );
        }
    }
}

#[test]
fn selected_orders_agree_nonseasonal() {
    check_orders(false);
}

#[test]
fn selected_orders_agree_seasonal_m1() {
    check_orders(true);
}

#[test]
fn forecasts_agree_where_orders_match_nonseasonal() {
    check_forecasts(false);
}

#[test]
fn forecasts_agree_where_orders_match_seasonal_m1() {
    check_forecasts(true);
}

#[test]
fn beams_agree_where_orders_match_nonseasonal() {
    check_beams(false);
}

#[test]
fn beams_agree_where_orders_match_seasonal_m1() {
    check_beams(true);
}

/// pmdarima's own `seasonal=False` result is reproducible: rerun with every
/// starting parameter perturbed by a relative 1e-13 (the noise between two
/// least-squares implementations), it selects the same model and its
/// forecasts move by at most 1e-6 (relative).
fn pm_reproducible(case: &Value) -> bool {
    let (a, b) = (&case["nonseasonal"], &case["nonseasonal_perturbed"]);
    if b.is_null() || a.get("error").is_some() || b.get("error").is_some() {
        return a.get("error").is_some() && b.get("error").is_some();
    }
    if a["order"] != b["order"] || a["with_intercept"] != b["with_intercept"] {
        return false;
    }
    f64s(&a["forecast"])
        .iter()
        .zip(f64s(&b["forecast"]))
        .all(|(x, y)| (x - y).abs() <= 1e-6 * x.abs().max(1.0))
}

#[test]
fn reproducible_references_match_exactly() {
    let out = outcomes(false);
    let mut n = 0;
    let mut failures = Vec::new();
    for (case, o) in cases().iter().zip(out) {
        if !pm_reproducible(case) {
            continue;
        }
        n += 1;
        let ok = o.order_match
            && o.forecast_err.is_none_or(|e| e <= FORECAST_REL_TOL)
            && o.beams_equal != Some(false);
        if !ok {
            failures.push(format!("{}: {}", o.name, o.detail));
        }
    }
    let unstable: Vec<&str> = cases()
        .iter()
        .filter(|c| !pm_reproducible(c))
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    println!(
        "pmdarima reproducible under 1e-13 start perturbations for {n}/{} series; \
         order, forecasts and beams match on {}/{n} of them; not reproducible: {unstable:?}",
        cases().len(),
        n - failures.len()
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
