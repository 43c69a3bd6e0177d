#!/usr/bin/env python3
"""Forced deformation (issue #21): the four planners on maps that force the pair off its ideal distance, every
path checked independently, beside the least-deformation reference.

    python3 benches/deformation_bench.py [--kinds acute,hairpin,zigzag,elbow] [--seeds 5] [--first-seed 1000]
        [--maps FILE ...] [--runs 20] [--algorithms rrt,rrt-path,trrt,trrt-path] [--jobs 1] [--json]
        [--output FILE] [--resolution XY_M THETA_DEG] [--no-reference]

Maps: the forced kinds of the generator (`dualcarry.maps.generate.FORCED_KINDS`), seeds --first-seed ..
--first-seed + --seeds − 1. **Seeds 0–999 are the tuning range** (tune the planners there); the default
**1000–1004 is held out** (measure there, never tune). --maps adds (or, with --seeds 0, replaces them by) map
files or shipped names, e.g. maps kept outside the repository.

Per map and planner, planner seeds 1..--runs with default parameters: the success rate, where a success is a
path that passes the independent checker (tests/reference_geometry.py: it starts at the start's configuration,
ends at the goal's, every node feasible, every edge a feasible straight motion); the median over successes of
the max |d − l| over the motions (each straight edge's exact distance range, `_core.segment_distance_range`),
of the integrated cost (eq. 6.1 over arc length, `_core.path_statistics`) and, over all runs, of the plan time
(`total_time`: guide and search). Beside them the reference's lower and feasible bounds
(benches/deformation_reference.py), cached per map sha256 in deformation_reference_cache.json beside --output
(or in the current folder), so reruns are quick; --no-reference skips computing the bounds the cache lacks (for
success and time alone). Then issue #21's verdicts per map: T-RRT-Path ≥ 99% and
RRT-Path ≥ 99% success, T-RRT ≥ 95%, T-RRT-Path's median max |d − l| ≤ the feasible bound, T-RRT-Path's median
integrated cost < RRT-Path's, T-RRT-Path's median plan time ≤ 50 ms; and a final line saying which hold on every
map. Workers are processes (--jobs), each run on one thread (RAYON_NUM_THREADS=1). Quote the load (`uptime`).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

os.environ["RAYON_NUM_THREADS"] = "1"

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import deformation_reference as dref  # noqa: E402
from reference_geometry import Geometry  # noqa: E402

import dualcarry as dc  # noqa: E402
from dualcarry import _core  # noqa: E402
from dualcarry.maps.generate import FORCED_KINDS  # noqa: E402

ALGORITHMS = ("rrt", "rrt-path", "trrt", "trrt-path")
#: Issue #21's targets.
SUCCESS_TARGET = {"trrt-path": 0.99, "rrt-path": 0.99, "trrt": 0.95}
TIME_TARGET = 0.050  # s, T-RRT-Path's median plan time
CACHE_NAME = "deformation_reference_cache.json"

_MAPS: dict[str, tuple[dc.Map, Geometry]] = {}


def _map(spec: str) -> tuple[dc.Map, Geometry]:
    if spec not in _MAPS:
        m = dref.load(spec)
        _MAPS[spec] = (m, Geometry.from_map(m))
    return _MAPS[spec]


def check(m: dc.Map, geometry: Geometry, path: np.ndarray) -> str:
    """What the independent checker finds wrong with a path ("" when nothing)."""
    if len(path) == 0:
        return "empty path"
    if not np.allclose(path[0], m.start_config, atol=1e-9):
        return "does not start at the start"
    if not np.allclose(path[-1], m.goal_config, atol=1e-9):
        return "does not end at the goal"
    ok, why = geometry.path_feasible(path)
    return "" if ok else why


def run_one(task: tuple[str, str, int]) -> dict[str, Any]:
    spec, algorithm, seed = task
    m, geometry = _map(spec)
    r = dc.plan(m, algorithm=algorithm, seed=seed)
    row: dict[str, Any] = {"map": spec, "algorithm": algorithm, "seed": seed, "time": float(r.stats["total_time"])}
    row["planner_success"] = bool(r.success)
    row["success"] = False
    if r.success:
        path = np.ascontiguousarray(r.path, dtype=np.float64)
        problem = check(m, geometry, path)
        row["problem"] = problem
        row["success"] = not problem
        ideal = m.formation.ideal_distance
        if len(path) > 1:
            lo, hi = _core.segment_distance_range(np.ascontiguousarray(path[:-1]), np.ascontiguousarray(path[1:]))
            row["max_deviation"] = float(max(np.max(hi) - ideal, ideal - np.min(lo), 0.0))
        else:
            row["max_deviation"] = float(abs(np.hypot(*(path[0, 2:] - path[0, :2])) - ideal))
        row["integrated_cost"] = float(_core.path_statistics(path, ideal, None)["integrated_cost"])
    return row


def reference_one(task: tuple[str, float, float]) -> dict[str, Any]:
    spec, xy, theta = task
    m, _ = _map(spec)
    ref, _ = dref.reference(m, xy, theta)
    return {"spec": spec, **ref.__dict__}


def _median(values: list[float]) -> float | None:
    return statistics.median(values) if values else None


def summarize(rows: list[dict[str, Any]], spec: str, algorithm: str) -> dict[str, Any]:
    mine = [r for r in rows if r["map"] == spec and r["algorithm"] == algorithm]
    ok = [r for r in mine if r["success"]]
    return {
        "runs": len(mine),
        "success_rate": len(ok) / len(mine) if mine else None,
        "max_deviation": _median([r["max_deviation"] for r in ok]),
        "integrated_cost": _median([r["integrated_cost"] for r in ok]),
        "time": _median([r["time"] for r in mine]),
        "checker_rejected": sum(1 for r in mine if r["planner_success"] and not r["success"]),
    }


def verdicts(cells: dict[str, dict[str, Any]], ref: dict[str, Any]) -> dict[str, bool | None]:
    """Issue #21's checks on one map; None where a figure is missing (no success, no reference)."""
    out: dict[str, bool | None] = {}
    for algorithm, target in SUCCESS_TARGET.items():
        if algorithm in cells:
            out[f"{algorithm} success ≥ {target:.0%}"] = cells[algorithm]["success_rate"] >= target
    tp, rp = cells.get("trrt-path"), cells.get("rrt-path")
    if tp is not None:
        bound = ref.get("feasible_bound")
        dev = tp["max_deviation"]
        out["trrt-path max |d−l| ≤ feasible bound"] = None if bound is None or dev is None else dev <= bound
        out["trrt-path time ≤ 50 ms"] = tp["time"] <= TIME_TARGET
        if rp is not None:
            a, b = tp["integrated_cost"], rp["integrated_cost"]
            out["trrt-path cost < rrt-path's"] = None if a is None or b is None else a < b
    return out


def _fmt(v: Any, spec: str = ".3f") -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return format(v, spec)
    return str(v)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kinds", default=",".join(FORCED_KINDS))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--maps", nargs="*", default=[], metavar="FILE")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--algorithms", default=",".join(ALGORITHMS))
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--output", type=Path, help="write the JSON results here too (the reference cache goes beside it)")
    ap.add_argument("--resolution", nargs=2, type=float, default=[dref.DEFAULT_XY, dref.DEFAULT_THETA_DEG])
    ap.add_argument(
        "--no-reference",
        action="store_true",
        help="do not compute the reference bounds (a cached one is still shown; the bound's verdict is then missing)",
    )
    args = ap.parse_args(argv)
    kinds = [k for k in args.kinds.split(",") if k]
    for k in kinds:
        if k not in FORCED_KINDS:
            print(
                f"deformation_bench.py: unknown forced kind {k!r} (known: {', '.join(FORCED_KINDS)})", file=sys.stderr
            )
            return 2
    algorithms = [a for a in args.algorithms.split(",") if a]
    for a in algorithms:
        if a not in ALGORITHMS:
            print(f"deformation_bench.py: unknown algorithm {a!r} (known: {', '.join(ALGORITHMS)})", file=sys.stderr)
            return 2
    specs = [f"{k}:{s}" for k in kinds for s in range(args.first_seed, args.first_seed + args.seeds)]
    for f in args.maps:
        try:
            dc.load_map(f)
        except dc.InputError as err:
            print(f"deformation_bench.py: {err}", file=sys.stderr)
            return 2
        specs.append(f)
    if not specs:
        print("deformation_bench.py: no maps (--seeds 0 and no --maps)", file=sys.stderr)
        return 2
    cache_path = (args.output.parent if args.output else Path.cwd()) / CACHE_NAME
    cache: dict[str, Any] = json.loads(cache_path.read_text()) if cache_path.exists() else {}
    shas = {spec: _map(spec)[0].sha256 for spec in specs}
    resolution = [float(v) for v in args.resolution]
    key = {spec: f"{shas[spec]}@{resolution[0]:g},{resolution[1]:g}" for spec in specs}
    todo = [] if args.no_reference else [(spec, *resolution) for spec in specs if key[spec] not in cache]
    runs = [(spec, a, seed) for spec in specs for a in algorithms for seed in range(1, args.runs + 1)]
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(args.jobs) as pool:
        for i, ref in enumerate(pool.imap_unordered(reference_one, todo), 1):
            cache[key[ref["spec"]]] = ref
            tmp = cache_path.with_suffix(".tmp")
            tmp.write_text(json.dumps(cache, indent=1))
            tmp.replace(cache_path)
            print(f"\rreference {i}/{len(todo)} ({time.perf_counter() - t0:.0f} s)", end="", file=sys.stderr)
        rows = []
        for i, row in enumerate(pool.imap_unordered(run_one, runs, chunksize=1), 1):
            rows.append(row)
            if i % 10 == 0 or i == len(runs):
                print(f"\rplans {i}/{len(runs)} ({time.perf_counter() - t0:.0f} s)", end="", file=sys.stderr)
    print(file=sys.stderr)
    results = []
    held = {}
    for spec in specs:
        ref = cache.get(key[spec], {"lower_bound": None, "feasible_bound": None})
        cells = {a: summarize(rows, spec, a) for a in algorithms}
        v = verdicts(cells, ref)
        for name, ok in v.items():
            held.setdefault(name, []).append(ok)
        results.append({"map": spec, "sha256": shas[spec], "reference": ref, "planners": cells, "verdicts": v})
    overall = {name: all(x is True for x in oks) for name, oks in held.items()}
    if args.json:
        print(json.dumps({"maps": results, "holds_on_every_map": overall, "runs": args.runs}, indent=1))
    else:
        print(
            "| map | lower / feasible bound (m) | "
            + " | ".join(f"{a}: success, max |d−l|, ∫c dσ, time" for a in algorithms)
            + " |"
        )
        print("|---|---|" + "---|" * len(algorithms))
        for res in results:
            ref = res["reference"]
            cells = []
            for a in algorithms:
                c = res["planners"][a]
                cells.append(
                    f"{c['success_rate']:.0%}, {_fmt(c['max_deviation'])}, {_fmt(c['integrated_cost'], '.4g')}, "
                    f"{_fmt(None if c['time'] is None else c['time'] * 1e3, '.1f')} ms"
                    + (f" ({c['checker_rejected']} rejected by the checker)" if c["checker_rejected"] else "")
                )
            print(
                f"| {res['map']} | {_fmt(ref['lower_bound'])} / {_fmt(ref['feasible_bound'])} | "
                + " | ".join(cells)
                + " |"
            )
        print()
        for res in results:
            failed = [n for n, ok in res["verdicts"].items() if ok is not True]
            print(f"{res['map']}: " + ("all hold" if not failed else "not: " + "; ".join(failed)))
        print("holds on every map: " + ", ".join(f"{n}: {'yes' if ok else 'no'}" for n, ok in overall.items()))
    if args.output:
        tmp = args.output.with_suffix(".tmp")
        tmp.write_text(json.dumps({"maps": results, "holds_on_every_map": overall, "rows": rows}, indent=1))
        tmp.replace(args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
