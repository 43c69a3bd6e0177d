"""Corner blending of the pair's path in body coordinates (cx, cy, θ, d; `body`): the corners of the path of
straight body motions become quadratic Bézier curves in body coordinates, each checked exactly by the world.

At an interior node b_k the path turns from segment k−1 to segment k. The blend replaces the path from
``P0 = b_k − ℓ·w_in`` to ``P2 = b_k + ℓ·w_out`` by the quadratic Bézier with control point ``P1 = b_k``, where
``w = Δb / L`` is the segment's direction per unit of the path parameter (``L`` the longer UAV path along the
segment, as in `timing`). Centre, heading and distance are blended at once, one curve for the pair with one
path parameter. The curve leaves P0 along the incoming segment and reaches P2 along the outgoing one; with the
same leg ℓ on both sides (in path parameter units) the derivative with respect to the path parameter is
continuous across both junctions, in body coordinates and so in both UAVs' positions, so a blended corner has
no velocity jump and the time law only has to respect the curve's curvature.

**Distance.** Along a blend d is the quadratic Bézier of d(P0), d_k, d(P2), all on straight body segments whose
d is linear between the nodes' distances: a blend never leaves the range of d of the nodes around it. A path at
d = l stays at d = l through every blend, so no turn of the pair is refused for its distance, and the deviation
bound (max |d − l| of the path, exact: the largest node deviation) holds for every blend by construction; it is
still checked on the exact distance range of each blend.

The leg is at most half of each adjacent segment (the whole of the first and last segment, which no other
blend shares), and is chosen per corner: every corner's largest blend is checked with
``m.body_motion_feasible`` (conservative advancement along the curve, exact UAV distance range) and with
the deviation bound; corners that fail try a leg ``shrink`` times shorter, up to ``tries`` times; a corner
that never passes keeps its raw node, where the time law stops the pair. Where one blend was shrunk, the freed
share of a segment goes to the neighbouring corner in a second round (``grow``), so a corner beside an obstacle
does not cost its neighbour's curve.

Before blending, `drop_kinks` removes nodes beside segments shorter than ``SHORT`` where the straight body
motion between the node's neighbours is feasible: shortcutting leaves millimetre-long, sharply turning
segments, and a blend is no longer than the segments beside its corner.

`polyline` (no map, `time_parameterize`) keeps the straight motions in (x1, y1, x2, y2), ``geometry`` "config":
the map-less timing flies exactly the segments it was given.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..planning.paths import as_path, drop_repeats
from . import body as bd

if TYPE_CHECKING:
    from ..maps import Map

SHORT = 0.25  # m: segments shorter than this are kinks to drop before blending (see `drop_kinks`)
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X = (_GL_X + 1) / 2
_GL_W = _GL_W / 2


@dataclass
class BlendedPath:
    """The pair's path as quadratic Bézier pieces, in order from start to goal.

    ``geometry`` says in which coordinates the pieces are: "body" (cx, cy, θ, d; `body`, what `blend_corners`
    makes) or "config" (x1, y1, x2, y2, the straight segments of `polyline`). ``control`` is (P, 3, 4): start,
    control point and end of each piece (a straight piece has its midpoint as control point). ``length`` (P,)
    is each piece's span of the path parameter (a straight piece's longer UAV path, a blend's ``2ℓ``). ``stop``
    (P,) is True where the path turns without a blend at the end of the piece: the pair passes there at rest.
    ``ends`` (2, 4) are the exact start and goal configurations. ``stats`` counts the corners by outcome."""

    control: np.ndarray
    length: np.ndarray
    stop: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)
    geometry: str = "config"
    ends: np.ndarray | None = None

    @property
    def start(self) -> np.ndarray:
        return np.asarray(self.ends[0] if self.ends is not None else self.control[0, 0])

    @property
    def end(self) -> np.ndarray:
        return np.asarray(self.ends[1] if self.ends is not None else self.control[-1, 2])

    def at(self, piece: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """Configurations (N, 4) at parameters ``lam`` (N,) in [0, 1] of pieces ``piece`` (N,)."""
        return curve(self.control[piece], lam, self.geometry)[:, 0]

    def derivatives(self, piece: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Configurations (N, 4) and their first and second derivatives with respect to the path parameter."""
        frames = curve(self.control[piece], lam, self.geometry)
        length = self.length[piece][:, None]
        return frames[:, 0], frames[:, 1] / length, frames[:, 2] / length**2

    def feasible(self, m: Map, control: np.ndarray) -> np.ndarray:
        """(N,) bool: pieces ``control`` (N, 3, 4) in this path's geometry, each checked continuously."""
        if len(control) == 0:
            return np.zeros(0, dtype=bool)
        if self.geometry == "body":
            return bd.feasible(m, control)
        return np.asarray(m.bezier_motion_feasible(control[:, 0], control[:, 1], control[:, 2]), dtype=bool)

    def distance_range(self, m: Map) -> np.ndarray:
        """(P, 2): the exact smallest and largest UAV distance along each piece."""
        c = self.control
        if self.geometry == "body":
            return bd.distance_range(c)
        return np.asarray(m.bezier_distance_range(c[:, 0], c[:, 1], c[:, 2]))

    def uav_lengths(self) -> tuple[float, float]:
        """Path length (m) of UAV1 and UAV2 along the curves (Gauss–Legendre, 16 points per piece)."""
        c = self.control
        if self.geometry == "body":
            per_piece = bd.piece_uav_lengths(c)
            return float(per_piece[:, 0].sum()), float(per_piece[:, 1].sum())
        lam = _GL_X[None, :, None]
        vel = 2 * ((1 - lam) * (c[:, 1:2] - c[:, 0:1]) + lam * (c[:, 2:3] - c[:, 1:2]))  # (P, 16, 4)
        speeds = np.stack([np.hypot(vel[..., 0], vel[..., 1]), np.hypot(vel[..., 2], vel[..., 3])])  # (2, P, 16)
        return tuple(float(v) for v in (speeds * _GL_W).sum(axis=(1, 2)))  # type: ignore[return-value]


def curve(c: np.ndarray, lam: np.ndarray, geometry: str) -> np.ndarray:
    """Quadratic Béziers ``c`` (N, 3, 4) in ``geometry`` at ``lam`` (N,) -> (N, 3, 4): configurations and their
    first and second derivatives with respect to ``lam``."""
    lam = np.asarray(lam, dtype=np.float64)
    if geometry == "body":
        return bd.body_curve(c, lam)
    t = lam[:, None]
    first = 2 * ((1 - t) * (c[:, 1] - c[:, 0]) + t * (c[:, 2] - c[:, 1]))
    second = np.broadcast_to(2 * (c[:, 2] - 2 * c[:, 1] + c[:, 0]), first.shape)
    return np.stack([bezier_at(c, lam), first, second], axis=1)


def bezier_at(c: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Quadratic Béziers ``c`` (N, 3, 4) at parameters ``lam`` (N,), by de Casteljau; exactly the end at 1."""
    lam = np.asarray(lam, dtype=np.float64)[:, None]
    a = c[:, 0] + (c[:, 1] - c[:, 0]) * lam
    b = c[:, 1] + (c[:, 2] - c[:, 1]) * lam
    q = a + (b - a) * lam
    return np.where(lam == 1.0, c[:, 2], q)


def bezier_pieces(c: np.ndarray, t0: np.ndarray, t1: np.ndarray) -> np.ndarray:
    """The parts ``t0 .. t1`` of quadratic Béziers ``c`` (N, 3, 4), again quadratic Béziers (by blossoming)."""
    t0 = np.asarray(t0, dtype=np.float64)[:, None]
    t1 = np.asarray(t1, dtype=np.float64)[:, None]
    first = c[:, 0] + (c[:, 1] - c[:, 0]) * t0
    second = c[:, 1] + (c[:, 2] - c[:, 1]) * t0
    control = first + (second - first) * t1
    return np.stack([bezier_at(c, t0[:, 0]), control, bezier_at(c, t1[:, 0])], axis=1)


def straight_pieces(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Straight motions a[i] -> b[i] as quadratic Béziers (N, 3, 4) (the midpoint as control point)."""
    return np.stack([a, (a + b) / 2, b], axis=1)


def segment_lengths(path: np.ndarray) -> np.ndarray:
    """Path-parameter span of each straight segment: the faster UAV's travel, ``max(|Δp1|, |Δp2|)``."""
    delta = np.diff(path, axis=0)
    return np.maximum(np.hypot(delta[:, 0], delta[:, 1]), np.hypot(delta[:, 2], delta[:, 3]))


def polyline(path: ArrayLike) -> BlendedPath:
    """The piecewise-linear path as straight motions in (x1, y1, x2, y2), unblended: the pair stops at every node
    where it turns (the map-less timing, `time_parameterize`)."""
    path = drop_repeats(as_path(path))
    if len(path) < 2:
        return BlendedPath(straight_pieces(path[:1], path[:1]), np.zeros(1), np.zeros(1, dtype=bool))
    return _unblended(straight_pieces(path[:-1], path[1:]), segment_lengths(path), "config", None)


def body_polyline(b: np.ndarray, ends: np.ndarray) -> BlendedPath:
    """The straight body motions between body nodes ``b`` (K, 4), unblended (the pair stops where it turns);
    ``ends`` the exact start and goal configurations."""
    if len(b) < 2:
        return BlendedPath(bd.straight(b[:1], b[:1]), np.zeros(1), np.zeros(1, dtype=bool), {}, "body", ends)
    return _unblended(bd.straight(b[:-1], b[1:]), bd.segment_lengths(b), "body", ends)


def _unblended(control: np.ndarray, seg: np.ndarray, geometry: str, ends: np.ndarray | None) -> BlendedPath:
    w = (control[:, 2] - control[:, 0]) / seg[:, None]
    stop = np.zeros(len(seg), dtype=bool)
    stop[:-1] = ~np.all(np.abs(w[1:] - w[:-1]) <= 1e-12, axis=1)
    stats = {"corners": int(stop.sum()), "blended": 0, "shrunk": 0, "raw": int(stop.sum())}
    return BlendedPath(control, seg, stop, stats, geometry, ends)


def _corner_curves(b: np.ndarray, w: np.ndarray, nodes: np.ndarray, legs: np.ndarray) -> np.ndarray:
    q = b[nodes]
    return np.stack([q - legs[:, None] * w[nodes - 1], q, q + legs[:, None] * w[nodes]], axis=1)


def _accepted(m: Map, curves: np.ndarray, bound: float, ideal: float) -> np.ndarray:
    if len(curves) == 0:
        return np.zeros(0, dtype=bool)
    d = bd.distance_range(curves)
    ok = np.maximum(d[:, 1] - ideal, ideal - d[:, 0]) <= bound
    if ok.any():
        ok[ok] = bd.feasible(m, curves[ok])
    return ok


def blend_corners(
    m: Map,
    path: ArrayLike,
    *,
    max_deviation: float | None = None,
    shrink: float = 0.6,
    tries: int = 14,
    short: float = SHORT,
) -> BlendedPath:
    """Blend every corner of ``path`` on map ``m`` in body coordinates (see the module docstring). Every segment
    of ``path`` is flown as its straight body motion, checked (`body.body_path`, which raises `JobFailed` for a
    segment feasible in no form). ``max_deviation`` defaults to the body path's exact ``max |d − l|`` (its
    largest node deviation, never above the straight 4-D path's)."""
    path = drop_repeats(as_path(path))
    ends = path[[0, -1]].copy()
    nodes, b = bd.body_path(m, path)
    ideal = float(m.formation.ideal_distance)
    flown = bd.max_deviation(b, ideal)  # exact max |d − l| of the straight body motions
    bound = flown if max_deviation is None else float(max_deviation)
    splits = len(nodes) - len(path)
    if len(b) < 3:
        out = body_polyline(b, ends)
        out.stats.update(kinks_dropped=0, segments_split=splits, max_deviation_path=flown)
        return out
    nodes_before = len(b)
    b = drop_kinks(m, b, bound, short=short)
    if len(b) < 3:
        out = body_polyline(b, ends)
        out.stats.update(kinks_dropped=nodes_before - len(b), segments_split=splits, max_deviation_path=flown)
        return out
    # the blend's own distance range is computed by another (exact) formula: a relative and an absolute rounding
    # margin (a path at d = l has a bound of a few 1e-15 m from the rounding of its nodes' distances)
    bound = bound * (1 + 1e-12) + 1e-12
    seg = bd.segment_lengths(b)
    w = np.diff(b, axis=0) / seg[:, None]
    turns = ~np.all(np.abs(w[1:] - w[:-1]) <= 1e-12, axis=1)  # node k + 1 turns
    corners = np.flatnonzero(turns) + 1  # node indices
    share = np.full(len(seg), 0.5)
    share[0] = share[-1] = 1.0
    if len(seg) == 2:
        share[:] = 1.0
    legs = np.zeros(len(b))  # per node; 0 at start and goal
    # round 1: every corner at its largest blend, shrinking the ones that fail
    first = np.minimum(seg[corners - 1] * share[corners - 1], seg[corners] * share[corners])
    legs[corners] = _search(m, b, w, corners, first, bound, ideal, shrink, tries)
    # round 2: a corner that got its whole share, beside one that took less, grows into the rest of the shared
    # segments; even nodes first, then odd ones, so that two growing blends never claim the same segment
    grown = 0
    for parity in (0, 1):
        nodes_k = corners[(corners % 2 == parity) & (legs[corners] >= first * (1 - 1e-12))]
        room = np.minimum(seg[nodes_k - 1] - legs[nodes_k - 1], seg[nodes_k] - legs[nodes_k + 1])
        keep = room > legs[nodes_k] * (1 + 1e-6)
        nodes_k, room = nodes_k[keep], room[keep]
        better = _accepted(m, _corner_curves(b, w, nodes_k, room), bound, ideal)
        legs[nodes_k[better]] = room[better]
        grown += int(better.sum())
    # pieces in order: line, blend, line, blend, ..., line
    control, length, stop = [], [], []
    for k in range(len(seg)):
        start = b[k] + legs[k] * w[k] if k > 0 else b[0]
        end = b[k + 1] - legs[k + 1] * w[k] if k + 1 < len(b) - 1 else b[-1]
        span = seg[k] - (legs[k] if k > 0 else 0.0) - (legs[k + 1] if k + 1 < len(b) - 1 else 0.0)
        if span > 1e-12 * max(1.0, seg[k]):
            control.append(bd.straight(start[None], end[None])[0])
            length.append(span)
            stop.append(False)
        node = k + 1
        if node < len(b) - 1:
            if legs[node] > 0:
                control.append(_corner_curves(b, w, np.array([node]), legs[node : node + 1])[0])
                length.append(2 * legs[node])
                stop.append(False)
            elif turns[node - 1] and stop:
                stop[-1] = True
    raw = int(np.sum(legs[corners] == 0))
    stats = {
        "corners": len(corners),
        "blended": len(corners) - raw,
        "shrunk": int(np.sum((legs[corners] > 0) & (legs[corners] < first * (1 - 1e-12)))),
        "grown": grown,
        "raw": raw,
        "kinks_dropped": nodes_before - len(b),
        "segments_split": splits,
        "max_deviation_path": flown,
        "max_deviation_bound": bound,
    }
    return BlendedPath(np.array(control), np.array(length), np.array(stop, dtype=bool), stats, "body", ends)


def drop_kinks(m: Map, b: np.ndarray, bound: float, *, short: float = SHORT, rounds: int = 50) -> np.ndarray:
    """Remove the body nodes beside segments shorter than ``short`` (path-parameter metres) where the straight
    body motion between the node's neighbours is feasible, keeps ``max |d − l| <= bound`` and turns by at most
    `body.MAX_TURN`: shortcutting leaves such kinks (a few millimetres long, turning sharply), and a blend can
    be no longer than the segments beside its corner. Shortest first; no two neighbouring nodes in one round."""
    ideal = float(m.formation.ideal_distance)
    refused: set[bytes] = set()  # node triples (before, node, after) already tried and kept

    def key(k: int) -> bytes:
        return b[k - 1 : k + 2].tobytes()

    for _ in range(rounds):
        if len(b) < 3:
            break
        seg = bd.segment_lengths(b)
        near = np.minimum(seg[:-1], seg[1:])  # per interior node 1 .. K-2
        order = np.flatnonzero(near < short)
        order = order[np.argsort(near[order], kind="stable")] + 1
        picked: list[int] = []
        for k in order:
            if key(int(k)) not in refused and all(abs(int(k) - j) > 1 for j in picked):
                picked.append(int(k))
        if not picked:
            break
        nodes = np.array(picked)
        motions = bd.straight(b[nodes - 1], b[nodes + 1])
        d = bd.distance_range(motions)
        ok = (np.maximum(d[:, 1] - ideal, ideal - d[:, 0]) <= bound) & (
            np.abs(b[nodes + 1, 2] - b[nodes - 1, 2]) <= bd.MAX_TURN
        )
        if ok.any():
            ok[ok] = bd.feasible(m, motions[ok])
        refused.update(key(int(k)) for k in nodes[~ok])
        b = np.delete(b, nodes[ok], axis=0)
    return b


def _search(
    m: Map,
    b: np.ndarray,
    w: np.ndarray,
    corners: np.ndarray,
    legs: np.ndarray,
    bound: float,
    ideal: float,
    shrink: float,
    tries: int,
) -> np.ndarray:
    """The largest of ``legs · shrink^i`` (i < tries) per corner whose blend passes, 0 where none does."""
    legs = legs.astype(np.float64).copy()
    result = np.zeros(len(corners))
    pending = np.arange(len(corners))
    for _ in range(tries):
        if len(pending) == 0:
            break
        ok = _accepted(m, _corner_curves(b, w, corners[pending], legs[pending]), bound, ideal)
        result[pending[ok]] = legs[pending[ok]]
        pending = pending[~ok]
        legs[pending] *= shrink
    return result
