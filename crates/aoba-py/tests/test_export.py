"""A trained model's weights for PyTorch: `Model.state_dict()` names and lays
them out as PyTorch's modules do, `Model.config()` is its config.json, and the
PyTorch re-implementation of examples/python/aoba_torch.py with those weights
predicts what the native engine predicts (within 1e-5) on real views and on
random windows; `Model.save_safetensors` writes the same tensors."""

import json
import pathlib
import shutil
import struct
import sys

import numpy as np
import pytest

import aoba

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "examples" / "python"))

TAUS = np.linspace(0.01, 0.99, 99)


def train(cli, tmp_path_factory, name, *args):
    out = tmp_path_factory.mktemp("models") / name
    cli("train", *args, "--trajectories", "16", "--val-trajectories", "8", "--batch", "8",
        "--lr", "1e-3", "--epochs", "1", "--out", out)
    return out


@pytest.fixture(scope="module")
def paper_model(cli, tmp_path_factory):
    """The authors' tracking ODE-LSTM (re/im input, mean pooling)."""
    return train(cli, tmp_path_factory, "track-paper", "--model", "track", "--preset", "paper")


@pytest.fixture(scope="module")
def scan_model(cli, tmp_path_factory):
    """The refined ODE-LSTM on all 64 beams (stride 2, flattened)."""
    return train(cli, tmp_path_factory, "scan", "--model", "scan")


@pytest.fixture(scope="module")
def lstm_model(cli, tmp_path_factory):
    """The one-step LSTM on the tracking beams."""
    return train(cli, tmp_path_factory, "lstm-track", "--model", "lstm-track")


@pytest.fixture(scope="module")
def lstm_scan_model(cli, tmp_path_factory):
    """The one-step LSTM on all 64 beams."""
    return train(cli, tmp_path_factory, "lstm-scan", "--model", "lstm")


def with_solver(tiny_model, tmp_path_factory, solver):
    """The tiny model's weights with another solver and 2 sub-steps (only
    config.json says which; its weights' checksum still holds)."""
    out = tmp_path_factory.mktemp("models") / f"track-{solver}"
    shutil.copytree(tiny_model, out)
    cfg = json.loads((out / "config.json").read_text())
    cfg["config"].update(solver=solver, sub_steps=2)
    (out / "config.json").write_text(json.dumps(cfg))
    return out


@pytest.fixture(scope="module")
def heun_model(tiny_model, tmp_path_factory):
    return with_solver(tiny_model, tmp_path_factory, "heun")


@pytest.fixture(scope="module")
def rk4_model(tiny_model, tmp_path_factory):
    return with_solver(tiny_model, tmp_path_factory, "rk4")


@pytest.fixture(scope="module")
def views(test_npz):
    """Windows and query instants of real periods, by their number of beams:
    what a predictor is shown on two trajectories of the test set when
    tracking (11 beams) and when scanning every period (64)."""
    class Collect:
        def __init__(self):
            self.seen = []

        def predict(self, view):
            self.seen.append((view.pilots.copy(), view.window_beams.copy(), view.taus.copy()))
            return np.full(len(view.taus), view.beams[0])

    out = {}
    for beams, switching in ((11, "periodic"), (64, "scan-every-t")):
        c = Collect()
        aoba.run(test_npz, c, trajectories=[0, 3], switching=switching)
        assert len(c.seen) >= 10 and all(v[0].shape[2] == beams for v in c.seen)
        out[beams] = c.seen
    return out


def physics(pilots, window_beams, codebook=64):
    """The physics encoding ([5, P, S]: magnitude, dB below the strongest,
    beam position, fractional peak, drift) of a re/im window, as the
    refined models take it (close to aoba's; it only has to be realistic)."""
    mag = np.hypot(pilots[0], pilots[1])
    db = np.maximum(0.0, 1.0 + 20.0 * np.log10(np.maximum(mag, 1e-30)) / 40.0)
    span = codebook - 1
    pos = window_beams / span
    best = mag.argmax(axis=1)
    rows = np.arange(len(mag))
    c = mag[rows, best]
    right = np.where(best + 1 < mag.shape[1], mag[rows, np.minimum(best + 1, mag.shape[1] - 1)], 0.0)
    peak = (window_beams[rows, best] + right / (c + right)) / span
    drift = 8.0 * np.diff(peak, prepend=peak[0])
    n = mag.shape[1]
    ch = [mag, db, pos, np.repeat(peak[:, None], n, 1), np.repeat(drift[:, None], n, 1)]
    return np.stack(ch).astype(np.float32)


def window_of(model, view):
    pilots, window_beams, _ = view
    return pilots if model.channels == 2 else physics(pilots, window_beams)


def random_window(model, p, rng):
    """A random window of `p` pilots with the physics channels in range."""
    x = rng.normal(size=(model.channels, p, model.beams)).astype(np.float32)
    if model.channels == 5:
        x[0] = np.abs(x[0])
        x[1] = rng.uniform(0, 1, size=x[1].shape)
        x[2] = (np.arange(model.beams) + rng.integers(0, 64 - model.beams + 1)) / 63.0
        x[3] = x[2][:, [5]] + rng.normal(scale=0.01, size=(p, 1))
        x[4] = rng.normal(scale=0.1, size=(p, 1))
    return x


def test_state_dict_has_pytorch_names_shapes_and_the_trained_values(tiny_model):
    model = aoba.load_model(tiny_model)
    sd = model.state_dict()
    cfg = model.config()
    h, s, e = cfg["hidden_size"], model.beams, cfg["extractor"]
    features = e["pooling"]["features"]
    assert sd["lstm.weight_ih"].shape == (4 * h, features)
    assert sd["lstm.weight_hh"].shape == (4 * h, h)
    assert sd["lstm.bias_ih"].shape == (4 * h,)
    np.testing.assert_array_equal(sd["lstm.bias_hh"], 0.0)
    assert sd["extractor.convs.0.weight"].shape == (e["conv_channels"][0], e["in_channels"], 1, e["kernel"])
    assert sd["extractor.input_norm.weight"].shape == (e["in_channels"],)
    assert sd["extractor.norms.1.running_var"].shape == (e["conv_channels"][1],)
    assert sd["head.weight"].shape == (s, h)
    assert sd["skip.weight"].shape == (s, e["in_channels"] * s)
    assert sd["ode.inner.weight"].shape == (cfg["ode_hidden_size"], h)
    assert sd["bump.shift.weight"].shape == (1, h)
    assert sd["anchor"].shape == (1,)
    assert not any(k.endswith((".gamma", ".beta")) and "norm" in k for k in sd)
    assert not any(k.startswith("lstm.gates") for k in sd)
    for k, v in sd.items():
        assert v.dtype == np.float32 and np.isfinite(v).all(), k
    # Trained: the weights moved off their initial values, the statistics
    # off (0, 1).
    assert not np.allclose(sd["extractor.input_norm.running_mean"], 0.0)
    assert not np.allclose(sd["bump.log_kappa"], 9.0, atol=0, rtol=0)
    # Each call is a fresh copy.
    sd["head.bias"][:] = 0
    assert not np.array_equal(model.state_dict()["head.bias"], sd["head.bias"])


def test_config_is_the_config_object_of_config_json(tiny_model, lstm_scan_model):
    for d in (tiny_model, lstm_scan_model):
        model = aoba.load_model(d)
        stored = json.loads((pathlib.Path(d) / "config.json").read_text())
        assert model.config() == stored["config"]
        assert model.kind == stored["kind"]


@pytest.mark.parametrize(
    "which",
    ["tiny_model", "paper_model", "scan_model", "lstm_model", "lstm_scan_model", "heun_model", "rk4_model"],
)
def test_pytorch_reimplementation_matches_the_native_engine(which, request, views):
    torch = pytest.importorskip("torch")
    import aoba_torch

    model = aoba.load_model(request.getfixturevalue(which))
    net = aoba_torch.from_model(model)
    assert not net.training
    if which in ("heun_model", "rk4_model"):
        assert net.solver == model.config()["solver"] == which[:-6] and net.sub_steps == 2
    # Real periods (the first of a trajectory has one pilot, later ones up to 10).
    for view in views[model.beams]:
        x = window_of(model, view)
        taus = view[2]
        want = model(x, taus)
        with torch.no_grad():
            got = net(torch.from_numpy(x), torch.from_numpy(taus)).numpy()
        assert got.shape == want.shape
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-5)
    # Random windows of several lengths, one batch of them against each.
    rng = np.random.default_rng(7)
    xs = [random_window(model, 4, rng) for _ in range(3)]
    with torch.no_grad():
        batch = net(torch.from_numpy(np.stack(xs)), torch.from_numpy(TAUS)).numpy()
    for i, x in enumerate(xs):
        np.testing.assert_allclose(batch[i], model(x, TAUS), rtol=0, atol=1e-5)
    for p in (1, 2, 10):
        x = random_window(model, p, rng)
        with torch.no_grad():
            got = net(torch.from_numpy(x), torch.from_numpy(TAUS)).numpy()
        np.testing.assert_allclose(got, model(x, TAUS), rtol=0, atol=1e-5)
    # The match is not vacuous: other weights give other probabilities.
    with torch.no_grad():
        net.head.bias.add_(1.0 * torch.arange(model.beams))
        got = net(torch.from_numpy(xs[0]), torch.from_numpy(TAUS)).numpy()
    assert np.abs(got - model(xs[0], TAUS)).max() > 1e-3


@pytest.mark.parametrize("which", ["tiny_model", "lstm_model"])
def test_logits_of_every_period_are_the_predictions_after_its_pilot(which, request):
    """What aoba trains on: period p's logits are what the native engine
    predicts from the window that ends at pilot p."""
    torch = pytest.importorskip("torch")
    import aoba_torch

    model = aoba.load_model(request.getfixturevalue(which))
    net = aoba_torch.from_model(model)
    rng = np.random.default_rng(11)
    x = random_window(model, 6, rng)
    taus = np.sort(rng.uniform(0.01, 0.99, size=(6, 9)), axis=1)  # other offsets per period
    with torch.no_grad():
        logits = net.logits(torch.from_numpy(x[None]), torch.from_numpy(taus[None]))
    assert logits.shape == (1, 6, 9, model.beams)
    probs = torch.softmax(logits, dim=-1)[0].numpy()
    for p in range(6):
        want = model(x[:, : p + 1], taus[p])
        np.testing.assert_allclose(probs[p], want, rtol=0, atol=1e-5)


def read_safetensors(path):
    raw = pathlib.Path(path).read_bytes()
    (n,) = struct.unpack("<Q", raw[:8])
    assert n % 8 == 0
    header = json.loads(raw[8 : 8 + n])
    data = raw[8 + n :]
    meta = header.pop("__metadata__")
    spans = sorted(v["data_offsets"] for v in header.values())
    assert spans[0][0] == 0 and spans[-1][1] == len(data)
    assert all(a[1] == b[0] for a, b in zip(spans, spans[1:]))
    tensors = {}
    for k, v in header.items():
        assert v["dtype"] == "F32"
        a, b = v["data_offsets"]
        tensors[k] = np.frombuffer(data[a:b], dtype="<f4").reshape(v["shape"])
    return meta, tensors


def test_save_safetensors_writes_the_state_dict(tiny_model, tmp_path):
    model = aoba.load_model(tiny_model)
    path = tmp_path / "model.safetensors"
    model.save_safetensors(path)
    meta, tensors = read_safetensors(path)
    sd = model.state_dict()
    assert tensors.keys() == sd.keys()
    for k in sd:
        np.testing.assert_array_equal(tensors[k], sd[k], err_msg=k)
    assert meta["aoba_kind"] == "ode_lstm"
    assert json.loads(meta["aoba_config"]) == model.config()
    assert [p.name for p in tmp_path.iterdir()] == ["model.safetensors"]  # no temporary left
    # A missing folder is made; a folder in the way is an OSError naming it.
    model.save_safetensors(tmp_path / "new" / "model.safetensors")
    assert read_safetensors(tmp_path / "new" / "model.safetensors")[1].keys() == sd.keys()
    with pytest.raises(OSError, match="writing the safetensors file .*new.*[Ii]s a directory"):
        model.save_safetensors(tmp_path / "new")
