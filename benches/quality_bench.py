#!/usr/bin/env python3
"""Plan quality on seeded generated maps (the tuning set) and on the four Table 6.1 maps (the check), issue #10.

    python3 benches/quality_bench.py [--seeds 20] [--first-seed 1] [--kinds corridor,narrow,...]
        [--algorithms trrt-path,trrt,rrt-path] [--param NAME=VALUE ...] [--jobs 2] [--no-check] [--no-generated]

Generated maps (`dualcarry.maps.generate.generated_map`, every kind of `KINDS`, seeds first-seed ..
first-seed + seeds − 1): per kind and planner the success rate within `max_nodes` (10 000), the median path
cost (eq. 6.1 summed over the path's nodes; its mean and 90th percentile beside), the median of max |d − l|,
the median total time and the number of successful paths that fail the independent check (every node
feasible, every edge passing the exact continuous motion check of `Map.motion_feasible`, each UAV ≤ one step
per edge). Then, unless --no-check, the four shipped
Table 6.1 maps with 20 seeds each, ours against the thesis: path cost and success per planner.

Defaults are each planner's documented defaults; --param changes them (as `dualcarry plan --param`). Tune with
the generated maps; the shipped maps are the check. Quote the machine load (`uptime`) with any time.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import statistics
import sys
import time
from typing import Any

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import dualcarry as dc  # noqa: E402
from dualcarry.maps.generate import KINDS, generated_map  # noqa: E402
from dualcarry.planning.bench import THESIS_MAPS, THESIS_TABLE  # noqa: E402

_MAPS: dict[Any, Any] = {}


def path_problems(m: Any, path: np.ndarray, step: float, tolerance: float) -> list[str]:
    """What is wrong with a returned path, checked independently of the planner (empty: nothing)."""
    out = []
    if not np.all(m.feasible(path)):
        out.append("infeasible node")
    if len(path) > 1:
        if not np.all(m.motion_feasible(path[:-1], path[1:])):
            out.append("infeasible edge")
        moves = np.maximum(np.hypot(*(path[1:, :2] - path[:-1, :2]).T), np.hypot(*(path[1:, 2:] - path[:-1, 2:]).T))
        if moves.max() > max(step, tolerance) + 1e-9:
            out.append(f"a UAV moved {moves.max():.3f} m in one edge")
    return out


def _load(key: Any) -> Any:
    if key not in _MAPS:
        _MAPS[key] = generated_map(*key) if isinstance(key, tuple) else dc.load_map(key)
    return _MAPS[key]


def run_one(task: tuple[Any, dc.PlanParams]) -> dict[str, Any]:
    key, params = task
    m = _load(key)
    r = dc.plan(m, params)
    row: dict[str, Any] = {
        "map": m.name,
        "kind": key[0] if isinstance(key, tuple) else m.name,
        "algorithm": params.algorithm.value,
        "seed": params.seed,
        "success": bool(r.success),
        "time": float(r.stats["total_time"]),
        "tree_nodes": int(r.stats["tree_nodes"]),
    }
    if r.success:
        path = np.asarray(r.path)
        d = np.hypot(path[:, 2] - path[:, 0], path[:, 3] - path[:, 1])
        dev = np.abs(d - m.formation.ideal_distance)
        row |= {
            "cost": float(r.stats["path_cost"]),
            "max_dev": float(dev.max()),
            "path_nodes": len(path),
            "problems": path_problems(m, path, params.step, params.goal_tolerance),
        }
    return row


def run_all(tasks: list[tuple[Any, dc.PlanParams]], jobs: int) -> list[dict[str, Any]]:
    if jobs <= 1:
        return [run_one(t) for t in tasks]
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    with ctx.Pool(jobs) as pool:
        return list(pool.imap(run_one, tasks, chunksize=4))


def med(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in rows if r["success"]]
    return {
        "runs": len(rows),
        "success": len(ok) / len(rows),
        "cost": med([r["cost"] for r in ok]),
        "mean_cost": statistics.fmean([r["cost"] for r in ok]) if ok else float("nan"),
        "p90_cost": float(np.quantile([r["cost"] for r in ok], 0.9)) if ok else float("nan"),
        "max_dev": med([r["max_dev"] for r in ok]),
        "time_ms": 1e3 * med([r["time"] for r in rows]),
        "tree_nodes": med([r["tree_nodes"] for r in rows]),
        "bad_paths": sum(bool(r["problems"]) for r in ok),
        "failed": [r["map"] for r in rows if not r["success"]],
    }


def params_for(algorithm: str, words: list[str], seed: int) -> dc.PlanParams:
    p = dc.PlanParams.for_algorithm(algorithm)
    for w in words:
        name, _, text = w.partition("=")
        p = p.with_text(name.strip(), text.strip())
    return p.replace(seed=seed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--algorithms", default="trrt-path,trrt,rrt-path")
    ap.add_argument("--param", action="append", default=[], help="NAME=VALUE, as dualcarry plan --param")
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--check-seeds", type=int, default=20, help="seeds per shipped map (default 20)")
    ap.add_argument("--no-check", action="store_true", help="skip the shipped Table 6.1 maps")
    ap.add_argument("--no-generated", action="store_true", help="skip the generated maps")
    ap.add_argument("--show-failures", action="store_true")
    a = ap.parse_args()
    algorithms = [x for x in a.algorithms.split(",") if x]
    kinds = [k for k in a.kinds.split(",") if k]
    for k in kinds:
        if k not in KINDS:
            sys.exit(f"quality_bench.py: unknown kind {k!r} (known: {', '.join(KINDS)})")
    t0 = time.perf_counter()
    print(f"parameters changed: {', '.join(a.param) or 'none'}; load: {os.getloadavg()[0]:.2f}")
    if not a.no_generated:
        seeds = range(a.first_seed, a.first_seed + a.seeds)
        tasks = [((k, s), params_for(alg, a.param, s)) for alg in algorithms for k in kinds for s in seeds]
        rows = run_all(tasks, a.jobs)
        print(f"\ngenerated maps, seeds {seeds[0]}..{seeds[-1]}: medians (cost over successes, time over all runs)")
        print(
            f"{'planner':<10}{'kind':<10}{'success':>9}{'cost':>10}{'mean':>10}{'p90':>10}{'max|d-l|':>10}"
            f"{'time ms':>9}{'nodes':>8}{'bad':>5}"
        )
        for alg in algorithms:
            mine = [r for r in rows if r["algorithm"] == alg]
            for k in [*kinds, "all"]:
                sel = mine if k == "all" else [r for r in mine if r["kind"] == k]
                s = summarise(sel)
                print(
                    f"{alg:<10}{k:<10}{s['success']:>9.1%}{s['cost']:>10.3g}{s['mean_cost']:>10.3g}"
                    f"{s['p90_cost']:>10.3g}{s['max_dev']:>10.3f}"
                    f"{s['time_ms']:>9.2f}{s['tree_nodes']:>8.0f}{s['bad_paths']:>5}"
                )
                if a.show_failures and s["failed"] and k != "all":
                    print(f"{'':<20}failed: {' '.join(s['failed'])}")
    if not a.no_check:
        seeds = range(1, a.check_seeds + 1)
        paths = [str(dc.maps.shipped.resolve_map_path(n)) for n in THESIS_MAPS]
        tasks = [(p, params_for(alg, a.param, s)) for alg in algorithms for p in paths for s in seeds]
        rows = run_all(tasks, a.jobs)
        print(f"\nthe check: Table 6.1 maps, {a.check_seeds} seeds, medians; ours / thesis")
        print(f"{'planner':<10}" + " | ".join(f"{n:>32}" for n in THESIS_MAPS))
        for alg in algorithms:
            cells = []
            for n in THESIS_MAPS:
                s = summarise([r for r in rows if r["algorithm"] == alg and r["map"] == n])
                thesis = THESIS_TABLE.get(alg, {}).get(n)
                ref = f"{thesis[4]:.4g}" if thesis else "-"
                cells.append(f"{s['cost']:.3g} / {ref} ({s['success']:.0%}, {s['time_ms']:.2g} ms)")
            print(f"{alg:<10}" + " | ".join(f"{c:>32}" for c in cells))
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
