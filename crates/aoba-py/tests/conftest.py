"""Fixtures of the Python package's tests: the `aoba` command line (built by
cargo if needed) that the package must agree with, a small test set written
by it, and a tiny trained model."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli():
    """A function running the `aoba` binary of this checkout."""
    exe = os.environ.get("AOBA_BIN")
    if not exe:
        exe = str(ROOT / "target" / "debug" / "aoba")
        if not os.path.exists(exe):
            subprocess.run(["cargo", "build", "-q", "-p", "aoba-cli"], cwd=ROOT, check=True)

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"aoba {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def test_npz(cli, tmp_path_factory):
    """A 6-trajectory test set at 10 m/s, seed 3, written by `aoba dataset`."""
    path = tmp_path_factory.mktemp("sets") / "test.npz"
    cli("dataset", "--kind", "test", "--speed", "10", "--trajectories", "6", "--seed", "3", "--out", path)
    return path


@pytest.fixture(scope="session")
def tiny_model(cli, tmp_path_factory):
    """A tracking ODE-LSTM trained for one epoch on a few trajectories."""
    out = tmp_path_factory.mktemp("models") / "track"
    cli(
        "train", "--model", "track", "--trajectories", "24", "--val-trajectories", "8",
        "--batch", "8", "--lr", "1e-3", "--epochs", "1", "--out", out,
    )
    return out
