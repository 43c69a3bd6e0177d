#!/usr/bin/env python3
"""Anytime refinement on forced-deformation maps (issue #21 item 5; docs/planning.md, "Anytime refinement").

    python3 benches/anytime_bench.py [--map-seeds 1000-1002] [--seeds 10] [--first-seed 1]
        [--kinds acute,hairpin,...] [--algorithms trrt-path,rrt-path] [--time-limit 1] [--rounds N]
        [--maps MAP ...] [--param NAME=VALUE ...] [--jobs 1] [--json FILE] [--by-map] [--from-json FILE]
        [--no-independent-check]

Maps: `dualcarry.maps.generate.generated_map(kind, map_seed)` for each kind of `FORCED_KINDS` and each map seed
(seeds 0–999 are the tuning set, seeds ≥ 1000 are held out), or with --maps the map files (or shipped names) given,
one row each. On each map every planner runs with planner seeds first-seed .. first-seed + seeds − 1, its
documented defaults and `time_limit` (or `refine_rounds` with --rounds). Per kind (per map with --by-map) and
planner: successes, the median over successful runs of the first solution's and the refined path's max |d − l|,
integrated cost and length (from the run's `best_cost_progress`, whose first point is the first solution), how many
runs lowered max |d − l| and the integrated cost, the median rounds and improvements, and the refined paths that
fail a check (every node feasible, every edge passing the world's exact continuous checks and the independent
checker of tests/reference_geometry.py, as a straight 4-D motion and as a straight body motion; each UAV at most
one step per edge). A time-limited run's rounds depend on the machine's load: quote `uptime` with the figures; its
round count (`--param refine_rounds=N`) repeats it exactly.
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

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference_geometry import Geometry  # noqa: E402

import dualcarry as dc  # noqa: E402
from dualcarry import _core  # noqa: E402
from dualcarry.maps.generate import FORCED_KINDS, generated_map  # noqa: E402

FIGURES = ("max_deviation", "integrated_cost", "length")
#: A generated map (kind, map seed) or a map file's path.
MapKey = tuple[str, int] | str
_MAPS: dict[MapKey, tuple[dc.Map, Geometry]] = {}
#: Set by --no-independent-check: the world's exact checks only.
_INDEPENDENT = [True]


def path_problems(m: Any, geometry: Geometry | None, path: np.ndarray, step: float, tolerance: float) -> list[str]:
    """What is wrong with a refined path (empty: nothing): by the world's exact checks, which the refinement
    used, and (``geometry`` given) by the independent checker (tests/reference_geometry.py), which shares no code
    with them (4-11 s a path on a loaded machine: it advances conservatively along edges that touch walls)."""
    out = []
    if not np.array_equal(path[0], m.start_config) or not np.array_equal(path[-1], m.goal_config):
        out.append("ends moved")
    if not np.all(m.feasible(path)):
        out.append("infeasible node")
    if len(path) > 1:
        if not np.all(m.motion_feasible(path[:-1], path[1:])):
            out.append("infeasible 4-D edge")
        bodies = _core.path_bodies(np.ascontiguousarray(path))
        a, b = bodies[:-1], bodies[1:]
        if not np.all(m.body_motion_feasible(a, (a + b) / 2, b)):
            out.append("infeasible body edge")
        if geometry is not None:
            ok, why = geometry.path_feasible(path)
            if not ok:
                out.append(f"independent checker: {why}")
            if not np.all(geometry.body_motion_feasible(a, b)):
                out.append("independent checker: infeasible body edge")
        moves = np.maximum(np.hypot(*(path[1:, :2] - path[:-1, :2]).T), np.hypot(*(path[1:, 2:] - path[:-1, 2:]).T))
        if moves.max() > max(step, tolerance) + 1e-9:
            out.append(f"a UAV moved {moves.max():.3f} m in one edge")
    return out


def run_one(task: tuple[MapKey, dc.PlanParams]) -> dict[str, Any]:
    key, params = task
    if key not in _MAPS:
        m = dc.load_map(key) if isinstance(key, str) else generated_map(*key)
        _MAPS[key] = (m, Geometry.from_map(m))
    m, geometry = _MAPS[key]
    r = dc.plan(m, params)
    kind, map_seed = (m.name, None) if isinstance(key, str) else key
    row: dict[str, Any] = {"kind": kind, "map_seed": map_seed, "algorithm": params.algorithm.value}
    row.update(seed=params.seed, success=r.success, plan_time=r.stats["plan_time"])
    if r.success:
        progress = r.stats["best_cost_progress"]
        first, last = progress[0], progress[-1]
        for k in FIGURES:
            row[f"first_{k}"], row[k] = first[k], last[k]
        row.update(
            first_time=first["time"],
            rounds=r.stats["refine_rounds"],
            improvements=len(progress) - 1,
            problems=path_problems(
                m, geometry if _INDEPENDENT[0] else None, r.path, params.step, params.goal_tolerance
            ),
        )
    return row


def _median(values: list[float]) -> float | None:
    return statistics.median(values) if values else None


def summarise(rows: list[dict[str, Any]], by_map: bool = False) -> list[dict[str, Any]]:
    """One cell per (kind, planner), or per (map, planner) with ``by_map``."""

    def name(r: dict[str, Any]) -> str:
        return f"{r['kind']}-{r['map_seed']}" if by_map and r["map_seed"] is not None else r["kind"]

    cells = []
    for where in dict.fromkeys(map(name, rows)):
        for algorithm in dict.fromkeys(r["algorithm"] for r in rows):
            rs = [r for r in rows if name(r) == where and r["algorithm"] == algorithm]
            ok = [r for r in rs if r["success"]]
            cell: dict[str, Any] = {"map": where, "algorithm": algorithm, "runs": len(rs), "successes": len(ok)}
            for k in FIGURES:
                cell[f"first_{k}"] = _median([r[f"first_{k}"] for r in ok])
                cell[k] = _median([r[k] for r in ok])
            for k in ("max_deviation", "integrated_cost"):
                cell[f"lowered_{k}"] = sum(r[k] < r[f"first_{k}"] for r in ok)
            for k in ("first_time", "rounds", "improvements", "plan_time"):
                cell[k] = _median([r[k] for r in ok])
            cell["invalid"] = sum(bool(r["problems"]) for r in ok)
            cells.append(cell)
    return cells


def format_cells(cells: list[dict[str, Any]]) -> str:
    header = (
        "map",
        "planner",
        "ok",
        "max |d-l| (m)",
        "integrated cost",
        "length (m)",
        "lowered |d-l|, cost",
        "rounds",
        "impr.",
        "first at",
        "invalid",
    )

    def pair(c: dict[str, Any], k: str, fmt: str) -> str:
        a, b = c[f"first_{k}"], c[k]
        return "-" if a is None else f"{a:{fmt}} -> {b:{fmt}}"

    rows = [
        (
            c["map"],
            c["algorithm"],
            f"{c['successes']}/{c['runs']}",
            pair(c, "max_deviation", ".3f"),
            pair(c, "integrated_cost", ".4g"),
            pair(c, "length", ".1f"),
            f"{c['lowered_max_deviation']}, {c['lowered_integrated_cost']} of {c['successes']}",
            "-" if c["rounds"] is None else f"{c['rounds']:.0f}",
            "-" if c["improvements"] is None else f"{c['improvements']:.0f}",
            "-" if c["first_time"] is None else f"{c['first_time'] * 1e3:.0f} ms",
            str(c["invalid"]),
        )
        for c in cells
    ]
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    return "\n".join("  ".join(f"{v:<{w}}" for v, w in zip(r, widths)).rstrip() for r in (header, *rows))


def _seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map-seeds", default="1000-1002", help="map seeds, A-B inclusive (held out: >= 1000)")
    ap.add_argument("--seeds", type=int, default=10, help="planner seeds per map")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--kinds", default=",".join(FORCED_KINDS))
    ap.add_argument("--maps", nargs="*", default=[], metavar="MAP", help="map files (or shipped names) instead")
    ap.add_argument("--algorithms", default="trrt-path,rrt-path")
    ap.add_argument("--time-limit", type=float, default=1.0)
    ap.add_argument("--rounds", type=int, default=None, help="refine_rounds instead of the time limit")
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--json", default=None, help="write every run's row here")
    ap.add_argument("--no-independent-check", action="store_true", help="the world's exact checks only (quicker)")
    ap.add_argument("--by-map", action="store_true", help="one row per map instead of per kind")
    ap.add_argument("--from-json", default=None, help="summarise the rows of an earlier --json instead of running")
    args = ap.parse_args()
    if args.from_json:
        with open(args.from_json) as f:
            print(format_cells(summarise(json.load(f), args.by_map)))
        return 0

    from dualcarry.cli.params_opt import build_params

    refinement = {"refine_rounds": args.rounds, "time_limit": None} if args.rounds else {"time_limit": args.time_limit}
    _INDEPENDENT[0] = not args.no_independent_check
    keys: list[MapKey] = list(args.maps) or [
        (kind, map_seed) for kind in args.kinds.split(",") for map_seed in _seeds(args.map_seeds)
    ]
    tasks = []
    for key in keys:
        for algorithm in args.algorithms.split(","):
            base = build_params(algorithm, tuple(args.param), None)
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                tasks.append((key, base.replace(seed=seed, **refinement)))
    started = time.perf_counter()
    if args.jobs > 1:
        with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
            rows = pool.map(run_one, tasks, chunksize=1)
    else:
        rows = [run_one(t) for t in tasks]
    print(format_cells(summarise(rows, args.by_map)))
    load = os.getloadavg()
    print(f"\n{len(tasks)} runs in {time.perf_counter() - started:.0f} s, load average {load[0]:.1f}", file=sys.stderr)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
