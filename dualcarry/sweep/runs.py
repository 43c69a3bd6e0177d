"""A sweep as an ordered list of runs, and what one run does.

Run ``i`` gets its random numbers from ``SeedSequence(sweep seed, spawn_key=(i,))``: the planner's seed (unless the
sweep lists its seeds) and the flight's draws (start offsets, stall, wind, the simulator's own seed). A run's result
therefore depends only on the sweep file and its index, never on the worker that ran it or when."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..planning.figures import FIGURES, STAGES
from .spec import MapEntry, PlannerConfig, SweepSpec

#: Columns that are measurements of this machine's speed: the only ones that differ between two runs of a sweep.
TIMING_COLUMNS = ("total_time", "plan_time", "prepare_time", "sim_wall_time")

#: The path figures of each run, ``<path>_<figure>`` (docs/planning.md, "Path figures"): the raw path's always, the
#: smoothed and flown ones when the sweep makes trajectories (``trajectories: true``, or flights).
FIGURE_COLUMNS = tuple((f"{stage}_{name}", "float64") for stage in STAGES for name in FIGURES)

#: The results' columns and their Arrow types, in order (the flight columns only in sweeps that simulate).
PLAN_COLUMNS = (
    ("run", "int64"),
    ("plan", "int64"),
    ("map", "string"),
    ("config", "string"),
    ("algorithm", "string"),
    ("guide", "string"),
    ("parameters", "string"),
    ("seed", "int64"),
    ("success", "bool"),
    ("reason", "string"),
    ("error", "string"),
    ("path_cost", "float64"),
    *FIGURE_COLUMNS,
    ("iterations", "int64"),
    ("tree_nodes", "int64"),
    ("path_nodes", "int64"),
    ("total_time", "float64"),
    ("plan_time", "float64"),
    ("prepare_time", "float64"),
)
FLIGHT_COLUMNS = (
    ("flight", "int64"),
    ("start_offset_uav1", "float64"),
    ("start_offset_uav2", "float64"),
    ("stall_uav", "string"),
    ("stall_start", "float64"),
    ("stall_duration", "float64"),
    ("wind_x", "float64"),
    ("wind_y", "float64"),
    ("wind_gust", "float64"),
    ("sim_seed", "int64"),
    ("mission_ok", "bool"),
    ("mission_state", "string"),
    ("sim_failure", "string"),
    ("left_limits", "bool"),
    ("sim_max_deviation", "float64"),
    ("sim_min_distance", "float64"),
    ("sim_max_distance", "float64"),
    ("within_limits_share", "float64"),
    ("sim_duration", "float64"),
    ("sim_wall_time", "float64"),
    # the object's figures, `dualcarry.simulation.result.OBJECT_NUMBERS`, each as `object_numbers` gives it
    ("sim_peak_tension", "float64"),
    ("sim_max_swing", "float64"),
    ("sim_min_thrust_margin", "float64"),
    ("sim_slack_time", "float64"),
)


def columns(spec: SweepSpec) -> tuple[tuple[str, str], ...]:
    return PLAN_COLUMNS + (FLIGHT_COLUMNS if spec.simulate is not None else ())


#: The random streams of one run (spawn keys below the run index).
_PLANNER_STREAM = 0
_FLIGHT_STREAM = 1


def run_rng(sweep_seed: int, index: int, stream: int) -> np.random.Generator:
    """The generator of run ``index``'s stream ``stream``, independent of every other run's."""
    return np.random.default_rng(np.random.SeedSequence(sweep_seed, spawn_key=(index, stream)))


def run_seed(sweep_seed: int, index: int) -> int:
    """The planner seed of run ``index`` when the sweep gives a seed count (63 bits: fits Parquet's int64)."""
    return int(run_rng(sweep_seed, index, _PLANNER_STREAM).integers(0, 2**63 - 1))


@dataclass(frozen=True)
class Flight:
    """One simulated flight's drawn inputs."""

    number: int
    start_offset: tuple[float, float]
    stall: tuple[int, float, float] | None
    wind: tuple[float, float, float]
    seed: int
    mission: str
    sync: bool
    grippers: bool
    max_time: float | None


@dataclass(frozen=True)
class PlanRun:
    index: int
    map: MapEntry
    planner: PlannerConfig
    seed: int
    flight: Flight | None = None
    #: Smooth and time the path for the smoothed and flown figures (`SweepSpec.trajectories`).
    trajectories: bool = False

    @property
    def plan(self) -> int:
        """The plan's number: the index of its first run (its flights follow it)."""
        return self.index - (self.flight.number if self.flight is not None else 0)


def _draw_flight(spec: SweepSpec, index: int, number: int) -> Flight:
    sim = spec.simulate
    assert sim is not None
    rng = run_rng(spec.seed, index, _FLIGHT_STREAM)
    offsets = (max(0.0, float(sim.start_offset[0].draw(rng))), max(0.0, float(sim.start_offset[1].draw(rng))))
    stall = None
    if sim.stall is not None:
        happens = float(rng.uniform()) < float(sim.stall["probability"].values[0])
        uav, start, duration = (sim.stall[k].draw(rng) for k in ("uav", "start", "duration"))
        if happens:
            stall = (int(uav), float(start), float(duration))
    wind = (
        float(sim.wind["mean_x"].draw(rng)),
        float(sim.wind["mean_y"].draw(rng)),
        max(0.0, float(sim.wind["gust"].draw(rng))),
    )
    seed = int(rng.integers(0, 2**63 - 1))
    return Flight(number, offsets, stall, wind, seed, sim.mission, sim.sync, sim.grippers, sim.max_time)


def expand(spec: SweepSpec) -> list[PlanRun]:
    """Every run of the sweep in its fixed order: maps, then planners (their grids, last key fastest), then seeds,
    then flights."""
    runs: list[PlanRun] = []
    flights = spec.simulate.flights if spec.simulate is not None else 0
    seed_list = spec.seeds if isinstance(spec.seeds, tuple) else None
    for m in spec.maps:
        for planner in spec.planners:
            for k in range(spec.seed_count):
                for number in range(max(flights, 1)):
                    index = len(runs)
                    seed = seed_list[k] if seed_list is not None else run_seed(spec.seed, index - number)
                    flight = _draw_flight(spec, index, number) if flights else None
                    runs.append(PlanRun(index, m, planner, seed, flight, spec.trajectories))
    return runs


# ---- one run, in a worker --------------------------------------------------------------------------------------

_maps: dict[str, Any] = {}
_last_plan: tuple[Any, Any] | None = None  # (key, PlanSetup): the flights of one plan follow each other


def _load(entry: MapEntry) -> Any:
    from pathlib import Path

    from ..maps import parse_map
    from ..maps.generate import random_map

    if entry.label not in _maps:
        if entry.generated_seed is not None:
            _maps[entry.label] = random_map(entry.generated_seed)
        else:
            assert entry.data is not None and entry.path is not None
            _maps[entry.label] = parse_map(entry.data, source=entry.path, file=Path(entry.path))
    return _maps[entry.label]


def _plan(run: PlanRun) -> Any:
    """The run's planning (`pipeline.PlanSetup`, solved), shared with the flights of the same plan, which fly its
    plan document."""
    global _last_plan
    from .._core import PlanParams
    from ..pipeline import PlanSetup
    from ..planning import plan

    key = (run.map.label, run.planner.fields, run.seed)
    if _last_plan is not None and _last_plan[0] == key:
        return _last_plan[1]
    fields = dict(run.planner.fields)
    params = PlanParams.for_algorithm(fields.pop("algorithm")).replace(seed=run.seed, **fields)
    setup = PlanSetup.of(plan(_load(run.map), params))
    _last_plan = (key, setup)
    return setup


def _figure_columns(stats: dict[str, Any]) -> dict[str, Any]:
    figures = stats.get("figures") or {}
    return {
        f"{stage}_{name}": None if not figures.get(stage) else figures[stage][name]
        for stage in STAGES
        for name in FIGURES
    }


def _plan_columns(run: PlanRun, setup: Any) -> dict[str, Any]:
    result = setup.result
    stats = result.stats
    if run.trajectories and result.success:  # the plan as `dualcarry plan` makes it (cached for its flights)
        stats = setup.document().stats
    fields = dict(run.planner.fields)
    return {
        "success": bool(result.success),
        "reason": result.reason,
        "path_cost": stats.get("path_cost"),
        "total_time": float(stats["total_time"]),
        "plan_time": float(stats["plan_time"]),
        "prepare_time": float(stats["prepare_time"]),
        "iterations": int(stats["iterations"]),
        "tree_nodes": int(stats["tree_nodes"]),
        "path_nodes": int(stats["path_nodes"]),
        **_figure_columns(stats),
        "guide": None if result.guide is None else str(result.guide.value),
        "parameters": json.dumps({k: v for k, v in fields.items() if k != "algorithm"}, sort_keys=True),
    }


def _flight_columns(run: PlanRun, setup: Any) -> dict[str, Any]:
    from ..simulation import SimOptions, Stall, Wind
    from ..simulation.result import object_numbers
    from ..simulation.runner import simulate

    flight = run.flight
    assert flight is not None
    out: dict[str, Any] = {
        "flight": flight.number,
        "start_offset_uav1": flight.start_offset[0],
        "start_offset_uav2": flight.start_offset[1],
        "stall_uav": None if flight.stall is None else f"uav{flight.stall[0] + 1}",
        "stall_start": None if flight.stall is None else flight.stall[1],
        "stall_duration": None if flight.stall is None else flight.stall[2],
        "wind_x": flight.wind[0],
        "wind_y": flight.wind[1],
        "wind_gust": flight.wind[2],
        "sim_seed": flight.seed,
    }
    if not setup.result.success:
        return out
    options = SimOptions(
        mission=flight.mission,
        sync=flight.sync,
        start_offset=flight.start_offset,
        stalls=() if flight.stall is None else (Stall(*flight.stall),),
        wind=Wind(mean_x=flight.wind[0], mean_y=flight.wind[1], gust=flight.wind[2]),
        seed=flight.seed,
        grippers=flight.grippers,
        max_time=flight.max_time,
    )
    summary = simulate(setup.document(), setup.map, options).summary
    within = summary["within_limits"]
    out.update(
        {
            "mission_ok": bool(summary["mission_ok"]),
            "mission_state": summary["mission_state"],
            "sim_failure": summary["failure"],
            "sim_max_deviation": summary["max_deviation"],
            "sim_min_distance": summary["min_distance"],
            "sim_max_distance": summary["max_distance"],
            "left_limits": None if within is None else not within,
            "within_limits_share": summary["within_limits_share"],
            "sim_duration": float(summary["duration"]),
            "sim_wall_time": float(summary["wall_time"]),
            **{f"sim_{name}": value for name, value in object_numbers(summary).items()},
        }
    )
    return out


def execute_run(run: PlanRun) -> dict[str, Any]:
    """One row: the run's inputs and its results. A run that raises is a row with ``error`` (never a lost run)."""
    row: dict[str, Any] = {
        "run": run.index,
        "plan": run.plan,
        "map": run.map.label,
        "config": run.planner.label,
        "algorithm": run.planner.algorithm,
        "seed": run.seed,
        "error": None,
    }
    try:
        setup = _plan(run)
        row.update(_plan_columns(run, setup))
        if run.flight is not None:
            row.update(_flight_columns(run, setup))
    except Exception as err:  # noqa: BLE001  # recorded in the row: one bad run must not end a sweep of thousands
        row.update({"success": False, "error": f"{type(err).__name__}: {' '.join(str(err).split())}"})
        row.setdefault("reason", "error")
    return row


#: An environment variable naming a file every run appends its index to (docs/sweep.md): which runs a sweep
#: actually computed, e.g. to see that a resumed sweep did not run a finished run again.
RUN_LOG_VARIABLE = "DUALCARRY_SWEEP_RUN_LOG"


def execute_batch(runs: list[PlanRun]) -> list[dict[str, Any]]:
    """What one engine task does: several short runs in a row (their engine overhead shared)."""
    rows = [execute_run(r) for r in runs]
    log = os.environ.get(RUN_LOG_VARIABLE)
    if log:
        # one write with O_APPEND per batch: lines of concurrent workers never interleave
        fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            os.write(fd, "".join(f"{r.index}\n" for r in runs).encode())
        finally:
            os.close(fd)
    return rows


def auto_batch_size(todo: int, workers: int, simulate: bool) -> int:
    """Runs per task: flights take seconds (one each); plans take milliseconds, so a task holds enough of them to
    make the engine's few milliseconds per task negligible, while leaving some 16 tasks per worker to balance."""
    if simulate:
        return 1
    return max(1, min(50, math.ceil(todo / max(1, workers * 16))))
