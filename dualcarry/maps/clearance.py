"""The clearance margin a map's pair keeps (the map's ``flight.clearance_margin``; docs/maps.md, "Clearance margin").

Planning, smoothing, blending and timing check the pair on the map's **margin world** (`Map.world`): the core's
world keeping ``margin + CHORD_ALLOWANCE`` metres between every part of the pair and every obstacle or border edge
(`World.with_margin`, `rust/world/margin.rs`), less only at the **narrowed places** the map demands. The exported
samples and the straight lines between them (what a tracker flies) are then checked on the **chord world**
(`Map.chord_world`), keeping the margin itself: the allowance is what the chords between samples may cut off the
curve.

Where the map has no room for the margin (`narrowed_places`): at a start or goal nearer than it to an obstacle, and
at every narrow place of the way the guide takes (`_core.guiding_path`, measured across by
`_core.narrowest_place`) whose width leaves the pair less than the margin each side. Each becomes a zone: within
``radius`` of the place (measured to the pair's UAV-to-UAV segment) the margin is ``KEEP`` of the room there, and it
rises at `_core.World`'s zone slope beyond.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core

#: Metres the curve keeps beyond the margin, so that the straight lines between samples keep the margin (the
#: core's one definition, `rust/world/margin.rs`).
CHORD_ALLOWANCE: float = _core.CHORD_ALLOWANCE
#: The share of a narrow place's room (its width less the pair's, per side) that the margin keeps there: the rest
#: is the planner's tolerance to pass.
KEEP = 0.5
#: Metres between the guide's points at which the way is measured across.
STEP = 0.25
#: Narrowed places nearer than this to each other are one (the smaller margin kept).
MERGE = 0.1


@dataclass(frozen=True)
class Narrowed:
    """A place where the map has no room for the margin: its point, the zone's radius, the margin the curve keeps
    there and the margin the exported samples and the lines between them keep (``curve − CHORD_ALLOWANCE``, at
    least 0)."""

    x: float
    y: float
    radius: float
    curve_margin: float

    @property
    def margin(self) -> float:
        return max(0.0, self.curve_margin - CHORD_ALLOWANCE)


def narrowed_places(
    world: _core.World,
    start: np.ndarray,
    goal: np.ndarray,
    uav_radius: float,
    object_width: float,
    margin: float,
) -> list[Narrowed]:
    """The places of ``world`` (the exact one) where the pair cannot keep ``margin`` (+ the allowance) on its way from
    configuration ``start`` to ``goal``; none when the margin is 0 (nothing is asked beyond SPEC §1)."""
    if margin <= 0:
        return []
    want = margin + CHORD_ALLOWANCE
    radius = uav_radius + want
    found: list[Narrowed] = []
    ends = np.vstack([start, goal])
    for q, room in zip(ends, world.pair_distance(ends), strict=True):
        if room < want:
            found.append(Narrowed(float(q[0] + q[2]) / 2, float(q[1] + q[3]) / 2, radius, KEEP * float(room)))
    half = _core.needed_width(uav_radius, object_width)[0] / 2
    centre = [(float(q[0] + q[2]) / 2, float(q[1] + q[3]) / 2) for q in ends]
    guide = _core.guiding_path(world, centre[0], centre[1], _core.PlanParams())
    points = guide.get("points")
    if points is not None and len(points) > 1:
        for p in _resampled(np.asarray(points, dtype=np.float64), STEP):
            place = _core.narrowest_place(world, (float(p[0]), float(p[1])))
            room = float(place["clearance"]) - half
            if room < want:
                x, y = place["point"]
                found.append(Narrowed(float(x), float(y), radius, KEEP * max(0.0, room)))
    return _merged(found)


def _resampled(points: np.ndarray, step: float) -> np.ndarray:
    """Points every ``step`` metres along the polyline ``points`` (its ends included)."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    at = np.append(np.arange(0.0, s[-1], step), s[-1])
    return np.column_stack([np.interp(at, s, points[:, 0]), np.interp(at, s, points[:, 1])])


def _merged(places: list[Narrowed], near: float = MERGE, radius: float = 0.0) -> list[Narrowed]:
    """Places nearer than ``near`` to a kept one fold into it, the smaller margin kept, its radius at least
    ``radius``; in the order found."""
    kept: list[Narrowed] = []
    for p in places:
        for i, k in enumerate(kept):
            if np.hypot(p.x - k.x, p.y - k.y) < near:
                if p.curve_margin < k.curve_margin or k.radius < radius:
                    margin = min(k.curve_margin, p.curve_margin)
                    kept[i] = Narrowed(k.x, k.y, max(k.radius, p.radius, radius), margin)
                break
        else:
            kept.append(p)
    return kept


#: Metres between the configurations at which a raw path's clearance is measured (`path_places`).
PATH_STEP = 0.01
#: Samples either way over which a raw path's smallest room is taken (`path_places`).
PATH_WINDOW = 3
#: Metres of room below which a raw path is taken to touch (`path_places`: the curve keeps nothing there).
PATH_CONTACT = 1e-3
#: Places of a raw path nearer than this to each other are one (`path_places`); a place's zone reaches this much
#: farther than the configurations it stands for.
PATH_MERGE = 0.05


def path_places(world: _core.World, path: np.ndarray) -> list[Narrowed]:
    """The places where the raw ``path`` ((K, 4) nodes, flown as straight body motions on the exact ``world``)
    keeps less than twice `CHORD_ALLOWANCE`: on a map without a margin (SPEC §1's exact world, which the planner
    searches) the curve keeps the allowance everywhere but there, and there `KEEP` of what the raw path keeps
    (never more than the allowance), so that the raw path itself is a way on the curve's world. Each place is the
    point of the pair's UAV-to-UAV segment nearest an obstacle at such a configuration, its zone reaching
    `PATH_MERGE` beyond it (nearer places merged, the smallest margin kept)."""
    curve = _core.BodyCurve.of_path(world, np.ascontiguousarray(path, dtype=np.float64))
    span = float(curve.span)
    s = np.unique(np.concatenate([np.arange(0.0, span, PATH_STEP), np.cumsum(curve.spans), [0.0, span]]))
    s = s[s <= span]
    q = np.asarray(curve.sample(s))
    room = np.asarray(world.pair_distance(q))
    low = np.flatnonzero(room < 2 * CHORD_ALLOWANCE)
    if not len(low):
        return []
    # the smallest room within `PATH_WINDOW` samples either way: the raw path between samples may pass nearer
    padded = np.pad(room, PATH_WINDOW, mode="edge")
    window = np.min([padded[i : i + len(room)] for i in range(2 * PATH_WINDOW + 1)], axis=0)
    t = np.linspace(0.0, 1.0, 11)
    found = []
    for k in low:
        a, b = q[k, :2], q[k, 2:]
        points = a + t[:, None] * (b - a)
        x, y = points[int(np.argmin(np.asarray(world.clearance(points))))]
        keep = min(CHORD_ALLOWANCE, KEEP * float(window[k])) if window[k] >= PATH_CONTACT else 0.0
        found.append(Narrowed(float(x), float(y), PATH_MERGE, keep + CHORD_ALLOWANCE))
    # a merged place's zone covers the places folded into it, and the motion between two samples
    return _merged(found, PATH_MERGE, 2 * (PATH_MERGE + PATH_STEP))


def path_worlds(world: _core.World, places: list[Narrowed]) -> tuple[_core.World, _core.World]:
    """The worlds of a map without a margin for the curve made from a raw path (`Map.along`): the curve keeps the
    chord allowance except at the path's tight ``places`` (`path_places`); the samples and the lines between them
    are checked for contact on the exact ``world``."""
    zones = [(p.x, p.y, p.radius, p.curve_margin - CHORD_ALLOWANCE) for p in places]
    return world.with_margin(CHORD_ALLOWANCE, zones), world


def allowance_worlds(world: _core.World) -> tuple[_core.World, _core.World]:
    """The worlds of a map whose margin is given up but not the chord allowance: the curve keeps the allowance, the
    samples and the lines between them are checked for contact (`Map.relaxed`)."""
    return world.with_margin(CHORD_ALLOWANCE), world


def margin_worlds(world: _core.World, places: list[Narrowed], margin: float) -> tuple[_core.World, _core.World]:
    """The margin world (the curve's: ``margin + CHORD_ALLOWANCE``) and the chord world (the margin) of ``world``;
    with margin 0 both are ``world`` itself (the plans of a map without a margin are those of SPEC §1)."""
    if margin <= 0:
        return world, world
    curve = world.with_margin(margin + CHORD_ALLOWANCE, [(p.x, p.y, p.radius, p.curve_margin) for p in places])
    chord = world.with_margin(margin, [(p.x, p.y, p.radius, p.margin) for p in places])
    return curve, chord
