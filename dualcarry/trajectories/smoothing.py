"""Shortcutting of the 4-D path (x1, y1, x2, y2) of the two UAVs.

A shortcut replaces the piece of the path between two points of it (anywhere on its segments, or at its
nodes) by the straight 4-D segment between them. It is kept only when

- the straight segment is a feasible motion (``m.motion_feasible``, checked continuously; its ends lie on
  segments already checked, so they are feasible configurations), batched over many candidates at once;
- it shortens the path: each UAV's trace of a straight 4-D segment is straight, so neither UAV's path gets
  longer, and the summed UAV length must drop;
- it does not raise the path's integrated cost (see `integrated_cost`) and does not raise the path's largest
  deviation from the ideal distance above the planner's path's (see `max_deviation`).

Cost of a path whose node count changes: the sum of node costs (the planner's ``path_cost``, Table 6.1) is not
comparable between paths with different node counts, so the path's cost here is the plan's configuration cost
(``PlanParams.cost``: eq. 6.1 by default) integrated along the path, ``∫ c(q(σ)) dσ``, with σ the mean of the two
UAVs' travelled distances (a pure translation by D metres at d = l + e costs c·D), computed by the core
(`planning::quality::segment_integrated_cost`, the integral of the plan's ``cost_per_metre`` statistic too). The
largest deviation ``max |d − l|`` along a segment is exact: d is the norm of an affine function of the segment
parameter, convex, so its maximum sits at an end and its minimum has a closed form.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from .paths import as_path, drop_repeats

if TYPE_CHECKING:
    from ..maps import Map

#: A configuration cost kind: a `CostKind`, its name, or None for eq. 6.1.
CostLike = _core.CostKind | str | None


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


@dataclass
class SmoothResult:
    """The shortcut path and figures before and after (lengths in m, summed over both UAVs)."""

    path: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)


def smooth_path(
    m: Map,
    path: ArrayLike,
    *,
    seed: int = 0,
    rounds: int = 200,
    batch: int = 48,
    patience: int = 25,
    cost: CostLike = None,
) -> SmoothResult:
    """Shortcut ``path`` on map ``m`` (anything with ``feasible``, ``motion_feasible`` and
    ``formation.ideal_distance``) without raising its integrated ``cost`` (the plan's `CostKind`; default
    eq. 6.1). Deterministic for a given ``seed``; start and goal are kept exactly.
    Stops after ``rounds`` rounds of ``batch`` candidates, or ``patience`` rounds in a row without a gain."""
    path = drop_repeats(as_path(path).copy())
    nodes0 = len(path)
    ideal = float(m.formation.ideal_distance)
    rng = np.random.default_rng(seed)
    cost0, dev0, len0 = integrated_cost(path, ideal, cost), max_deviation(path, ideal), summed_length(path)
    best, accepted, idle, done = cost0, 0, 0, 0
    for done in range(1, rounds + 1):
        if len(path) < 3 or idle >= patience:
            done -= 1
            break
        gained = False
        delta = np.diff(path, axis=0)
        seg_w = (np.hypot(delta[:, 0], delta[:, 1]) + np.hypot(delta[:, 2], delta[:, 3])) / 2
        sig = np.concatenate([[0.0], np.cumsum(seg_w)])
        total = sig[-1]
        u = np.sort(rng.uniform(0.0, total, size=(batch, 2)), axis=1)
        snap = rng.uniform(size=(batch, 2)) < 0.35  # node-to-node shortcuts remove nodes
        nearest = np.abs(u[..., None] - sig[None, None, :]).argmin(axis=2)
        u = np.where(snap, sig[nearest], u)
        k = np.clip(np.searchsorted(sig, u, side="right") - 1, 0, len(seg_w) - 1)
        lam = np.clip((u - sig[k]) / np.where(seg_w[k] > 0, seg_w[k], 1.0), 0.0, 1.0)
        q = path[k] + lam[..., None] * delta[k]
        ka, kb = k[:, 0], k[:, 1]
        # an end at a node's position belongs to the segment after the node for qa, before it for qb
        kb = np.where((lam[:, 1] == 0.0) & (kb > 0), kb - 1, kb)
        lam_b = np.where((lam[:, 1] == 0.0) & (k[:, 1] > 0), 1.0, lam[:, 1])
        new_w = (np.hypot(*(q[:, 1, 0:2] - q[:, 0, 0:2]).T) + np.hypot(*(q[:, 1, 2:4] - q[:, 0, 2:4]).T)) / 2
        gain = (u[:, 1] - u[:, 0]) - new_w
        cand = np.flatnonzero((kb > ka) & (gain > 1e-9 * max(1.0, total)))
        if len(cand):  # the cheap test first: the collision check is what costs
            cand = cand[segment_max_deviation(q[cand, 0], q[cand, 1], ideal) <= dev0]
        if len(cand):
            cand = cand[np.asarray(m.motion_feasible(q[cand, 0], q[cand, 1]), dtype=bool)]
        # apply disjoint shortcuts, largest gain first, from the goal end backwards so indices stay valid
        chosen: list[int] = []
        for i in cand[np.argsort(-gain[cand], kind="stable")]:
            if all(kb[i] < ka[j] or kb[j] < ka[i] for j in chosen):
                chosen.append(int(i))
        for i in sorted(chosen, key=lambda j: -ka[j]):
            head = path[: ka[i] + 1]
            tail = path[kb[i] + 1 :]
            mid = [q[i, 0]] if lam[i, 0] > 0.0 else []
            mid += [q[i, 1]] if lam_b[i] < 1.0 else []
            trial = drop_repeats(np.vstack([head] + [np.atleast_2d(x) for x in mid] + [tail]))
            trial_cost = integrated_cost(trial, ideal, cost)
            if trial_cost <= best and summed_length(trial) < summed_length(path):
                path, best, gained = trial, trial_cost, True
                accepted += 1
        idle = 0 if gained else idle + 1
    len1 = summed_length(path)
    stats = {
        "seed": seed,
        "rounds": done,
        "shortcuts": accepted,
        "nodes_before": nodes0,
        "nodes_after": len(path),
        "length_before": len0,
        "length_after": len1,
        "length_reduction": len0 - len1,
        "integrated_cost_before": cost0,
        "integrated_cost_after": best,
        "max_deviation_before": dev0,
        "max_deviation_after": max_deviation(path, ideal),
    }
    return SmoothResult(path=path, stats=stats)
