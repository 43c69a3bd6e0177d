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

#: Metres the curve keeps beyond the margin, so that the straight lines between samples keep the margin: a chord
#: between samples 0.2 s apart at 1 m/s cuts at most a few millimetres off the curve (measured: 8.7 mm at most
#: on the shipped and held-out maps without a margin).
CHORD_ALLOWANCE = 0.01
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


def _merged(places: list[Narrowed]) -> list[Narrowed]:
    """Places nearer than `MERGE` to a kept one fold into it, the smaller margin kept; in the order found."""
    kept: list[Narrowed] = []
    for p in places:
        for i, k in enumerate(kept):
            if np.hypot(p.x - k.x, p.y - k.y) < MERGE:
                if p.curve_margin < k.curve_margin:
                    kept[i] = Narrowed(k.x, k.y, max(k.radius, p.radius), p.curve_margin)
                break
        else:
            kept.append(p)
    return kept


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
