"""Predictors through `aoba.evaluate` and `aoba.run`: a Python predictor gives
exactly what the Rust baseline of the same rule gives, a loaded model
predicts what `aoba predict` predicts, and the protocol keywords matter."""

import csv
import json

import numpy as np
import pytest

import aoba


class PyHold:
    """Hold the strongest beam of the last stage, computed from the view."""

    name = "python hold"

    def __init__(self):
        self.resets = 0
        self.calls = 0

    def reset(self):
        self.resets += 1

    def predict(self, view):
        self.calls += 1
        p = view.pilots
        assert p.dtype == np.float32 and p.shape[0] == 2 and p.shape[2] == len(view.beams)
        power = p[0, -1] ** 2 + p[1, -1] ** 2
        return np.full(len(view.taus), view.beams[int(np.argmax(power))])


def without_name(r):
    return {k: v for k, v in r.items() if k != "method"}


@pytest.mark.parametrize("switching", ["periodic", "track-only", "scan-every-t", "triggered"])
def test_python_hold_equals_the_rust_hold(test_npz, switching):
    set_ = aoba.Dataset.load(test_npz)
    rust = aoba.evaluate(set_, aoba.baselines.hold(), switching=switching)
    hold = PyHold()
    py = aoba.evaluate(set_, hold, switching=switching)
    assert py["method"] == "python hold"
    assert without_name(py) == without_name(rust)
    periods = set_.spec["periods"]
    assert hold.resets >= set_.trajectories and hold.calls == set_.trajectories * periods


def test_python_hold_equals_the_cli_baseline(cli, test_npz, tmp_path):
    cli("evaluate", "--baseline", "hold", "--dataset", test_npz, "--out", tmp_path)
    ref = json.loads((tmp_path / "kpis.json").read_text())
    got = aoba.evaluate(str(test_npz), PyHold())
    for key in ["normalized_gain", "top1_accuracy", "overhead", "spectral_efficiency",
                "top_k_accuracy", "bpd_mean_db", "dba", "protocol"]:
        assert got[key] == ref[key], key


def test_scores_rank_and_the_keywords_change_the_protocol(test_npz):
    class Scores:
        def predict(self, view):
            p = view.pilots
            power = p[0, -1] ** 2 + p[1, -1] ** 2
            return np.tile(np.log(power + 1e-12), (len(view.taus), 1))  # logits, [K, S]

    hold = aoba.evaluate(test_npz, aoba.baselines.hold())
    scored = aoba.evaluate(test_npz, Scores())
    assert scored["normalized_gain"] == hold["normalized_gain"]
    assert scored["top1_accuracy"] == hold["top1_accuracy"]
    every_t = aoba.evaluate(test_npz, Scores(), switching="scan-every-t")
    assert every_t["overhead"] == 1.0 and hold["overhead"] < 0.5
    even = aoba.evaluate(test_npz, aoba.baselines.ekf(), strategy="even", tracking_beams=5)
    assert even["protocol"]["tracking_beams"] == 5
    assert even["protocol"]["strategy"]["kind"] == "even"


def test_rows_of_run_match_evaluate(test_npz):
    rows = aoba.run(test_npz, aoba.baselines.ekf())
    metrics = aoba.evaluate(test_npz, aoba.baselines.ekf())
    assert np.isclose(rows["normalized_gain"].mean(), metrics["normalized_gain"], rtol=0, atol=1e-12)
    assert set(rows["mode"].tolist()) == {"Scan", "Track"}
    one = aoba.run(test_npz, PyHold(), trajectories=[2])
    assert set(one["trajectory"].tolist()) == {2}


def test_loaded_model_predicts_what_aoba_predict_predicts(cli, tiny_model, test_npz, tmp_path):
    out = tmp_path / "predictions.csv"
    cli("predict", "--model", tiny_model, "--dataset", test_npz, "--out", out)
    with open(out) as f:
        ref = list(csv.DictReader(f))
    model = aoba.load_model(tiny_model)
    assert model.kind == "ode_lstm" and model.protocol["view"]["kind"] == "tracking"
    got = aoba.run(test_npz, model)
    assert len(ref) == len(got["predicted_beam"])
    assert [int(r["predicted_beam"]) for r in ref] == got["predicted_beam"].tolist()
    assert [int(r["best_beam"]) for r in ref] == got["best_beam"].tolist()
    assert [r["mode"] for r in ref] == got["mode"].tolist()
    np.testing.assert_allclose([float(r["probability"]) for r in ref], got["probability"], atol=5e-5)
    # Its metrics through evaluate are those of the same rows.
    m = aoba.evaluate(test_npz, model)
    assert np.isclose(m["normalized_gain"], got["normalized_gain"].mean(), atol=1e-12)


def test_the_model_is_a_callable_on_one_window(tiny_model):
    model = aoba.load_model(tiny_model)
    rng = np.random.default_rng(0)
    pilots = rng.normal(size=(model.channels, 3, model.beams)).astype(np.float32)
    taus = np.linspace(0.01, 0.99, 7)
    probs = model(pilots, taus)
    assert probs.shape == (7, model.beams)
    np.testing.assert_allclose(probs.sum(axis=1), 1.0, atol=1e-5)
    again = model(pilots.tolist(), taus.tolist())  # lists work too
    np.testing.assert_array_equal(again, probs)
    assert not np.array_equal(model(pilots * 0.5 + 1.0, taus), probs)


def test_window_keywords_equal_the_cli(cli, test_npz, tmp_path):
    cli("evaluate", "--baseline", "ekf", "--dataset", test_npz, "--centre", "measured",
        "--keep-paths-db", "0", "--out", tmp_path)
    ref = json.loads((tmp_path / "kpis.json").read_text())
    paper = aoba.evaluate(test_npz, aoba.baselines.ekf(), centre="measured", keep_paths_db=0.0)
    assert paper["protocol"]["centre"] == "measured" and paper["protocol"]["keep_paths_db"] == 0.0
    assert paper["normalized_gain"] == ref["normalized_gain"]
    assert paper["protocol"] == ref["protocol"]
    default = aoba.evaluate(test_npz, aoba.baselines.ekf())
    assert default["protocol"]["centre"] == "lead" and default["protocol"]["keep_paths_db"] == 3.0
