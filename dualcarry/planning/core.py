"""`dualcarry.plan`: one planning run on a map, its result, and the plan document it becomes."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from .._core import Algorithm, GuideMethod, PlanParams
from ..errors import InputError
from ..grid import Narrowest, guide_search, narrowest_place, narrowest_way, passage_problem
from ..maps import Map
from ..planfile import PlanDocument
from ..planparams import make_params
from .figures import PATH_FIGURES, STAGES, path_figures

#: The columns of one point of ``stats["best_cost_progress"]`` (docs/planning.md, "Anytime refinement"): the
#: seconds since the search began, the objective J = length + integrated_cost_weight * integrated_cost, and the
#: path's figures, as the core's `planning::refine::Progress` orders them.
PROGRESS_COLUMNS = ("time", "objective", "length", "integrated_cost", "max_deviation")


def progress_points(progress: np.ndarray) -> list[dict[str, float]]:
    """The core's (P, 5) progress rows as one dict per improvement (`PROGRESS_COLUMNS`)."""
    return [dict(zip(PROGRESS_COLUMNS, map(float, row))) for row in np.asarray(progress).reshape(-1, 5)]


@dataclass
class PlanResult:
    """One run. ``path`` (K, 4) start to goal (empty when ``success`` is False); ``tree_nodes`` (N, 4) and
    ``tree_parents`` (N,) (-1 for the root) the whole search tree; ``guide_path`` (G, 2) the guiding path the
    run followed (None for RRT and T-RRT); ``stats`` as Table 6.1 names them plus the run's counters
    (``path_cost``: Table 6.1's sum of the configuration cost, ``parameters.cost``, eq. 6.1 by default, over the
    path's nodes), the raw path's figures (`PATH_FIGURES`, and ``figures["raw"]``: `FIGURES` of the path with
    each edge flown as a straight body motion; None without a path; `dualcarry.pipeline.finish` adds the smoothed
    and flown ones to the plan document's stats) and ``parameters`` everything the run used. Data only:
    `dualcarry.pipeline` smooths, times and exports it."""

    map: Map
    algorithm: Algorithm
    guide: GuideMethod | None
    seed: int
    success: bool
    reason: str
    path: np.ndarray
    tree_nodes: np.ndarray
    tree_parents: np.ndarray
    guide_path: np.ndarray | None
    stats: dict[str, Any]
    parameters: PlanParams = field(default_factory=PlanParams)
    #: For a failed run, where the way is narrowest against the width the pair needs (None: nothing to say).
    diagnosis: str | None = None

    @property
    def tree(self) -> tuple[np.ndarray, np.ndarray]:
        return self.tree_nodes, self.tree_parents


def plan(
    m: Map,
    params: PlanParams | None = None,
    *,
    algorithm: Algorithm | str | None = None,
    seed: int | None = None,
    max_nodes: int | None = None,
    guide: GuideMethod | str | None = None,
    guide_path: Any = None,
    **overrides: Any,
) -> PlanResult:
    """Plan the pair's motion on ``m`` from its start to its goal.

    ``params``: a `PlanParams` (default: the documented defaults of ``algorithm``). ``algorithm`` (rrt,
    rrt-path, trrt, trrt-path), ``seed``, ``max_nodes``, ``guide`` (astar or dijkstra, the grid search behind
    the guiding path of the -path planners) and any other field of `PlanParams` given as keywords change it
    (docs/planning.md lists them: step, goal_tolerance, transition, c_max, ...). ``guide_path`` (K, 2)
    object-centre points replaces the grid search. A run that finds no path returns ``success=False`` with
    ``reason`` naming the limit that stopped it.
    """
    named = {"algorithm": algorithm, "seed": seed, "max_nodes": max_nodes, "guide": guide}
    p = make_params(params, **{k: v for k, v in named.items() if v is not None}, **overrides)

    guided = p.algorithm.guided
    guide_info: dict[str, float] = {}
    points = None
    prepare_time = 0.0
    narrowest_point: tuple[float, float] | None = None
    widest: Narrowest | None = None
    if guided and guide_path is None:  # the guide search judges the passage itself (no guide where it is too narrow)
        found = guide_search(m, p)
        prepare_time = found.prepare_time
        if found.path is None:
            return _no_way(m, p, found.why_none(m, p.guide_resolution), prepare_time)
        points = np.asarray(found.path.points, dtype=float)
        guide_info = {"length": found.path.length, "min_clearance": found.path.min_clearance}
        narrowest_point = found.path.narrowest_point
    else:  # RRT, T-RRT or a given guide: the same passage rule first, so that a way too narrow fails at once
        if guide_path is not None:
            points = np.asarray(guide_path, dtype=float)
            if points.ndim != 2 or points.shape[1] != 2 or len(points) == 0:
                raise InputError(f"guide_path must have shape (K, 2), got {points.shape}")
        clock = time.perf_counter()
        widest = narrowest_way(m, resolution=p.guide_resolution)
        prepare_time = time.perf_counter() - clock
        problem = passage_problem(m, widest)
        if problem is not None:
            return _no_way(m, p, problem, prepare_time)
    try:
        out = _core.plan(m.world, m.start_config, m.goal_config, None if points is None else points.tolist(), p)
        spent = out["plan_time"]
        relaxed = None if out["success"] else m.relaxed()
        while relaxed is not None:  # no way keeping the margin: again without it (then without the allowance)
            m = relaxed
            out = _core.plan(m.world, m.start_config, m.goal_config, None if points is None else points.tolist(), p)
            spent += out["plan_time"]
            relaxed = None if out["success"] else m.relaxed()
        out["plan_time"] = spent
    except _core.CoreInputError as err:
        raise InputError(str(err)) from None

    diagnosis = None
    if out["success"]:
        reason = "goal reached"
    else:
        if out["stop"] == "node limit":
            reason = f"node limit ({p.max_nodes} nodes)"
        else:
            reason = f"iteration limit ({p.max_iterations} iterations)"
        diagnosis = _diagnose(m, narrowest_point, widest)
    path = out["path"]
    figures = path_figures(m, path if out["success"] else None, p.cost)
    stats = {
        "prepare_time": prepare_time,
        "plan_time": out["plan_time"],
        "total_time": prepare_time + out["plan_time"],
        "tree_nodes": int(len(out["tree_nodes"])),
        "path_nodes": int(len(path)),
        "path_cost": figures.pop("path_cost"),
        **{k: figures[k] for k in PATH_FIGURES},
        "iterations": int(out["iterations"]),
        "rejected_samples": int(out["rejected_infeasible"] + out["rejected_transition"] + out["rejected_no_motion"]),
        "rejected_infeasible": int(out["rejected_infeasible"]),
        "rejected_transition": int(out["rejected_transition"]),
        "rejected_no_motion": int(out["rejected_no_motion"]),
        "final_temperature": float(out["final_temperature"]),
        "c_max": float(out["c_max"]),
        "guide_index": int(out["guide_index"]) if guided else None,
        "first_deviation": None if out["first_deviation"] is None else float(out["first_deviation"]),
        "tightening_rounds": int(out["tightening_rounds"]),
        "tightening_floor": float(out["tightening_floor"]),
        "relaxed_moves": int(out["relaxed_moves"]),
        "stop": out["stop"],
        "seed": p.seed,
        "figures": figures["figures"],
    }
    progress = progress_points(out["progress"])
    stats["objective"] = progress[-1]["objective"] if progress else None
    stats["refine_rounds"] = int(out["refine_rounds"])
    stats["best_cost_progress"] = progress
    stats.update({f"guide_{k}": v for k, v in guide_info.items()})
    parents = out["tree_parents"].astype(np.int64)
    parents[parents == np.iinfo(np.uint32).max] = -1
    return PlanResult(
        map=m,
        algorithm=p.algorithm,
        guide=p.guide if guided else None,
        seed=p.seed,
        success=bool(out["success"]),
        reason=reason,
        path=path,
        tree_nodes=out["tree_nodes"],
        tree_parents=parents,
        guide_path=points,
        stats=stats,
        parameters=p,
        diagnosis=diagnosis,
    )


def _diagnose(m: Map, narrowest_point: tuple[float, float] | None, widest: Narrowest | None) -> str | None:
    """Why a run may have failed where it did: the narrowest place of the guiding path it followed (for the
    unguided planners and a given guide: of the widest way from start to goal, which the pair can pass, or the run
    had not started) against the width the pair needs."""
    if narrowest_point is not None:
        return f"the guiding path's narrowest place is {narrowest_place(m, narrowest_point).describe(m)}"
    if widest is None:
        return None
    return f"the widest way from start to goal is {widest.describe(m)}"


def _no_way(m: Map, p: PlanParams, reason: str, prepare_time: float) -> PlanResult:
    """The run that did not start: no guide, or no way the pair can pass (``reason`` says which and where)."""
    stats: dict[str, Any] = {
        "prepare_time": prepare_time,
        "plan_time": 0.0,
        "total_time": prepare_time,
        "tree_nodes": 0,
        "path_nodes": 0,
        **{k: v for k, v in path_figures(m, None).items() if k != "figures"},
        "iterations": 0,
        "rejected_samples": 0,
        "stop": "no guiding path" if p.algorithm.guided else "no passage",
        "seed": p.seed,
        "figures": dict.fromkeys(STAGES),
        "objective": None,
        "refine_rounds": 0,
        "best_cost_progress": [],
    }
    return PlanResult(
        map=m,
        algorithm=p.algorithm,
        guide=p.guide if p.algorithm.guided else None,
        seed=p.seed,
        success=False,
        reason=reason,
        path=np.zeros((0, 4)),
        tree_nodes=np.zeros((0, 4)),
        tree_parents=np.zeros(0, dtype=np.int64),
        guide_path=None,
        stats=stats,
        parameters=p,
        diagnosis=None,
    )


def to_document(result: PlanResult) -> PlanDocument:
    """The plan JSON document (SPEC §3) for ``result``; `dualcarry.planfile.save_plan` writes it."""
    m = result.map
    return PlanDocument(
        map_name=m.name,
        map_sha256=m.sha256,
        map_file=str(m.file) if m.file is not None else "",
        algorithm=result.algorithm.value,
        guide=None if result.guide is None else result.guide.value,
        seed=result.seed,
        parameters=result.parameters,
        success=result.success,
        reason=result.reason,
        stats=dict(result.stats),
        path=np.asarray(result.path, dtype=float).reshape(-1, 4),
        guide_path=None if result.guide_path is None else np.asarray(result.guide_path, dtype=float),
        dualcarry_version=_core.__version__,
    )
