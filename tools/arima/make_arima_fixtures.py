#!/usr/bin/env python3
"""Generate golden fixtures for the Rust `aoba-arima` crate from pmdarima.

The Rust crate reimplements the ARIMA baseline of the paper: pmdarima's
``auto_arima`` (non-seasonal, stepwise, ``max_p = max_q = 5``) on a short
series of best-beam indices, followed by a 99-step forecast that is clipped
to ``[0, Q - 1]`` and rounded.  This script runs the reference implementation
on a fixed, seeded set of series and writes everything the Rust integration
tests compare against to ``tests/fixtures/arima_golden.json``.

Usage (from the crate root)::

    python3 -m venv .venv && .venv/bin/pip install pmdarima statsmodels numpy
    .venv/bin/python tools/arima/make_arima_fixtures.py [--out PATH] [--quick]

The package versions used are recorded in the fixture (``versions``); rerun
the script when upgrading pmdarima/statsmodels/scipy/numpy and check the
agreement numbers in the README again.

For every series the fixture stores, for both ``seasonal=False`` (the
default of the Rust ``AutoArima``) and pmdarima's own default
``seasonal=True`` with ``m=1`` (which only changes the intercept rule):

* the input, ``ndiffs`` (KPSS, alpha 0.05, max_d 2), the selected order,
  whether an intercept was used, the AIC and the fitted parameters;
* the 99-step forecast as raw floats and as beams (``np.clip`` then
  ``np.round``, i.e. round-half-to-even);
* the ``seasonal=False`` result once more with every starting parameter
  perturbed by a relative ``1e-13`` (``nonseasonal_perturbed``), which tells
  the tests which reference results are well determined;
* a trace of every candidate model the stepwise search fitted (order,
  intercept, information criterion after pmdarima's root test, parameters,
  log-likelihood and optimizer iterations), which is what makes misses
  diagnosable.

It also stores a few stand-alone checks: KPSS statistics (statsmodels'
``kpss`` with the lag pmdarima uses) and p-values (pmdarima's ``KPSSTest``),
and statsmodels SARIMAX log-likelihoods at fixed parameters.
"""

import argparse
import json
import os
import platform
import sys
import time
import warnings

import numpy as np

Q_BEAMS = 64
STEPS = 99
MAX_P = 5
MAX_Q = 5


def _versions():
    import pmdarima
    import scipy
    import sklearn
    import statsmodels

    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "statsmodels": statsmodels.__version__,
        "pmdarima": pmdarima.__version__,
        "scikit-learn": sklearn.__version__,
    }


# ---------------------------------------------------------------------------
# Series generation (seeded)
# ---------------------------------------------------------------------------

def _clip_beams(x):
    return np.clip(np.round(x), 0, Q_BEAMS - 1).astype(int)


def make_series(rng):
    """Return a list of (name, list-of-floats) pairs."""
    out = []

    def add(name, x):
        out.append((name, [float(v) for v in x]))

    # Random walks of beam indices with drift.
    for i in range(10):
        n = 10 if i < 6 else 40
        start = rng.integers(5, 58)
        drift = rng.choice([-1.0, -0.5, 0.0, 0.5, 1.0])
        steps = rng.integers(-1, 2, size=n - 1) + drift * (rng.random(n - 1) < 0.5)
        x = np.concatenate([[start], start + np.cumsum(steps)])
        add(f"rw_drift_{i}", _clip_beams(x))

    # Realistic beam tracks: slowly increasing integer sequences with repeats.
    for i in range(12):
        n = 10 if i < 8 else 40
        start = rng.integers(0, 40)
        inc = (rng.random(n - 1) < rng.uniform(0.2, 0.6)).astype(int)
        if i % 4 == 3:
            inc = inc * rng.integers(1, 3, size=n - 1)
        x = np.concatenate([[start], start + np.cumsum(inc)])
        add(f"track_up_{i}", _clip_beams(x))

    # Decreasing tracks and tracks with a hand-over jump.
    for i in range(4):
        n = 10 if i < 3 else 40
        start = rng.integers(20, 63)
        dec = (rng.random(n - 1) < 0.4).astype(int)
        x = np.concatenate([[start], start - np.cumsum(dec)])
        add(f"track_down_{i}", _clip_beams(x))
    for i in range(3):
        n = 10
        a = rng.integers(5, 30)
        b = a + rng.integers(8, 25)
        k = rng.integers(3, 8)
        x = np.r_[np.full(k, a), np.full(n - k, b)] + (rng.random(n) < 0.3)
        add(f"track_jump_{i}", _clip_beams(x))

    # Constant series.
    for v, n in ((0, 10), (17, 10), (63, 10), (31, 40), (8, 5)):
        add(f"constant_{v}_{n}", [v] * n)

    # Series with two or three distinct values.
    for i in range(8):
        n = 10 if i < 6 else 40
        base = rng.integers(1, 60)
        vals = base + rng.choice([0, 1] if i % 2 == 0 else [-1, 0, 1],
                                 size=n, p=None)
        if i == 0:
            vals = np.full(n, base)
            vals[-1] = base + 1
        if i == 1:
            vals = base + (np.arange(n) % 2)
        add(f"few_values_{i}", _clip_beams(vals))

    # Noisy AR(1): raw floats and rounded to beams.
    for i in range(8):
        n = 10 if i < 4 else 40
        phi = rng.uniform(0.3, 0.9)
        mu = rng.uniform(10, 50)
        x = np.empty(n)
        x[0] = mu + rng.normal(0, 2)
        for t in range(1, n):
            x[t] = mu + phi * (x[t - 1] - mu) + rng.normal(0, 2)
        if i % 2 == 0:
            add(f"ar1_float_{i}", np.round(x, 6))
        else:
            add(f"ar1_beams_{i}", _clip_beams(x))

    # Short series (with two points pmdarima raises an uncaught IndexError
    # from statsmodels' starting values; the fixture records the error).
    add("short_1", [float(rng.integers(0, 64))])
    add("short_2", [17, 18])
    for n in (3, 4, 5, 6, 7, 8, 9):
        start = rng.integers(10, 50)
        x = start + np.cumsum(rng.integers(-1, 2, size=n))
        add(f"short_{n}", _clip_beams(x))

    # A pure linear ramp (constant first difference) and a few extras.
    add("ramp_10", np.arange(10) + 3)
    add("ramp_40", np.arange(40) // 2 + 1)
    add("zigzag_10", [10, 12, 11, 13, 12, 14, 13, 15, 14, 16])
    add("random_uniform_10", rng.integers(0, 64, size=10))
    return out


# ---------------------------------------------------------------------------
# Running pmdarima with a trace of candidate fits
# ---------------------------------------------------------------------------

def _finite(x):
    x = float(x)
    return x if np.isfinite(x) else None


class perturbed_start_params:
    """Context manager multiplying every SARIMAX starting parameter by
    ``1 + 1e-13 * N(0, 1)`` (seeded).

    This is the size of the floating-point noise between two correct
    implementations of the least-squares starting values (different SVD
    routines), so a second pmdarima run under it measures how well the
    reference result itself is determined: stepwise searches whose
    candidates hit the 50-iteration limit on flat likelihoods can end
    elsewhere.
    """

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)

    def __enter__(self):
        from statsmodels.tsa.statespace.sarimax import SARIMAX

        self.cls = SARIMAX
        self.orig = SARIMAX.start_params
        rng, orig = self.rng, self.orig

        def start_params(model):
            sp = np.asarray(orig.fget(model), dtype=float)
            return sp * (1.0 + 1e-13 * rng.standard_normal(sp.shape))

        SARIMAX.start_params = property(start_params)
        return self

    def __exit__(self, *exc):
        self.cls.start_params = self.orig
        return False


def run_auto_arima(y, seasonal):
    import pmdarima as pm
    from pmdarima.arima import _auto_solvers as solvers

    trace = []
    original = solvers._fit_candidate_model

    def recording(*args, **kwargs):
        fit, fit_time, ic = original(*args, **kwargs)
        rec = {
            "order": list(kwargs["order"]),
            "with_intercept": bool(kwargs["with_intercept"]),
            "ic": _finite(ic),
        }
        res = getattr(fit, "arima_res_", None)
        if res is None:
            rec["error"] = True
        else:
            rec["params"] = [float(v) for v in res.params]
            rec["llf"] = _finite(res.llf)
            rec["aic"] = _finite(res.aic)
            rv = res.mle_retvals or {}
            rec["iterations"] = int(rv.get("iterations", -1))
            rec["converged"] = bool(rv.get("converged", False))
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    rec["start_params"] = [float(v)
                                           for v in res.model.start_params]
            except Exception:  # pragma: no cover - diagnostics only
                pass
        trace.append(rec)
        return fit, fit_time, ic

    solvers._fit_candidate_model = recording
    try:
        t0 = time.time()
        model = pm.auto_arima(
            np.asarray(y, dtype=float),
            max_p=MAX_P,
            max_q=MAX_Q,
            seasonal=seasonal,
            suppress_warnings=True,
            error_action="ignore",
        )
        elapsed = time.time() - t0
    except Exception as exc:  # pmdarima raises for hopeless inputs
        return {"error": f"{type(exc).__name__}: {exc}", "trace": trace}
    finally:
        solvers._fit_candidate_model = original

    fc = np.asarray(model.predict(n_periods=STEPS), dtype=float)
    beams = np.round(np.clip(fc, 0, Q_BEAMS - 1)).astype(int)
    return {
        "order": list(model.order),
        "with_intercept": bool(model.with_intercept),
        "aic": float(model.aic()),
        "params": [float(v) for v in model.arima_res_.params],
        "forecast": [float(v) for v in fc],
        "beams": [int(v) for v in beams],
        "seconds": elapsed,
        "trace": trace,
    }


# ---------------------------------------------------------------------------
# Stand-alone checks
# ---------------------------------------------------------------------------

def kpss_checks(series):
    from pmdarima.arima.stationarity import KPSSTest
    from statsmodels.tsa.stattools import kpss

    out = []
    for name, x in series:
        x = np.asarray(x, dtype=float)
        if len(x) < 3 or np.all(x == x[0]):
            continue
        lags = int(np.trunc(4 * (len(x) / 100.0) ** 0.25))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            stat = kpss(x, regression="c", nlags=lags)[0]
        pval, should = KPSSTest(alpha=0.05).should_diff(x)
        out.append({"name": name, "x": [float(v) for v in x], "lags": lags,
                    "stat": float(stat), "pvalue": float(pval),
                    "should_diff": bool(should)})
    return out


def loglike_checks():
    import statsmodels.api as sm

    rng = np.random.default_rng(7)
    y = np.round(20 + np.cumsum(rng.normal(0, 1, size=25)), 3)
    cases = [
        ((1, 0, 0), "c", [2.0, 0.7, 1.3]),
        ((0, 0, 1), "c", [20.0, 0.4, 2.0]),
        ((2, 0, 1), None, [0.5, 0.3, -0.2, 1.5]),
        ((1, 1, 1), None, [0.3, 0.2, 0.8]),
        ((0, 1, 2), "c", [0.1, -0.3, 0.25, 0.9]),
        ((2, 2, 0), None, [-0.4, -0.2, 1.1]),
        ((0, 1, 0), None, [1.0]),
        ((3, 0, 2), "c", [1.5, 0.5, -0.2, 0.1, 0.3, 0.2, 1.7]),
    ]
    out = []
    for order, trend, params in cases:
        mod = sm.tsa.statespace.SARIMAX(y, order=order, trend=trend)
        llf = mod.loglike(np.asarray(params))
        res = mod.filter(np.asarray(params))
        fc = res.get_prediction(start=len(y), end=len(y) + 9).predicted_mean
        out.append({"order": list(order), "trend": trend is not None,
                    "params": params, "llf": float(llf),
                    "start_params": [float(v) for v in mod.start_params],
                    "forecast10": [float(v) for v in fc]})
    return {"y": [float(v) for v in y], "cases": out}


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    default_out = os.path.join(here, "..", "..", "crates", "aoba-arima", "tests",
                               "fixtures", "arima_golden.json")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=default_out)
    ap.add_argument("--quick", action="store_true",
                    help="only the first 5 series (for smoke tests)")
    ap.add_argument("--seed", type=int, default=20240611)
    args = ap.parse_args(argv)

    warnings.simplefilter("ignore")
    rng = np.random.default_rng(args.seed)
    series = make_series(rng)
    if args.quick:
        series = series[:5]

    from pmdarima.arima import ndiffs

    cases = []
    for i, (name, y) in enumerate(series):
        t0 = time.time()
        yy = np.asarray(y, dtype=float)
        try:
            nd = int(ndiffs(yy, test="kpss", alpha=0.05, max_d=2))
        except Exception as exc:  # pragma: no cover - not expected
            nd = None
            print(f"ndiffs failed on {name}: {exc}", file=sys.stderr)
        case = {
            "name": name,
            "y": y,
            "ndiffs": nd,
            "nonseasonal": run_auto_arima(y, seasonal=False),
            "seasonal_m1": run_auto_arima(y, seasonal=True),
        }
        with perturbed_start_params(seed=args.seed + i):
            pert = run_auto_arima(y, seasonal=False)
        pert.pop("trace", None)
        pert.pop("seconds", None)
        case["nonseasonal_perturbed"] = pert
        cases.append(case)
        r = case["nonseasonal"]
        print(f"[{i + 1}/{len(series)}] {name}: n={len(y)} d={nd} "
              f"order={r.get('order')} int={r.get('with_intercept')} "
              f"({time.time() - t0:.1f}s)", file=sys.stderr)

    fixture = {
        "description": "pmdarima auto_arima golden fixtures for aoba-arima; "
                       "generated by tools/make_arima_fixtures.py",
        "versions": _versions(),
        "settings": {
            "max_p": MAX_P, "max_q": MAX_Q, "steps": STEPS,
            "q_beams": Q_BEAMS, "seed": args.seed,
            "information_criterion": "aic", "test": "kpss", "alpha": 0.05,
            "max_d": 2, "method": "lbfgs", "maxiter": 50,
            "rounding": "np.round(np.clip(f, 0, Q-1)) (half to even)",
        },
        "cases": cases,
        "kpss": kpss_checks(series),
        "loglike": loglike_checks(),
    }
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump(fixture, fh, indent=1)
        fh.write("\n")
    print(f"wrote {len(cases)} cases to {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
