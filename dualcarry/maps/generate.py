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
  what the pair needs.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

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
        """The pair's width turned in line with its way (the core's `needed_width`)."""
        from ..grid import needed_width

        return needed_width(self.radius, self.object_width)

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
}
KINDS = tuple(BUILDERS)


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
