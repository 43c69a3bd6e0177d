"""Throughput of `dualcarry sweep` (issue #17): the same 2 000 plans in this process, one after the other, and on the
embedded LocalCluster (2 worker processes), in the same run.

    python benches/sweep_bench.py [--runs 2000] [--workers 2] [--map narrow-passage-1]
        [--planner "{algorithm: trrt-path, guide_resolution: 0.15}"]

The default planner is the thesis's T-RRT-Path on a finer guide grid than its default: about 10 ms per plan on
this machine class, the plan length the issue names (the defaults plan in 2-4 ms, where any engine's share grows).

Figures:
- ratio: single-process wall time / LocalCluster wall time, from the first task submitted to the last row kept
  (the cluster's start, a few seconds once per sweep, is reported beside it, and the ratio with it included);
- engine overhead per run, wall: (workers x cluster wall − the tasks' own seconds) / the tasks' own seconds;
- engine overhead per run, CPU: (CPU seconds of every process of the cluster, this one included, during the
  sweep − the single-process CPU seconds) / the single-process CPU seconds. It does not depend on what else the
  machine runs, so it is the figure to trust on a shared machine;
- ratio, CPU: workers x single-process CPU seconds / the cluster's CPU seconds: the ratio the sweep reaches when
  each worker has a core of its own and every process of the cluster shares them (a quiet machine).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import psutil

from dualcarry.sweep import EngineOptions, expand, parse_spec, run_sweep
from dualcarry.sweep.engine import connect
from dualcarry.sweep.runs import execute_batch


def _cpu(procs: list[psutil.Process]) -> float:
    total = 0.0
    for p in procs:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.NoSuchProcess:
            pass
    return total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--map", default="narrow-passage-1")
    ap.add_argument("--planner", default="{algorithm: trrt-path, guide_resolution: 0.15}", help="a sweep planner entry")
    ap.add_argument("--batch-size", type=int, default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    text = f"maps: [{args.map}]\nplanners: [{args.planner}]\nseeds: {args.runs}\n"
    spec = parse_spec(text, "bench.yaml")
    runs = expand(spec)

    # single process: every run in a row, here
    me = psutil.Process()
    cpu0, wall0 = _cpu([me]), time.perf_counter()
    rows = execute_batch(runs)
    single_wall, single_cpu = time.perf_counter() - wall0, _cpu([me]) - cpu0
    plan_ms = statistics.median(r["total_time"] for r in rows) * 1000
    assert all(r["error"] is None for r in rows)

    with tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        with connect(EngineOptions(workers=args.workers)) as (client, workers):
            startup = time.perf_counter() - started
            pids = list(client.run(os.getpid).values())
            procs = [me, *[psutil.Process(p) for p in pids]]
            cpu0 = _cpu(procs)
            outcome = run_sweep(
                spec,
                Path(tmp) / "results.parquet",
                EngineOptions(scheduler=client.scheduler.address, batch_size=args.batch_size, progress=False),
            )
            cluster_cpu = _cpu(procs) - cpu0
    cluster_wall = outcome.run_time
    result = {
        "runs": args.runs,
        "map": args.map,
        "planner": spec.planners[0].label,
        "plan_median_ms": plan_ms,
        "workers": workers,
        "batches": outcome.batches,
        "single_wall_s": single_wall,
        "single_cpu_s": single_cpu,
        "cluster_startup_s": startup,
        "cluster_wall_s": cluster_wall,
        "cluster_wall_with_startup_s": cluster_wall + startup,
        "ratio": single_wall / cluster_wall,
        "ratio_with_startup": single_wall / (cluster_wall + startup),
        "tasks_wall_s": outcome.compute_time,
        "tasks_cpu_s": outcome.compute_cpu,
        "overhead_wall": (workers * cluster_wall - outcome.compute_time) / outcome.compute_time,
        "overhead_cpu": (cluster_cpu - single_cpu) / single_cpu,
        "ratio_cpu": workers * single_cpu / cluster_cpu,
        "cluster_cpu_s": cluster_cpu,
        "load_average": os.getloadavg(),
        "cpus": os.cpu_count(),
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"{args.runs} plans of {result['planner']} on {args.map}: median plan {plan_ms:.1f} ms")
    print(f"single process   {single_wall:7.2f} s wall, {single_cpu:7.2f} s CPU")
    print(
        f"in the tasks     {outcome.compute_time:7.2f} s wall, {outcome.compute_cpu:7.2f} s CPU (summed over workers)"
    )
    print(
        f"LocalCluster x{workers} {cluster_wall:7.2f} s wall ({outcome.batches} tasks), "
        f"{cluster_cpu:7.2f} s CPU of all its processes; start {startup:.2f} s"
    )
    print(
        f"ratio            {result['ratio']:.2f}x wall ({result['ratio_with_startup']:.2f}x with the cluster's start), "
        f"{result['ratio_cpu']:.2f}x CPU-time based"
    )
    print(f"engine overhead  {result['overhead_wall']:.1%} per run (wall), {result['overhead_cpu']:.1%} (CPU)")
    print(
        f"load average     {' '.join(f'{v:.2f}' for v in result['load_average'])} on {os.cpu_count()} CPUs",
        file=sys.stdout,
    )


if __name__ == "__main__":
    main()
