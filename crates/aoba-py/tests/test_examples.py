"""The examples run: `examples/python/train_pytorch.py --quick` trains its
PyTorch model on `aoba.samples`, and its table shows the model well above a
random predictor, next to the baselines and a trained aoba model."""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def table(stdout):
    """The rows of the example's table: name -> (gain, top-1)."""
    lines = stdout.strip().splitlines()
    assert lines[0].split() == ["method", "gain", "top-1"], stdout
    rows = {}
    for line in lines[1:]:
        if line.startswith("("):
            continue
        name, gain, top1 = line.rsplit(None, 2)
        rows[name.strip()] = (float(gain), float(top1))
    return rows


def test_train_pytorch_quick(cli):
    if os.environ.get("AOBA_REQUIRE_TORCH"):
        import torch  # noqa: F401  (CI installs it: no skip there)
    else:
        pytest.importorskip("torch", reason="the example needs PyTorch (pip install aoba[torch])")
    cli("--version")  # builds the binary the example trains its aoba model with
    env = dict(os.environ)
    env.setdefault("AOBA_BIN", str(ROOT / "target" / "debug" / "aoba"))
    p = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / "train_pytorch.py"), "--quick"],
        capture_output=True, text=True, env=env, timeout=600,
    )
    assert p.returncode == 0, p.stderr
    rows = table(p.stdout)
    ours, random = rows["pytorch GRU (this example)"], rows["random"]
    assert len(rows) == 6, rows  # ours, the aoba model, hold, EKF, drift, random
    # 11 candidate beams: a random pick is right 1 time in 11.
    assert random[1] < 0.2
    assert ours[1] > 0.4 and ours[1] > 2 * random[1], rows
    assert ours[0] > random[0], rows
