"""`dualcarry.plan`: one planning run on a map, its result, and the plan document it becomes."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from .._core import Algorithm, GuideMethod, PlanParams
from ..errors import InputError
from ..grid import GuideSearch, guide_search, narrowest_place, narrowest_way
from ..maps import Map
from ..planfile import PlanDocument
from ..planparams import make_params
from .quality import path_figures


@dataclass
class PlanResult:
    """One run. ``path`` (K, 4) start to goal (empty when ``success`` is False); ``tree_nodes`` (N, 4) and
    ``tree_parents`` (N,) (-1 for the root) the whole search tree; ``guide_path`` (G, 2) the guiding path the
    run followed (None for RRT and T-RRT); ``stats`` as Table 6.1 names them plus the run's counters
    (``path_cost``: Table 6.1's sum of the configuration cost, ``parameters.cost``, eq. 6.1 by default, over the
    path's nodes) and the path's formation figures (`PATH_FIGURES`: ``max_deviation`` and ``mean_deviation``
    |d − l| over the nodes, ``path_length``, ``integrated_cost``, ``cost_per_metre``; None without a path);
    ``parameters`` everything the run used. Data only: `dualcarry.pipeline` smooths, times and exports it."""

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
    if guided:
        if guide_path is not None:
            points = np.asarray(guide_path, dtype=float)
            if points.ndim != 2 or points.shape[1] != 2 or len(points) == 0:
                raise InputError(f"guide_path must have shape (K, 2), got {points.shape}")
        else:
            found = guide_search(m, p)
            prepare_time = found.prepare_time
            if found.path is None:
                return _no_guide(m, p, found)
            points = np.asarray(found.path.points, dtype=float)
            guide_info = {"length": found.path.length, "min_clearance": found.path.min_clearance}
            narrowest_point = found.path.narrowest_point
    try:
        out = _core.plan(m.world, m.start_config, m.goal_config, None if points is None else points.tolist(), p)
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
        diagnosis = _diagnose(m, narrowest_point, given_guide=guide_path is not None and guided)
    path = out["path"]
    stats = {
        "prepare_time": prepare_time,
        "plan_time": out["plan_time"],
        "total_time": prepare_time + out["plan_time"],
        "tree_nodes": int(len(out["tree_nodes"])),
        "path_nodes": int(len(path)),
        "path_cost": float(out["path_cost"]) if out["success"] else None,
        **path_figures(path if out["success"] else None, m.formation.ideal_distance, p.cost),
        "iterations": int(out["iterations"]),
        "rejected_samples": int(out["rejected_infeasible"] + out["rejected_transition"] + out["rejected_no_motion"]),
        "rejected_infeasible": int(out["rejected_infeasible"]),
        "rejected_transition": int(out["rejected_transition"]),
        "rejected_no_motion": int(out["rejected_no_motion"]),
        "final_temperature": float(out["final_temperature"]),
        "c_max": float(out["c_max"]),
        "guide_index": int(out["guide_index"]) if guided else None,
        "stop": out["stop"],
        "seed": p.seed,
    }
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


def _diagnose(m: Map, narrowest_point: tuple[float, float] | None, given_guide: bool) -> str | None:
    """Why a run may have failed where it did: the narrowest place of the guiding path it followed (for the
    unguided planners and a given guide: of the widest way from start to goal) against the width the pair needs."""
    if narrowest_point is not None:
        return f"the guiding path's narrowest place is {narrowest_place(m, narrowest_point).describe(m)}"
    widest = narrowest_way(m)
    if widest is None:
        return None
    verdict = "" if widest.passable else " (the pair cannot pass it)"
    unchecked = " (the given guide_path was not checked)" if given_guide else ""
    return f"the widest way from start to goal is {widest.describe(m)}{verdict}{unchecked}"


def _no_guide(m: Map, p: PlanParams, found: GuideSearch) -> PlanResult:
    prepare_time = found.prepare_time
    stats = {
        "prepare_time": prepare_time,
        "plan_time": 0.0,
        "total_time": prepare_time,
        "tree_nodes": 0,
        "path_nodes": 0,
        "path_cost": None,
        **path_figures(None, m.formation.ideal_distance),
        "iterations": 0,
        "rejected_samples": 0,
        "stop": "no guiding path",
        "seed": p.seed,
    }
    return PlanResult(
        map=m,
        algorithm=p.algorithm,
        guide=p.guide,
        seed=p.seed,
        success=False,
        reason=found.why_none(m, p.guide_resolution),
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
