"""Sweeps: a grid of training seeds x speeds x suites x methods, run serially
or as Ray tasks, gathered into one ``results.json``.

::

    from aoba import sweep
    grid = sweep.Grid(seeds=(1, 2), speeds=(10.0,), models=("track",),
                      baselines=("hold", "ekf"), train_options={"epochs": 1})
    results = sweep.run(grid, "out/sweep", executor="ray")

The tasks, and what each one writes under ``out_dir``:

- one per data set (a training, a validation and a test set per suite and
  speed), ``aoba.dataset`` written to ``sets/{suite}-{speed}-{kind}.npz``;
- one per (model kind, training seed, suite, speed): ``aoba.train`` on that
  suite and speed's training and validation sets into
  ``models/{suite}-{speed}-{kind}-seed{seed}``;
- one per (method, test set[, seed]): ``aoba.evaluate`` of a baseline, or of a
  trained model, on a test set.

Every task's inputs are the outputs of the tasks before it (with Ray, as
``ObjectRef`` arguments: Ray starts a task once its inputs exist), so each data
set is made once and shared. ``results.json`` (written atomically, keys
sorted, rows in a fixed order, paths relative to ``out_dir``) is the same,
byte for byte, whichever executor ran the grid.

``executor="ray"`` imports Ray (``pip install "aoba[ray]"``) and, unless Ray
is already initialised, calls ``ray.init()``, which joins the cluster named by
the ``RAY_ADDRESS`` environment variable (``ray start --head`` on one machine,
``ray start --address=HEAD:6379`` on the others) or else starts a local Ray on
this machine. The sets and models are files under ``out_dir``: on a cluster,
``out_dir`` is best a folder every node shares (NFS, ...). Without one, pass
``share="object-store"``: each task then also returns its files' bytes through
Ray's object store, and a task that needs them on another node writes them
under the same ``out_dir`` there first.
"""

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from . import _aoba

RESULTS_FILE = "results.json"
"""The file :func:`run` writes under its ``out_dir``."""

BASELINES = ("hold", "ekf", "arima", "drift", "oracle", "window_oracle")
"""The baselines a grid can name (``aoba.baselines``)."""

MODEL_KINDS = ("track", "scan", "lstm", "lstm-track")
"""The model kinds a grid can train (``aoba.train``'s ``kind``)."""


@dataclass(frozen=True)
class Grid:
    """What a sweep runs.

    ``seeds``: the training seeds (one model per seed, kind, suite and speed);
    ``speeds``: m/s, one set of data sets per speed; ``suites``: name ->
    keyword arguments of ``aoba.dataset`` (``{"o1": {}}``, ``{"routes":
    {"mobility": "routes", "blockers": 4}}``, ...) that make that suite's sets;
    ``models``: model kinds to train; ``baselines``: baseline names. The sets
    have ``train_trajectories``, ``val_trajectories`` and
    ``test_trajectories``, their seeds drawn from ``data_seed`` (the test set
    ``data_seed``, the training and validation sets ``data_seed * 7919 + 1``
    and ``+ 2``, as ``aoba train`` derives them). ``train_options`` are keyword
    arguments of ``aoba.train`` (``epochs``, ``lr``, ``batch``, ...; not
    ``kind`` or ``seed``), ``protocol`` those of ``aoba.evaluate`` (the same
    for every method).
    """

    seeds: Sequence[int] = (1,)
    speeds: Sequence[float] = (10.0,)
    suites: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: {"o1": {}})
    models: Sequence[str] = ("track",)
    baselines: Sequence[str] = ("hold", "ekf")
    train_trajectories: int = 1024
    val_trajectories: int = 256
    test_trajectories: int = 256
    data_seed: int = 1
    train_options: Mapping[str, Any] = field(default_factory=dict)
    protocol: Mapping[str, Any] = field(default_factory=dict)

    def check(self) -> None:
        """Raise ``ValueError`` naming the first field that cannot run."""
        for name in ("seeds", "speeds", "suites"):
            if len(getattr(self, name)) == 0:
                raise ValueError(f"Grid.{name}: empty; give at least one")
        if not self.models and not self.baselines:
            raise ValueError("Grid.models and Grid.baselines: both empty; name at least one method")
        for kind in self.models:
            if kind not in MODEL_KINDS:
                raise ValueError(f"Grid.models: `{kind}`: expected one of {', '.join(MODEL_KINDS)}")
        for name in self.baselines:
            if name not in BASELINES:
                raise ValueError(f"Grid.baselines: `{name}`: expected one of {', '.join(BASELINES)}")
        for v in self.speeds:
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"Grid.speeds: {v!r}: a speed is a positive number of m/s")
        for name in self.suites:
            if not name or "/" in name or name.startswith("."):
                raise ValueError(f"Grid.suites: {name!r}: a suite's name names its files; use letters, digits, - or _")
        for key in ("kind", "seed"):
            if key in self.train_options:
                raise ValueError(f"Grid.train_options: `{key}` is set by the grid (Grid.models, Grid.seeds)")
        for label, n in (("train", self.train_trajectories), ("val", self.val_trajectories),
                         ("test", self.test_trajectories)):
            if not (isinstance(n, int) and n >= 1):
                raise ValueError(f"Grid.{label}_trajectories: {n!r}: at least 1 trajectory")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"Grid.seeds: {list(self.seeds)}: a seed appears twice")

    def to_dict(self) -> Dict[str, Any]:
        """The grid as JSON values (what ``results.json`` records under ``grid``)."""
        return {
            "seeds": [int(s) for s in self.seeds],
            "speeds": [float(v) for v in self.speeds],
            "suites": {k: dict(v) for k, v in self.suites.items()},
            "models": list(self.models),
            "baselines": list(self.baselines),
            "train_trajectories": self.train_trajectories,
            "val_trajectories": self.val_trajectories,
            "test_trajectories": self.test_trajectories,
            "data_seed": self.data_seed,
            "train_options": dict(self.train_options),
            "protocol": dict(self.protocol),
        }


class SweepError(RuntimeError):
    """A task of the sweep failed; ``task`` names it, the message says why."""

    def __init__(self, task: str, message: str):
        super().__init__(f"sweep task `{task}` failed: {message}")
        self.task = task
        self.reason = message

    def __reduce__(self):
        return (SweepError, (self.task, self.reason))


# --- Files passed between tasks ----------------------------------------------------------------


def _artifact(out_dir: str, rel: str, share: str) -> Dict[str, Any]:
    """What a task hands on: the path ``rel`` under ``out_dir`` and, when the
    object store carries the files, their bytes (a folder's files by name)."""
    files: Optional[Dict[str, bytes]] = None
    if share == "object-store":
        at = os.path.join(out_dir, rel)
        if os.path.isdir(at):
            files = {}
            for name in sorted(os.listdir(at)):
                p = os.path.join(at, name)
                if os.path.isfile(p) and not name.startswith("."):
                    with open(p, "rb") as f:
                        files[name] = f.read()
        else:
            with open(at, "rb") as f:
                files = {"": f.read()}
    return {"path": rel, "files": files}


def _local(out_dir: str, art: Dict[str, Any]) -> str:
    """The artifact's path on this node, its files written there first when
    they came through the object store and are not here yet."""
    at = os.path.join(out_dir, art["path"])
    files = art.get("files")
    if files is None or os.path.exists(at):
        return at
    if "" in files:
        _write_atomic(at, files[""])
    else:
        os.makedirs(at, exist_ok=True)
        for name, data in files.items():
            _write_atomic(os.path.join(at, name), data)
    return at


def _write_atomic(path: str, data: bytes) -> None:
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-" + os.path.basename(path))
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


# --- The tasks (plain functions: the serial executor calls them, Ray wraps them) ---------------


def _guarded(name: str, job: Callable[[], Any]) -> Any:
    try:
        return job()
    except SweepError:
        raise
    except Exception as e:  # noqa: BLE001  (any failure is the task's)
        raise SweepError(name, f"{type(e).__name__}: {e}") from e


def _build_set(name: str, out_dir: str, rel: str, share: str, kind: str, speed: float,
               trajectories: int, seed: int, options: Dict[str, Any]) -> Dict[str, Any]:
    def job():
        path = os.path.join(out_dir, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        _aoba.dataset(kind, speed, trajectories, seed, **options).save(path)
        return _artifact(out_dir, rel, share)

    return _guarded(name, job)


def _train_model(name: str, out_dir: str, rel: str, share: str, kind: str, seed: int,
                 train_art: Dict[str, Any], val_art: Dict[str, Any],
                 options: Dict[str, Any]) -> Dict[str, Any]:
    def job():
        train_path, val_path = _local(out_dir, train_art), _local(out_dir, val_art)
        _aoba.train(train_path, val_path, os.path.join(out_dir, rel), kind=kind, seed=seed, **options)
        return _artifact(out_dir, rel, share)

    return _guarded(name, job)


def _evaluate(name: str, out_dir: str, row: Dict[str, Any], set_art: Dict[str, Any],
              model_art: Optional[Dict[str, Any]], protocol: Dict[str, Any]) -> Dict[str, Any]:
    def job():
        path = _local(out_dir, set_art)
        if model_art is None:
            predictor = _aoba.baseline(row["method"])
        else:
            predictor = _aoba.load_model(_local(out_dir, model_art))
        kpis = _aoba.evaluate(path, predictor, name=row["method"], **protocol)
        # The set as out_dir names it: the same whatever folder the sweep ran in.
        kpis["dataset"] = set_art["path"]
        out = dict(row)
        out["kpis"] = kpis
        if model_art is not None:
            out["model"] = model_art["path"]
        return out

    return _guarded(name, job)


# --- The plan and the executors ----------------------------------------------------------------


def _speed_label(v: float) -> str:
    return f"{float(v):g}"


class _Plan:
    """The tasks of a grid in a fixed order, each with its inputs' indices."""

    def __init__(self, grid: Grid, out_dir: str, share: str):
        self.tasks: List[Tuple[str, Callable[..., Any], Tuple[Any, ...], Tuple[int, ...]]] = []
        self.evaluations: List[int] = []
        for suite, options in grid.suites.items():
            options = dict(options)
            for speed in grid.speeds:
                tag = f"{suite}-{_speed_label(speed)}"
                sets = {}
                for kind, n, seed in (
                    ("train", grid.train_trajectories, grid.data_seed * 7919 + 1),
                    ("val", grid.val_trajectories, grid.data_seed * 7919 + 2),
                    ("test", grid.test_trajectories, grid.data_seed),
                ):
                    rel = f"sets/{tag}-{kind}.npz"
                    name = f"dataset {kind} suite={suite} speed={_speed_label(speed)}"
                    sets[kind] = self._add(name, _build_set, (out_dir, rel, share, kind, float(speed), n, seed, options), ())
                row = {"suite": suite, "speed": float(speed)}
                for method in grid.baselines:
                    name = f"evaluate {method} suite={suite} speed={_speed_label(speed)}"
                    r = dict(row, method=method, seed=None, learned=False)
                    self.evaluations.append(
                        self._add(name, _evaluate, (out_dir, r, None, None, dict(grid.protocol)), (sets["test"],), slots=(2,)))
                for kind in grid.models:
                    for seed in grid.seeds:
                        rel = f"models/{tag}-{kind}-seed{seed}"
                        name = f"train {kind} seed={seed} suite={suite} speed={_speed_label(speed)}"
                        t = self._add(name, _train_model,
                                      (out_dir, rel, share, kind, int(seed), None, None, dict(grid.train_options)),
                                      (sets["train"], sets["val"]), slots=(5, 6))
                        name = f"evaluate {kind} seed={seed} suite={suite} speed={_speed_label(speed)}"
                        r = dict(row, method=kind, seed=int(seed), learned=True)
                        self.evaluations.append(
                            self._add(name, _evaluate, (out_dir, r, None, None, dict(grid.protocol)),
                                      (sets["test"], t), slots=(2, 3)))

    def _add(self, name, fn, args, deps, slots=()):
        self.tasks.append((name, fn, args, tuple(zip(slots, deps))))
        return len(self.tasks) - 1

    @staticmethod
    def fill(args: Tuple[Any, ...], deps, values) -> Tuple[Any, ...]:
        out = list(args)
        for slot, dep in deps:
            out[slot] = values[dep]
        return tuple(out)


def _run_serial(plan: _Plan) -> List[Dict[str, Any]]:
    values: List[Any] = []
    for name, fn, args, deps in plan.tasks:
        values.append(fn(name, *_Plan.fill(args, deps, values)))
    return [values[i] for i in plan.evaluations]


def _import_ray():
    try:
        import ray  # noqa: PLC0415  (optional: only executor="ray" needs it)
    except ImportError as e:
        raise ImportError(
            'executor="ray" needs Ray, which is not installed: pip install "aoba[ray]" '
            '(or pip install "ray>=2.9")'
        ) from e
    return ray


def ray_runtime_env(num_cpus: float = 1) -> Dict[str, Any]:
    """The runtime environment of the sweep's Ray tasks that ask for
    ``num_cpus`` CPUs: Rust's thread pool (rayon) in their workers as wide as
    that (``RAYON_NUM_THREADS``), so that tasks running side by side do not
    each spread over every core of the node and fight for them.

    :func:`run` gives it to each task; passing it to ``ray.init`` too
    (``ray.init(runtime_env=sweep.ray_runtime_env())``, as :func:`run` does
    when it starts Ray itself) lets the tasks use the workers Ray starts with
    the job instead of starting their own.
    """
    return {"env_vars": {"RAYON_NUM_THREADS": str(max(1, int(num_cpus)))}}


def _run_ray(plan: _Plan, num_cpus: float) -> List[Dict[str, Any]]:
    ray = _import_ray()
    env = ray_runtime_env(num_cpus)
    if not ray.is_initialized():
        ray.init(runtime_env=env)  # RAY_ADDRESS, when set, names the cluster to join
    remotes: Dict[Any, Any] = {}
    refs: List[Any] = []
    for name, fn, args, deps in plan.tasks:
        remote = remotes.get(fn)
        if remote is None:
            remote = remotes[fn] = ray.remote(fn)
        # ObjectRefs as arguments: Ray runs the task once its inputs exist and
        # passes their values.
        call_args = _Plan.fill(args, deps, refs)
        refs.append(remote.options(num_cpus=num_cpus, name=name, max_retries=0, runtime_env=env).remote(name, *call_args))
    out = []
    for i in plan.evaluations:
        try:
            out.append(ray.get(refs[i]))
        except ray.exceptions.RayTaskError as e:
            for r in refs:  # the tasks not yet run are of no use now
                ray.cancel(r)
            cause = e.cause if getattr(e, "cause", None) is not None else e
            if isinstance(cause, SweepError):
                raise SweepError(cause.task, cause.reason) from None
            raise SweepError(plan.tasks[i][0], f"{type(cause).__name__}: {cause}") from None
    return out


def _order(row: Dict[str, Any]) -> Tuple[Any, ...]:
    return (row["suite"], row["speed"], row["learned"], row["method"],
            -1 if row["seed"] is None else row["seed"])


def run(grid: Grid, out_dir: "os.PathLike[str] | str", executor: str = "serial", *,
        num_cpus: float = 1, share: str = "folder") -> Dict[str, Any]:
    """Run every task of ``grid`` and write ``out_dir/results.json``; return its contents.

    ``executor``: ``serial`` (one task after another in this process) or
    ``ray`` (each a Ray task asking for ``num_cpus`` CPUs; ``ray.init()`` is
    called unless Ray is initialised, joining the cluster of ``RAY_ADDRESS``
    if set). ``share``: ``folder`` (the tasks read each other's files under
    ``out_dir``, a folder every node sees) or ``object-store`` (the files'
    bytes also travel through Ray's object store, for nodes that share no
    folder). A failed task raises :class:`SweepError` naming it (the files
    already made stay). Each run needs a new ``out_dir``: a model folder that
    already holds a model is refused, as ``aoba.train`` refuses it.

    ``results.json``: ``{"grid": grid.to_dict(), "results": [...]}``, a row
    per evaluation (``suite``, ``speed``, ``method``, ``learned``, ``seed``
    (null for a baseline), ``model`` (a trained model's folder), ``kpis``: the
    dict of ``aoba.evaluate``), ordered by suite, speed, baselines before
    models, method and seed.
    """
    grid.check()
    if executor not in ("serial", "ray"):
        raise ValueError(f"executor `{executor}`: expected serial or ray")
    if share not in ("folder", "object-store"):
        raise ValueError(f"share `{share}`: expected folder or object-store")
    if not (isinstance(num_cpus, (int, float)) and num_cpus > 0):
        raise ValueError(f"num_cpus={num_cpus!r}: each task needs a positive number of CPUs")
    out = os.path.abspath(os.fspath(out_dir))
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"out_dir {out}: is a file; name a folder")
    os.makedirs(out, exist_ok=True)
    plan = _Plan(grid, out, share)
    rows = _run_serial(plan) if executor == "serial" else _run_ray(plan, num_cpus)
    results = {"grid": grid.to_dict(), "results": sorted(rows, key=_order)}
    text = json.dumps(results, sort_keys=True, indent=2) + "\n"
    _write_atomic(os.path.join(out, RESULTS_FILE), text.encode())
    return results


__all__ = ["BASELINES", "Grid", "MODEL_KINDS", "RESULTS_FILE", "SweepError", "ray_runtime_env", "run"]
