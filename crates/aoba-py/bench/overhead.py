"""The cost per period of a predictor written in Python against the same
predictor in Rust: hold-the-strongest-beam through `aoba.evaluate`, both on
one thread (run with RAYON_NUM_THREADS=1, which this script sets), the two
sides alternated, medians of the rounds.

    python crates/aoba-py/bench/overhead.py [--trajectories 256] [--rounds 7]
"""

import argparse
import os
import statistics
import time

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import aoba  # noqa: E402


class PyHold:
    def predict(self, view):
        p = view.pilots
        power = p[0, -1] ** 2 + p[1, -1] ** 2
        return np.full(len(view.taus), view.beams[int(np.argmax(power))])


class PyNothing:
    """The least a Python predictor can do: the protocol's call, nothing else."""

    def __init__(self):
        self.answer = None

    def predict(self, view):
        if self.answer is None or len(self.answer) != len(view.taus):
            self.answer = np.full(len(view.taus), view.beams[0])
        return np.full(len(view.taus), view.beams[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trajectories", type=int, default=256)
    ap.add_argument("--rounds", type=int, default=7)
    a = ap.parse_args()
    test = aoba.dataset("test", speed=10, trajectories=a.trajectories, seed=1)
    periods = test.trajectories * test.spec["periods"]
    sides = {"rust hold": aoba.baselines.hold(), "python hold": PyHold(), "python no-op": PyNothing()}
    times = {k: [] for k in sides}
    for _ in range(a.rounds):
        for name, p in sides.items():
            t0 = time.perf_counter()
            aoba.evaluate(test, p)
            times[name].append(time.perf_counter() - t0)
    rust = statistics.median(times["rust hold"])
    print(f"{periods} periods per round, {a.rounds} rounds, RAYON_NUM_THREADS={os.environ['RAYON_NUM_THREADS']}")
    for name, t in times.items():
        m = statistics.median(t)
        print(f"{name:13} median {m * 1e3:8.1f} ms   {m / periods * 1e6:7.1f} us/period   "
              f"{m / rust:5.2f}x rust   (+{(m - rust) / periods * 1e6:6.1f} us/period)")


if __name__ == "__main__":
    main()
