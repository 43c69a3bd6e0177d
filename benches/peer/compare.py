#!/usr/bin/env python3
"""dualcarry's T-RRT-Path against OMPL's C++ TRRT on the same pair and map (issue #4's peer).

    sudo apt-get install -y libompl-dev g++        # Debian 12: OMPL 1.5
    pip install -e .                                # dualcarry, from a fresh checkout
    python3 benches/peer/compare.py [--runs 50] [--map benches/peer/gap-1m.yaml] [--time-limit 5]

Needs libompl-dev, which CI does not install, so no test runs this; it runs end to end from a fresh checkout
once OMPL is installed. It builds benches/peer/ompl_trrt.cpp with g++ into a temporary directory (nothing is
written to the checkout), then, in the same run, plans seeds 1..N with both:

- OMPL: `ompl_trrt MAP --seed 1 --runs N` (one forked child per seed, `ompl::RNG::setSeed(seed)`), time =
  `TRRT::solve` alone, one thread;
- dualcarry: `dualcarry.plan(m, algorithm="trrt-path", guide="dijkstra", seed=s)` with RAYON_NUM_THREADS=1,
  time = `stats["total_time"]` (guiding path included).

Prints per planner the median time (over all runs, a failed run counts with its time), the medians of path
nodes and costs (over the successful runs), the success rate, and OMPL/dualcarry ratios. Costs are eq. 6.1,
c(q) = ((d − l)·10)^4, summed two ways: over the path's own nodes (Table 6.1's definition, which depends on
each planner's step), and over the path resampled at dualcarry's step, the same function for both: each edge
cut into ceil(max(|Δp1|, |Δp2|) / 0.25 m) equal pieces, every resulting state counted once, start and goal
included. The second is comparable; so is the third, the mean of eq. 6.1 over the path interpolated every 2 cm
(per run; the table gives its mean over the successful runs, the issue #10 figure, and its median).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

os.environ["RAYON_NUM_THREADS"] = "1"  # before dualcarry (and its rayon pool) loads

import numpy as np  # noqa: E402

import dualcarry as dc  # noqa: E402

HERE = Path(__file__).resolve().parent
STEP = 0.25


def cost(q: np.ndarray, ideal: float) -> np.ndarray:
    """Eq. 6.1 for each row (x1, y1, x2, y2) of q (the core's)."""
    d = np.hypot(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
    return np.asarray(dc._core.distance_cost(d, ideal))


def resampled(path: np.ndarray, step: float) -> np.ndarray:
    """The path's states with every edge cut into ceil(max(|Δp1|, |Δp2|) / step) equal pieces (no UAV moves more
    than `step` per piece), each resulting state once, start and goal included."""
    states = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        w = max(math.hypot(b[0] - a[0], b[1] - a[1]), math.hypot(b[2] - a[2], b[3] - a[3]))
        n = max(1, math.ceil(w / step - 1e-9))
        t = (np.arange(1, n + 1) / n)[:, None]
        states.append(a + t * (b - a))
    return np.vstack(states)


def resampled_cost(path: np.ndarray, ideal: float, step: float = STEP) -> float:
    """Eq. 6.1 summed over the path with every edge cut so that no UAV moves more than `step` per piece."""
    return float(cost(resampled(path, step), ideal).sum())


def interpolated_mean_cost(path: np.ndarray, ideal: float, spacing: float = 0.02) -> float:
    """Eq. 6.1 averaged over the path interpolated every `spacing` metres (no UAV moves more than that between
    two states): the cost per state of the motion itself, independent of how many nodes a planner returns."""
    return float(cost(resampled(path, spacing), ideal).mean())


def agreement(exe: Path, m, n: int = 20000, seed: int = 7) -> tuple[int, int]:
    """Feasibility of n random pairs by the peer's checker and by dualcarry's world: (disagreements, feasible
    count). Half the centres are uniform over the map, half within 1.5 m of an obstacle's bounding box (where
    the verdicts are close calls); any orientation; distance up to 0.2 m beyond the limits either side."""
    rng = np.random.default_rng(seed)
    (x0, y0), (x1, y1) = np.asarray(m.bounds, dtype=float).reshape(2, 2)
    c = rng.uniform([x0, y0], [x1, y1], size=(n, 2))
    boxes = [(o.points.min(axis=0) - 1.5, o.points.max(axis=0) + 1.5) for o in m.obstacles]
    for i in range(n // 2 if boxes else 0):
        lo, hi = boxes[i % len(boxes)]
        c[i] = rng.uniform(lo, hi)
    return checker_disagreements(exe, m.file, m, c, rng)


def checker_disagreements(exe: Path, problem, m, centres: np.ndarray, rng) -> tuple[int, int]:
    """(disagreements, feasible count) of a peer's checker (`EXE PROBLEM --verdicts`, one configuration a line on
    stdin, 1 or 0 a line back) and dualcarry's world on pairs centred at ``centres``: any orientation, UAV
    distance up to 0.2 m beyond the limits either side, drawn from ``rng``. The one query both peer benches run."""
    n, f = len(centres), m.formation
    th = rng.uniform(0, math.pi, n)
    d = rng.uniform(f.min_distance - 0.2, f.max_distance + 0.2, n)
    h = 0.5 * d[:, None] * np.stack([np.cos(th), np.sin(th)], axis=1)
    q = np.hstack([centres - h, centres + h])
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in q)
    out = subprocess.run(
        [str(exe), str(problem), "--verdicts"], input=text, check=True, capture_output=True, text=True
    ).stdout.split()
    theirs = np.array([v == "1" for v in out])
    ours = np.asarray(m.feasible(q), dtype=bool)
    return int((theirs != ours).sum()), int(ours.sum())


def build(tmp: Path) -> Path:
    """Compile ompl_trrt.cpp. Debian's ompl.pc lists unversioned boost .so files that only the boost -dev
    packages ship, so only its --cflags are used and the link line is -lompl."""
    try:
        cflags = shlex.split(
            subprocess.run(["pkg-config", "--cflags", "ompl"], check=True, capture_output=True, text=True).stdout
        )
    except (OSError, subprocess.CalledProcessError):
        cflags = ["-std=c++14", "-I/usr/include/ompl-1.5", "-I/usr/include/eigen3"]
    exe = tmp / "ompl_trrt"
    cmd = ["g++", "-O2", *cflags, "-o", str(exe), str(HERE / "ompl_trrt.cpp"), "-lompl"]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        sys.exit(f"compare.py: cannot run g++ ({e}); apt-get install g++ libompl-dev")
    if r.returncode != 0:
        sys.exit(
            f"compare.py: building the OMPL peer failed (is libompl-dev installed?): {shlex.join(cmd)}\n{r.stderr}"
        )
    return exe


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def summary(name, runs):
    ok = [r for r in runs if r["success"]]
    return {
        "planner": name,
        "runs": len(runs),
        "success": len(ok) / len(runs),
        "time_ms": 1e3 * median([r["time"] for r in runs]),
        "path_nodes": median([r["path_nodes"] for r in ok]),
        "cost_nodes": median([r["path_cost_nodes"] for r in ok]),
        "cost_resampled": median([r["path_cost_resampled"] for r in ok]),
        "mean_cost_2cm": statistics.fmean([r["mean_cost_2cm"] for r in ok]) if ok else float("nan"),
        "median_mean_cost_2cm": median([r["mean_cost_2cm"] for r in ok]),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--map", default=str(HERE / "gap-1m.yaml"))
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--time-limit", type=float, default=5.0, help="OMPL's limit per run, s (default 5)")
    ap.add_argument(
        "--resolution",
        type=float,
        default=0.01,
        help="OMPL's motion-check resolution, m of 4-D distance (default 0.01)",
    )
    ap.add_argument("--range", type=float, default=0.0, help="TRRT's range, m (default: OMPL's own)")
    ap.add_argument("--json", action="store_true", help="print the summaries as JSON")
    a = ap.parse_args()

    m = dc.load_map(a.map)
    ideal = m.formation.ideal_distance
    with tempfile.TemporaryDirectory() as tmp:
        exe = build(Path(tmp))
        disagree, nfeas = agreement(exe, m)
        out = subprocess.run(
            [
                str(exe),
                a.map,
                "--seed",
                "1",
                "--runs",
                str(a.runs),
                "--time-limit",
                str(a.time_limit),
                "--resolution",
                str(a.resolution),
                "--range",
                str(a.range),
            ],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    ompl_runs = [json.loads(line) for line in out.splitlines() if line.strip()]
    for r in ompl_runs:
        if r["success"]:
            assert r["nodes_feasible"], r["seed"]
            q = np.array(r["path"])
            assert all(m.feasible(q))  # the peer's checker agrees with dualcarry's world
            r["edges_ok"] = bool(all(m.motion_feasible(q[:-1], q[1:])))
            r["mean_cost_2cm"] = interpolated_mean_cost(q, ideal)

    dc_runs = []
    for s in range(1, a.runs + 1):
        res = dc.plan(m, algorithm="trrt-path", guide="dijkstra", seed=s)
        row = {"seed": s, "success": bool(res.success), "time": res.stats["total_time"]}
        if res.success:
            row |= {
                "path_nodes": len(res.path),
                "path_cost_nodes": float(res.stats["path_cost"]),
                "path_cost_resampled": resampled_cost(np.asarray(res.path), ideal),
                "mean_cost_2cm": interpolated_mean_cost(np.asarray(res.path), ideal),
            }
        dc_runs.append(row)

    o, d = summary("OMPL TRRT", ompl_runs), summary("dualcarry T-RRT-Path", dc_runs)
    if a.json:
        per_run = [{k: v for k, v in r.items() if k != "path"} for r in ompl_runs]
        print(
            json.dumps(
                {
                    "map": a.map,
                    "ompl": o,
                    "dualcarry": d,
                    "range": ompl_runs[0]["range"],
                    "resolution": a.resolution,
                    "checker_disagreements": disagree,
                    "ompl_runs": per_run,
                    "dualcarry_runs": dc_runs,
                }
            )
        )
        return
    print(
        f"{Path(a.map).name}: {a.runs} seeds; OMPL TRRT range {ompl_runs[0]['range']:.3g} m, motion "
        f"resolution {a.resolution} m, limit {a.time_limit} s"
    )
    print(
        f"checkers: {disagree} disagreements on 20000 random pairs ({nfeas} feasible); OMPL paths whose every "
        f"edge passes dualcarry's continuous motion check: {sum(r.get('edges_ok', False) for r in ompl_runs)}"
        f" of {sum(r['success'] for r in ompl_runs)}"
    )
    print(
        f"{'planner':<22}{'success':>9}{'time ms':>10}{'nodes':>8}{'cost (nodes)':>14}{'cost (0.25 m)':>15}"
        f"{'mean c 2cm':>12}{'(median)':>10}"
    )
    for s in (o, d):
        print(
            f"{s['planner']:<22}{s['success']:>9.0%}{s['time_ms']:>10.2f}{s['path_nodes']:>8.0f}"
            f"{s['cost_nodes']:>14.1f}{s['cost_resampled']:>15.1f}{s['mean_cost_2cm']:>12.3f}"
            f"{s['median_mean_cost_2cm']:>10.3f}"
        )
    keys = ("time_ms", "cost_resampled", "cost_nodes", "mean_cost_2cm")
    ratio = {k: (f"{o[k] / d[k]:.3g}x" if d[k] > 1e-9 else "inf (ours 0 to rounding)") for k in keys}
    print(
        f"ratio OMPL / dualcarry: time {ratio['time_ms']}, cost (0.25 m) {ratio['cost_resampled']}, "
        f"cost (nodes) {ratio['cost_nodes']}, mean cost at 2 cm {ratio['mean_cost_2cm']}"
    )


if __name__ == "__main__":
    main()
