"""`aoba.samples`: the arrays are what the Rust trainer trains on (its own
batches of the same set written by `aoba dataset`), each period's window is
what a predictor is shown in `aoba.evaluate`, and a genie that answers with
the labels and gains scores as the window oracle."""

import numpy as np
import pytest

import aoba
from aoba import _aoba


@pytest.fixture(scope="module")
def train_npz(cli, tmp_path_factory):
    """A 5-trajectory training set at 10 m/s, seed 3, written by `aoba dataset`."""
    path = tmp_path_factory.mktemp("sets") / "train.npz"
    cli("dataset", "--kind", "train", "--speed", "10", "--trajectories", "5", "--seed", "3", "--out", path)
    return path


@pytest.mark.parametrize("kind", ["track", "scan"])
def test_samples_are_the_trainers_batches(train_npz, kind):
    # aoba.samples of the set made in memory, against the batches `aoba train`'s
    # recipe feeds its trainer from the file the command line wrote.
    s = aoba.samples(aoba.dataset("train", 10, 5, seed=3), kind=kind)
    t = _aoba._trainer_samples(str(train_npz), kind=kind)
    n, c, p, width = s.pilots.shape
    assert len(s) == n == 5 and c == 2 and p == 10
    assert width == (11 if kind == "track" else 64)
    assert s.pilots.dtype == np.float32 and s.labels.dtype == np.int64
    for key in ["pilots", "taus", "labels"]:
        assert np.array_equal(getattr(s, key), t[key]), key
    k = s.taus.shape[2]
    assert s.window_beams.shape == (n, p, width)
    assert s.gains.shape == (n, p, k, width)
    assert np.array_equal(s.label_beams, np.take_along_axis(s.window_beams, s.labels, axis=2))
    # Where the best beam lies in the window, the label is it, and its gain is 1.
    inside = s.label_beams == s.best_beams
    assert inside.mean() > 0.5
    label_gain = np.take_along_axis(s.gains, s.labels[..., None], axis=3)[..., 0]
    assert np.all(label_gain[inside] == 1.0) and np.all(s.gains[~inside] < 1.0)
    if kind == "scan":
        assert inside.all() and s.switching == ["scan-every-t"] * n
    else:
        assert s.switching == ["periodic", "track-only"] * 2 + ["periodic"]
    # Another set (its own noise and trajectories) gives other samples.
    other = aoba.samples(aoba.dataset("train", 10, 5, seed=4), kind=kind)
    assert not np.array_equal(other.pilots, s.pilots)


class Genie:
    """Replays samples period by period: answers sample `n`'s labels (or
    gains, as scores), checking that the view is the sample's window."""

    def __init__(self, samples, trajectories, answer):
        self.s, self.order, self.answer = samples, trajectories, answer
        self.calls = 0
        self.mismatches = []

    def predict(self, view):
        periods = self.s.pilots.shape[2]
        n, p = self.order[self.calls // periods], self.calls % periods
        self.calls += 1
        want = self.s.view(n, p)
        for key in ["pilots", "window_beams", "beams", "taus"]:
            got = np.asarray(getattr(view, key))
            if got.shape != want[key].shape or not np.array_equal(got, want[key]):
                self.mismatches.append((n, p, key))
        if self.answer == "labels":
            return self.s.label_beams[n, p]
        return self.s.gains[n, p]


def test_a_genie_of_the_labels_scores_as_the_window_oracle(test_npz):
    # All beams every period: the window oracle picks the true best, the label.
    s = aoba.samples(test_npz, kind="scan", seed=0)
    genie = Genie(s, range(len(s)), "labels")
    got = aoba.evaluate(test_npz, genie, switching="scan-every-t", seed=0)
    oracle = aoba.evaluate(test_npz, aoba.baselines.window_oracle(), switching="scan-every-t", seed=0)
    assert genie.mismatches == [] and genie.calls == s.pilots.shape[0] * s.pilots.shape[2]
    assert got["normalized_gain"] == oracle["normalized_gain"] == 1.0
    assert got["top1_accuracy"] == oracle["top1_accuracy"]
    hold = aoba.evaluate(test_npz, aoba.baselines.hold(), switching="scan-every-t", seed=0)
    assert hold["normalized_gain"] < got["normalized_gain"]


@pytest.mark.parametrize("answer", ["labels", "gains"])
def test_a_genie_replayed_in_the_tracking_protocol(test_npz, answer):
    # Each trajectory under the rule it was sampled with (aoba.run: protocol seed
    # 0). The even strategy: the uneven one turns its window by the direction of
    # motion, which the protocol takes from the predicted beams while the
    # measured ones have not moved yet, so a genie's windows can differ there.
    s = aoba.samples(test_npz, seed=0, strategy="even")
    periods, k = s.pilots.shape[2], s.taus.shape[2]
    for n in range(len(s)):
        genie = Genie(s, [n], answer)
        rows = aoba.run(test_npz, genie, trajectories=[n], strategy="even", **s.protocol(n))
        assert genie.mismatches == [], genie.mismatches[:3]
        assert genie.calls == periods
        gain = rows["normalized_gain"].reshape(periods, k)
        if answer == "gains":
            # The truly best beam of the window: the window oracle on measured windows.
            assert np.allclose(gain, s.gains[n].max(axis=2), rtol=0, atol=1e-6)
        else:
            label_gain = np.take_along_axis(s.gains[n], s.labels[n][..., None], axis=2)[..., 0]
            assert np.allclose(gain, label_gain, rtol=0, atol=1e-6)
            assert np.array_equal(rows["predicted_beam"].reshape(periods, k), s.label_beams[n])
        assert np.array_equal(rows["best_beam"].reshape(periods, k), s.best_beams[n])


def test_uneven_windows_are_those_of_a_predictor_that_holds(test_npz):
    # With the default (uneven) windows, a predictor that holds the strongest
    # beam (the one the samples are built with) sees exactly the samples' windows.
    s = aoba.samples(test_npz, seed=0)

    class Hold(Genie):
        def predict(self, view):
            super().predict(view)
            power = view.pilots[0, -1] ** 2 + view.pilots[1, -1] ** 2
            return np.full(len(view.taus), view.beams[int(np.argmax(power))])

    for n in range(len(s)):
        hold = Hold(s, [n], "labels")
        aoba.run(test_npz, hold, trajectories=[n], **s.protocol(n))
        assert hold.mismatches == [] and hold.calls == s.pilots.shape[2]


def test_bad_keywords_name_themselves(test_npz):
    with pytest.raises(ValueError, match="kind `lstm`: expected track"):
        aoba.samples(test_npz, kind="lstm")
    with pytest.raises(ValueError, match="tracking_beams 0: must be in 1..=64"):
        aoba.samples(test_npz, tracking_beams=0)
    with pytest.raises(ValueError, match="strategy"):
        aoba.samples(test_npz, strategy="wide")
    with pytest.raises(ValueError, match=r"samples\(\): every 0: a periodic rule scans every N >= 1"):
        aoba.samples(test_npz, every=0)
    with pytest.raises(ValueError, match=r"keep_paths_db 99: must be in 0..=60 dB"):
        aoba.samples(test_npz, keep_paths_db=99)
    with pytest.raises(ValueError, match="centre `middle`: expected measured, lead or predicted"):
        aoba.samples(test_npz, centre="middle")
    with pytest.raises(ValueError, match="encoding `x`"):
        aoba.samples(test_npz, encoding="x")
    s = aoba.samples(test_npz, tracking_beams=7, strategy="even", encoding="power", every=2)
    assert s.pilots.shape[1:] == (3, 10, 7) and s.every == 2
    assert aoba.samples(test_npz).every == 4, "aoba train's scan every 4 periods"
    with pytest.raises(IndexError, match="there are 6 samples"):
        s.view(6, 0)
