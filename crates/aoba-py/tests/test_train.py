"""`aoba.train`: the model folder of `aoba train` from two data sets (the same
library call, the same defaults and refusals), the same weights for the same
seed, and bad arguments as ValueErrors naming the argument."""

import numpy as np
import pytest

import aoba

TINY = dict(epochs=1, batch=8, lr=1e-3)


@pytest.fixture(scope="module")
def sets():
    """The sets `aoba train --trajectories 24 --val-trajectories 8 --seed 1`
    makes (its seeds: seed * 7919 + 1 and + 2)."""
    train = aoba.dataset("train", 10, 24, seed=7919 + 1)
    val = aoba.dataset("val", 10, 8, seed=7919 + 2)
    return train, val


def weights(model):
    return {k: np.asarray(v) for k, v in model.state_dict().items()}


def test_train_writes_a_loadable_model_folder(sets, tmp_path):
    out = tmp_path / "track"
    model = aoba.train(*sets, out, **TINY)
    assert isinstance(model, aoba.Model) and model.kind == "ode_lstm"
    for name in ("config.json", "weights.bpk", "protocol.json", "curve.csv"):
        assert (out / name).is_file(), name
    assert len((out / "curve.csv").read_text().strip().splitlines()) == 2  # header + 1 epoch
    again = aoba.load_model(out)
    a, b = weights(model), weights(again)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    kpis = aoba.evaluate(aoba.dataset("test", 10, 4, seed=3), again)
    assert 0.0 < kpis["normalized_gain"] <= 1.0


def test_train_gives_the_cli_model(sets, tiny_model, tmp_path):
    """The fixture `tiny_model` is `aoba train --model track --trajectories 24
    --val-trajectories 8 --batch 8 --lr 1e-3 --epochs 1` (seed 1)."""
    ours = weights(aoba.train(*sets, tmp_path / "m", **TINY))
    cli = weights(aoba.load_model(tiny_model))
    assert ours.keys() == cli.keys()
    assert all(np.array_equal(ours[k], cli[k]) for k in ours)


def test_same_seed_same_weights(sets, tmp_path):
    a = weights(aoba.train(*sets, tmp_path / "a", seed=5, kind="lstm", **TINY))
    b = weights(aoba.train(*sets, tmp_path / "b", seed=5, kind="lstm", **TINY))
    c = weights(aoba.train(*sets, tmp_path / "c", seed=6, kind="lstm", **TINY))
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert any(not np.array_equal(a[k], c[k]) for k in a)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"kind": "gru"}, "kind `gru`"),
        ({"strategy": "wide"}, "strategy"),
        ({"preset": "big"}, "preset"),
        ({"lr": 0.0}, r"lr=0: the learning rate"),
        ({"lr": float("nan")}, r"lr=NaN"),
        ({"batch": 0}, "batch=0"),
        ({"epochs": 0}, "epochs=0"),
        ({"engine": "fast"}, "engine"),
        ({"device": "tpu"}, "device"),
        ({"resume": True}, "resume=True"),
    ],
)
def test_bad_arguments_name_the_argument(sets, tmp_path, kwargs, message):
    args = dict(TINY, **kwargs)
    with pytest.raises(ValueError, match=message):
        aoba.train(*sets, tmp_path / "m", **args)
    assert not (tmp_path / "m" / "weights.bpk").exists()


def test_a_folder_with_a_model_is_not_overwritten(sets, tmp_path):
    out = tmp_path / "m"
    aoba.train(*sets, out, **TINY)
    before = (out / "weights.bpk").read_bytes()
    with pytest.raises(ValueError, match="already holds a model"):
        aoba.train(*sets, out, **TINY)
    assert (out / "weights.bpk").read_bytes() == before
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="is a file"):
        aoba.train(*sets, tmp_path / "file", **TINY)


def test_a_missing_set_file_is_refused(sets, tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.npz"):
        aoba.train(tmp_path / "missing.npz", sets[1], tmp_path / "m", **TINY)
    assert not (tmp_path / "m").exists()


@pytest.fixture
def sigint_raises():
    """Ctrl-C raising KeyboardInterrupt (a background job inherits SIGINT ignored)."""
    import signal

    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_ctrl_c_stops_training(sets, tmp_path, sigint_raises):
    import _thread
    import threading
    import time

    start = time.monotonic()
    aoba.train(*sets, tmp_path / "one", **TINY)
    one_epoch = time.monotonic() - start
    # 300 epochs take about 300 times as long; Ctrl-C comes after about two.
    timer = threading.Timer(2 * one_epoch, _thread.interrupt_main)  # as Ctrl-C does
    out = tmp_path / "long"
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            aoba.train(*sets, out, **dict(TINY, epochs=300, early_stop=0))
    finally:
        timer.cancel()
    assert not (out / "curve.csv").exists()  # written once training ends
    assert not (out / ".aoba.lock").exists()  # the lock is released
