"""Corner blending of the pair's path in body coordinates (cx, cy, θ, d; `body`): the corners of the path of
straight body motions become quadratic Bézier curves in body coordinates, each checked exactly by the world. The
blending is the core's (`BodyCurve.blended`, `rust/world/curve.rs`); this module calls it and keeps the map-less
polyline of `time_parameterize`.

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
blend shares), and is chosen per corner: every corner's largest blend is checked with the world's exact body
motion check (conservative advancement along the curve, exact UAV distance range) and with the deviation bound;
corners that fail try a leg ``shrink`` times shorter, up to ``tries`` times; a corner that never passes keeps
its raw node, where the time law stops the pair. Where one blend was shrunk, the freed share of a segment goes to
the neighbouring corner in a second round (grow), so a corner beside an obstacle does not cost its neighbour's
curve.

Before blending, nodes beside segments shorter than ``SHORT`` are dropped where the straight body motion between
the node's neighbours is feasible: shortcutting leaves millimetre-long, sharply turning segments, and a blend is
no longer than the segments beside its corner.

`polyline` (no map, `time_parameterize`) keeps the straight motions in (x1, y1, x2, y2): the map-less timing
flies exactly the segments it was given.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from ..planning.paths import as_path, drop_repeats
from . import body as bd

if TYPE_CHECKING:
    from ..maps import Map

SHORT = 0.25  # m: segments shorter than this are kinks to drop before blending


@dataclass
class Polyline:
    """Straight motions in (x1, y1, x2, y2) as quadratic Bézier pieces (the map-less timing's path): ``control``
    (P, 3, 4) start, midpoint and end of each piece, ``spans`` (P,) each piece's span of the path parameter (the
    faster UAV's travel), ``stop`` (P,) True where the path turns at the end of the piece, ``ends`` (2, 4) the
    exact start and goal. The same attributes and `at` / `derivatives` as `_core.BodyCurve`, what `timing`
    takes."""

    control: np.ndarray
    spans: np.ndarray
    stop: np.ndarray
    ends: np.ndarray

    def at(self, piece: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """Configurations (N, 4) at parameters ``lam`` (N,) in [0, 1] of pieces ``piece`` (N,)."""
        return self.derivatives(piece, lam)[:, 0]

    def derivatives(self, piece: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """(N, 3, 4): configurations and their first and second derivatives with respect to the path parameter."""
        c = self.control[piece]
        t = np.asarray(lam, dtype=np.float64)[:, None]
        a = c[:, 0] + (c[:, 1] - c[:, 0]) * t
        b = c[:, 1] + (c[:, 2] - c[:, 1]) * t
        q = np.where(t == 1.0, c[:, 2], a + (b - a) * t)
        first = 2 * ((1 - t) * (c[:, 1] - c[:, 0]) + t * (c[:, 2] - c[:, 1]))
        second = np.broadcast_to(2 * (c[:, 2] - 2 * c[:, 1] + c[:, 0]), first.shape)
        span = self.spans[piece][:, None]
        return np.stack([q, first / span, second / span**2], axis=1)

    def uav_lengths(self) -> tuple[float, float]:
        """Path length (m) of UAV1 and UAV2 along the straight pieces."""
        delta = self.control[:, 2] - self.control[:, 0]
        return float(np.hypot(delta[:, 0], delta[:, 1]).sum()), float(np.hypot(delta[:, 2], delta[:, 3]).sum())


#: What `timing` flies: the body curve of a map's path, or the map-less polyline.
TimedPath = _core.BodyCurve | Polyline


def segment_lengths(path: np.ndarray) -> np.ndarray:
    """Path-parameter span of each straight segment: the faster UAV's travel, ``max(|Δp1|, |Δp2|)``."""
    delta = np.diff(path, axis=0)
    return np.maximum(np.hypot(delta[:, 0], delta[:, 1]), np.hypot(delta[:, 2], delta[:, 3]))


def polyline(path: ArrayLike) -> Polyline:
    """The piecewise-linear path as straight motions in (x1, y1, x2, y2), unblended: the pair stops at every node
    where it turns (the map-less timing, `time_parameterize`)."""
    path = drop_repeats(as_path(path))
    ends = path[[0, -1]].copy()
    if len(path) < 2:
        return Polyline(np.stack([path[:1]] * 3, axis=1), np.zeros(1), np.zeros(1, dtype=bool), ends)
    seg = segment_lengths(path)
    control = np.stack([path[:-1], (path[:-1] + path[1:]) / 2, path[1:]], axis=1)
    w = (control[:, 2] - control[:, 0]) / seg[:, None]
    stop = np.zeros(len(seg), dtype=bool)
    stop[:-1] = ~np.all(np.abs(w[1:] - w[:-1]) <= 1e-12, axis=1)
    return Polyline(control, seg, stop, ends)


def blend_corners(
    m: Map,
    path: ArrayLike | _core.BodyCurve,
    *,
    max_deviation: float | None = None,
    shrink: float = 0.6,
    tries: int = 14,
    short: float = SHORT,
) -> _core.BodyCurve:
    """Blend every corner of ``path`` on map ``m`` in body coordinates (see the module docstring): a path of
    configurations is flown as its straight body motions, checked (`body.curve_of_path`, which raises `JobFailed`
    for a segment feasible in no form), or give that curve itself. ``max_deviation`` defaults to the body path's
    exact ``max |d − l|`` (its largest node deviation, never above the straight 4-D path's). The curve's
    ``blending`` counts the corners by outcome."""
    curve = path if isinstance(path, _core.BodyCurve) else bd.curve_of_path(m, drop_repeats(as_path(path)))
    return curve.blended(
        m.world,
        float(m.formation.ideal_distance),
        max_deviation=None if max_deviation is None else float(max_deviation),
        shrink=float(shrink),
        tries=int(tries),
        short=float(short),
    )
