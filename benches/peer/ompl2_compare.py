#!/usr/bin/env python3
"""dualcarry's T-RRT-Path with anytime refinement against OMPL 2.0's TRRT, TRRTstar, ATRRT, AORRTC and BIT*
on the same problems under the same objective (issue #21 item 7).

    benches/peer/build_ompl.sh SRC BUILD        # once: the OMPL 2.0 library from a source tree
    python3 benches/peer/ompl2_compare.py --ompl-src SRC --ompl-build BUILD [--seeds 5] [--json runs.json]
    python3 benches/peer/ompl2_compare.py --from-json runs.json [more.json ...]      # the tables again

Not in CI (it needs the OMPL build). It compiles benches/peer/ompl2_planners.cpp into a temporary directory
(nothing is written to the checkout), then for every problem, in the same run:

- writes the problem (dualcarry's map: border and obstacle polygons, formation, start and goal configurations
  as `Map.start_config` / `goal_config` give them) as the peer's plain text file, and checks that the peer's
  validity checker and dualcarry's world agree on 20 000 random pairs (half near the walls);
- OMPL: each planner, seeds 1..N, once with a 1 s and once with a 10 s limit (`ompl2_planners --time-limit`;
  one forked child per seed, `ompl::RNG::setSeed(seed)`, setup outside the timing, one thread);
- dualcarry: `dualcarry.plan(m, algorithm="trrt-path", seed=s, time_limit=1 / 10)` (RAYON_NUM_THREADS=1), the
  planner's defaults otherwise.

Every figure is computed here by the same functions for both: a path is **valid** when every edge passes
dualcarry's exact continuous motion check (`Map.motion_feasible`) — OMPL checks its motions discretely at
1 cm; **J** = `dualcarry._core.path_objective(path, l, PlanParams())` = length + λ·∫ c dσ (λ = 1, c = eq. 6.1,
`rust/planning/refine.rs: objective`), which the peers' OMPL objective implements too (the C++ and Rust
values of every OMPL path are compared: `ompl_cost_rel_err`). **First solution**: OMPL's as
`ompl2_planners.cpp` defines it (its 10 s runs), dualcarry's = `prepare_time` (the guiding path) + the first
`best_cost_progress` point's time. Medians over the seeds; a failed run counts as the limit (time) or +inf
(J). Targets per problem (issue #21 item 7): dualcarry's median first solution ≥ 10× sooner than the fastest
OMPL planner's; dualcarry's median J after 1 s ≤ the best OMPL planner's median J after 10 s.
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
import time
from pathlib import Path

os.environ["RAYON_NUM_THREADS"] = "1"  # before dualcarry (and its rayon pool) loads

import numpy as np  # noqa: E402

import dualcarry as dc  # noqa: E402
from dualcarry.maps.generate import FORCED_KINDS, generated_map  # noqa: E402
from dualcarry.maps.model import Circle, Map  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from compare import checker_disagreements  # noqa: E402  (the OMPL 1.5 peer's bench, beside this one)

PLANNERS = ("TRRT", "TRRTstar", "ATRRT", "AORRTC", "BITstar")
LIMITS = (1.0, 10.0)
#: The generated forced-deformation maps' seed (one per kind; any seed < 1000, the tuning range).
FORCED_SEED = 100


def problems(forced_seed: int) -> list[tuple[str, Map]]:
    """The peer set: the three gap maps, one generated map of every forced kind, the two shipped forced maps."""
    out = [(p.stem, dc.load_map(p)) for p in sorted(HERE.glob("gap-*.yaml"))]
    out += [(f"{k}-{forced_seed}", generated_map(k, forced_seed)) for k in FORCED_KINDS]
    out += [(name, dc.load_map(name)) for name in ("acute-corner", "hairpin")]
    return out


def problem_text(m: Map) -> str:
    """The peer's problem file of `m` (see ompl2_planners.cpp)."""
    if m.occupancy is not None or any(isinstance(o, Circle) for o in m.obstacles):
        raise SystemExit(f"ompl2_compare.py: {m.name}: the peer takes polygon maps only")

    def poly(points: np.ndarray) -> str:
        return f"{len(points)} " + " ".join(repr(float(v)) for v in np.asarray(points, dtype=float).ravel())

    f = m.formation
    lines = [
        f"formation {f.ideal_distance!r} {f.min_distance!r} {f.max_distance!r} {f.uav_radius!r} {f.object_width!r}",
        "start " + " ".join(repr(float(v)) for v in m.start_config),
        "goal " + " ".join(repr(float(v)) for v in m.goal_config),
        "border " + poly(m.border),
        *("obstacle " + poly(o.points) for o in m.obstacles),
    ]
    return "\n".join(lines) + "\n"


def build(tmp: Path, src: Path, bld: Path, lib: Path | None = None) -> Path:
    """Compile the peer against the OMPL build's headers (SRC/src, BUILD/src for config.h) and its libompl.so
    (found under BUILD, or in ``lib``)."""
    if lib is None:
        lib = next((p.parent for p in bld.rglob("libompl.so") if p.is_file()), None)
    if lib is None or not (lib / "libompl.so").is_file():
        raise SystemExit(f"ompl2_compare.py: no libompl.so under {bld} (run benches/peer/build_ompl.sh first)")
    exe = tmp / "ompl2_planners"
    cmd = [
        "g++",
        "-O2",
        "-std=c++17",
        str(HERE / "ompl2_planners.cpp"),
        f"-I{src / 'src'}",
        f"-I{bld / 'src'}",
        "-I/usr/include/eigen3",
        f"-L{lib}",
        f"-Wl,-rpath,{lib}",
        "-lompl",
        "-o",
        str(exe),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"ompl2_compare.py: building the peer failed: {shlex.join(cmd)}\n{r.stderr}")
    return exe


def agreement(exe: Path, problem: Path, m: Map, n: int = 20000, seed: int = 7) -> tuple[int, int]:
    """(disagreements, feasible count) of the peer's checker and dualcarry's world on n random pairs: half the
    centres uniform over the map's box, half within 0.6 m of a border or obstacle vertex (close calls)."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = m.bounds
    c = rng.uniform([x0, y0], [x1, y1], size=(n, 2))
    vertices = np.vstack([m.border, *(o.points for o in m.obstacles)])
    near = vertices[rng.integers(len(vertices), size=n // 2)] + rng.uniform(-0.6, 0.6, size=(n // 2, 2))
    c[: n // 2] = near
    return checker_disagreements(exe, problem, m, c, rng)


def judge(m: Map, path: list[list[float]] | np.ndarray, params: dc.PlanParams) -> tuple[bool, float]:
    """(every edge passes dualcarry's exact motion check, J of the path)."""
    q = np.asarray(path, dtype=float)
    ok = bool(np.all(m.feasible(q))) and (len(q) < 2 or bool(np.all(m.motion_feasible(q[:-1], q[1:]))))
    return ok, float(dc._core.path_objective(q, m.formation.ideal_distance, params))


RUN_KEYS = ("planner", "seed", "time_limit", "exact", "status", "start_restored", "solve_time", "first_solution_time")


def run_ompl(exe: Path, problem: Path, m: Map, planner: str, seeds: int, limit: float) -> list[dict]:
    cmd = [str(exe), str(problem), "--planner", planner, "--seed", "1", "--runs", str(seeds)]
    out = subprocess.run([*cmd, "--time-limit", str(limit)], check=True, capture_output=True, text=True).stdout
    params = dc.PlanParams()
    runs = []
    for line in out.splitlines():
        r = json.loads(line)
        row = {k: r[k] for k in RUN_KEYS}
        row["progress"] = r["progress"]
        if r["exact"]:
            valid, j = judge(m, r["path"], params)
            row |= {"valid": valid, "J": j, "nodes": len(r["path"]), "ompl_cost_rel_err": abs(r["ompl_cost"] - j) / j}
        else:
            row |= {"valid": False, "J": None}
        runs.append(row)
    return runs


def run_dualcarry(m: Map, seeds: int, limit: float) -> list[dict]:
    params = dc.PlanParams()
    runs = []
    for s in range(1, seeds + 1):
        res = dc.plan(m, algorithm="trrt-path", seed=s, time_limit=limit)
        st = res.stats
        row = {"planner": "dualcarry T-RRT-Path", "seed": s, "time_limit": limit, "exact": bool(res.success)}
        row["solve_time"] = st["total_time"]
        if res.success:
            progress = st["best_cost_progress"]
            valid, j = judge(m, res.path, params)
            row |= {
                "first_solution_time": st["prepare_time"] + progress[0]["time"],
                "progress": [[p["time"], p["objective"]] for p in progress],
                "valid": valid,
                "J": j,
                "nodes": len(res.path),
                "max_deviation": st["max_deviation"],
                "refine_rounds": st["refine_rounds"],
            }
        else:
            row |= {"first_solution_time": None, "progress": [], "valid": False, "J": None}
        runs.append(row)
    return runs


def measure(a: argparse.Namespace) -> list[dict]:
    src, bld = Path(a.ompl_src).resolve(), Path(a.ompl_build).resolve()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        exe = build(Path(tmp), src, bld, Path(a.ompl_lib).resolve() if a.ompl_lib else None)
        for name, m in problems(a.forced_seed):
            if a.problems and name not in a.problems.split(","):
                continue
            t0 = time.monotonic()
            problem = Path(tmp) / f"{name}.txt"
            problem.write_text(problem_text(m))
            disagree, nfeas = agreement(exe, problem, m)
            row: dict = {"problem": name, "checker_disagreements": disagree, "checker_feasible": nfeas, "runs": []}
            for limit in LIMITS:
                for planner in a.planners.split(","):
                    row["runs"] += run_ompl(exe, problem, m, planner, a.seeds, limit)
                row["runs"] += run_dualcarry(m, a.seeds, limit)
            row["seconds"] = time.monotonic() - t0
            row["load"] = os.getloadavg()[0]
            rows.append(row)
            print(f"{name}: {row['seconds']:.0f} s, load {row['load']:.1f}", file=sys.stderr, flush=True)
            if a.json:  # after every problem, so that a cut-off run keeps what it measured
                Path(a.json).write_text(json.dumps(rows))
    return rows


def median(xs: list[float]) -> float:
    return statistics.median(xs) if xs else math.nan


def summarise(row: dict) -> list[dict]:
    """Per planner: success (valid exact path with the 10 s limit), median first-solution time (10 s runs,
    failures as the limit), median J after 1 s and after 10 s (failures as +inf)."""
    out = []
    names = list(dict.fromkeys(r["planner"] for r in row["runs"]))
    for name in names:
        cell: dict = {"planner": name}
        for limit in LIMITS:
            runs = [r for r in row["runs"] if r["planner"] == name and r["time_limit"] == limit]
            js = [r["J"] if r["valid"] else math.inf for r in runs]
            cell[f"J_{limit:g}s"] = median(js)
            if limit == LIMITS[-1]:
                ok = [r for r in runs if r["valid"]]
                cell["success"] = f"{len(ok)}/{len(runs)}"
                cell["exact_invalid"] = sum(r["exact"] and not r["valid"] for r in runs)
                cell["first_s"] = median(
                    [
                        r["first_solution_time"] if r["valid"] and r["first_solution_time"] is not None else limit
                        for r in runs
                    ]
                )
                errs = [r["ompl_cost_rel_err"] for r in ok if "ompl_cost_rel_err" in r]
                cell["ompl_cost_rel_err"] = max(errs) if errs else None
        out.append(cell)
    return out


def fmt_time(t: float) -> str:
    return f"{1e3 * t:.3g} ms" if t < 1 else f"{t:.3g} s"


def fmt_j(j: float) -> str:
    return "–" if math.isinf(j) else f"{j:.4g}"


def report(rows: list[dict]) -> None:
    print("| problem | planner | success (10 s) | first solution | J after 1 s | J after 10 s |")
    print("|---|---|---|---|---|---|")
    verdicts = []
    for row in rows:
        cells = summarise(row)
        for c in cells:
            print(
                f"| {row['problem']} | {c['planner']} | {c['success']} | {fmt_time(c['first_s'])} | "
                f"{fmt_j(c['J_1s'])} | {fmt_j(c['J_10s'])} |"
            )
        ours = next(c for c in cells if c["planner"].startswith("dualcarry"))
        peers = [c for c in cells if not c["planner"].startswith("dualcarry")]
        fastest = min(peers, key=lambda c: c["first_s"])
        best = min(peers, key=lambda c: c["J_10s"])
        ratio = fastest["first_s"] / ours["first_s"]
        verdicts.append(
            f"{row['problem']}: first solution {ratio:.3g}x sooner than {fastest['planner']} "
            f"({'met' if ratio >= 10 else 'NOT met'}); J after 1 s {ours['J_1s']:.12g} vs best OMPL after 10 s "
            f"{best['J_10s']:.12g} ({best['planner']}; {'met' if ours['J_1s'] <= best['J_10s'] else 'NOT met'}); "
            f"checker disagreements {row['checker_disagreements']}/20000; OMPL exact but invalid "
            f"{sum(c['exact_invalid'] for c in peers)}; max |J_OMPL - J_dualcarry| / J "
            f"{max((c['ompl_cost_rel_err'] or 0) for c in peers):.1e}; {row['seconds']:.0f} s, load {row['load']:.1f}"
        )
    print()
    for v in verdicts:
        print(v)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ompl-src", help="the OMPL source tree")
    ap.add_argument("--ompl-build", help="its build directory (benches/peer/build_ompl.sh)")
    ap.add_argument("--ompl-lib", help="the folder of libompl.so (default: found under --ompl-build)")
    ap.add_argument("--seeds", type=int, default=5, help="planner seeds 1..N per problem (default 5)")
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument("--problems", default="", help="comma-separated problem names (default: all)")
    ap.add_argument("--forced-seed", type=int, default=FORCED_SEED, help="seed of the generated forced maps")
    ap.add_argument("--json", help="write every run to this file")
    ap.add_argument("--from-json", nargs="+", help="report runs written by --json instead of measuring")
    a = ap.parse_args()
    if a.from_json:
        rows = [row for f in a.from_json for row in json.loads(Path(f).read_text())]
    else:
        if not (a.ompl_src and a.ompl_build):
            ap.error("--ompl-src and --ompl-build are required to measure")
        rows = measure(a)
    report(rows)


if __name__ == "__main__":
    main()
