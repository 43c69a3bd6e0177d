"""`dualcarry bench --ompl-log FILE` (issue #21 item 8): the bench's runs in OMPL's benchmark log format, which
OMPL's ``ompl_benchmark_statistics.py`` turns into the SQLite database that Planner Arena and OMPL's plots read.

The format is OMPL's ``doc/markdown/benchmark.md`` ("The benchmark logfile format"): a preamble (version,
experiment name, experiment properties, host, date, setup, cpu, seed, time and memory limits, runs per planner,
total time, planner count), then per planner its common properties, its run properties and one line of values
per run, and its progress properties with one line of samples per run. One log holds one experiment, so the
bench writes one log per map (docs/planning.md, "OMPL benchmark log").
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import platform
import socket
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._core import PlanParams, __version__
from ..fileio import atomic_write

Getter = Callable[[dict[str, Any]], Any]


def _segments(r: dict[str, Any]) -> int | None:
    return r["path_nodes"] - 1 if r["success"] else None


#: The run properties: (name and type as the log writes them, the value from one run's bench stats). Names
#: with OMPL's meaning first (time, solved, solution length, solution segments, graph states), then dualcarry's
#: figures (the deformation figures of "Path quality", the anytime refinement's). A missing value (a failed
#: run has no path) is written empty, which the format allows.
RUN_PROPERTIES: tuple[tuple[str, Getter], ...] = (
    ("time REAL", lambda r: r["total_time"]),
    ("solved BOOLEAN", lambda r: r["success"]),
    ("solution length REAL", lambda r: r["path_length"]),
    ("solution segments INTEGER", _segments),
    ("graph states INTEGER", lambda r: r["tree_nodes"]),
    ("best cost REAL", lambda r: r["objective"]),
    ("seed INTEGER", lambda r: r["seed"]),
    ("prepare time REAL", lambda r: r["prepare_time"]),
    ("first solution time REAL", lambda r: r["first_solution_time"]),
    ("first cost REAL", lambda r: r["first_objective"]),
    ("refine rounds INTEGER", lambda r: r["refine_rounds"]),
    ("max deviation REAL", lambda r: r["max_deviation"]),
    ("first max deviation REAL", lambda r: r["first_max_deviation"]),
    ("mean deviation REAL", lambda r: r["mean_deviation"]),
    ("integrated cost REAL", lambda r: r["integrated_cost"]),
    ("cost per metre REAL", lambda r: r["cost_per_metre"]),
    ("path cost REAL", lambda r: r["path_cost"]),
)
#: The progress properties: one sample per point of the run's ``best_cost_progress`` (time since the search
#: began; best cost = the refinement objective J of the best path so far).
PROGRESS_PROPERTIES: tuple[tuple[str, str], ...] = (
    ("time REAL", "time"),
    ("best cost REAL", "objective"),
    ("max deviation REAL", "max_deviation"),
    ("integrated cost REAL", "integrated_cost"),
    ("solution length REAL", "length"),
)
#: The formation, as experiment properties (one word each: OMPL's reader joins a name's words).
EXPERIMENT_PROPERTIES = ("ideal_distance", "min_distance", "max_distance", "uav_radius", "object_width")


@dataclass(frozen=True)
class Experiment:
    """One map's runs: ``runs[algorithm][i]`` is the bench stats of seed ``seeds[i]`` (`bench._run`)."""

    name: str
    setup: str
    formation: dict[str, float]
    params: Sequence[PlanParams]
    seeds: Sequence[int]
    runs: dict[str, list[dict[str, Any]]]
    started: _dt.datetime


def value(v: Any) -> str:
    """One datum: booleans 0/1, integers as written, reals with 17 significant digits, None empty."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, int):
        return str(v)
    x = float(v)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(x)


def _param_text(v: Any) -> str:
    return "None" if v is None else str(getattr(v, "value", v))


def _cpuinfo() -> str:
    model = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            model = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), "")
    except OSError:
        pass
    return f"{platform.platform()}\n{model or platform.processor() or 'unknown cpu'}, {os.cpu_count()} cores\n"


def format_log(e: Experiment) -> str:
    """The log text of one experiment."""
    limits = {p.time_limit for p in e.params}
    limit = limits.pop() if len(limits) == 1 else None
    total = sum(r["total_time"] for runs in e.runs.values() for r in runs)
    lines = [
        f"dualcarry version {__version__}",
        f"Experiment {e.name}",
        f"{len(EXPERIMENT_PROPERTIES)} experiment properties",
        *(f"{k} REAL = {value(e.formation[k])}" for k in EXPERIMENT_PROPERTIES),
        f"Running on {socket.gethostname() or 'unknown'}",
        f"Starting at {e.started.strftime('%Y-%m-%d %H:%M:%S')}",
        "<<<|",
        *e.setup.rstrip("\n").split("\n"),
        "|>>>",
        "<<<|",
        *_cpuinfo().rstrip("\n").split("\n"),
        "|>>>",
        f"{e.seeds[0] if e.seeds else 0} is the random seed",
        # the bench's time limit when every planner has the same one; none (inf): each run ends at its own limits
        f"{value(limit if limit is not None else math.inf)} seconds per run",
        f"{value(math.inf)} MB per run",
        f"{len(e.seeds)} runs per planner",
        f"{value(total)} seconds spent to collect the data",
        f"{len(e.params)} planners",
    ]
    for p in e.params:
        a = p.algorithm.value
        common = {k: v for k, v in p.to_dict().items() if k not in ("algorithm", "seed")}
        lines.append(f"dualcarry_{a}")
        lines.append(f"{len(common)} common properties")
        lines += [f"{k} = {_param_text(v)}" for k, v in common.items()]
        lines.append(f"{len(RUN_PROPERTIES)} properties for each run")
        lines += [name for name, _ in RUN_PROPERTIES]
        runs = e.runs[a]
        lines.append(f"{len(runs)} runs")
        lines += ["".join(f"{value(get(r))}; " for _, get in RUN_PROPERTIES) for r in runs]
        lines.append(f"{len(PROGRESS_PROPERTIES)} progress properties for each run")
        lines += [name for name, _ in PROGRESS_PROPERTIES]
        lines.append(f"{len(runs)} runs")
        for r in runs:
            samples = r.get("best_cost_progress") or []
            lines.append("".join("".join(f"{value(s[k])}," for _, k in PROGRESS_PROPERTIES) + ";" for s in samples))
        lines.append(".")
    return "\n".join(lines) + "\n"


def log_paths(path: str | os.PathLike[str], names: Sequence[str]) -> list[Path]:
    """Where each map's log goes: ``path`` itself for one map; for several, ``STEM.MAP.SUFFIX`` beside it
    (``.log`` when ``path`` has no suffix), one experiment per file as the format wants."""
    target = Path(path)
    if len(names) == 1:
        return [target]
    suffix = target.suffix or ".log"
    stem = target.name[: -len(target.suffix)] if target.suffix else target.name
    return [target.with_name(f"{stem}.{name}{suffix}") for name in names]


def write_logs(path: str | os.PathLike[str], experiments: Sequence[Experiment]) -> list[Path]:
    """Write each experiment's log (`log_paths`), each atomically; returns the files written."""
    paths = log_paths(path, [e.name for e in experiments])
    for target, e in zip(paths, experiments):
        with atomic_write(target) as f:
            f.write(format_log(e))
    return paths
