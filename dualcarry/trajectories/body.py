"""The pair's path in body coordinates (cx, cy, θ, d): the object's centre, its heading (UAV1 → UAV2, unwrapped
along the path) and the UAV distance. Smoothing, corner blends and timing move the pair along straight lines and
quadratic Bézier curves in these coordinates, so a path whose nodes are at the ideal distance gives a
trajectory exactly at it, however it turns (a straight motion in (x1, y1, x2, y2) between two configurations at
distance l with headings Δθ apart brings the UAVs to l·cos(Δθ/2) half way).

The formulas (configurations of body coordinates, derivatives, the exact distance range) are the core's
(`rust/world/body.rs`); every motion in body coordinates is checked continuously by the world
(``m.body_motion_feasible``: conservative advancement with the speed bound of a rotating, stretching body).

**A path's segments.** The planner's path is a chain of straight motions in (x1, y1, x2, y2), each checked by
the planner. `body_path` flies each segment as the straight body motion between its nodes (where the pair is at
d = l at both nodes, it stays at l), checked through the world. Where the body motion of a segment is refused but
its straight 4-D motion is feasible (it grazes an obstacle more closely than the few millimetres the two differ
by), the segment is split at points of its straight motion (feasible configurations, whose UAV distance lies in
the segment's own range) until every part's body motion passes: the deviation never exceeds the straight
segment's. A segment feasible in neither form is `JobFailed`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import _core
from ..errors import JobFailed
from ..planning.quality import CostLike

if TYPE_CHECKING:
    from ..maps import Map

__all__ = ["body_path", "bodies", "body_configs", "body_curve", "straight", "feasible", "piece_uav_lengths"]

SPLITS = 16  # halvings of a segment whose body motion is refused (a part 1/65536 of the segment)
MAX_TURN = 3.0  # rad: the largest heading change of one segment (unwrapping takes each turn the short way)
_PIECE = 0.5  # m of change of d, rad of change of θ per quadrature piece of `segment_integrals`
_MAX_PIECES = 256

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X = (_GL_X + 1) / 2
_GL_W = _GL_W / 2


def bodies(path: np.ndarray) -> np.ndarray:
    """Body coordinates (K, 4) of a path's configurations, the headings unwrapped (`_core.path_bodies`)."""
    return np.asarray(_core.path_bodies(np.ascontiguousarray(path, dtype=np.float64)))


def body_configs(b: np.ndarray) -> np.ndarray:
    """Configurations (N, 4) of body coordinates (N, 4) (`_core.body_configs`)."""
    return np.asarray(_core.body_configs(np.ascontiguousarray(b, dtype=np.float64)))


def body_curve(control: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Quadratic Béziers in body coordinates ``control`` (N, 3, 4) at parameters ``t`` (N,) -> (N, 3, 4): the
    configuration and its first and second derivatives with respect to t (`_core.body_curve`)."""
    c = np.ascontiguousarray(control, dtype=np.float64)
    return np.asarray(
        _core.body_curve(
            np.ascontiguousarray(c[:, 0]),
            np.ascontiguousarray(c[:, 1]),
            np.ascontiguousarray(c[:, 2]),
            np.ascontiguousarray(t, dtype=np.float64),
        )
    )


def straight(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Straight body motions a[i] -> b[i] as quadratic Béziers (N, 3, 4) (the midpoint as control point)."""
    return np.stack([a, (a + b) / 2, b], axis=1)


def feasible(m: Map, control: np.ndarray) -> np.ndarray:
    """(N,) bool: each body motion (N, 3, 4) checked continuously by the world (``m.body_motion_feasible``)."""
    if len(control) == 0:
        return np.zeros(0, dtype=bool)
    return np.asarray(m.body_motion_feasible(control[:, 0], control[:, 1], control[:, 2]), dtype=bool)


def distance_range(control: np.ndarray) -> np.ndarray:
    """(N, 2): the exact smallest and largest UAV distance along each body motion (`_core.body_distance_range`)."""
    if len(control) == 0:
        return np.zeros((0, 2))
    c = np.ascontiguousarray(control, dtype=np.float64)
    return np.asarray(
        _core.body_distance_range(
            np.ascontiguousarray(c[:, 0]), np.ascontiguousarray(c[:, 1]), np.ascontiguousarray(c[:, 2])
        )
    )


def piece_uav_lengths(control: np.ndarray) -> np.ndarray:
    """(N, 2): the path length (m) of UAV1 and UAV2 along each body motion (Gauss–Legendre, 16 points)."""
    n = len(control)
    if n == 0:
        return np.zeros((0, 2))
    frames = body_curve(np.repeat(control, len(_GL_X), axis=0), np.tile(_GL_X, n))
    vel = frames[:, 1].reshape(n, len(_GL_X), 4)
    speeds = np.stack([np.hypot(vel[..., 0], vel[..., 1]), np.hypot(vel[..., 2], vel[..., 3])], axis=-1)
    return np.asarray((speeds * _GL_W[None, :, None]).sum(axis=1))


def segment_integrals(
    a: np.ndarray, b: np.ndarray, ideal: float, cost: CostLike = None
) -> tuple[np.ndarray, np.ndarray]:
    """Along each straight body motion a[i] -> b[i]: the path lengths of both UAVs (N, 2) and the configuration
    cost ``cost`` (the core's `distance_cost`; default eq. 6.1) integrated with the mean of the two UAVs'
    travel as the measure (N,), by 16-point Gauss–Legendre quadrature on pieces of at most ``_PIECE`` of change
    of d and of θ (d is linear along the motion, the UAV speeds smooth in t)."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    n = len(a)
    if n == 0:
        return np.zeros((0, 2)), np.zeros(0)
    change = np.maximum(np.abs(b[:, 3] - a[:, 3]), np.abs(b[:, 2] - a[:, 2]))
    pieces = np.clip(np.ceil(change / _PIECE), 1, _MAX_PIECES).astype(np.int64)
    seg = np.repeat(np.arange(n), pieces)
    first = np.repeat(np.cumsum(pieces) - pieces, pieces)
    per = pieces[seg].astype(np.float64)
    t = ((np.arange(len(seg)) - first)[:, None] + _GL_X[None, :]) / per[:, None]  # (P, 16)
    m = len(_GL_X)
    control = straight(a, b)[np.repeat(seg, m)]
    frames = body_curve(control, t.ravel())
    vel = frames[:, 1]
    speed = np.stack([np.hypot(vel[:, 0], vel[:, 1]), np.hypot(vel[:, 2], vel[:, 3])], axis=-1).reshape(-1, m, 2)
    d = a[np.repeat(seg, m), 3] + t.ravel() * (b[np.repeat(seg, m), 3] - a[np.repeat(seg, m), 3])
    c = np.asarray(_core.distance_cost(d, float(ideal), cost)).reshape(-1, m)
    weight = _GL_W[None, :] / per[:, None]
    lengths = (speed * weight[..., None]).sum(axis=1)  # (P, 2)
    costs = (c * speed.mean(axis=2) * weight).sum(axis=1)
    out_len = np.stack([np.bincount(seg, weights=lengths[:, i], minlength=n) for i in (0, 1)], axis=1)
    return out_len, np.bincount(seg, weights=costs, minlength=n)


def segment_lengths(b: np.ndarray) -> np.ndarray:
    """Path-parameter span of each straight body segment b[k] -> b[k+1]: the longer UAV path along it."""
    if len(b) < 2:
        return np.zeros(0)
    return np.asarray(piece_uav_lengths(straight(b[:-1], b[1:])).max(axis=1))


def integrated_cost(b: np.ndarray, ideal: float, cost: CostLike = None) -> float:
    """The configuration cost ``cost`` (default eq. 6.1) integrated along the straight body motions between
    body nodes ``b`` (`segment_integrals`)."""
    if len(b) < 2:
        return 0.0
    return float(segment_integrals(b[:-1], b[1:], ideal, cost)[1].sum())


def summed_length(b: np.ndarray) -> float:
    """Summed UAV path length (m) along the straight body motions between body nodes ``b``."""
    if len(b) < 2:
        return 0.0
    return float(piece_uav_lengths(straight(b[:-1], b[1:])).sum())


def body_path(m: Map, path: np.ndarray, *, splits: int = SPLITS) -> tuple[np.ndarray, np.ndarray]:
    """The path's nodes (K', 4) and their body coordinates (K', 4) such that every straight body motion between
    consecutive nodes is feasible (module docstring: segments refused as body motions are split on their
    straight 4-D motion). The given nodes are kept bit for bit. Raises `JobFailed` for a segment that is feasible
    neither as a body motion nor as a straight motion, or that turns by more than ``MAX_TURN``."""
    nodes = np.asarray(path, dtype=np.float64)
    if len(nodes) < 2:
        return nodes, bodies(nodes)
    b = bodies(nodes)
    turn = np.abs(np.diff(b[:, 2]))
    if np.any(turn > MAX_TURN):
        k = int(np.flatnonzero(turn > MAX_TURN)[0])
        raise JobFailed(f"path segment {k} turns the pair by {turn[k]:.2f} rad, more than {MAX_TURN} in one motion")
    good = feasible(m, straight(b[:-1], b[1:]))
    if good.all():
        return nodes, b
    bad = np.flatnonzero(~good)
    chord = np.asarray(m.motion_feasible(nodes[bad], nodes[bad + 1]), dtype=bool)
    if not chord.all():
        k = int(bad[np.flatnonzero(~chord)[0]])
        raise JobFailed(f"path segment {k} is not a feasible motion on map {m.name}")
    for _ in range(splits):
        bad = np.flatnonzero(~good)
        if len(bad) == 0:
            return nodes, b
        # halve every refused part on its straight motion (a part of a feasible straight motion is feasible)
        mid = (nodes[bad] + nodes[bad + 1]) / 2
        nodes = np.insert(nodes, bad + 1, mid, axis=0)
        good = np.insert(good, bad + 1, False)
        b = bodies(nodes)
        fresh = np.flatnonzero(~good)
        good[fresh] = feasible(m, straight(b[fresh], b[fresh + 1]))
    if not good.all():
        raise JobFailed(f"a path segment's body motion stays infeasible after {splits} halvings on map {m.name}")
    return nodes, b


def max_deviation(b: np.ndarray, ideal: float) -> float:
    """Largest |d − l| anywhere on the straight body motions between body nodes ``b`` (K, 4), exactly: d is
    linear along each, so the largest deviation is at a node."""
    return float(np.abs(np.asarray(b)[:, 3] - ideal).max())
