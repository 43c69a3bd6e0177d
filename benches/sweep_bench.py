"""Throughput of `dualcarry sweep` (issue #17): the same 2 000 plans in this process, one after the other, and on the
embedded LocalCluster (2 worker processes), in the same run: in interleaved rounds (A B B A), so that a change
of the machine's load falls on both sides alike.

    python benches/sweep_bench.py [--runs 2000] [--workers 2] [--map narrow-passage-1]
        [--planner "{algorithm: trrt-path, guide_resolution: 0.15}"]

The default planner is the thesis's T-RRT-Path on a finer guide grid than its default: about 10 ms per plan on
this machine class, the plan length the issue names (the defaults plan in 2-4 ms, where any engine's share grows).

Figures:
- ratio: single-process wall time / LocalCluster wall time, from the first task submitted to the last row kept
  (the engine's whole path: batching, Dask, the Parquet parts, the compaction left out; the cluster's start, a few
  seconds once per sweep, is reported beside it, and the ratio with it included), also per round;
- engine overhead per run, wall: (workers x cluster wall − the tasks' own seconds) / the tasks' own seconds;
- engine overhead per run, CPU: (CPU seconds of every process of the cluster, this one included, during the
  sweep − the single-process CPU seconds) / the single-process CPU seconds. It does not depend on what else the
  machine runs, so it is the figure to trust on a shared machine;
- ratio, CPU: workers x single-process CPU seconds / the cluster's CPU seconds: the ratio the sweep reaches when
  each worker has a core of its own and every process of the cluster shares them (a quiet machine);
- the machine's own ceiling: the same runs on a plain `ProcessPoolExecutor` of as many processes (no Dask, no
  Parquet), in the same rounds; cluster rate / pool rate is the engine's efficiency on this machine, whatever it
  can do in parallel at the time.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import multiprocessing
import os
import statistics
import tempfile
import time
from pathlib import Path

import psutil

from dualcarry.sweep import EngineOptions, expand, parse_spec
from dualcarry.sweep.engine import connect, run_jobs
from dualcarry.sweep.runs import auto_batch_size, columns, execute_batch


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
    ap.add_argument("--rounds", type=int, default=4, help="interleaved rounds (ABBA) the runs are split into")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--map", default="narrow-passage-1")
    ap.add_argument("--planner", default="{algorithm: trrt-path, guide_resolution: 0.15}", help="a sweep planner entry")
    ap.add_argument("--batch-size", type=int, default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    text = f"maps: [{args.map}]\nplanners: [{args.planner}]\nseeds: {args.runs}\n"
    spec = parse_spec(text, "bench.yaml")
    runs = expand(spec)
    size = -(-len(runs) // args.rounds)
    chunks = [runs[i : i + size] for i in range(0, len(runs), size)]
    me = psutil.Process()
    single = {"wall": 0.0, "cpu": 0.0}
    cluster = {"wall": 0.0, "cpu": 0.0, "tasks_wall": 0.0, "tasks_cpu": 0.0, "batches": 0}
    pool_wall = 0.0
    round_ratios = []
    plan_times: list[float] = []
    pool = concurrent.futures.ProcessPoolExecutor(args.workers, mp_context=multiprocessing.get_context("forkserver"))
    list(pool.map(execute_batch, [chunks[0][:2]] * args.workers))  # started and warm, as the cluster's workers

    with tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        with connect(EngineOptions(workers=args.workers)) as (client, workers):
            startup = time.perf_counter() - started
            pids = list(client.run(os.getpid).values())
            procs = [me, *[psutil.Process(p) for p in pids]]
            # Same runs on both sides, in rounds A B B A ...: the machine's load drifts, and each side sees it alike.
            for k, chunk in enumerate(chunks):
                order = ("single", "cluster", "pool") if k % 2 == 0 else ("pool", "cluster", "single")
                walls = {}
                for side in order:
                    if side == "single":
                        cpu0, wall0 = _cpu([me]), time.perf_counter()
                        rows = execute_batch(chunk)
                        walls[side] = time.perf_counter() - wall0
                        single["wall"] += walls[side]
                        single["cpu"] += _cpu([me]) - cpu0
                        assert all(r["error"] is None for r in rows)
                        plan_times += [r["total_time"] for r in rows]
                    elif side == "pool":
                        wall0 = time.perf_counter()
                        step = auto_batch_size(len(chunk), args.workers, False)
                        list(pool.map(execute_batch, [chunk[i : i + step] for i in range(0, len(chunk), step)]))
                        walls[side] = time.perf_counter() - wall0
                        pool_wall += walls[side]
                    else:
                        cpu0 = _cpu(procs)
                        outcome = run_jobs(
                            chunk,
                            execute_batch,
                            columns(spec),
                            Path(tmp) / f"round{k}.parquet",
                            f"{spec.fingerprint}-{k}",
                            EngineOptions(
                                scheduler=client.scheduler.address, batch_size=args.batch_size, progress=False
                            ),
                            batch_size=lambda todo, workers: auto_batch_size(todo, workers, False),
                        )
                        walls[side] = outcome.run_time
                        cluster["cpu"] += _cpu(procs) - cpu0
                        cluster["wall"] += outcome.run_time
                        cluster["tasks_wall"] += outcome.compute_time
                        cluster["tasks_cpu"] += outcome.compute_cpu
                        cluster["batches"] += outcome.batches
                round_ratios.append(walls["single"] / walls["cluster"])
    pool.shutdown()
    plan_ms = statistics.median(plan_times) * 1000
    result = {
        "runs": len(runs),
        "rounds": len(chunks),
        "map": args.map,
        "planner": spec.planners[0].label,
        "plan_median_ms": plan_ms,
        "single_cpu_per_plan_ms": single["cpu"] / len(runs) * 1000,
        "workers": workers,
        "batches": cluster["batches"],
        "single_wall_s": single["wall"],
        "single_cpu_s": single["cpu"],
        "cluster_startup_s": startup,
        "cluster_wall_s": cluster["wall"],
        "ratio": single["wall"] / cluster["wall"],
        "ratio_with_startup": single["wall"] / (cluster["wall"] + startup),
        "round_ratios": round_ratios,
        "ratio_median_of_rounds": statistics.median(round_ratios),
        "tasks_wall_s": cluster["tasks_wall"],
        "tasks_cpu_s": cluster["tasks_cpu"],
        "overhead_wall": (workers * cluster["wall"] - cluster["tasks_wall"]) / cluster["tasks_wall"],
        "overhead_cpu": (cluster["cpu"] - single["cpu"]) / single["cpu"],
        "ratio_cpu": workers * single["cpu"] / cluster["cpu"],
        "pool_wall_s": pool_wall,
        "pool_ratio": single["wall"] / pool_wall,
        "engine_efficiency": pool_wall / cluster["wall"],
        "cluster_cpu_s": cluster["cpu"],
        "load_average": os.getloadavg(),
        "cpus": os.cpu_count(),
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(
        f"{len(runs)} plans of {result['planner']} on {args.map} in {len(chunks)} interleaved rounds: median plan "
        f"{plan_ms:.1f} ms ({result['single_cpu_per_plan_ms']:.1f} ms CPU)"
    )
    print(f"single process   {single['wall']:7.2f} s wall, {single['cpu']:7.2f} s CPU")
    print(
        f"in the tasks     {cluster['tasks_wall']:7.2f} s wall, {cluster['tasks_cpu']:7.2f} s CPU (summed over workers)"
    )
    print(
        f"LocalCluster x{workers} {cluster['wall']:7.2f} s wall ({cluster['batches']} tasks), "
        f"{cluster['cpu']:7.2f} s CPU of all its processes; start {startup:.2f} s"
    )
    print(
        f"ratio            {result['ratio']:.2f}x wall ({result['ratio_with_startup']:.2f}x with the cluster's start; "
        f"rounds {' '.join(f'{r:.2f}' for r in round_ratios)}), {result['ratio_cpu']:.2f}x CPU-time based"
    )
    print(
        f"plain pool x{args.workers}    {pool_wall:7.2f} s wall: ratio {result['pool_ratio']:.2f}x, the machine's "
        f"ceiling now; the cluster reaches {result['engine_efficiency']:.1%} of the pool's rate"
    )
    print(f"engine overhead  {result['overhead_wall']:.1%} per run (wall), {result['overhead_cpu']:.1%} (CPU)")
    print(f"load average     {' '.join(f'{v:.2f}' for v in result['load_average'])} on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
