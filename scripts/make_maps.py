#!/usr/bin/env python3
"""Writes the shipped maps in maps/ (the top-level folder the wheel carries, listed by `dualcarry map list`): the four
benchmark maps of the thesis's Table 6.1 and the four experiment maps of its chapter 7, scaled for its
hexacopters (UAV spacing 3 m, radius 0.5 m).

The thesis's figures are lost from its text, so the layouts are redrawn from its descriptions; rerun this
script after changing a layout: `python3 scripts/make_maps.py`. Two more force a deformation (issue #21):
`acute-corner` (figure 6.3) and `hairpin`, corridors between two open rooms drawn by the generator's rule for
its forced kinds (`dualcarry.maps.generate.corridor_between_rooms`, `corner_width`).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

MAPS = Path(__file__).resolve().parents[1] / "maps"  # shipped in the wheel (pyproject's [tool.maturin] include)

FORMATION = {"ideal_distance": 3.0, "min_distance": 2.2, "max_distance": 3.4, "uav_radius": 0.5, "object_width": 0.4}


def rect(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def wall_with_gaps(x0, x1, y0, y1, gaps):
    """Rectangles of a wall from y0 to y1 between x0 and x1, broken by the (lo, hi) gaps."""
    pieces, y = [], y0
    for lo, hi in sorted(gaps):
        pieces.append(rect(x0, y, x1, lo))
        y = hi
    pieces.append(rect(x0, y, x1, y1))
    return pieces


def corridor(centreline, width):
    """The simple polygon of a corridor of `width` around a polyline, with mitred corners."""
    half = width / 2.0

    def offset(side):
        pts = []
        n = len(centreline)
        for i in range(n):
            normals = []
            for j in (i - 1, i):
                if 0 <= j < n - 1:
                    (ax, ay), (bx, by) = centreline[j], centreline[j + 1]
                    length = math.hypot(bx - ax, by - ay)
                    normals.append((-(by - ay) / length * side, (bx - ax) / length * side))
            nx = sum(v[0] for v in normals)
            ny = sum(v[1] for v in normals)
            norm = math.hypot(nx, ny)
            nx, ny = nx / norm, ny / norm
            # Miter: stretch so the offset edges stay `half` from the centreline; a long miter (the outer
            # side of an acute corner) is bevelled instead, as a wall would be built.
            scale = half / (nx * normals[0][0] + ny * normals[0][1])
            x, y = centreline[i]
            outer = len(normals) == 2 and side * (normals[0][0] * normals[1][1] - normals[0][1] * normals[1][0]) < 0
            if outer and scale > 1.5 * half:
                pts += [[round(x + v[0] * half, 3), round(y + v[1] * half, 3)] for v in normals]
            else:
                pts.append([round(x + nx * scale, 3), round(y + ny * scale, 3)])
        return pts

    return offset(+1) + offset(-1)[::-1]


def fmt_points(points):
    return "[" + ", ".join(f"[{p[0]:g}, {p[1]:g}]" for p in points) + "]"


def write(stem, name, description, border, obstacles, start, goal, margin=None):
    lines = [f"name: {name}", f"description: {json.dumps(description)}", f"border: {fmt_points(border)}"]
    if obstacles:
        lines.append("obstacles:")
        for ob in obstacles:
            if ob[0] == "polygon":
                lines.append(f"  - polygon: {fmt_points(ob[1])}")
            else:
                (cx, cy), r = ob[1], ob[2]
                lines.append(f"  - circle: {{center: [{cx:g}, {cy:g}], radius: {r:g}}}")
    lines.append("formation:")
    lines += [f"  {k}: {v:g}" for k, v in FORMATION.items()]
    for key, (x, y, yaw) in (("start", start), ("goal", goal)):
        lines.append(f"{key}: {{x: {x:g}, y: {y:g}, yaw_deg: {yaw:g}}}")
    lines += ["flight:", "  altitude: 2.5", "  max_speed: 1.0", "  max_acceleration: 1.0", "  dt: 0.2"]
    if margin is not None:
        lines.append(f"  clearance_margin: {margin:g}")
    (MAPS / f"{stem}.yaml").write_text("\n".join(lines) + "\n")


def forced(stem, description, turns, length, start_yaw, goal_yaw):
    """A corridor between two open rooms whose tightest corner lets the pair through at UAV distances up to
    ``length`` (the shipped formation: 3 m ideal, so it must close up), by the generator's own rule."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from dualcarry.maps.generate import corner_width, corridor_between_rooms, forced_legs

    f = FORMATION
    pair = f["ideal_distance"] + 2 * f["uav_radius"]
    width = max(corner_width(length, abs(t), f["uav_radius"], f["object_width"]) for t in turns)
    legs = forced_legs(turns, width, pair, [1.5] * (len(turns) + 1))
    room = (pair + 1.5, pair + 1.5)
    built = corridor_between_rooms(turns, legs, width, room, room, pair)
    assert built is not None, stem
    outline, (ax, ay), (bx, by) = built
    border = [[round(x, 3), round(y, 3)] for x, y in outline]
    write(
        stem,
        stem,
        description,
        border,
        [],
        (round(ax, 3), round(ay, 3), start_yaw),
        (round(bx, 3), round(by, 3), goal_yaw),
        # Sized at the pair's limit (its corridor just wide enough closed up), so it leaves no room for a clearance
        # margin: the map says so (docs/maps.md, "Clearance margin").
        margin=0,
    )


def main():
    MAPS.mkdir(exist_ok=True)
    # Table 6.1 (a): an empty field; the pair turns from crosswise to lengthwise on the way.
    write(
        "without-obstacles",
        "without-obstacles",
        "Table 6.1 (a): no obstacles, orientation change",
        rect(0, 0, 30, 20),
        [],
        (5, 10, 90),
        (25, 10, 0),
    )
    # Table 6.1 (b): one wall across the field with a gap narrower than the UAV spacing.
    write(
        "narrow-passage-1",
        "narrow-passage-1",
        "Table 6.1 (b): a wall with one 2 m gap",
        rect(0, 0, 40, 20),
        [("polygon", p) for p in wall_with_gaps(19, 21, 0, 20, [(9.0, 11.0)])],
        (6, 10, 90),
        (34, 10, 90),
    )
    # Table 6.1 (c): two walls whose gaps are offset, so the pair threads both in turn.
    walls = wall_with_gaps(13, 14, 0, 20, [(3.0, 5.0)]) + wall_with_gaps(26, 27, 0, 20, [(15.0, 17.0)])
    write(
        "narrow-passage-2",
        "narrow-passage-2",
        "Table 6.1 (c): two walls with offset 2 m gaps",
        rect(0, 0, 40, 20),
        [("polygon", p) for p in walls],
        (5, 10, 90),
        (35, 10, 90),
    )
    # Table 6.1 (d): a 5 m corridor with a 90° corner and an acute (60°) corner.
    write(
        "two-corners",
        "two-corners",
        "Table 6.1 (d): corridor with a 90 degree and a 60 degree corner",
        corridor(
            [(0, 4), (24, 4), (24, 22), (24 + 16 * math.cos(math.radians(-60)), 22 + 16 * math.sin(math.radians(-60)))],
            5.0,
        ),
        [],
        (4, 4, 0),
        (24 + 12 * math.cos(math.radians(-60)), 22 + 12 * math.sin(math.radians(-60)), -60),
    )
    # Chapter 7.2 forest: scattered trunks, start and goal orientations differ.
    trees = [
        (9, 4),
        (10, 13),
        (13, 8.5),
        (15, 16),
        (17, 3.5),
        (18.5, 11),
        (22, 6.5),
        (23, 15),
        (26, 10),
        (12, 1.5),
        (20, 18.5),
        (7.5, 17.5),
        (28, 4),
    ]
    write(
        "forest",
        "forest",
        "Chapter 7.2: flight in a forest with an orientation change",
        rect(0, 0, 34, 20),
        [("circle", t, 0.25) for t in trees],
        (3.5, 10, 90),
        (31, 14, 0),
    )
    # Chapter 7.2: a wall whose passage (1.8 m) is narrower than the UAV spacing (3 m).
    write(
        "narrow-wall",
        "narrow-wall",
        "Chapter 7.2: wall with a 1.8 m passage, narrower than the UAV spacing",
        rect(0, 0, 30, 16),
        [("polygon", p) for p in wall_with_gaps(14.5, 15.5, 0, 16, [(7.1, 8.9)])],
        (6, 8, 90),
        (24, 8, 90),
    )
    # Chapter 7.3.1: several narrow passages, an L-shaped block and poles.
    complex_obstacles = [("polygon", p) for p in wall_with_gaps(10, 11, 0, 24, [(18.0, 20.0)])]
    complex_obstacles += [("polygon", p) for p in wall_with_gaps(22, 23, 0, 24, [(3.0, 5.0), (12.0, 14.0)])]
    complex_obstacles += [("polygon", p) for p in wall_with_gaps(34, 35, 0, 24, [(8.0, 10.0)])]
    complex_obstacles += [("polygon", [[14, 6], [19, 6], [19, 8], [16, 8], [16, 13], [14, 13]])]
    complex_obstacles += [("circle", c, 0.2) for c in [(5, 6), (6, 16), (28, 18), (29, 6), (40, 16), (41, 5)]]
    write(
        "complex",
        "complex",
        "Chapter 7.3.1: several narrow passages, a concave block and poles",
        rect(0, 0, 46, 24),
        complex_obstacles,
        (4, 11, 90),
        (42, 11, 90),
    )
    # Chapter 7.3.2: a 4 m passage with a 90° corner and a sharp (50°) one.
    end = (20 + 14 * math.cos(math.radians(-50)), 22 + 14 * math.sin(math.radians(-50)))
    write(
        "passage-two-corners",
        "passage-two-corners",
        "Chapter 7.3.2: 4 m passage with a 90 degree and a sharp 50 degree corner",
        corridor([(0, 4), (20, 4), (20, 22), end], 4.0),
        [],
        (4, 4, 0),
        (20 + 10 * math.cos(math.radians(-50)), 22 + 10 * math.sin(math.radians(-50)), -50),
    )
    # Thesis §6.5, figure 6.3 (its drawing is lost; its text: "a corner with the acute angle. When the UAVs keep
    # ideal distance with the tensioned hinge, the angle of the corner is too acute to go through, but when the
    # UAVs get closer ... [they] can go through the corner"): a corridor turning by 140° (its walls meet at
    # 40°) so wide that the pair passes closed up to 2.6 m, not at its ideal 3 m.
    forced(
        "acute-corner",
        "Thesis figure 6.3: an acute corner (turning by 140 degrees) the pair passes only closed up (2.6 m)",
        [140.0],
        2.6,
        0,
        0,
    )
    # A hairpin: two right-angle turns the same way, the pair passing only closed up (2.6 m).
    forced(
        "hairpin",
        "A hairpin (two right-angle turns the same way) the pair passes only closed up (2.6 m)",
        [90.0, 90.0],
        2.6,
        90,
        0,
    )


if __name__ == "__main__":
    main()
