"""`aoba.Scene.trace` and `aoba.dataset` give what the command line gives."""

import json

import numpy as np
import pytest

import aoba

POSITIONS = np.array([[250.0, 400.0, 2.0], [262.5, 377.0, 1.5], [300.0, 395.0, 1.8]])


def test_trace_equals_the_cli_json(cli, tmp_path):
    csv = tmp_path / "p.csv"
    csv.write_text("x,y,z\n" + "\n".join(",".join(map(str, p)) for p in POSITIONS) + "\n")
    ref = json.loads(cli("trace", "--positions", csv, "--format", "json").stdout)
    got = aoba.Scene.o1().trace(POSITIONS, bs=1, max_order=3)
    assert len(ref["positions"]) == len(POSITIONS)
    for i, r in enumerate(ref["positions"]):
        assert got["positions"][i].tolist() == r["position"]
        assert got["best_beam"][i] == r["best_beam"]
        assert got["beam_gains"][i].tolist() == r["beam_gains"]
        assert got["num_paths"][i] == len(r["paths"])
        mine = got["paths"]["position_index"] == i
        for field in ["delay_s", "aod_az_deg", "aod_zen_deg", "aoa_az_deg", "aoa_zen_deg",
                      "gain_re", "gain_im", "power_db"]:
            assert got["paths"][field][mine].tolist() == [p[field] for p in r["paths"]], field
        names = [n for n, m in zip(got["paths"]["interactions"], mine) if m]
        assert names == [p["interactions"] for p in r["paths"]]
    for key in ["bs", "bs_position", "max_order", "max_paths", "beams", "elements", "codebook"]:
        assert got["generator"][key] == ref["generator"][key], key


def test_trace_settings_change_the_answer():
    scene = aoba.Scene.o1()
    los_only = scene.trace(POSITIONS, max_order=0)
    full = scene.trace(POSITIONS, max_order=3)
    assert (los_only["num_paths"] <= 1).all()
    assert full["num_paths"].sum() > los_only["num_paths"].sum()


def test_dataset_equals_the_cli_npz(test_npz):
    ref = np.load(test_npz)
    got = aoba.dataset("test", speed=10, trajectories=6, seed=3)
    assert sorted(got.keys()) == sorted(ref.files)
    for name in ref.files:
        assert got[name].dtype == ref[name].dtype, name
        np.testing.assert_array_equal(got[name], ref[name], err_msg=name)
    other = aoba.dataset("test", speed=10, trajectories=6, seed=4)
    assert not np.array_equal(other["pilots_re"], got["pilots_re"])


def test_dataset_round_trips_through_npz(tmp_path):
    d = aoba.dataset("val", speed=[5, 20], trajectories=4, seed=9, periods=3)
    assert d.trajectories == 4 and d.spec["periods"] == 3
    assert d["speed_mps"].tolist() == [5.0, 20.0, 5.0, 20.0]
    path = tmp_path / "val.npz"
    d.save(path)
    back = aoba.Dataset.load(path)
    for name in d:
        np.testing.assert_array_equal(back[name], d[name])
    with np.load(path) as z:
        np.testing.assert_array_equal(z["beam_gains"], d["beam_gains"])
    plain = d.to_dict()
    assert isinstance(plain, dict) and set(plain) == set(d.keys())
    with pytest.raises(ValueError):
        d["beam_gains"][0, 0, 0, 0] = 1.0  # read-only: it shows the set evaluate runs on
