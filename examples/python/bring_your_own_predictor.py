"""Bring your own beam predictor: a small numpy model put through aoba's
alignment protocol next to the EKF, holding the last beam and, given a model
folder, AOBA's ODE-LSTM, on the same trajectories.

    pip install ./crates/aoba-py
    python examples/python/bring_your_own_predictor.py [MODEL_DIR]

MODEL_DIR is a folder written by `aoba train` or `aoba reproduce` (for
example aoba-out/models/data-*/track-uneven-*); without it AOBA is left out.
"""

import sys

import numpy as np

import aoba


class PeakDrift:
    """Carry the power peak along at the speed it moved between stages.

    It finds the fractional beam of the power peak in each stage (the
    power-weighted centroid of the three strongest columns, in codebook beams
    through ``view.window_beams``) and extrapolates its drift over the last
    period to each query instant. Everything it needs is in the view: no
    state between periods.
    """

    name = "peak drift (numpy, yours)"

    def predict(self, view):
        power = view.pilots[0] ** 2 + view.pilots[1] ** 2  # [P, S]
        peak = [self.centroid(row, b.astype(float)) for row, b in zip(power, view.window_beams)]
        drift = peak[-1] - peak[-2] if len(peak) > 1 else 0.0
        wanted = peak[-1] + drift * view.taus
        beams = view.beams.astype(float)
        # Answer with a beam of the view: the one nearest the extrapolated peak.
        nearest = np.abs(wanted[:, None] - beams[None, :]).argmin(axis=1)
        return view.beams[nearest]

    @staticmethod
    def centroid(power, beams):
        top = np.argsort(power)[-3:]
        return float((power[top] * beams[top]).sum() / power[top].sum())


def main():
    test = aoba.dataset("test", speed=[10, 20, 30], trajectories=48, seed=1)
    methods = [
        aoba.baselines.hold(),
        aoba.baselines.ekf(),
        PeakDrift(),
        aoba.baselines.window_oracle(),
    ]
    if len(sys.argv) > 1:
        methods.insert(3, aoba.load_model(sys.argv[1]))
    print(f"{test.trajectories} test trajectories at 10, 20 and 30 m/s, "
          "11 uneven candidates, a full scan every 4 periods\n")
    print(f"{'method':42} {'gain':>6} {'top-1':>6} {'top-3':>6} {'overhead':>8}")
    for m in methods:
        r = aoba.evaluate(test, m)
        label = r["method"] + (" [genie]" if r["genie"] else "")
        print(f"{label[:42]:42} {r['normalized_gain']:6.3f} {r['top1_accuracy']:6.3f} "
              f"{r['top_k_accuracy'][2]:6.3f} {r['overhead']:8.3f}")


if __name__ == "__main__":
    main()
