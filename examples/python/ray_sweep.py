"""A sweep on Ray: training seeds x speeds x suites x methods (learned models
and baselines), each data set built once, one Ray task per training and per
evaluation, gathered into one results.json (the same bytes as a serial run).

    pip install "./crates/aoba-py[ray]"
    python examples/python/ray_sweep.py --quick            # a local Ray on this machine
    RAY_ADDRESS=HEAD:6379 python examples/python/ray_sweep.py   # a cluster (ray start ...)

On a cluster, --out is best a folder every node shares; without one pass
--share object-store (the files travel through Ray's object store).
--executor serial runs the same tasks one after another, without Ray.
"""

import argparse
import json
import time

from aoba import sweep


def grid(quick: bool) -> sweep.Grid:
    if quick:
        return sweep.Grid(
            seeds=(1, 2), speeds=(10.0,), suites={"o1": {}}, models=("track",),
            baselines=("hold", "ekf"), train_trajectories=64, val_trajectories=16,
            test_trajectories=32, train_options={"epochs": 2, "batch": 16, "lr": 1e-3},
        )
    return sweep.Grid(
        seeds=(1, 2, 3), speeds=(5.0, 10.0, 20.0),
        suites={"o1": {}, "routes": {"mobility": "routes", "blockers": 4}},
        models=("track", "lstm"), baselines=("hold", "ekf", "drift", "window_oracle"),
        train_trajectories=2048, val_trajectories=256, test_trajectories=512,
        train_options={"epochs": 20},
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="a tiny grid (well under a minute on 2 cores)")
    p.add_argument("--out", default="aoba-out/ray-sweep", help="output folder (a new one per run)")
    p.add_argument("--executor", choices=("ray", "serial"), default="ray")
    p.add_argument("--address", help="the Ray cluster to join (default: $RAY_ADDRESS, else a local Ray)")
    p.add_argument("--num-cpus", type=float, default=1, help="CPUs each task asks for")
    p.add_argument("--share", choices=("folder", "object-store"), default="folder")
    a = p.parse_args()
    if a.executor == "ray":
        import ray

        # address=None: RAY_ADDRESS if set, else a local Ray. The sweep's runtime
        # environment for the whole job: its tasks use the workers Ray starts.
        ray.init(address=a.address, runtime_env=sweep.ray_runtime_env(a.num_cpus))
    t0 = time.perf_counter()
    results = sweep.run(grid(a.quick), a.out, executor=a.executor, num_cpus=a.num_cpus, share=a.share)
    seconds = time.perf_counter() - t0
    print(f"{'suite':<8} {'speed':>5}  {'method':<14} {'seed':>4}  {'gain':>6}  {'top-1':>6}")
    for r in results["results"]:
        k = r["kpis"]
        seed = "-" if r["seed"] is None else r["seed"]
        print(f"{r['suite']:<8} {r['speed']:>5g}  {r['method']:<14} {seed:>4}  "
              f"{k['normalized_gain']:>6.3f}  {k['top1_accuracy']:>6.3f}")
    print(json.dumps({"executor": a.executor, "seconds": round(seconds, 1),
                      "results": f"{a.out}/{sweep.RESULTS_FILE}"}))


if __name__ == "__main__":
    main()
