#!/usr/bin/env python3
"""Write a small DeepMIMO v4-format scenario folder for aoba's import tests.

DeepMIMO v4 stores one matrix per file, `{matrix}_t{set:03}_tx{tx:03}_r{rx:03}.npz`
(numpy savez; one array inside), users x paths, NaN where a user has fewer
paths, plus `params.json`. This writes a 3 x 4 user grid (0.5 m spacing) for
one BS with hand-made paths so the Rust test knows every expected value:

  user u (row r = u // 4, column c = u % 4) at (100 + 0.5 c, 200 + 0.5 r, 2)
  path k < 1 + (u % 3): power = -80 - 6 k - u dBW, phase = 30 k + 7 u deg,
  aod_az = -40 + 10 k + u deg, aod_el (zenith) = 90 + 2 k deg, delay = (300 + 10 k + u) ns,
  inter = 0 for k = 0 (LoS) and 1, 11, ... for reflections.

Usage: python3 tools/deepmimo/make_v4_fixture.py crates/aoba-channel/tests/fixtures/deepmimo_v4_small
"""
import json
import os
import sys

import numpy as np

out = sys.argv[1] if len(sys.argv) > 1 else "deepmimo_v4_small"
os.makedirs(out, exist_ok=True)
rows, cols, max_paths = 3, 4, 25
n = rows * cols
code = "t001_tx000_r000"

rx_pos = np.zeros((n, 3))
mats = {m: np.full((n, max_paths), np.nan) for m in
        ["power", "phase", "delay", "aod_az", "aod_el", "aoa_az", "aoa_el", "inter"]}
for u in range(n):
    r, c = divmod(u, cols)
    rx_pos[u] = [100 + 0.5 * c, 200 + 0.5 * r, 2.0]
    for k in range(1 + u % 3):
        mats["power"][u, k] = -80 - 6 * k - u
        mats["phase"][u, k] = 30 * k + 7 * u
        mats["aod_az"][u, k] = -40 + 10 * k + u
        mats["aod_el"][u, k] = 90 + 2 * k
        mats["aoa_az"][u, k] = 140 + 10 * k
        mats["aoa_el"][u, k] = 90 - 2 * k
        mats["delay"][u, k] = (300 + 10 * k + u) * 1e-9
        mats["inter"][u, k] = 0 if k == 0 else int("1" * k)

np.savez(os.path.join(out, f"rx_pos_{code}.npz"), rx_pos=rx_pos)
np.savez(os.path.join(out, f"tx_pos_{code}.npz"), tx_pos=np.array([[90.0, 195.0, 6.0]]))
for m, a in mats.items():
    np.savez(os.path.join(out, f"{m}_{code}.npz"), **{m: a})
with open(os.path.join(out, "params.json"), "w") as f:
    json.dump({"version": "4.0.0-fixture", "rt_params": {"frequency": 28e9},
               "txrx_sets": {"txrx_set_1": {"is_tx": True}}, "note": "aoba test fixture"}, f, indent=1)
print(f"wrote {n} users x {max_paths} paths to {out}")
