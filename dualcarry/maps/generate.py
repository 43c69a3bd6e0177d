"""Seeded maps for tuning and benchmarks. Same seed (and kind), same map; start and goal always feasible.

- `random_map(seed)`: a 40 × 20 m room, the shipped formation, start and goal at its two ends, and between them
  poles, boxes and (often) a wall with one gap;
- `generated_map(kind, seed)`, `KINDS` (issue #10: the planners are tuned on these, never on the shipped maps
  alone): corridors with bends, bends so tight the pair must close up, narrow passages, walls with gaps,
  forests, rooms with doors, a door the pair must turn for, a slalom, a star-shaped room and clutter, each with
  the shipped formation or the OMPL peer's. Every kind is built so that the pair can pass (its passages are
  wider than the pair turned in line, with room to spare), though a seed may still make a way too tight to
  turn in;
- `doorway_map(seed, width)`: the passage check's maps (issue #25): one door, the only way, of any width around
  what the pair needs;
- `FORCED_KINDS` (issue #21, appended to `KINDS`, so the older kinds' maps are unchanged): corridors between two
  open rooms whose corners **force** the pair to close up: acute corners turning by 100–160° (thesis figure
  6.3), hairpins, zigzags and narrow right-angle elbows, each with issue #21's formation, the shipped maps' or
  the OMPL peer's (`FORCED_FORMATIONS`). The corridor is drawn so wide that its tightest corner lets through a
  pair at most `FORCE_MARGIN` shorter than the ideal distance and at least `PASS_MARGIN` longer than the minimum
  (`corner_pass_length`): every map forces a deformation and can be passed (benches/deformation_reference.py
  checks both on a lattice; tests/test_generate_forced.py over a fixed seed range).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .. import _core
from ..errors import InputError
from .loader import parse_map
from .model import Map


def random_map(seed: int) -> Map:
    """The map of ``seed`` (named ``generated-SEED``); start and goal are always feasible, a path is likely
    but not guaranteed."""
    rng = np.random.default_rng(seed)
    obstacles: list[str] = []
    if rng.uniform() < 0.6:  # a wall across the room with one gap
        x = rng.uniform(14, 26)
        gap = rng.uniform(1.6, 3.0)
        y = rng.uniform(3, 17 - gap)
        obstacles.append(f"  - polygon: [[{x:.3f}, 0], [{x + 1:.3f}, 0], [{x + 1:.3f}, {y:.3f}], [{x:.3f}, {y:.3f}]]")
        top = y + gap
        obstacles.append(
            f"  - polygon: [[{x:.3f}, {top:.3f}], [{x + 1:.3f}, {top:.3f}], [{x + 1:.3f}, 20], [{x:.3f}, 20]]"
        )
    for _ in range(rng.integers(3, 9)):
        cx, cy = rng.uniform(9, 31), rng.uniform(1, 19)
        if rng.uniform() < 0.5:
            obstacles.append(f"  - circle: {{center: [{cx:.3f}, {cy:.3f}], radius: {rng.uniform(0.2, 1.0):.3f}}}")
        else:
            w, h, a = rng.uniform(0.5, 3.0), rng.uniform(0.5, 3.0), rng.uniform(0, np.pi)
            corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2
            rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            pts = corners @ rot.T + [cx, cy]
            obstacles.append("  - polygon: [" + ", ".join(f"[{px:.3f}, {py:.3f}]" for px, py in pts) + "]")
    start_yaw, goal_yaw = rng.choice([0, 45, 90, 135]), rng.choice([0, 45, 90, 135])
    text = "\n".join(
        [
            f"name: generated-{seed}",
            "border: [[0, 0], [40, 0], [40, 20], [0, 20]]",
            "obstacles:" if obstacles else "obstacles: []",
            *obstacles,
            "formation: {ideal_distance: 3, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4}",
            f"start: {{x: 4, y: {rng.uniform(4, 16):.3f}, yaw_deg: {start_yaw}}}",
            f"goal: {{x: 36, y: {rng.uniform(4, 16):.3f}, yaw_deg: {goal_yaw}}}",
            "",
        ]
    )
    return parse_map(text, source=f"generated-{seed}")


#: The shipped maps' formation (Table 6.1) and the OMPL peer's; each map draws one of them.
FORMATIONS = (
    "{ideal_distance: 3, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4}",
    "{ideal_distance: 2.6, min_distance: 2.0, max_distance: 3.2, uav_radius: 0.3, object_width: 0.2}",
)

Rect = tuple[float, float, float, float]  # x0, y0, x1, y1


def _rect(r: Rect) -> str:
    x0, y0, x1, y1 = r
    return f"  - polygon: [[{x0:.3f}, {y0:.3f}], [{x1:.3f}, {y0:.3f}], [{x1:.3f}, {y1:.3f}], [{x0:.3f}, {y1:.3f}]]"


def _circle(x: float, y: float, r: float) -> str:
    return f"  - circle: {{center: [{x:.3f}, {y:.3f}], radius: {r:.3f}}}"


def _complement(width: float, height: float, free: list[Rect]) -> list[Rect]:
    """The rectangles that fill [0, width] × [0, height] outside the union of the ``free`` rectangles (one per
    run of uncovered cells in each column strip of the free rectangles' edges)."""
    xs = sorted({0.0, width, *(min(max(v, 0.0), width) for r in free for v in (r[0], r[2]))})
    ys = sorted({0.0, height, *(min(max(v, 0.0), height) for r in free for v in (r[1], r[3]))})
    out: list[Rect] = []
    for xa, xb in zip(xs[:-1], xs[1:]):
        if xb - xa < 1e-9:
            continue
        run: float | None = None
        for ya, yb in zip(ys[:-1], ys[1:]):
            cx, cy = 0.5 * (xa + xb), 0.5 * (ya + yb)
            covered = any(r[0] <= cx <= r[2] and r[1] <= cy <= r[3] for r in free)
            if not covered and run is None:
                run = ya
            if covered and run is not None:
                out.append((xa, run, xb, ya))
                run = None
        if run is not None:
            out.append((xa, run, xb, height))
    return out


class _Spec:
    """What a kind's builder fills in."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.formation = FORMATIONS[int(rng.integers(len(FORMATIONS)))]
        peer = self.formation is FORMATIONS[1]
        self.ideal = 2.6 if peer else 3.0
        self.radius = 0.3 if peer else 0.5
        self.object_width = 0.2 if peer else 0.4
        self.border: list[tuple[float, float]] = [(0, 0), (40, 0), (40, 20), (0, 20)]
        self.obstacles: list[str] = []
        self.start = (4.0, 10.0, 0.0)
        self.goal = (36.0, 10.0, 0.0)

    @property
    def needed_width(self) -> float:
        """The pair's width turned in line with its way (the core's `needed_width`, the one formula)."""
        from .. import _core

        return float(_core.needed_width(self.radius, self.object_width)[0])

    @property
    def length(self) -> float:
        """The pair's length at the ideal distance, UAV discs included."""
        return self.ideal + 2 * self.radius

    def yaw(self) -> float:
        return float(self.rng.choice([0, 45, 90, 135]))


def _corridor(s: _Spec, widths: tuple[float, float] = (1.0, 1.4)) -> None:
    """A corridor with two to four right-angle bends from the left end of the map to the right, ``widths``
    (as shares of the pair's length) wide."""
    rng = s.rng
    w = rng.uniform(*widths) * s.length
    half = w / 2
    legs = int(rng.integers(2, 5))
    xs = np.sort(rng.uniform(8, 32, legs))
    xs = np.concatenate([[0.0], xs, [40.0]])
    y = rng.uniform(half + 1, 20 - half - 1)
    free: list[Rect] = []
    points = [(0.0, y)]
    for i in range(1, len(xs)):
        free.append((xs[i - 1] - half, y - half, xs[i] + half, y + half))
        if i < len(xs) - 1:
            ny = rng.uniform(half + 1, 20 - half - 1)
            free.append((xs[i] - half, min(y, ny) - half, xs[i] + half, max(y, ny) + half))
            y = ny
        points.append((float(xs[i]), y))
    s.obstacles += [_rect(r) for r in _complement(40, 20, free)]
    s.start = (4.0, points[0][1], 0.0)
    s.goal = (36.0, points[-1][1], 0.0)


def _bend(s: _Spec) -> None:
    """A corridor whose bends are too tight for the pair at its ideal distance (0.4-0.55 of its length wide):
    the pair must close up to turn, as in the thesis's acute corner (figure 6.3)."""
    _corridor(s, (0.4, 0.55))


def _narrow(s: _Spec) -> None:
    """One thick wall across the map with a gap barely wider than the pair's width (thesis narrow passages)."""
    rng = s.rng
    x = rng.uniform(14, 24)
    thick = rng.uniform(0.5, 2.5)
    gap = rng.uniform(1.6, 2.4) * s.needed_width
    y = rng.uniform(4, 16 - gap)
    s.obstacles += [_rect((x, 0, x + thick, y)), _rect((x, y + gap, x + thick, 20))]
    s.start = (4.0, rng.uniform(5, 15), s.yaw())
    s.goal = (36.0, rng.uniform(5, 15), s.yaw())


def _gaps(s: _Spec) -> None:
    """Two or three thin walls across the map, each with one gap."""
    rng = s.rng
    n = int(rng.integers(2, 4))
    xs = np.linspace(10, 30, n) + rng.uniform(-2, 2, n)
    for x in xs:
        gap = rng.uniform(1.6, 3.0)
        y = rng.uniform(1.5, 18.5 - gap)
        s.obstacles += [_rect((x, 0, x + 0.4, y)), _rect((x, y + gap, x + 0.4, 20))]
    s.start = (4.0, rng.uniform(5, 15), s.yaw())
    s.goal = (36.0, rng.uniform(5, 15), s.yaw())


def _forest(s: _Spec) -> None:
    """Poles of radius 0.15-0.5 m between start and goal, at least a pair's width plus 0.6 m apart."""
    rng = s.rng
    poles: list[tuple[float, float, float]] = []
    spacing = 2 * s.radius + 0.6
    for _ in range(400):
        if len(poles) >= int(rng.integers(25, 45)):
            break
        x, y, r = rng.uniform(8.5, 31.5), rng.uniform(0.5, 19.5), rng.uniform(0.15, 0.5)
        if all(math.hypot(x - px, y - py) - r - pr >= spacing for px, py, pr in poles):
            poles.append((x, y, r))
    s.obstacles += [_circle(*p) for p in poles]
    s.start = (4.0, rng.uniform(5, 15), s.yaw())
    s.goal = (36.0, rng.uniform(5, 15), s.yaw())


def _rooms(s: _Spec) -> None:
    """Two rows of rooms; each inner wall has one door 1.8-2.6 m wide, start and goal in opposite rooms."""
    rng = s.rng
    cols = int(rng.integers(2, 4))
    xs = np.linspace(0, 40, cols + 1)
    t = 0.3

    def door() -> float:
        return float(rng.uniform(1.8, 2.6))

    # The horizontal wall at y = 10, cut by one door per room.
    for a, b in zip(xs[:-1], xs[1:]):
        w = door()
        d0 = rng.uniform(a + 1, b - 1 - w)
        s.obstacles += [_rect((a, 10 - t / 2, d0, 10 + t / 2)), _rect((d0 + w, 10 - t / 2, b, 10 + t / 2))]
    for x in xs[1:-1]:
        for y0, y1 in ((0.0, 10 - t / 2), (10 + t / 2, 20.0)):
            w = door()
            d0 = rng.uniform(y0 + 1, y1 - 1 - w)
            s.obstacles += [_rect((x - t / 2, y0, x + t / 2, d0)), _rect((x - t / 2, d0 + w, x + t / 2, y1))]
    first, last = 0.5 * (xs[0] + xs[1]), 0.5 * (xs[-2] + xs[-1])
    lower = rng.uniform() < 0.5
    s.start = (first, 5.0 if lower else 15.0, 0.0)
    s.goal = (last, 15.0 if lower else 5.0, 0.0)


def _door(s: _Spec) -> None:
    """A wall across the map with one door near a corner: the pair, across its way at start, must turn."""
    rng = s.rng
    x = rng.uniform(16, 22)
    w = s.needed_width * rng.uniform(1.5, 2.2)
    top = rng.uniform() < 0.5
    y0 = 20 - w - rng.uniform(0.3, 1.5) if top else rng.uniform(0.3, 1.5)
    s.obstacles += [_rect((x, 0, x + 0.3, y0)), _rect((x, y0 + w, x + 0.3, 20))]
    s.start = (rng.uniform(4, 8), rng.uniform(5, 15), 90.0)
    s.goal = (rng.uniform(32, 36), rng.uniform(5, 15), 90.0)


def _slalom(s: _Spec) -> None:
    """Walls from the bottom and the top in turn, leaving 2.5-4 m at the other side."""
    rng = s.rng
    n = int(rng.integers(3, 6))
    xs = np.linspace(9, 31, n)
    for i, x in enumerate(xs):
        opening = rng.uniform(1.0, 1.3) * s.length
        if i % 2 == 0:
            s.obstacles.append(_rect((x, 0, x + 0.4, 20 - opening)))
        else:
            s.obstacles.append(_rect((x, opening, x + 0.4, 20)))
    s.start = (4.0, rng.uniform(5, 15), s.yaw())
    s.goal = (36.0, rng.uniform(5, 15), s.yaw())


def _star(s: _Spec) -> None:
    """A star-shaped room (5-7 arms): start in one arm, goal in another, the walls between them in the way."""
    rng = s.rng
    arms = int(rng.integers(5, 8))
    outer, inner = rng.uniform(10, 12), rng.uniform(5.5, 7)
    c = 13.0
    phase = rng.uniform(0, 2 * math.pi)
    pts = []
    for k in range(2 * arms):
        r = outer if k % 2 == 0 else inner
        a = phase + math.pi * k / arms
        pts.append((c + r * math.cos(a), c + r * math.sin(a)))
    s.border = pts
    i, j = 0, int(rng.integers(1, arms))

    def in_arm(k: int) -> tuple[float, float, float]:
        a = phase + 2 * math.pi * k / arms
        return (c + inner * math.cos(a), c + inner * math.sin(a), math.degrees(a) % 180)

    s.start, s.goal = in_arm(i), in_arm(j)


def _clutter(s: _Spec) -> None:
    """Boxes and poles scattered between start and goal (the older `random_map`'s mix, denser)."""
    rng = s.rng
    for _ in range(int(rng.integers(6, 14))):
        cx, cy = rng.uniform(9, 31), rng.uniform(1, 19)
        if rng.uniform() < 0.4:
            s.obstacles.append(_circle(cx, cy, rng.uniform(0.2, 1.0)))
        else:
            w, h, a = rng.uniform(0.5, 3.0), rng.uniform(0.5, 3.0), rng.uniform(0, np.pi)
            corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2
            rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            p = corners @ rot.T + [cx, cy]
            s.obstacles.append("  - polygon: [" + ", ".join(f"[{x:.3f}, {y:.3f}]" for x, y in p) + "]")
    s.start = (4.0, rng.uniform(5, 15), s.yaw())
    s.goal = (36.0, rng.uniform(5, 15), s.yaw())


# ---- forced deformation (issue #21) ---------------------------------------------------------------------------

#: The forced kinds' formations (ideal, min, max distance, UAV radius, object width): issue #21's, the shipped
#: maps' (Table 6.1) and the OMPL peer's.
FORCED_FORMATIONS: tuple[tuple[float, float, float, float, float], ...] = (
    (3.0, 2.0, 3.4, 0.35, 0.2),
    (3.0, 2.2, 3.4, 0.5, 0.4),
    (2.6, 2.0, 3.2, 0.3, 0.2),
)
#: The tightest corner of a forced map lets through a pair at most this much shorter than the ideal distance
#: (m), so that even a 2 cm, 1° lattice rounded in the pair's favour cannot pass at the ideal distance ...
FORCE_MARGIN = 0.15
#: ... and at least this much longer than the minimum distance (m), so that a lattice whose clearances are
#: inflated by the moves between neighbouring states still passes.
PASS_MARGIN = 0.2


def corner_pass_length(width: float, turn_deg: float, uav_radius: float, object_width: float) -> float:
    """The longest UAV distance d with which the pair (discs of ``uav_radius`` at the ends of a segment of
    length d, the object ``object_width`` wide along it) turns a corner of a corridor ``width`` wide whose
    direction changes by ``turn_deg`` (0 < turn < 180), mitred (sharp) on the outside.

    The ladder argument: at every heading ψ between the two legs' some placement must fit, and the tightest is
    the chord that passes the inner corner at the object's half width h with its ends a UAV radius from the two
    outer walls, of length (W − r − h·cos ψ)/sin ψ + (W − r − h·cos(φ − ψ))/sin(φ − ψ); its minimum over ψ is
    at ψ = φ/2 (tests/test_generate_forced.py). Turning the other way (backing into the sharp outer tip, a
    turn by 180° − φ) meets the same chord across the tip."""
    half = math.radians(turn_deg) / 2
    return 2 * (width - uav_radius - object_width / 2 * math.cos(half)) / math.sin(half)


def corner_width(length: float, turn_deg: float, uav_radius: float, object_width: float) -> float:
    """The corridor width whose corner of ``turn_deg`` lets the pair through at UAV distances up to ``length``
    (the inverse of `corner_pass_length`)."""
    half = math.radians(turn_deg) / 2
    return uav_radius + object_width / 2 * math.cos(half) + length * math.sin(half) / 2


def _segment_distances(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from the point p (2,) to each segment a[i] -> b[i] ((N, 2) each)."""
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    return np.asarray(np.hypot(*(a + t[:, None] * ab - p).T))


Room = tuple[float, float]  # side (across the corridor) and depth (along it), m


def corridor_between_rooms(
    turns: list[float], lengths: list[float], width: float, room_a: Room, room_b: Room, pair: float
) -> tuple[list[tuple[float, float]], tuple[float, float], tuple[float, float]] | None:
    """The outline of a corridor ``width`` wide along a centreline of legs ``lengths`` that turns by ``turns``
    (degrees, left positive; mitred, sharp outside), from room A to room B, rectangles at its two ends that the
    corridor enters through one wall and that extend away from the neighbouring leg (opposite the first and
    the last turn), so the two never meet. Returns the outline (shifted to the first quadrant, touching both
    axes), room A's and room B's centres; None when the outline crosses itself or something other than a
    corner's own two legs comes within the corner's reach ((W/2)/cos(φ/2) from its vertex) plus half the
    ``pair`` (its length at the ideal distance, discs included) and 0.5 m: then two corners, or a corner and a
    room, would be taken at once and `corner_pass_length` would not be the rule."""
    w = width
    headings = [0.0]
    for t in turns:
        headings.append(headings[-1] + math.radians(t))
    points = [np.zeros(2)]
    for h, length in zip(headings, lengths):
        points.append(points[-1] + length * np.array([math.cos(h), math.sin(h)]))

    def side(i: int, sign: int) -> list[np.ndarray]:
        """The outline's points at centreline vertex i on the left (sign 1) or right (−1), in the centreline's
        order: the offset point at an end, the mitre point on a corner's inner side, and on its outer side an
        arc of radius W about the inner corner (a circumscribed polygon, each side tangent to it): no sharp
        outer tip, which a pair could back into to turn the other way, by 180° − φ."""
        normals = [np.array([-math.sin(h), math.cos(h)]) for h in headings[max(i - 1, 0) : i + 1]]
        if len(normals) == 1:
            return [points[i] + sign * w / 2 * normals[0]]
        n = normals[0] + normals[1]
        n /= np.linalg.norm(n)
        inner = 1 if turns[i - 1] > 0 else -1
        corner = points[i] + inner * (w / 2 / float(n @ normals[0])) * n
        if sign == inner:
            return [corner]
        a0 = math.atan2(*(sign * normals[0])[::-1])
        sweep = math.radians(turns[i - 1])
        pieces = max(2, math.ceil(abs(turns[i - 1]) / 5.0))
        arc = [corner + w * np.array([math.cos(a0), math.sin(a0)])]
        radius = w / math.cos(sweep / (2 * pieces))
        for k in range(1, pieces + 1):
            a = a0 + (k - 0.5) * sweep / pieces
            arc.append(corner + radius * np.array([math.cos(a), math.sin(a)]))
        arc.append(corner + w * np.array([math.cos(a0 + sweep), math.sin(a0 + sweep)]))
        return arc

    def room(end: np.ndarray, u: np.ndarray, turn: float, size: Room) -> tuple[list[np.ndarray], np.ndarray]:
        side, depth = size
        n = np.array([-u[1], u[0]])
        lw, rw = (w / 2, side - w / 2) if turn > 0 else (side - w / 2, w / 2)
        corners = [end + lw * n, end + lw * n + depth * u, end - rw * n + depth * u, end - rw * n]
        return corners, end + depth / 2 * u + (lw - rw) / 2 * n

    u_first = np.array([math.cos(headings[0]), math.sin(headings[0])])
    u_last = np.array([math.cos(headings[-1]), math.sin(headings[-1])])
    legs = len(points) - 1
    corners_b, centre_b = room(points[-1], u_last, turns[-1], room_b)
    # Room A lies behind the first leg: seen from it, "forward" is −u_first and its left is the corridor's right.
    corners_a, centre_a = room(points[0], -u_first, -turns[0], room_a)
    # The outline as labelled points (each labels the edge that starts at it: a leg's wall, a corner's arc,
    # a room): left walls forward, room B, right walls back, room A.
    chain: list[tuple[np.ndarray, str]] = []
    for i in range(legs + 1):
        pts_i = side(i, 1)
        tail = f"leg{i}" if i < legs else "roomB"
        chain += [(q, f"corner{i - 1}") for q in pts_i[:-1]] + [(pts_i[-1], tail)]
    chain += [(c, "roomB") for c in corners_b]
    for i in range(legs, -1, -1):
        pts_i = side(i, -1)[::-1]
        tail = f"leg{i - 1}" if i > 0 else "roomA"
        chain += [(q, f"corner{i - 1}") for q in pts_i[:-1]] + [(pts_i[-1], tail)]
    chain += [(c, "roomA") for c in corners_a]
    kept = [chain[0]] + [c for prev, c in zip(chain, chain[1:]) if np.linalg.norm(c[0] - prev[0]) > 1e-9]
    if np.linalg.norm(kept[-1][0] - kept[0][0]) <= 1e-9:
        kept.pop()
    pts = np.array([c[0] for c in kept])
    labels = [c[1] for c in kept]
    if _core.polygon_self_intersection(pts.tolist()) is not None:
        return None
    a, b = pts, np.roll(pts, -1, axis=0)
    for k, t in enumerate(turns):
        foreign = np.array([lab not in (f"leg{k}", f"leg{k + 1}", f"corner{k}") for lab in labels])
        corner_reach = w / 2 / math.cos(math.radians(abs(t)) / 2) + pair / 2 + 0.5
        if foreign.any() and _segment_distances(points[k + 1], a[foreign], b[foreign]).min() < corner_reach:
            return None
    low = pts.min(axis=0)
    outline = [(float(x), float(y)) for x, y in pts - low]
    return (
        outline,
        (float(centre_a[0] - low[0]), float(centre_a[1] - low[1])),
        (
            float(centre_b[0] - low[0]),
            float(centre_b[1] - low[1]),
        ),
    )


def forced_legs(turns: list[float], width: float, pair: float, extra: list[float]) -> list[float]:
    """Leg lengths that hold the pair (``pair``: its length at the ideal distance, discs included) straight
    between the junctions at their ends (a junction reaches (W/2)·tan(φ/2) along its legs), with 1 m and
    ``extra`` (one per leg) to spare."""
    reach = [width / 2 * math.tan(math.radians(abs(t)) / 2) for t in turns]
    return [
        (reach[i - 1] if i > 0 else 0.0) + (reach[i] if i < len(turns) else 0.0) + pair + 1.0 + extra[i]
        for i in range(len(turns) + 1)
    ]


def formation_text(formation: tuple[float, float, float, float, float]) -> str:
    ideal, dmin, dmax, radius, obj = formation
    return (
        f"{{ideal_distance: {ideal:g}, min_distance: {dmin:g}, max_distance: {dmax:g}, "
        f"uav_radius: {radius:g}, object_width: {obj:g}}}"
    )


def _forced_corridor(s: _Spec, turns: list[float], extra: float = 3.0) -> bool:
    """A corridor between two open rooms that turns by ``turns``, for a formation drawn from
    `FORCED_FORMATIONS`, its width drawn by `corner_width` between the margins; False when the draw breaks a
    geometric rule (`corridor_between_rooms`)."""
    rng = s.rng
    formation = FORCED_FORMATIONS[int(rng.integers(len(FORCED_FORMATIONS)))]
    ideal, dmin, _, radius, obj = formation
    s.formation = formation_text(formation)
    target = rng.uniform(dmin + PASS_MARGIN, ideal - FORCE_MARGIN)
    w = max(corner_width(target, abs(t), radius, obj) for t in turns)
    pair = ideal + 2 * radius
    lengths = forced_legs(turns, w, pair, [rng.uniform(0, extra) for _ in range(len(turns) + 1)])
    room_b = (pair + rng.uniform(0.8, 2.0), pair + rng.uniform(0.8, 2.0))
    room_a = (pair + rng.uniform(0.8, 2.0), pair + rng.uniform(0.8, 2.0))
    built = corridor_between_rooms(turns, lengths, w, room_a, room_b, pair)
    if built is None:
        return False
    s.border, (ax, ay), (bx, by) = built
    s.obstacles = []
    s.start = (ax, ay, s.yaw())
    s.goal = (bx, by, s.yaw())
    return True


def _forced(draw_turns: Callable[[np.random.Generator], list[float]]) -> Callable[[_Spec], None]:
    """A forced kind's builder: turns drawn by ``draw_turns``, drawn again (from the same generator) until the
    layout keeps its geometric rules."""

    def build(s: _Spec) -> None:
        for _ in range(200):
            if _forced_corridor(s, draw_turns(s.rng)):
                return
        raise InputError("no forced corridor kept its geometric rules in 200 draws")

    return build


def _sign(rng: np.random.Generator) -> float:
    return 1.0 if rng.uniform() < 0.5 else -1.0


def _acute_turns(rng: np.random.Generator) -> list[float]:
    """One corner turning by 100–160° (thesis figure 6.3: too acute for the pair at its ideal distance)."""
    return [_sign(rng) * rng.uniform(100, 160)]


def _hairpin_turns(rng: np.random.Generator) -> list[float]:
    """A U: two turns the same way, 80–100° and the rest of 180°, so the corridor comes back alongside itself."""
    first = rng.uniform(80, 100)
    sign = _sign(rng)
    return [sign * first, sign * (180 - first)]


def _zigzag_turns(rng: np.random.Generator) -> list[float]:
    """Two or three acute turns (100–140°), alternately left and right."""
    sign = _sign(rng)
    return [sign * (-1) ** i * rng.uniform(100, 140) for i in range(int(rng.integers(2, 4)))]


def _elbow_turns(rng: np.random.Generator) -> list[float]:
    """One to three right-angle elbows, each left or right."""
    return [_sign(rng) * 90.0 for _ in range(int(rng.integers(1, 4)))]


FORCED_BUILDERS: dict[str, Callable[[_Spec], None]] = {
    "acute": _forced(_acute_turns),
    "hairpin": _forced(_hairpin_turns),
    "zigzag": _forced(_zigzag_turns),
    "elbow": _forced(_elbow_turns),
}


BUILDERS: dict[str, Callable[[_Spec], None]] = {
    "corridor": _corridor,
    "bend": _bend,
    "narrow": _narrow,
    "gaps": _gaps,
    "forest": _forest,
    "rooms": _rooms,
    "door": _door,
    "slalom": _slalom,
    "star": _star,
    "clutter": _clutter,
    # Appended after the older kinds: the generator is seeded with the kind's index, so theirs are unchanged.
    **FORCED_BUILDERS,
}
KINDS = tuple(BUILDERS)
#: The kinds whose every map forces a deformation (issue #21), the last of `KINDS`.
FORCED_KINDS = tuple(FORCED_BUILDERS)


def generated_map(kind: str, seed: int) -> Map:
    """The map of ``kind`` (one of `KINDS`) and ``seed``, named ``KIND-SEED``. A draw whose start or goal is
    infeasible (an obstacle on it) is drawn again from the same generator, so the result is still a function
    of (kind, seed)."""
    if kind not in BUILDERS:
        raise InputError(f"unknown map kind {kind!r} (known: {', '.join(KINDS)})")
    rng = np.random.default_rng([seed, KINDS.index(kind)])
    for _ in range(50):
        s = _Spec(rng)
        BUILDERS[kind](s)
        text = "\n".join(
            [
                f"name: {kind}-{seed}",
                "border: [" + ", ".join(f"[{x:.3f}, {y:.3f}]" for x, y in s.border) + "]",
                "obstacles:" if s.obstacles else "obstacles: []",
                *s.obstacles,
                f"formation: {s.formation}",
                f"start: {{x: {s.start[0]:.3f}, y: {s.start[1]:.3f}, yaw_deg: {s.start[2]:.1f}}}",
                f"goal: {{x: {s.goal[0]:.3f}, y: {s.goal[1]:.3f}, yaw_deg: {s.goal[2]:.1f}}}",
                # A forced kind's corridor is sized at the pair's limit: no room for a clearance margin.
                *(["flight: {clearance_margin: 0}"] if kind in FORCED_BUILDERS else []),
                "",
            ]
        )
        try:
            return parse_map(text, source=f"{kind}-{seed}")
        except InputError as err:
            if "infeasible" not in str(err):
                raise
    raise InputError(f"{kind}-{seed}: no feasible start and goal in 50 draws")


#: The passage check's pair: the OMPL peer's formation (it needs 0.60 m).
DOORWAY_FORMATION = FORMATIONS[1]


def doorway_map(seed: int, width: float | None = None) -> Map:
    """`doorway_text`'s map."""
    return parse_map(doorway_text(seed, width), source=f"doorway-{seed}")


def doorway_text(seed: int, width: float | None = None) -> str:
    """A 40 × 20 m room cut by a wall with one door, the only way from start to goal, for the passage check: the
    OMPL peer's formation (2 × uav_radius 0.3 = 0.60 m needed), the door ``width`` metres wide (default: drawn from
    0.45-0.65 m), the wall 0.05-0.8 m thick at -30..30 degrees from the y axis, the door anywhere along its middle
    10 m, and up to six poles and boxes in the two halves, at least 1.5 m from the wall. Named ``doorway-SEED``;
    the wall's corners are written to the micrometre, so the door is ``width`` wide to within 2 µm. The map file's
    text (`doorway_map` parses it)."""
    rng = np.random.default_rng([seed, 25])
    door = float(rng.uniform(0.45, 0.65)) if width is None else float(width)
    angle = math.radians(rng.uniform(-30, 30))
    thick = rng.uniform(0.05, 0.8)
    xc = rng.uniform(16, 24)
    along = np.array([math.sin(angle), math.cos(angle)])  # the wall's direction, from y = 0 up
    across = np.array([along[1], -along[0]])
    centre = np.array([xc, 10.0])
    offset = rng.uniform(-5, 5)  # where the door's middle is along the wall

    def piece(a: float, b: float) -> str:
        corners = [
            centre + along * u + across * v
            for u, v in ((a, -thick / 2), (b, -thick / 2), (b, thick / 2), (a, thick / 2))
        ]
        return "  - polygon: [" + ", ".join(f"[{x:.6f}, {y:.6f}]" for x, y in corners) + "]"

    base = [piece(-14.0, offset - door / 2), piece(offset + door / 2, 14.0)]
    for _ in range(50):  # a draw with an obstacle on start or goal is drawn again from the same generator
        obstacles = list(base)
        for _ in range(int(rng.integers(0, 7))):
            x, y, r = rng.uniform(7, 33), rng.uniform(1, 19), rng.uniform(0.15, 0.5)
            if abs(float((np.array([x, y]) - centre) @ across)) < thick / 2 + 1.5 + 1.5 * r:
                continue
            if rng.uniform() < 0.5:
                obstacles.append(_circle(x, y, r))
            else:
                obstacles.append(_rect((x - r, y - r, x + r, y + r)))
        yaws = [0, 45, 90, 135]
        text = "\n".join(
            [
                f"name: doorway-{seed}",
                "border: [[0, 0], [40, 0], [40, 20], [0, 20]]",
                "obstacles:",
                *obstacles,
                f"formation: {DOORWAY_FORMATION}",
                f"start: {{x: 4, y: {rng.uniform(5, 15):.3f}, yaw_deg: {rng.choice(yaws)}}}",
                f"goal: {{x: 36, y: {rng.uniform(5, 15):.3f}, yaw_deg: {rng.choice(yaws)}}}",
                "",
            ]
        )
        try:
            parse_map(text, source=f"doorway-{seed}")
            return text
        except InputError as err:
            if "infeasible" not in str(err):
                raise
    raise InputError(f"doorway-{seed}: no feasible start and goal in 50 draws")
