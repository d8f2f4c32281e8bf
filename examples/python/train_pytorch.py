"""Train a small PyTorch beam predictor on ``aoba.samples`` and score it with
``aoba.evaluate`` next to the classical baselines and a trained aoba model.

    python3 examples/python/train_pytorch.py            # under 3 minutes on a CPU
    python3 examples/python/train_pytorch.py --quick    # well under a minute (CI)

The model is a GRU over the window of alignment stages: each stage's pilots on
its ``S`` candidate beams (their power, phase-free) and how far the candidate
window moved since the stage before; from the state after the last stage, a
small head scores the ``S`` beams at every query instant ``tau``. It trains as
the Rust trainer does, on whole trajectories (an output at every period,
cross-entropy against ``samples.labels``), and runs inside the protocol as any
predictor does: ``predict(view)`` returns ``[K, S]`` scores.

Needs ``pip install aoba[torch]`` (or any PyTorch). The aoba model is loaded
from ``--model DIR`` or, without it, trained tiny by the ``aoba`` command line
(``$AOBA_BIN``, ``aoba`` on the PATH, or this checkout's ``target/debug/aoba``;
its row is left out with a note when none is found).
"""

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch
from torch import nn

import aoba


def features(pilots: torch.Tensor) -> torch.Tensor:
    """Phase-free features of each stage, ``[B, C, P, S]`` -> ``[B, P, 2 S]``: the
    power of each column (over the strongest's) and the same in dB, ``1 + dB / 40``
    clipped at 0 (the channel's common phase carries no beam information)."""
    power = (pilots[:, 0] ** 2 + pilots[:, 1] ** 2).clamp_min(1e-12)
    db = (1 + 10 * torch.log10(power) / 40).clamp_min(0)
    return torch.cat([power, db], dim=-1)


class WindowGru(nn.Module):
    """A GRU over the stages of a window, then beam scores per query instant."""

    def __init__(self, beams: int, hidden: int = 64):
        super().__init__()
        self.beams = beams
        self.inp = nn.Sequential(nn.Linear(2 * beams + 1, hidden), nn.ReLU())
        self.gru = nn.GRU(hidden, hidden, batch_first=True)
        self.head = nn.Sequential(nn.Linear(hidden + 1 + 2 * beams, hidden), nn.ReLU(), nn.Linear(hidden, beams))
        # The last stage's power straight to the scores: holding the strongest
        # beam is then the starting point the GRU corrects.
        self.skip = nn.Parameter(torch.tensor(8.0))

    def forward(self, pilots, shift, taus):
        """``pilots`` ``[B, C, P, S]``, ``shift`` ``[B, P]``, ``taus`` ``[B, P, K]``
        -> logits ``[B, P, K, S]``."""
        f = features(pilots)
        b, p, _ = f.shape
        h, _ = self.gru(self.inp(torch.cat([f, shift[..., None]], dim=-1)))
        k = taus.shape[2]
        stage = f[:, :, None].expand(b, p, k, -1)
        x = torch.cat([h[:, :, None].expand(b, p, k, -1), taus[..., None], stage], dim=-1)
        return self.head(x) + self.skip * stage[..., self.beams:]


def shifts(window_beams: np.ndarray) -> np.ndarray:
    """How far each stage's window moved since the previous one, in beams / S
    (``[..., P, S]`` -> ``[..., P]``; 0 for the first)."""
    first = window_beams[..., 0].astype(np.float32)
    out = np.zeros_like(first)
    out[..., 1:] = (first[..., 1:] - first[..., :-1]) / window_beams.shape[-1]
    return out


class TorchPredictor:
    """The trained network as an ``aoba.evaluate`` predictor."""

    name = "pytorch GRU (this example)"

    def __init__(self, net: WindowGru):
        self.net = net.eval()

    def predict(self, view):
        pilots = torch.from_numpy(np.array(view.pilots))[None]
        shift = torch.from_numpy(shifts(np.asarray(view.window_beams)))[None]
        taus = np.asarray(view.taus, dtype=np.float32)
        p = pilots.shape[2]
        # Only the last stage's output is needed: the query instants of this period.
        t = torch.zeros(1, p, len(taus))
        t[0, -1] = torch.from_numpy(taus)
        with torch.no_grad():
            return self.net(pilots, shift, t)[0, -1].numpy()


class RandomPredictor:
    """Random scores: the floor every learned model must clear."""

    name = "random"

    def __init__(self, seed: int):
        self.rng = np.random.default_rng(seed)

    def predict(self, view):
        return self.rng.standard_normal((len(view.taus), len(view.beams)))


def tensors(s: aoba.Samples):
    return (
        torch.from_numpy(np.array(s.pilots)),
        torch.from_numpy(shifts(s.window_beams)),
        torch.from_numpy(np.array(s.taus)),
        torch.from_numpy(np.array(s.labels)),
    )


def train(train_s: aoba.Samples, val_s: aoba.Samples, epochs: int, seed: int, log) -> WindowGru:
    torch.manual_seed(seed)
    s = train_s.pilots.shape[3]
    net = WindowGru(s)
    opt = torch.optim.Adam(net.parameters(), lr=3e-3)
    x, sh, t, y = tensors(train_s)
    vx, vsh, vt, vy = tensors(val_s)
    g = torch.Generator().manual_seed(seed)
    best, best_state = float("inf"), None
    for epoch in range(epochs):
        net.train()
        for idx in torch.randperm(len(x), generator=g).split(32):
            logits = net(x[idx], sh[idx], t[idx])
            loss = nn.functional.cross_entropy(logits.reshape(-1, s), y[idx].reshape(-1))
            opt.zero_grad()
            loss.backward()
            opt.step()
        net.eval()
        with torch.no_grad():
            logits = net(vx, vsh, vt)
            val = nn.functional.cross_entropy(logits.reshape(-1, s), vy.reshape(-1)).item()
            acc = (logits.argmax(-1) == vy).float().mean().item()
        if val < best:
            best, best_state = val, {k: v.clone() for k, v in net.state_dict().items()}
        log(f"epoch {epoch + 1:3d}: validation loss {val:.3f}, top-1 {acc:.3f}")
    net.load_state_dict(best_state)
    return net


def aoba_binary():
    exe = os.environ.get("AOBA_BIN") or shutil.which("aoba")
    if exe:
        return exe
    local = pathlib.Path(__file__).resolve().parents[2] / "target" / "debug" / "aoba"
    return str(local) if local.exists() else None


def aoba_model(args, work, log):
    """The aoba model to compare with: ``--model``, or a tiny one trained now."""
    if args.model:
        return aoba.load_model(args.model), None
    exe = aoba_binary()
    if exe is None:
        return None, "no aoba binary (set AOBA_BIN or pass --model): its row is left out"
    out = pathlib.Path(work) / "track"
    n, val, epochs = (24, 8, 1) if args.quick else (256, 64, 4)
    log(f"training a tiny aoba model ({n} trajectories, {epochs} epochs) with {exe} ...")
    subprocess.run(
        [exe, "train", "--model", "track", "--speed", str(args.speed), "--trajectories", str(n),
         "--val-trajectories", str(val), "--batch", "8", "--lr", "1e-3", "--epochs", str(epochs),
         "--seed", str(args.seed), "--out", str(out)],
        check=True, capture_output=True, text=True,
    )
    return aoba.load_model(out), None


def table(test_set, net, model, model_name, seed):
    """The rows (method, gain, top-1) of every predictor on ``test_set``."""
    predictors = [
        (TorchPredictor(net), None),
        (aoba.baselines.hold(), None),
        (aoba.baselines.ekf(), None),
        (aoba.baselines.drift(), None),
        (RandomPredictor(seed), None),
    ]
    if model is not None:
        predictors.insert(1, (model, model_name))
    rows = []
    for p, name in predictors:
        r = aoba.evaluate(test_set, p, name=name)
        rows.append((r["method"], r["normalized_gain"], r["top1_accuracy"]))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", default=bool(os.environ.get("AOBA_EXAMPLE_QUICK")),
                    help="a CI-sized run, well under a minute (also AOBA_EXAMPLE_QUICK=1)")
    ap.add_argument("--model", help="an aoba model folder (aoba train --out) to compare with")
    ap.add_argument("--speed", type=float, default=10.0, help="user speed, m/s")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--epochs", type=int, help="training epochs (default 30, quick 12)")
    args = ap.parse_args(argv)
    log = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
    t0 = time.time()
    torch.set_num_threads(min(4, os.cpu_count() or 1))
    n_train, n_val, n_test = (128, 16, 8) if args.quick else (768, 128, 48)
    epochs = args.epochs or (12 if args.quick else 30)
    log(f"data sets: {n_train} training, {n_val} validation, {n_test} test trajectories ...")
    train_set = aoba.dataset("train", args.speed, n_train, seed=args.seed)
    val_set = aoba.dataset("val", args.speed, n_val, seed=args.seed + 100)
    test_set = aoba.dataset("test", args.speed, n_test, seed=args.seed + 200)
    # As aoba train makes them: the protocol's seed --seed for training, --seed + 1 for validation.
    train_s = aoba.samples(train_set, seed=args.seed)
    val_s = aoba.samples(val_set, seed=args.seed + 1)
    log(f"samples: pilots {train_s.pilots.shape}, labels {train_s.labels.shape}")
    net = train(train_s, val_s, epochs, args.seed, log)
    with tempfile.TemporaryDirectory(prefix="aoba-example-") as work:
        model, note = aoba_model(args, work, log)
        name = f"aoba ODE-LSTM ({args.model or 'tiny, trained now'})"
        rows = table(test_set, net, model, name, args.seed)
    width = max(len(r[0]) for r in rows)
    print(f"{'method':<{width}}  {'gain':>6}  {'top-1':>6}")
    for name, gain, top1 in rows:
        print(f"{name:<{width}}  {gain:6.3f}  {top1:6.3f}")
    if note:
        print(f"({note})")
    log(f"done in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
