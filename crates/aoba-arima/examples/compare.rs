//! Development aid: compares every candidate fit and every auto_arima result
//! with a golden fixture and prints the differences.
//!
//! `cargo run --release --example compare -- [FIXTURE] [CASE-FILTER]`

use aoba_arima::{fit_model, kpss_ndiffs, loglike, start_params, ArimaSpec, AutoArima};
use serde_json::Value;

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .cloned()
        .unwrap_or("tests/fixtures/arima_golden.json".into());
    let filter = args.get(2).cloned().unwrap_or_default();
    let fx: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let ll = &fx["loglike"];
    let y = f64s(&ll["y"]);
    for c in ll["cases"].as_array().unwrap() {
        let o = f64s(&c["order"]);
        let spec = ArimaSpec {
            p: o[0] as usize,
            d: o[1] as usize,
            q: o[2] as usize,
            intercept: c["trend"].as_bool().unwrap(),
        };
        let l = loglike(&spec, &f64s(&c["params"]), &y);
        let sp = start_params(&spec, &y);
        println!(
            "loglike {:?}: ours {l:.12} sm {:.12} | start ours {:?} sm {:?}",
            o,
            c["llf"].as_f64().unwrap(),
            sp,
            f64s(&c["start_params"])
        );
    }
    let mut n_cand = 0;
    let mut n_cand_ok = 0;
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        if !name.contains(&filter) {
            continue;
        }
        let y = f64s(&case["y"]);
        let nd = kpss_ndiffs(&y, 0.05, 2);
        let r = &case["nonseasonal"];
        println!(
            "== {name} n={} ndiffs ours {nd} pm {}",
            y.len(),
            case["ndiffs"]
        );
        for t in r["trace"].as_array().unwrap() {
            let o = f64s(&t["order"]);
            let spec = ArimaSpec {
                p: o[0] as usize,
                d: o[1] as usize,
                q: o[2] as usize,
                intercept: t["with_intercept"].as_bool().unwrap(),
            };
            let fit = fit_model(&y, spec, 50);
            let pm_ic = t["ic"].as_f64().unwrap_or(f64::INFINITY);
            let pm_aic = t["aic"].as_f64().unwrap_or(f64::NAN);
            n_cand += 1;
            match fit {
                Some(f) => {
                    let ic = f.ranked_ic();
                    let ok = (ic.is_infinite() && pm_ic.is_infinite())
                        || (ic - pm_ic).abs() < 1e-6 * pm_ic.abs().max(1.0);
                    if ok {
                        n_cand_ok += 1;
                    }
                    let sp = start_params(&spec, &y);
                    println!("  {} {:?} int={} ic ours {:.6} pm {:.6} aic ours {:.6} pm {:.6} it {} pm {} {}",
                        if ok { "ok " } else { "BAD" }, o, spec.intercept, ic, pm_ic, f.aic, pm_aic, f.iterations, t["iterations"],
                        if ok { String::new() } else { format!("\n      params ours {:?}\n      params pm   {:?}\n      start ours {:?}\n      start pm   {:?}", f.params, f64s(&t["params"]), sp, t.get("start_params").map(f64s).unwrap_or_default()) });
                }
                None => println!("  ERR {:?} int={} pm ic {}", o, spec.intercept, pm_ic),
            }
        }
        match AutoArima::default().fit(&y) {
            Ok(fit) => {
                let po = f64s(&r["order"]);
                let pmo = (po[0] as usize, po[1] as usize, po[2] as usize);
                let fc = fit.forecast(99);
                let pfc = f64s(&r["forecast"]);
                let maxd = fc
                    .iter()
                    .zip(&pfc)
                    .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
                    .fold(0.0, f64::max);
                println!("  RESULT {} ours {:?} int={} aic {:.6} | pm {:?} int={} aic {:.6} | fc maxreldiff {:.2e}",
                    if fit.order() == pmo && fit.with_intercept() == r["with_intercept"].as_bool().unwrap() { "MATCH" } else { "MISMATCH" },
                    fit.order(), fit.with_intercept(), fit.aic(), pmo, r["with_intercept"], r["aic"].as_f64().unwrap(), maxd);
            }
            Err(e) => println!("  RESULT ours error {e} | pm {:?}", r.get("order")),
        }
    }
    println!("candidates matching: {n_cand_ok}/{n_cand}");
}
