"""A 4-D path's measures (x1, y1, x2, y2 of the pair, straight motions between the nodes), the figures of the
core's `planning::quality` for Python: the formation figures of `PlanResult.stats` (`path_figures`), the
configuration cost integrated along the path (`integrated_cost`; not Table 6.1's ``path_cost``, the node sum),
the exact largest deviation from the ideal distance (`max_deviation`) and the UAVs' lengths. Every formula is the
core's; smoothing measures the planner's path with these ("before") and the body path with `trajectories.body`.

The integrated cost is ``∫ c(q(σ)) dσ`` with σ the mean of the two UAVs' travelled distances (a pure translation
by D metres at d = l + e costs c·D), under the plan's cost kind (``PlanParams.cost``, eq. 6.1 by default). The
largest deviation ``max |d − l|`` along a straight segment is exact: d is the norm of an affine function of the
segment parameter, convex, so its maximum sits at an end and its minimum has a closed form (the core's).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from .paths import as_path

#: A configuration cost kind: a `CostKind`, its name, or None for eq. 6.1.
CostLike = _core.CostKind | str | None

#: The path's formation figures in `PlanResult.stats` (docs/planning.md, "Path quality"), as
#: `_core.path_statistics` names them ("length" becomes "path_length").
PATH_FIGURES = ("max_deviation", "mean_deviation", "path_length", "integrated_cost", "cost_per_metre")


def path_figures(path: np.ndarray | None, ideal_distance: float, cost: Any = None) -> dict[str, float | None]:
    """`PATH_FIGURES` of ``path`` ((K, 4); None or empty: all None) under cost ``cost`` (default eq. 6.1), by the
    core (`planning::path_statistics`)."""
    if path is None or len(path) == 0:
        return dict.fromkeys(PATH_FIGURES)
    s = _core.path_statistics(np.ascontiguousarray(path, dtype=np.float64), float(ideal_distance), cost)
    s["path_length"] = s.pop("length")
    return {k: float(s[k]) for k in PATH_FIGURES}


def config_cost(d: np.ndarray, ideal: float, cost: CostLike = None) -> np.ndarray:
    """The configuration cost ``cost`` (default eq. 6.1) of UAV distances ``d`` (any shape), by the core
    (`planning::distance_cost`)."""
    return np.asarray(_core.distance_cost(np.asarray(d, dtype=np.float64), float(ideal), cost))


def uav_lengths(path: ArrayLike) -> tuple[float, float]:
    """Path lengths (m) of UAV1 and UAV2 along the piecewise-linear 4-D path."""
    path = as_path(path)
    delta = np.diff(path, axis=0)
    return float(np.hypot(delta[:, 0], delta[:, 1]).sum()), float(np.hypot(delta[:, 2], delta[:, 3]).sum())


def summed_length(path: ArrayLike) -> float:
    """Summed UAV path length (m): what smoothing shortens."""
    return sum(uav_lengths(path))


def segment_costs(a: np.ndarray, b: np.ndarray, ideal: float, cost: CostLike = None) -> np.ndarray:
    """Integrated cost of each straight 4-D segment a[i] -> b[i] (see module docstring)."""
    a = np.ascontiguousarray(np.atleast_2d(a), dtype=np.float64)
    b = np.ascontiguousarray(np.atleast_2d(b), dtype=np.float64)
    return np.asarray(_core.segment_integrated_costs(a, b, float(ideal), cost))


def segment_max_deviation(a: np.ndarray, b: np.ndarray, ideal: float) -> np.ndarray:
    """Exact max |d − l| along each straight segment a[i] -> b[i] (the core's exact distance range)."""
    a = np.ascontiguousarray(np.atleast_2d(a), dtype=np.float64)
    b = np.ascontiguousarray(np.atleast_2d(b), dtype=np.float64)
    dmin, dmax = _core.segment_distance_range(a, b)
    return np.maximum(dmax - ideal, ideal - dmin)


def integrated_cost(path: ArrayLike, ideal: float, cost: CostLike = None) -> float:
    """The configuration cost ``cost`` (default eq. 6.1) integrated along the path (see module docstring); not
    Table 6.1's ``path_cost``, the node sum."""
    path = as_path(path)
    if len(path) < 2:
        return 0.0
    return float(segment_costs(path[:-1], path[1:], ideal, cost).sum())


def max_deviation(path: ArrayLike, ideal: float) -> float:
    """Largest |d − l| anywhere on the path (exact, not only at its nodes)."""
    path = as_path(path)
    if len(path) < 2:
        return float(abs(np.hypot(path[0, 2] - path[0, 0], path[0, 3] - path[0, 1]) - ideal))
    return float(segment_max_deviation(path[:-1], path[1:], ideal).max())
