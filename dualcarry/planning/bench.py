"""Table 6.1 again: the four planners on the thesis's benchmark maps over many seeds, beside the thesis's own
figures, with the speed-ups and the checks of issue #4, and the quality table of issue #10 (our path cost
against the thesis's, the pair's deviation from the ideal distance, the cost per metre)."""

from __future__ import annotations

import datetime
import math
import multiprocessing
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from .._core import PlanParams
from ..errors import InputError
from ..fileio import check_output
from ..maps import load_map
from ..maps.shipped import resolve_map_path
from ..numfmt import figure
from ..planparams import ALGORITHMS, make_params
from . import omplog
from .core import PlanResult, plan
from .figures import FIGURE_LABELS, FIGURES, STAGE_LABELS, STAGES

THESIS_MAPS = ("without-obstacles", "narrow-passage-1", "narrow-passage-2", "two-corners")
METRICS = ("prepare_time", "total_time", "tree_nodes", "path_nodes", "path_cost")
#: The path's formation figures each run reports (`PlanResult.stats`), medians over the successful runs.
QUALITY = ("max_deviation", "mean_deviation", "cost_per_metre")
#: The anytime refinement's figures (`PlanParams.time_limit`, `refine_rounds`): the first solution's and the
#: refined path's, medians over the successful runs. The first solution's come from the run's best-cost progress.
REFINEMENT = (
    "refine_rounds",
    "first_solution_time",
    "first_objective",
    "objective",
    "first_max_deviation",
    "first_integrated_cost",
    "integrated_cost",
    "first_path_length",
    "path_length",
)
#: The cost kind of Table 6.1's path costs (eq. 6.1); a run with another cost gets no ratio against them.
THESIS_COST = "thesis"

#: Table 6.1 of the thesis: {algorithm: {map: (prepare s, total s, tree nodes, path nodes, path cost)}};
#: a map missing from an algorithm is a "-" there (the run did not end within 10 000 nodes).
THESIS_TABLE: dict[str, dict[str, tuple[float, float, float, float, float]]] = {
    "rrt": {
        "without-obstacles": (0.03, 4.03, 141.00, 114.00, 440.02),
        "narrow-passage-1": (0.08, 19.09, 166.50, 129.50, 552.80),
        "narrow-passage-2": (0.06, 1365.28, 924.00, 283.50, 2015.89),
        "two-corners": (0.00, 961.75, 2928.50, 241.00, 1421.44),
    },
    "rrt-path": {
        "without-obstacles": (0.15, 1.18, 82.00, 73.00, 1360.24),
        "narrow-passage-1": (0.08, 2.72, 125.00, 90.50, 1930.52),
        "narrow-passage-2": (0.07, 17.78, 321.50, 217.50, 2242.99),
        "two-corners": (0.02, 19.60, 226.00, 172.00, 2676.86),
    },
    "trrt": {
        "without-obstacles": (0.00, 10.96, 489.50, 78.50, 0.05),
        "narrow-passage-1": (0.00, 77.57, 595.00, 83.00, 0.17),
    },
    "trrt-path": {
        "without-obstacles": (0.16, 4.69, 134.75, 113.00, 11.65),
        "narrow-passage-1": (0.16, 44.86, 166.00, 125.50, 10.07),
        "narrow-passage-2": (0.07, 481.90, 502.00, 285.00, 60.02),
        "two-corners": (0.02, 216.31, 265.75, 233.25, 31.21),
    },
}


_MAPS: dict[str, Any] = {}


def _single_threaded() -> None:
    """Keep a worker's whole run on one thread: the guiding path's distance transform would otherwise spread
    over rayon's pool (the variable is read when the pool starts, at the worker's first transform)."""
    os.environ["RAYON_NUM_THREADS"] = "1"


#: What makes a run's plan document (`dualcarry.pipeline.finish`, given by the layer above: planning knows nothing
#: of trajectories); a module-level function, so that it reaches the worker processes.
Finish = Callable[[PlanResult], Any]


def _bench_map(path: str, clearance_margin: float | None) -> Any:
    """The map at ``path`` as the bench plans on it (its own margin, or ``clearance_margin``), loaded once a process."""
    m = _MAPS.get(path)
    if m is None:
        m = _MAPS[path] = load_map(path)
    return m if clearance_margin is None else m.with_clearance_margin(clearance_margin)


def _run(task: tuple[str, PlanParams, Finish | None, float | None]) -> tuple[tuple[str, str, int], dict[str, Any]]:
    """One benchmark run (in a worker process: the planner itself is single-threaded); with ``flown`` its path is
    smoothed and timed as `dualcarry plan` does (``flown(result)``, the plan document), for the smoothed and flown
    figures (not part of the times)."""
    path, params, flown, clearance_margin = task
    m = _bench_map(path, clearance_margin)
    r = plan(m, params)
    stats = {
        k: r.stats[k] for k in (*METRICS, *QUALITY, "objective", "refine_rounds", "integrated_cost", "path_length")
    }
    progress = r.stats["best_cost_progress"]
    first = progress[0] if progress else {}
    stats["first_solution_time"] = first.get("time")
    for k in ("objective", "max_deviation", "integrated_cost"):
        stats[f"first_{k}"] = first.get(k)
    stats["first_path_length"] = first.get("length")
    stats["success"] = r.success
    stats["seed"] = params.seed
    stats["best_cost_progress"] = progress
    stats["figures"] = flown(r).stats["figures"] if flown is not None and r.success else r.stats["figures"]
    return (m.name, params.algorithm.value, params.seed), stats


def _median(values: list[float]) -> float | None:
    return float(np.median(values)) if values else None


def run_bench(
    maps: Iterable[str | Path],
    params: Iterable[PlanParams | str] = ALGORITHMS,
    runs: int = 50,
    jobs: int | None = None,
    progress: Callable[[int], None] | None = None,
    *,
    first_seed: int = 1,
    flown: Finish | None = None,
    clearance_margin: float | None = 0.0,
    ompl_log: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Run every (map, planner, seed first_seed .. first_seed + runs - 1) and summarise it as Table 6.1 with the
    thesis beside it.

    ``params``: one entry per planner, a `PlanParams` or an algorithm's name (its documented defaults); each
    run is its entry with the run's seed. Runs are spread over ``jobs`` processes (default: the machine's cores,
    at most 2 here); each run's timing is that of one single-threaded planner. ``progress(n)`` is called after
    every n finished runs. Every run reports its raw path's figures; with ``flown`` (`dualcarry.pipeline.finish`)
    each path is also smoothed and timed as `dualcarry plan` does (seconds per run), for the smoothed and flown
    figures. ``clearance_margin``: what every map asks for; 0 by default, the thesis's problem (SPEC §1's exact
    world, no margin: Table 6.1 like for like); None: each map's own ``flight.clearance_margin``.
    With ``ompl_log`` every map's runs are also written in OMPL's benchmark log format
    (`omplog.write_logs`: that file for one map, one file per map beside it for several); the summary's
    ``ompl_log`` lists the files.
    """
    started = datetime.datetime.now(datetime.UTC)
    base = [p if isinstance(p, PlanParams) else make_params(algorithm=p) for p in params]
    algorithms = [p.algorithm.value for p in base]
    if len(set(algorithms)) != len(algorithms):
        raise InputError(f"each planner may be benchmarked once, got {', '.join(algorithms)}")
    if first_seed < 0:
        raise InputError(f"the first seed must be a non-negative integer, not {first_seed}")
    seeds = list(range(first_seed, first_seed + runs))
    paths = [str(resolve_map_path(m)) for m in maps]
    for p in paths:  # bad files fail here, with their one-line error, before any worker starts
        _MAPS[p] = load_map(p)
    if ompl_log is not None:  # and an output that cannot be written, before the runs
        for target in omplog.log_paths(ompl_log, [_MAPS[p].name for p in paths]):
            check_output(target, "OMPL benchmark log")
    if clearance_margin is not None and not clearance_margin >= 0:
        raise InputError(f"the clearance margin must be 0 m or more, not {clearance_margin}")
    tasks = [(p, b.replace(seed=seed), flown, clearance_margin) for p in paths for b in base for seed in seeds]
    jobs = jobs or min(2, os.cpu_count() or 1)
    results: dict[tuple[str, str, int], dict[str, Any]] = {}
    if jobs <= 1:
        _single_threaded()
        for t in tasks:
            key, stats = _run(t)
            results[key] = stats
            if progress:
                progress(1)
    else:
        # Not "fork": a process that has planned before (the API, a notebook) holds rayon's thread pool, and a
        # forked child inherits it without its threads and hangs at its first distance transform. A fork
        # server starts from a fresh interpreter, so every worker sets up its own single-threaded pool.
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        with ctx.Pool(jobs, initializer=_single_threaded) as pool:
            for key, stats in pool.imap_unordered(_run, tasks, chunksize=4):
                results[key] = stats
                if progress:
                    progress(1)
    names = [_MAPS[p].name for p in paths]
    summary = summarise(results, names, algorithms, seeds, costs={p.algorithm.value: p.cost.value for p in base})
    summary["parameters"] = {p.algorithm.value: p.to_dict() for p in base}
    if ompl_log is not None:
        margin_text = "the map's own" if clearance_margin is None else f"{clearance_margin:g} m"
        experiments = []
        for p in paths:
            m = _MAPS[p]
            f = m.formation
            experiments.append(
                omplog.Experiment(
                    name=m.name,
                    setup=(
                        f"dualcarry bench: map {m.name} ({p}, sha256 {m.sha256}), seeds {seeds[0]}..{seeds[-1]}, "
                        f"clearance margin {margin_text}, one single-threaded planner per run\n"
                    ),
                    formation={k: getattr(f, k) for k in omplog.EXPERIMENT_PROPERTIES},
                    params=base,
                    seeds=seeds,
                    runs={a: [results[(m.name, a, s)] for s in seeds] for a in algorithms},
                    started=started,
                )
            )
        summary["ompl_log"] = [str(f) for f in omplog.write_logs(ompl_log, experiments)]
    return summary


def thesis_cost(algorithm: str, map_name: str) -> float | None:
    """Table 6.1's path cost of ``algorithm`` on ``map_name`` (None: "-" there, or not a thesis cell)."""
    row = THESIS_TABLE.get(algorithm, {}).get(map_name)
    return row[METRICS.index("path_cost")] if row else None


def summarise(
    results: dict[tuple[str, str, int], dict[str, Any]],
    names: list[str],
    algorithms: list[str],
    seeds: list[int],
    costs: dict[str, str] | None = None,
) -> dict[str, Any]:
    """The summary of `run_bench`; ``costs`` the cost kind of each algorithm's runs (default thesis)."""
    runs = len(seeds)
    cells = []
    for name in names:
        for a in algorithms:
            rs = [results[(name, a, s)] for s in seeds]
            ok = [r for r in rs if r["success"]]
            cell: dict[str, Any] = {"map": name, "algorithm": a, "runs": runs, "success_rate": len(ok) / runs}
            # Times and tree sizes over every run (a failed run took its time too); path figures over successes.
            for k in ("prepare_time", "total_time", "tree_nodes"):
                cell[k] = _median([r[k] for r in rs])
            for k in ("path_nodes", "path_cost", *QUALITY, *REFINEMENT):
                cell[k] = _median([r[k] for r in ok])
            # each path's figures: medians over the successful runs that have them (smoothed and flown: --flown)
            cell["figures"] = {}
            for stage in STAGES:
                have = [r["figures"][stage] for r in ok if r["figures"].get(stage)]
                cell["figures"][stage] = {k: _median([f[k] for f in have]) for k in FIGURES} if have else None
            thesis = THESIS_TABLE.get(a, {}).get(name)
            cell["thesis"] = dict(zip(METRICS, thesis)) if thesis else None
            cell["speedup"] = thesis[1] / cell["total_time"] if thesis and cell["total_time"] else None
            # Our median path cost over the thesis's (below 1: cheaper), for eq. 6.1 costs only.
            cell["cost"] = (costs or {}).get(a, THESIS_COST)
            reference = thesis_cost(a, name)
            comparable = cell["cost"] == THESIS_COST and reference is not None and cell["path_cost"] is not None
            cell["cost_ratio"] = cell["path_cost"] / reference if comparable else None
            cells.append(cell)
    speedups = [c["speedup"] for c in cells if c["speedup"]]
    summary: dict[str, Any] = {
        "runs": runs,
        "seeds": [seeds[0], seeds[-1]] if seeds else [],
        "cells": cells,
        "geometric_mean_speedup": math.exp(sum(map(math.log, speedups)) / len(speedups)) if speedups else None,
        "min_speedup": min(speedups) if speedups else None,
        "checks": [],
    }
    by = {(c["map"], c["algorithm"]): c for c in cells}
    for name in names:
        rp, tp = by.get((name, "rrt-path")), by.get((name, "trrt-path"))
        if rp and tp and rp["path_cost"] is not None and tp["path_cost"] is not None:
            summary["checks"].append(
                {
                    "map": name,
                    # both medians, not their ratio: with the body expansion both are often ~1e-50 (d = l to
                    # rounding), and a ratio of rounding errors means nothing
                    "trrt_path_cost": tp["path_cost"],
                    "rrt_path_cost": rp["path_cost"],
                    "tree_ratio": tp["tree_nodes"] / rp["tree_nodes"],
                    "passed": tp["path_cost"] <= rp["path_cost"] and tp["tree_nodes"] <= 2 * rp["tree_nodes"],
                }
            )
    return summary


def _fmt(v: float | None, kind: str) -> str:
    if v is None:
        return "-"
    if kind == "time":
        return f"{v * 1e3:.3g} ms" if v < 1 else f"{v:.2f} s"
    if kind == "cost":
        return f"{v:,.0f}" if v >= 1e4 else f"{v:.4g}"
    return f"{v:.1f}"


def format_table(summary: dict[str, Any]) -> str:
    """Table 6.1 layout: per planner a block, per map two right-aligned columns (ours, the thesis's), then the
    speed-ups over the thesis and T-RRT-Path's path cost and tree against RRT-Path's."""
    cells = summary["cells"]
    kinds = {"prepare_time": "time", "total_time": "time", "tree_nodes": "n", "path_nodes": "n", "path_cost": "cost"}
    labels = {
        "prepare_time": "Prepare time",
        "total_time": "Total time",
        "tree_nodes": "Tree nodes",
        "path_nodes": "Path nodes",
        "path_cost": "Path cost",
    }
    names = list(dict.fromkeys(c["map"] for c in cells))
    algorithms = list(dict.fromkeys(c["algorithm"] for c in cells))
    by = {(c["map"], c["algorithm"]): c for c in cells}

    def rows_of(a: str) -> list[tuple[str, list[tuple[str, str]]]]:
        rows = []
        for k in METRICS:
            pairs = []
            for n in names:
                c = by[(n, a)]
                pairs.append((_fmt(c[k], kinds[k]), _fmt(c["thesis"][k] if c["thesis"] else None, kinds[k])))
            rows.append((labels[k], pairs))
        rows.append(("Success", [(f"{by[(n, a)]['success_rate'] * 100:.0f}%", "") for n in names]))
        rows.append(("Speed-up", [(f"{u:,.0f}x" if (u := by[(n, a)]["speedup"]) else "-", "") for n in names]))
        return rows

    blocks = {a: rows_of(a) for a in algorithms}
    label_width = max(len(label) for rows in blocks.values() for label, _ in rows) + 2
    # One width per map for "ours" and one for "thesis", shared by every planner's block, so blocks line up.
    ours_w = [max(len("ours"), *(len(r[1][i][0]) for rows in blocks.values() for r in rows)) for i in range(len(names))]
    theirs_w = [
        max(len("thesis"), *(len(r[1][i][1]) for rows in blocks.values() for r in rows)) for i in range(len(names))
    ]
    gap = "   "
    col_w = [max(o + 2 + t, len(n)) for o, t, n in zip(ours_w, theirs_w, names)]
    ours_w = [c - 2 - t for c, t in zip(col_w, theirs_w)]

    def line(label: str, pairs: list[tuple[str, str]]) -> str:
        body = gap.join(f"{o:>{ow}}  {t:>{tw}}" for (o, t), ow, tw in zip(pairs, ours_w, theirs_w))
        return f"{label:<{label_width}}{body}".rstrip()

    lines = []
    for a in algorithms:
        lines.append(f"{a}: medians over {summary['runs']} seeds")
        lines.append((" " * label_width + gap.join(f"{n:>{w}}" for n, w in zip(names, col_w))).rstrip())
        lines.append(line("", [("ours", "thesis")] * len(names)))
        lines += [line("  " + label, pairs) for label, pairs in blocks[a]]
        lines.append("")
    if summary["geometric_mean_speedup"]:
        lines.append(
            f"speed-up of the median total time over the thesis's: geometric mean "
            f"{summary['geometric_mean_speedup']:,.0f}x, lowest cell {summary['min_speedup']:,.0f}x"
        )
    for chk in summary["checks"]:
        lines.append(
            f"{chk['map']}: T-RRT-Path's median path cost {figure(chk['trrt_path_cost'], digits=3)} against "
            f"RRT-Path's {figure(chk['rrt_path_cost'], digits=3)}, its median tree {chk['tree_ratio']:.2f}x RRT-Path's"
        )
    return "\n".join(lines).rstrip()


def _ratio(v: float | None) -> str:
    if v is None:
        return "-"
    return f"{v:,.0f}x" if v >= 100 else f"{v:.3g}x"


def format_quality_table(summary: dict[str, Any]) -> str:
    """One row per (planner, map): our median path cost (Table 6.1's node sum), Table 6.1's, their ratio (ours /
    thesis), the success rate. The path figures are `format_figures_table`'s."""
    header = ("planner", "map", "cost", "path cost", "thesis", "ours/thesis", "success")
    rows = []
    for c in summary["cells"]:
        reference = thesis_cost(c["algorithm"], c["map"])
        if reference is not None:  # with another cost kind ours is not comparable: say what the thesis's is
            thesis = _fmt(reference, "cost") + ("" if c["cost"] == THESIS_COST else " (eq. 6.1)")
        elif c["map"] in THESIS_MAPS and c["algorithm"] in THESIS_TABLE:
            thesis = "failed"  # Table 6.1's "-": the thesis's run did not end within 10 000 nodes
        else:
            thesis = "-"
        rows.append(
            (
                c["algorithm"],
                c["map"],
                c["cost"],
                _fmt(c["path_cost"], "cost"),
                thesis,
                _ratio(c["cost_ratio"]),
                f"{c['success_rate'] * 100:.0f}%",
            )
        )
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    left = 3  # planner, map and cost kind left-aligned; numbers right-aligned

    def line(cells: tuple[str, ...]) -> str:
        parts = [f"{v:<{w}}" if i < left else f"{v:>{w}}" for i, (v, w) in enumerate(zip(cells, widths))]
        return "  ".join(parts).rstrip()

    lines = [f"path quality: medians over the successful runs of {summary['runs']} seeds (thesis: Table 6.1)"]
    lines += [line(header)] + [line(r) for r in rows]
    return "\n".join(lines)


def format_figures_table(summary: dict[str, Any]) -> str:
    """One row per (planner, map, path): the medians of the path figures (docs/planning.md, "Path figures") over
    the successful runs; the raw path always, the smoothed and flown ones when the bench made trajectories."""
    header = (
        "planner",
        "map",
        "path",
        *(label + (f" ({unit})" if unit else "") for label, unit in FIGURE_LABELS.values()),
    )
    rows = []
    for c in summary["cells"]:
        for stage in STAGES:
            f = c.get("figures", {}).get(stage)
            if f:
                rows.append((c["algorithm"], c["map"], STAGE_LABELS[stage], *(figure(f[k]) for k in FIGURES)))
    if not rows:
        return ""
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]

    def line(cells: tuple[str, ...]) -> str:
        return "  ".join(f"{v:<{w}}" if i < 3 else f"{v:>{w}}" for i, (v, w) in enumerate(zip(cells, widths))).rstrip()

    title = f"path figures: medians over the successful runs of {summary['runs']} seeds"
    return "\n".join([title, line(header), *(line(r) for r in rows)])


def format_refinement_table(summary: dict[str, Any]) -> str | None:
    """One row per (planner, map) whose runs refined their first path: the medians over the successful runs of
    the refinement rounds, the first solution's time, and the first path's objective, max |d − l|, integrated
    cost and length beside the refined path's (None when no run refined)."""
    cells = [c for c in summary["cells"] if c.get("refine_rounds")]
    if not cells:
        return None
    header = ("planner", "map", "rounds", "first at", "objective", "max |d-l|", "integrated cost", "length")

    def pair(a: float | None, b: float | None, fmt: str) -> str:
        return "-" if a is None or b is None else f"{a:{fmt}} -> {b:{fmt}}"

    rows = [
        (
            c["algorithm"],
            c["map"],
            f"{c['refine_rounds']:.0f}",
            _fmt(c["first_solution_time"], "time"),
            pair(c["first_objective"], c["objective"], ".4g"),
            pair(c["first_max_deviation"], c["max_deviation"], ".3f"),
            pair(c["first_integrated_cost"], c["integrated_cost"], ".4g"),
            pair(c["first_path_length"], c["path_length"], ".2f"),
        )
        for c in cells
    ]
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]

    def line(cells: tuple[str, ...]) -> str:
        parts = [f"{v:<{w}}" if i < 2 else f"{v:>{w}}" for i, (v, w) in enumerate(zip(cells, widths))]
        return "  ".join(parts).rstrip()

    lines = [
        f"anytime refinement: medians over the successful runs of {summary['runs']} seeds, first path -> refined "
        "(objective = length + integrated_cost_weight * integrated cost)"
    ]
    lines += [line(header)] + [line(r) for r in rows]
    return "\n".join(lines)
