"""`aoba.sweep`: a tiny grid (2 training seeds x 1 speed x 1 suite, one learned
model kind trained 1 epoch and 2 baselines) run serially and as Ray tasks on a
local 2-CPU Ray gives the same `results.json`, byte for byte; a failing task
is an error naming it. The Ray tests skip, with a message, where Ray is not
installed (`pip install "aoba[ray]"`)."""

import json
import sys

import pytest

import aoba
from aoba import sweep

TINY = sweep.Grid(
    seeds=(1, 2),
    speeds=(10.0,),
    suites={"o1": {}},
    models=("track",),
    baselines=("hold", "ekf"),
    train_trajectories=16,
    val_trajectories=8,
    test_trajectories=6,
    train_options={"epochs": 1, "batch": 8, "lr": 1e-3},
)

BAD = sweep.Grid(**{**TINY.__dict__, "seeds": (1,), "train_options": {"epochs": 1, "lr": 0.0}})


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    results = sweep.run(TINY, out)
    return out, results


@pytest.fixture(scope="module")
def local_ray():
    # pytest.importorskip, but for any ImportError (a Ray that is installed
    # and does not import skips too, saying why).
    try:
        import ray
    except ImportError as e:
        pytest.skip(f'Ray cannot be imported ({e}; pip install "aoba[ray]"): the Ray sweep is not tested')
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, runtime_env=sweep.ray_runtime_env())
    yield ray
    ray.shutdown()


def test_serial_sweep_gathers_every_evaluation(serial):
    out, results = serial
    rows = results["results"]
    assert [(r["method"], r["seed"]) for r in rows] == [
        ("ekf", None), ("hold", None), ("track", 1), ("track", 2)
    ]
    for r in rows:
        assert r["suite"] == "o1" and r["speed"] == 10.0
        assert r["kpis"]["dataset"] == "sets/o1-10-test.npz"
        assert r["kpis"]["trajectories"] == 6
        assert 0.0 < r["kpis"]["normalized_gain"] <= 1.0
    assert rows[2]["model"] == "models/o1-10-track-seed1"
    # Two seeds, two models: their weights differ.
    a = aoba.load_model(out / rows[2]["model"]).state_dict()
    b = aoba.load_model(out / rows[3]["model"]).state_dict()
    assert any((a[k] != b[k]).any() for k in a)
    text = (out / sweep.RESULTS_FILE).read_text()
    assert json.loads(text) == results
    assert text == json.dumps(results, sort_keys=True, indent=2) + "\n"
    assert results["grid"]["seeds"] == [1, 2]


def test_a_baseline_evaluates_as_aoba_evaluate_does(serial):
    out, results = serial
    hold = aoba.evaluate(out / "sets" / "o1-10-test.npz", aoba.baselines.hold(), name="hold")
    assert results["results"][1]["kpis"]["normalized_gain"] == hold["normalized_gain"]


def test_ray_sweep_equals_the_serial_one(serial, local_ray, tmp_path):
    out, _ = serial
    sweep.run(TINY, tmp_path, executor="ray")
    expected = (out / sweep.RESULTS_FILE).read_bytes()
    assert (tmp_path / sweep.RESULTS_FILE).read_bytes() == expected


def test_ray_failing_task_is_named(local_ray, tmp_path):
    with pytest.raises(sweep.SweepError, match=r"train track seed=1 suite=o1 speed=10.*lr=0") as e:
        sweep.run(BAD, tmp_path, executor="ray")
    assert e.value.task == "train track seed=1 suite=o1 speed=10"
    assert not (tmp_path / sweep.RESULTS_FILE).exists()


def test_serial_failing_task_is_named(tmp_path):
    with pytest.raises(sweep.SweepError, match=r"train track seed=1 suite=o1 speed=10.*ValueError: lr=0"):
        sweep.run(BAD, tmp_path)
    assert not (tmp_path / sweep.RESULTS_FILE).exists()


def test_missing_ray_says_how_to_install_it(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    with pytest.raises(ImportError, match=r'pip install "aoba\[ray\]"'):
        sweep.run(TINY, tmp_path, executor="ray")


@pytest.mark.parametrize(
    "change, message",
    [
        ({"seeds": ()}, "Grid.seeds: empty"),
        ({"models": ("gru",)}, "Grid.models: `gru`"),
        ({"baselines": ("lucky",)}, "Grid.baselines: `lucky`"),
        ({"speeds": (0.0,)}, "Grid.speeds: 0.0"),
        ({"train_options": {"seed": 3}}, "Grid.train_options: `seed`"),
        ({"seeds": (1, 1)}, "a seed appears twice"),
    ],
)
def test_a_bad_grid_is_refused_before_any_task(change, message, tmp_path):
    grid = sweep.Grid(**{**TINY.__dict__, **change})
    with pytest.raises(ValueError, match=message):
        sweep.run(grid, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_bad_run_arguments(tmp_path):
    with pytest.raises(ValueError, match="executor `dask`"):
        sweep.run(TINY, tmp_path, executor="dask")
    with pytest.raises(ValueError, match="num_cpus=0"):
        sweep.run(TINY, tmp_path, executor="ray", num_cpus=0)


def test_each_set_is_built_once_and_each_task_has_its_inputs(tmp_path):
    plan = sweep._Plan(TINY, str(tmp_path), "folder")
    names = [t[0] for t in plan.tasks]
    assert names == [
        "dataset train suite=o1 speed=10",
        "dataset val suite=o1 speed=10",
        "dataset test suite=o1 speed=10",
        "evaluate hold suite=o1 speed=10",
        "evaluate ekf suite=o1 speed=10",
        "train track seed=1 suite=o1 speed=10",
        "evaluate track seed=1 suite=o1 speed=10",
        "train track seed=2 suite=o1 speed=10",
        "evaluate track seed=2 suite=o1 speed=10",
    ]
    inputs = {t[0]: [names[d] for _, d in t[3]] for t in plan.tasks}
    assert inputs["train track seed=2 suite=o1 speed=10"] == [
        "dataset train suite=o1 speed=10", "dataset val suite=o1 speed=10"
    ]
    assert inputs["evaluate track seed=2 suite=o1 speed=10"] == [
        "dataset test suite=o1 speed=10", "train track seed=2 suite=o1 speed=10"
    ]
    assert inputs["evaluate ekf suite=o1 speed=10"] == ["dataset test suite=o1 speed=10"]
    assert [names[i] for i in plan.evaluations] == [n for n in names if n.startswith("evaluate")]


def test_object_store_files_are_written_where_missing(serial, tmp_path):
    """With share="object-store" a task's files travel as bytes, and a node
    without them (here: another out_dir) writes them before using them."""
    out, _ = serial
    for rel in ("sets/o1-10-test.npz", "models/o1-10-track-seed1"):
        art = sweep._artifact(str(out), rel, "object-store")
        assert art["files"]
        there = sweep._local(str(tmp_path), art)
        src = out / rel
        if src.is_dir():
            for name in art["files"]:
                assert (tmp_path / rel / name).read_bytes() == (src / name).read_bytes()
            assert "weights.bpk" in art["files"]
            aoba.load_model(there)
        else:
            assert (tmp_path / rel).read_bytes() == src.read_bytes()
    assert sweep._artifact(str(out), "sets/o1-10-test.npz", "folder")["files"] is None


def test_import_aoba_does_not_import_ray():
    import subprocess

    code = "import sys, aoba, aoba.sweep; assert 'ray' not in sys.modules, 'ray imported'"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
