"""The pair's path in body coordinates (cx, cy, θ, d): the object's centre, its heading (UAV1 → UAV2, unwrapped
along the path) and the UAV distance. Smoothing, corner blends and timing move the pair along straight lines and
quadratic Bézier curves in these coordinates, so a path whose nodes are at the ideal distance gives a
trajectory exactly at it, however it turns (a straight motion in (x1, y1, x2, y2) between two configurations at
distance l with headings Δθ apart brings the UAVs to l·cos(Δθ/2) half way).

The path the pair flies is one object of the core, `_core.BodyCurve` (`rust/world/curve.rs`): its pieces, spans
and stops, lengths, exact distance range, feasibility and sampling; the cost integral and the figures of a path
are `planning::quality`'s (`rust/planning/quality.rs`). This module is the thin Python side: numpy in and out,
the core's `CoreJobFailed` as `JobFailed`.

**A path's segments** (`curve_of_path`). The planner's path is a chain of straight motions in (x1, y1, x2, y2),
each checked by the planner. Each segment is flown as the straight body motion between its nodes (where the pair
is at d = l at both nodes, it stays at l), checked through the world. Where the body motion of a segment is
refused but its straight 4-D motion is feasible (it grazes an obstacle more closely than the few millimetres the
two differ by), the segment is split at points of its straight motion (feasible configurations, whose UAV
distance lies in the segment's own range) until every part's body motion passes: the deviation never exceeds the
straight segment's. A segment feasible in neither form is `JobFailed`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import _core
from ..errors import JobFailed
from ..planning.quality import CostLike

if TYPE_CHECKING:
    from ..maps import Map

__all__ = [
    "MAX_TURN",
    "bodies",
    "body_configs",
    "body_curve",
    "curve_of_path",
    "distance_range",
    "feasible",
    "motion_lengths",
    "straight",
    "straight_integrals",
]

#: rad: the largest heading change of one straight body motion (the core's `curve::MAX_TURN`).
MAX_TURN: float = _core.BODY_MAX_TURN


def _rows(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def bodies(path: np.ndarray) -> np.ndarray:
    """Body coordinates (K, 4) of a path's configurations, the headings unwrapped (`_core.path_bodies`)."""
    return np.asarray(_core.path_bodies(_rows(path)))


def body_configs(b: np.ndarray) -> np.ndarray:
    """Configurations (N, 4) of body coordinates (N, 4) (`_core.body_configs`)."""
    return np.asarray(_core.body_configs(_rows(b)))


def body_curve(control: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Quadratic Béziers in body coordinates ``control`` (N, 3, 4) at parameters ``t`` (N,) -> (N, 3, 4): the
    configuration and its first and second derivatives with respect to t (`_core.body_curve`)."""
    c = _rows(control)
    return np.asarray(_core.body_curve(_rows(c[:, 0]), _rows(c[:, 1]), _rows(c[:, 2]), _rows(t)))


def straight(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Straight body motions a[i] -> b[i] as quadratic Béziers (N, 3, 4): the midpoint as control point, as the
    core's `BodyMotion::straight`."""
    return np.stack([a, (a + b) / 2, b], axis=1)


def feasible(m: Map, control: np.ndarray) -> np.ndarray:
    """(N,) bool: each body motion (N, 3, 4), a shortcut of the smoothing, checked continuously by the map's
    shortcut world (``m.shortcut_world``: its margin world ``m.world``, the clearance margin kept, docs/maps.md;
    along a raw path with strict shortcuts, the whole chord allowance)."""
    if len(control) == 0:
        return np.zeros(0, dtype=bool)
    c = np.ascontiguousarray(control, dtype=np.float64)
    parts = (np.ascontiguousarray(c[:, k]) for k in range(3))
    return np.asarray(m.shortcut_world.body_motion_feasible(*parts), dtype=bool)


def distance_range(control: np.ndarray) -> np.ndarray:
    """(N, 2): the exact smallest and largest UAV distance along each body motion (`_core.body_distance_range`)."""
    if len(control) == 0:
        return np.zeros((0, 2))
    c = _rows(control)
    return np.asarray(_core.body_distance_range(_rows(c[:, 0]), _rows(c[:, 1]), _rows(c[:, 2])))


def motion_lengths(control: np.ndarray) -> np.ndarray:
    """(N, 2): the path length (m) of UAV1 and UAV2 along each body motion (`_core.body_motion_lengths`)."""
    if len(control) == 0:
        return np.zeros((0, 2))
    c = _rows(control)
    return np.asarray(_core.body_motion_lengths(_rows(c[:, 0]), _rows(c[:, 1]), _rows(c[:, 2])))


def straight_integrals(
    a: np.ndarray, b: np.ndarray, ideal: float, cost: CostLike = None
) -> tuple[np.ndarray, np.ndarray]:
    """Along each straight body motion a[i] -> b[i]: both UAVs' path lengths (N, 2) and the configuration cost
    ``cost`` (default eq. 6.1) integrated over σ (N,) (`_core.straight_body_integrals`, the core's
    `planning::quality::straight_body_integrals`)."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    if len(a) == 0:
        return np.zeros((0, 2)), np.zeros(0)
    lengths, costs = _core.straight_body_integrals(_rows(a), _rows(b), float(ideal), cost)
    return np.asarray(lengths), np.asarray(costs)


def curve_of_path(m: Map, path: np.ndarray) -> _core.BodyCurve:
    """The path's nodes ((K, 4), none repeating the one before) as a `_core.BodyCurve` of straight body motions,
    every one feasible on map ``m`` (module docstring: segments refused as body motions are split on their
    straight 4-D motion; the given nodes are kept bit for bit). Raises `JobFailed` for a segment that is feasible
    neither as a body motion nor as a straight motion, or that turns by more than ``MAX_TURN``."""
    try:
        return _core.BodyCurve.of_path(m.world, _rows(path))
    except _core.CoreJobFailed as err:
        raise JobFailed(f"{err} on map {m.name}") from None
