"""An independent exact checker of configurations and motions of the pair (SPEC §1), in plain numpy.

It shares no code with the core's collision world or the package's map model: it takes only a parsed map's
plain geometry (the border's points, each obstacle polygon's points, each circle's centre and radius, the
formation's five numbers; `Geometry.from_map`) and computes every distance itself. Other checks use it to judge
paths and trajectories without trusting the code that made them (benches/deformation_reference.py,
benches/deformation_bench.py, tests/test_reference_geometry.py).

- A configuration (x1, y1, x2, y2) is feasible when min_distance ≤ d ≤ max_distance, both UAV discs and the
  object rectangle (length d between the centres, `object_width` wide) lie inside the border and touch no
  obstacle; touching counts as a collision. `pair_clearance` is the exact distance from the pair's parts to the
  nearest obstacle or border edge (≤ 0 when a part touches or crosses one or lies outside).
- A straight motion a → b in (x1, y1, x2, y2) is checked by conservative advancement: no point of the pair moves
  faster than V = max(|Δp1|, |Δp2|) + (w/2)·|Δr|/d_min per unit of the motion's parameter (a rectangle point is
  p1 + u·r + s·n̂ with u ∈ [0, 1], |s| ≤ w/2 and |dn̂/dt| ≤ |r′|/|r|; r = p2 − p1 is affine in t, so its smallest
  length d_min is exact in closed form), so from a configuration whose parts are δ from everything the motion
  may advance by δ/V without any point reaching an obstacle. A motion whose clearance falls to `TOUCH` (1e-9 m)
  or that needs more than `MAX_STEPS` steps is infeasible: the check can call a motion infeasible that is not,
  never the reverse.
- A body motion (the trajectories' straight motion in body coordinates: centre, heading UAV1 → UAV2 and distance
  linear in t, docs/trajectories.md) by the same argument with V = |Δc| + |Δd|/2 + |Δθ|·√((d_max/2)² + (w/2)²).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: A clearance at or below this (m) counts as touching in the motion checks.
TOUCH = 1e-9
#: A motion needing more advancement steps than this is called infeasible (a safe answer).
MAX_STEPS = 100_000
#: Points per chunk in the vectorised distance computations (bounds the temporaries' memory).
CHUNK = 200_000


def _rows(a: ArrayLike, columns: int) -> FloatArray:
    out = np.asarray(a, dtype=np.float64)
    if out.ndim == 1:
        out = out.reshape(1, -1)
    if out.ndim != 2 or out.shape[1] != columns:
        raise ValueError(f"expected shape (N, {columns}), got {np.shape(a)}")
    return out


def point_segment_distance(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distance between points p (..., 2) and segments a -> b (..., 2), broadcast."""
    ab = b - a
    ap = p - a
    denom = np.sum(ab * ab, axis=-1)
    t = np.where(denom > 0, np.sum(ap * ab, axis=-1) / np.where(denom > 0, denom, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.asarray(np.sqrt(np.sum((p - closest) ** 2, axis=-1)))


def _cross(u: FloatArray, v: FloatArray) -> FloatArray:
    return np.asarray(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0])


def segments_intersect(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray) -> NDArray[np.bool_]:
    """Whether the closed segments a -> b and c -> d meet (touching included), broadcast."""
    d1 = _cross(b - a, c - a)
    d2 = _cross(b - a, d - a)
    d3 = _cross(d - c, a - c)
    d4 = _cross(d - c, b - c)
    proper = (((d1 > 0) & (d2 < 0)) | ((d1 < 0) & (d2 > 0))) & (((d3 > 0) & (d4 < 0)) | ((d3 < 0) & (d4 > 0)))

    def on(p: FloatArray, q: FloatArray, x: FloatArray, cr: FloatArray) -> NDArray[np.bool_]:
        # x collinear with p -> q and inside its bounding box
        return np.asarray(
            (cr == 0)
            & (np.minimum(p[..., 0], q[..., 0]) <= x[..., 0])
            & (x[..., 0] <= np.maximum(p[..., 0], q[..., 0]))
            & (np.minimum(p[..., 1], q[..., 1]) <= x[..., 1])
            & (x[..., 1] <= np.maximum(p[..., 1], q[..., 1]))
        )

    return np.asarray(proper | on(a, b, c, d1) | on(a, b, d, d2) | on(c, d, a, d3) | on(c, d, b, d4))


def segment_segment_distance(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray) -> FloatArray:
    """Distance between the segments a -> b and c -> d (0 when they meet), broadcast."""
    dist = np.minimum(
        np.minimum(point_segment_distance(a, c, d), point_segment_distance(b, c, d)),
        np.minimum(point_segment_distance(c, a, b), point_segment_distance(d, a, b)),
    )
    return np.asarray(np.where(segments_intersect(a, b, c, d), 0.0, dist))


def polygon_gap(p: ArrayLike, q: ArrayLike) -> float:
    """The smallest distance between the boundaries of the closed polygons p (K, 2) and q (M, 2): over every
    pair of their edges (0 where edges meet)."""
    a, c = _rows(p, 2), _rows(q, 2)
    b, d = np.roll(a, -1, axis=0), np.roll(c, -1, axis=0)
    return float(segment_segment_distance(a[:, None], b[:, None], c[None], d[None]).min())


def _inside_polygon(p: FloatArray, poly: FloatArray) -> NDArray[np.bool_]:
    """Even-odd rule: whether each point p (N, 2) lies inside the closed polygon (K, 2) (boundary undecided)."""
    inside = np.zeros(len(p), dtype=bool)
    x, y = p[:, 0], p[:, 1]
    for (xa, ya), (xb, yb) in zip(poly, np.roll(poly, -1, axis=0)):
        crosses = (ya > y) != (yb > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = xa + (y - ya) * (xb - xa) / (yb - ya)
        inside ^= crosses & (x < x_at)
    return inside


@dataclass(frozen=True)
class Formation:
    ideal_distance: float
    min_distance: float
    max_distance: float
    uav_radius: float
    object_width: float


class Geometry:
    """The free region of one map: inside the border, outside every obstacle polygon and circle."""

    def __init__(
        self,
        border: ArrayLike,
        polygons: list[ArrayLike],
        circles: list[tuple[ArrayLike, float]],
        formation: Formation,
    ) -> None:
        self.border = _rows(border, 2)
        self.polygons = [_rows(p, 2) for p in polygons]
        self.circle_centres = np.array([np.asarray(c, dtype=float) for c, _ in circles]).reshape(-1, 2)
        self.circle_radii = np.array([float(r) for _, r in circles], dtype=float)
        self.formation = formation
        rings = [self.border, *self.polygons]
        self.edge_a = np.concatenate([ring for ring in rings])
        self.edge_b = np.concatenate([np.roll(ring, -1, axis=0) for ring in rings])

    @classmethod
    def from_map(cls, m: Any) -> Geometry:
        """From a parsed `dualcarry.Map`: only its plain lists of points and numbers are read."""
        polygons = [np.asarray(o.points, dtype=float) for o in m.obstacles if hasattr(o, "points")]
        circles = [(np.asarray(o.center, dtype=float), float(o.radius)) for o in m.obstacles if hasattr(o, "radius")]
        f = m.formation
        formation = Formation(f.ideal_distance, f.min_distance, f.max_distance, f.uav_radius, f.object_width)
        return cls(np.asarray(m.border, dtype=float), polygons, circles, formation)

    # ---- points ---------------------------------------------------------------------------------------------

    def _inside_free(self, p: FloatArray) -> NDArray[np.bool_]:
        inside = _inside_polygon(p, self.border)
        for poly in self.polygons:
            inside &= ~_inside_polygon(p, poly)
        if len(self.circle_radii):
            dc = np.sqrt(((p[:, None, :] - self.circle_centres[None]) ** 2).sum(-1))
            inside &= np.all(dc > self.circle_radii[None], axis=1)
        return inside

    def _boundary_distance(self, p: FloatArray) -> FloatArray:
        """Distance from each point to the nearest edge or circle (unsigned)."""
        out = np.full(len(p), np.inf)
        for lo in range(0, len(p), max(1, CHUNK // max(1, len(self.edge_a)))):
            q = p[lo : lo + max(1, CHUNK // max(1, len(self.edge_a)))]
            d = point_segment_distance(q[:, None, :], self.edge_a[None], self.edge_b[None]).min(axis=1)
            if len(self.circle_radii):
                dc = np.abs(np.sqrt(((q[:, None, :] - self.circle_centres[None]) ** 2).sum(-1)) - self.circle_radii)
                d = np.minimum(d, dc.min(axis=1))
            out[lo : lo + len(q)] = d
        return out

    def point_clearance(self, p: ArrayLike) -> FloatArray:
        """Signed distance (m) of points (N, 2) to the nearest obstacle or border edge: positive inside the free
        region, negative (minus that distance) outside it, 0 on its boundary."""
        pts = _rows(p, 2)
        d = self._boundary_distance(pts)
        return np.asarray(np.where(self._inside_free(pts), d, -d))

    # ---- configurations -------------------------------------------------------------------------------------

    def _object_distance(self, p1: FloatArray, p2: FloatArray) -> FloatArray:
        """Distance from each object rectangle (between p1 and p2, object_width wide) to the nearest edge or
        circle; 0 where one touches or crosses it or an obstacle vertex lies in it."""
        h = self.formation.object_width / 2
        r = p2 - p1
        length = np.sqrt(np.sum(r * r, axis=1))
        u = r / np.where(length > 0, length, 1.0)[:, None]
        n = np.stack([-u[:, 1], u[:, 0]], axis=1)
        corners = np.stack([p1 + h * n, p2 + h * n, p2 - h * n, p1 - h * n], axis=1)  # (N, 4, 2)
        out = np.full(len(p1), np.inf)
        step = max(1, CHUNK // max(1, 4 * len(self.edge_a)))
        for lo in range(0, len(p1), step):
            sl = slice(lo, lo + step)
            c = corners[sl]
            ca, cb = c[:, :, None, :], np.roll(c, -1, axis=1)[:, :, None, :]
            ea, eb = self.edge_a[None, None], self.edge_b[None, None]
            d = segment_segment_distance(ca, cb, ea, eb).min(axis=(1, 2))
            # An edge wholly inside the rectangle meets none of its sides: its end inside counts as touching.
            rel = self.edge_a[None] - p1[sl][:, None, :]
            along = np.sum(rel * u[sl][:, None, :], axis=-1)
            across = np.sum(rel * n[sl][:, None, :], axis=-1)
            inside = (along >= 0) & (along <= length[sl][:, None]) & (np.abs(across) <= h)
            d = np.where(inside.any(axis=1), 0.0, d)
            if len(self.circle_radii):
                relc = self.circle_centres[None] - p1[sl][:, None, :]
                a_c = np.sum(relc * u[sl][:, None, :], axis=-1)
                s_c = np.sum(relc * n[sl][:, None, :], axis=-1)
                dx = np.maximum(np.maximum(-a_c, a_c - length[sl][:, None]), 0.0)
                dy = np.maximum(np.abs(s_c) - h, 0.0)
                dc = np.sqrt(dx * dx + dy * dy) - self.circle_radii[None]
                d = np.minimum(d, np.maximum(dc, 0.0).min(axis=1))
            out[sl] = d
        return out

    def pair_clearance(self, q: ArrayLike) -> FloatArray:
        """Exact distance (m) from the pair's parts to the nearest obstacle or border edge; ≤ 0 when a part
        touches or crosses one or a UAV centre lies outside the free region (distance bounds not included)."""
        cfg = _rows(q, 4)
        p1, p2 = cfg[:, :2], cfg[:, 2:]
        r = self.formation.uav_radius
        discs = np.minimum(self.point_clearance(p1), self.point_clearance(p2)) - r
        return np.asarray(np.minimum(discs, self._object_distance(p1, p2)))

    def distance_ok(self, d: FloatArray) -> NDArray[np.bool_]:
        f = self.formation
        return np.asarray((d >= f.min_distance) & (d <= f.max_distance))

    def feasible(self, q: ArrayLike) -> NDArray[np.bool_]:
        """SPEC §1 for each configuration (N, 4)."""
        cfg = _rows(q, 4)
        d = np.hypot(cfg[:, 2] - cfg[:, 0], cfg[:, 3] - cfg[:, 1])
        return np.asarray(self.distance_ok(d) & (self.pair_clearance(cfg) > 0))

    # ---- motions --------------------------------------------------------------------------------------------

    @staticmethod
    def segment_distance_range(a: ArrayLike, b: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Exact smallest and largest UAV distance along each straight motion a -> b: r(t) = r_a + t·(r_b − r_a)
        is affine, its length convex: the largest at an end, the smallest at the clamped foot of the origin."""
        a, b = _rows(a, 4), _rows(b, 4)
        ra, rb = a[:, 2:] - a[:, :2], b[:, 2:] - b[:, :2]
        dr = rb - ra
        denom = np.sum(dr * dr, axis=1)
        t = np.clip(np.where(denom > 0, -np.sum(ra * dr, axis=1) / np.where(denom > 0, denom, 1.0), 0.0), 0.0, 1.0)
        dmin = np.sqrt(np.sum((ra + t[:, None] * dr) ** 2, axis=1))
        dmax = np.maximum(np.sqrt(np.sum(ra * ra, axis=1)), np.sqrt(np.sum(rb * rb, axis=1)))
        return dmin, dmax

    def _advance(
        self, at: Any, speed: FloatArray, ok: NDArray[np.bool_], margin: ArrayLike = 0.0, max_steps: int = MAX_STEPS
    ) -> NDArray[np.bool_]:
        """Conservative advancement of each motion i (configuration at(t, idx), point speed bound speed[i]) from
        t = 0 to 1, the end checked too; ok[i] False is infeasible already. With ``margin`` (m, one or one per
        motion) every part must stay more than it away from everything: the clearance less the margin advances."""
        keep = np.broadcast_to(np.asarray(margin, dtype=np.float64), (len(speed),))
        t = np.zeros(len(speed))
        steps = np.zeros(len(speed), dtype=np.int64)
        result = ok.copy()
        active = ok.copy()
        while active.any():
            idx = np.flatnonzero(active)
            clearance = self.pair_clearance(at(t[idx], idx)) - keep[idx]
            touch = clearance <= TOUCH
            result[idx[touch]] = False
            finished = touch | (t[idx] >= 1.0)  # the end was reached and is clear, or a part touched
            active[idx[finished]] = False
            idx, clearance = idx[~finished], clearance[~finished]
            steps[idx] += 1
            over = steps[idx] > max_steps
            result[idx[over]] = False
            active[idx[over]] = False
            idx, clearance = idx[~over], clearance[~over]
            v = speed[idx]
            # Within clearance / v of the parameter no point of the pair can reach anything; a motion that does
            # not move is its one configuration, checked above.
            t[idx] = np.where(v > 0, np.minimum(t[idx] + clearance / np.where(v > 0, v, 1.0), 1.0), 1.0)
        return result

    def motion_feasible(
        self, a: ArrayLike, b: ArrayLike, margin: ArrayLike = 0.0, max_steps: int = MAX_STEPS
    ) -> NDArray[np.bool_]:
        """Each straight motion a[i] -> b[i] in (x1, y1, x2, y2), checked continuously (both ends included); with
        ``margin`` (m, one or one per motion), every part more than the margin from every obstacle and border edge
        all along (what a tracker flies between two samples keeping a clearance margin)."""
        a, b = _rows(a, 4), _rows(b, 4)
        dmin, dmax = self.segment_distance_range(a, b)
        ok = self.distance_ok(dmin) & self.distance_ok(dmax)
        dp1 = np.hypot(*(b[:, :2] - a[:, :2]).T)
        dp2 = np.hypot(*(b[:, 2:] - a[:, 2:]).T)
        dr = np.hypot(*((b[:, 2:] - b[:, :2]) - (a[:, 2:] - a[:, :2])).T)
        h = self.formation.object_width / 2
        speed = np.maximum(dp1, dp2) + h * dr / np.maximum(dmin, 1e-300)

        def at(t: FloatArray, idx: NDArray[np.int64]) -> FloatArray:
            return np.asarray(a[idx] + t[:, None] * (b[idx] - a[idx]))

        return self._advance(at, speed, ok, margin, max_steps)

    def body_motion_feasible(self, a: ArrayLike, b: ArrayLike, max_steps: int = MAX_STEPS) -> NDArray[np.bool_]:
        """Each body motion a[i] -> b[i] in (cx, cy, θ, d), centre, heading and distance linear in t (the heading
        turns by b[i, 2] − a[i, 2] as given, not the shorter way), checked continuously."""
        a, b = _rows(a, 4), _rows(b, 4)
        ok = self.distance_ok(a[:, 3]) & self.distance_ok(b[:, 3])
        h = self.formation.object_width / 2
        dc = np.hypot(*(b[:, :2] - a[:, :2]).T)
        dd = np.abs(b[:, 3] - a[:, 3])
        dth = np.abs(b[:, 2] - a[:, 2])
        dmax = np.maximum(a[:, 3], b[:, 3])
        speed = dc + dd / 2 + dth * np.sqrt((dmax / 2) ** 2 + h * h)

        def at(t: FloatArray, idx: NDArray[np.int64]) -> FloatArray:
            return body_to_config(a[idx] + t[:, None] * (b[idx] - a[idx]))

        return self._advance(at, speed, ok, max_steps=max_steps)

    def path_feasible(self, path: ArrayLike) -> tuple[bool, str]:
        """A path of configurations (K, 4): every node feasible and every edge a feasible straight motion;
        (True, "") or (False, what failed first)."""
        p = _rows(path, 4)
        nodes = self.feasible(p)
        if not nodes.all():
            return False, f"node {int(np.flatnonzero(~nodes)[0])} is infeasible"
        if len(p) > 1:
            edges = self.motion_feasible(p[:-1], p[1:])
            if not edges.all():
                return False, f"edge {int(np.flatnonzero(~edges)[0])} is infeasible"
        return True, ""


def body_to_config(body: ArrayLike) -> FloatArray:
    """(N, 4) body coordinates (cx, cy, θ, d) -> configurations (x1, y1, x2, y2): UAV1 behind, UAV2 ahead."""
    bd = _rows(body, 4)
    half = bd[:, 3:4] / 2 * np.stack([np.cos(bd[:, 2]), np.sin(bd[:, 2])], axis=1)
    return np.asarray(np.concatenate([bd[:, :2] - half, bd[:, :2] + half], axis=1))
