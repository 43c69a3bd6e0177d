"""The map as Python sees it: plain validated values plus the Rust collision world (SPEC §1, §6)."""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from .clearance import (
    CHORD_ALLOWANCE,
    Narrowed,
    allowance_worlds,
    margin_worlds,
    narrowed_places,
    path_places,
    path_worlds,
)
from .occupancy import OccupancyGrid


@dataclass(frozen=True)
class Polygon:
    points: np.ndarray  # (K, 2), as written in the file
    line: int = 0  # the YAML line the obstacle starts on (1-based), for messages


@dataclass(frozen=True)
class Circle:
    center: np.ndarray  # (2,)
    radius: float
    line: int = 0


@dataclass(frozen=True)
class Formation:
    ideal_distance: float
    min_distance: float
    max_distance: float
    uav_radius: float
    object_width: float


@dataclass(frozen=True)
class Pose:
    """The object's centre and the direction from UAV1 to UAV2."""

    x: float
    y: float
    yaw_deg: float


@dataclass(frozen=True)
class Flight:
    altitude: float = 2.5
    max_speed: float = 1.0
    max_acceleration: float = 1.0
    dt: float = 0.2
    #: Metres every part of the pair keeps from every obstacle and the border wherever the map has room
    #: (docs/maps.md, "Clearance margin"); 0 allowed.
    clearance_margin: float = 0.1


def pair_config(pose: Pose, distance: float) -> np.ndarray:
    """The configuration (x1, y1, x2, y2) of a pair centred on `pose` with its UAVs `distance` apart: UAV1
    behind, UAV2 ahead along yaw (the core's body -> configuration rule, `_core.body_configs`)."""
    body = np.array([[pose.x, pose.y, np.radians(pose.yaw_deg), distance]], dtype=np.float64)
    config: np.ndarray = _core.body_configs(body)[0]
    return config


def as_rows(array: ArrayLike, columns: int, name: str) -> np.ndarray:
    """A C-contiguous float64 (N, columns) view of `array`; one row is accepted as shape (columns,)."""
    out = np.ascontiguousarray(array, dtype=np.float64)
    if out.ndim == 1 and out.shape[0] == columns:
        out = out.reshape(1, columns)
    if out.ndim != 2 or out.shape[1] != columns:
        raise ValueError(f"{name} must have shape (N, {columns}), got {np.shape(array)}")
    return out


class Map:
    """A validated map and its collision world. Build it with `dualcarry.load_map`."""

    def __init__(
        self,
        *,
        name: str,
        description: str,
        file: Path | None,
        sha256: str | Callable[[], str],
        border: np.ndarray,
        obstacles: list[Polygon | Circle],
        formation: Formation,
        start: Pose,
        goal: Pose,
        flight: Flight,
        occupancy: OccupancyGrid | None = None,
        object: dict[str, float] | None = None,
    ) -> None:
        self.name = name
        self.description = description
        self.file = file
        self._sha256 = sha256
        self.border = border
        self.obstacles = obstacles
        self.formation = formation
        self.start = start
        self.goal = goal
        self.flight = flight
        #: The occupancy grid of a grid map (its obstacles and border), None for polygon maps.
        self.occupancy = occupancy
        #: The map's `object:` block as given (mass, length, string_length; absent keys absent), None without one:
        #: what `dualcarry simulate` flies (`simulation.ObjectParams.of_map`; the rest derived from the formation).
        self.object = object
        f = formation
        polygons = [(i, o.points.tolist()) for i, o in enumerate(obstacles) if isinstance(o, Polygon)]
        circles = [(i, tuple(o.center.tolist()), o.radius) for i, o in enumerate(obstacles) if isinstance(o, Circle)]
        values = (f.ideal_distance, f.min_distance, f.max_distance, f.uav_radius, f.object_width)
        #: The map's world as SPEC §1 has it (no margin): explanations, measures (clearances, figures).
        self.exact_world: _core.World
        if occupancy is None:
            self.exact_world = _core.World(border.tolist(), polygons, circles, values)
        else:
            self.exact_world = _core.World.from_grid(
                np.ascontiguousarray(occupancy.blocked),
                occupancy.resolution,
                occupancy.origin,
                polygons=polygons,
                circles=circles,
                formation=values,
            )

    @cached_property
    def narrowed(self) -> list[Narrowed]:
        """The places where the map has no room for the clearance margin (`clearance.narrowed_places`)."""
        f = self.formation
        return narrowed_places(
            self.exact_world,
            self.start_config,
            self.goal_config,
            f.uav_radius,
            f.object_width,
            self.flight.clearance_margin,
        )

    @cached_property
    def _margin_worlds(self) -> tuple[_core.World, _core.World]:
        return margin_worlds(self.exact_world, self.narrowed, self.flight.clearance_margin)

    #: Whether the margin is given up along the whole way (`relaxed`): the planner found no way keeping it.
    margin_relaxed: bool = False

    #: Whether the chord allowance is given up too (`relaxed`, the last resort).
    allowance_relaxed: bool = False

    def with_clearance_margin(self, margin: float) -> Map:
        """This map asking for ``margin`` metres of clearance instead of its own ``flight.clearance_margin`` (a copy;
        0: SPEC §1's exact world, as the thesis planned). Used by `bench`, whose Table 6.1 is the thesis's problem."""
        if not margin >= 0:
            raise ValueError(f"a clearance margin is a distance of 0 m or more, not {margin}")
        other = copy.copy(self)
        other.flight = replace(self.flight, clearance_margin=float(margin))
        other.allowance_along = False
        other._shortcut_world = None
        for cached in ("narrowed", "_margin_worlds"):
            other.__dict__.pop(cached, None)
        return other

    def relaxed(self) -> Map | None:
        """This map with its margin given up along the whole way, for a plan that found no way keeping it where the
        narrowed places allow (a passage the width rule does not see, such as a turn only the closed-up pair
        makes); the plan then reports where its trajectory keeps less. First the chord allowance is still kept; the
        map relaxed once more gives it up too (the exact world; the lines between samples are then not checked). A
        copy, so that this map's later plans are not changed by an earlier one; None when there is nothing left to
        give up (or nothing was asked: margin 0)."""
        if self.allowance_relaxed or self.flight.clearance_margin <= 0:
            return None
        other = copy.copy(self)
        if self.margin_relaxed:
            other.allowance_relaxed = True
            other.__dict__["_margin_worlds"] = (self.exact_world, self.exact_world)
        else:
            other.__dict__["_margin_worlds"] = allowance_worlds(self.exact_world)
        other.margin_relaxed = True
        return other

    #: Whether the curve keeps the chord allowance along a raw path on a map without a margin (`along`).
    allowance_along: bool = False

    #: The world the smoothing's shortcuts must be ways on, when not `world` (`along` with ``strict``).
    _shortcut_world: _core.World | None = None

    def along(self, path: np.ndarray, *, strict: bool = False) -> Map | None:
        """On a map without a clearance margin (0: the planner searches SPEC §1's exact world), this map for the
        curve made from the raw ``path``: smoothing, blending and timing keep the chord allowance wherever the raw
        path does (`clearance.path_places`), and the exported samples and the lines between them are checked for
        contact (`keeps_chords`). With ``strict`` the smoothing's shortcuts keep the whole allowance
        (`shortcut_world`): where the raw path passes closer, its stretch stays as it is. A copy; None with a
        margin (its worlds keep the allowance already) or when the raw path is no way on the exact world."""
        if self.flight.clearance_margin > 0 or self.margin_relaxed:
            return None
        try:
            places = path_places(self.exact_world, np.asarray(path, dtype=np.float64))
        except _core.CoreJobFailed:
            return None
        other = copy.copy(self)
        other.__dict__["_margin_worlds"] = path_worlds(self.exact_world, places)
        other.allowance_along = True
        if strict:
            other._shortcut_world = self.exact_world.with_margin(CHORD_ALLOWANCE)
        return other

    @property
    def shortcut_world(self) -> _core.World:
        """The world a shortcut of the smoothing must be a way on: `world`, except along a raw path with strict
        shortcuts (`along`), the exact world keeping the whole chord allowance."""
        return self.world if self._shortcut_world is None else self._shortcut_world

    @property
    def world(self) -> _core.World:
        """The world planning, smoothing, blending and timing check the pair on: the exact world keeping the
        clearance margin and its chord allowance, narrowed where the map demands (`dualcarry.maps.clearance`)."""
        return self._margin_worlds[0]

    @property
    def keeps_chords(self) -> bool:
        """Whether the exported samples and the straight lines between them are checked (`chord_world`): when the
        map asks for a margin and its plan did not give up the chord allowance, or, on a map without a margin, for
        the curve made along a raw path (`along`: checked for contact). A map without a margin whose raw path
        leaves no room for the allowance is planned as SPEC §1 asks, its lines between samples not checked."""
        return (self.flight.clearance_margin > 0 and not self.allowance_relaxed) or self.allowance_along

    @property
    def chord_world(self) -> _core.World:
        """The world keeping the clearance margin itself (narrowed likewise): what the exported samples and the
        straight lines between them are checked on."""
        return self._margin_worlds[1]

    @property
    def start_config(self) -> np.ndarray:
        return pair_config(self.start, self.formation.ideal_distance)

    @property
    def goal_config(self) -> np.ndarray:
        return pair_config(self.goal, self.formation.ideal_distance)

    @property
    def sha256(self) -> str:
        """The map's identity (its file's sha256; an occupancy map's grid YAML and image too), which a plan
        records: worked out on first use from what the loader gave, so that commands that never need it (`map
        check`) do not load hashlib's OpenSSL."""
        if callable(self._sha256):
            self._sha256 = self._sha256()
        return self._sha256

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self.exact_world.bounds

    def feasible(self, q: ArrayLike) -> np.ndarray:
        """(N, 4) configurations (x1, y1, x2, y2) -> (N,) bool, SPEC §1 (no margin; `world` keeps the map's)."""
        return self.exact_world.feasible(as_rows(q, 4, "q"))

    def motion_feasible(self, a: ArrayLike, b: ArrayLike) -> np.ndarray:
        """(N, 4), (N, 4) -> (N,) bool: each straight motion a[i] -> b[i], checked continuously."""
        return self.exact_world.motion_feasible(as_rows(a, 4, "a"), as_rows(b, 4, "b"))

    def bezier_motion_feasible(self, start: ArrayLike, control: ArrayLike, end: ArrayLike) -> np.ndarray:
        """(N, 4) x 3 -> (N,) bool: each quadratic Bézier motion of the pair (start, control point, end in
        configuration space), checked continuously like `motion_feasible`."""
        return self.exact_world.bezier_motion_feasible(
            as_rows(start, 4, "start"), as_rows(control, 4, "control"), as_rows(end, 4, "end")
        )

    def body_motion_feasible(self, start: ArrayLike, control: ArrayLike, end: ArrayLike) -> np.ndarray:
        """(N, 4) x 3 -> (N,) bool: each motion of the pair along a quadratic Bézier in body coordinates
        (cx, cy, θ, d: the object's centre, heading UAV1 → UAV2 and UAV distance; `dualcarry.trajectories.body`),
        checked continuously like `motion_feasible`."""
        return self.exact_world.body_motion_feasible(
            as_rows(start, 4, "start"), as_rows(control, 4, "control"), as_rows(end, 4, "end")
        )

    def bezier_distance_range(self, start: ArrayLike, control: ArrayLike, end: ArrayLike) -> np.ndarray:
        """(N, 4) x 3 -> (N, 2): the exact smallest and largest UAV distance along each quadratic Bézier motion."""
        return self.exact_world.bezier_distance_range(
            as_rows(start, 4, "start"), as_rows(control, 4, "control"), as_rows(end, 4, "end")
        )

    def pair_distance(self, q: ArrayLike) -> np.ndarray:
        """(N, 4) configurations -> (N,) exact metres from the pair (discs and object) to the nearest obstacle or
        border edge; 0 where a part touches one."""
        return self.exact_world.pair_distance(as_rows(q, 4, "q"))

    def clearance(self, p: ArrayLike) -> np.ndarray:
        """(N, 2) points -> (N,) metres to the nearest obstacle or border; 0 inside obstacles or outside."""
        return self.exact_world.clearance(as_rows(p, 2, "p"))

    def explain(self, q: ArrayLike) -> str | None:
        """Why configuration q (4,) is infeasible, in words; None when it is feasible."""
        x1, y1, x2, y2 = (float(v) for v in np.asarray(q, dtype=float).reshape(4))
        why = self.exact_world.explain((x1, y1, x2, y2))
        if why is None:
            return None
        kind, part, obstacle, distance = why
        f = self.formation
        if kind == "too_close":
            return f"the UAVs are {distance:.3f} m apart, closer than min_distance {f.min_distance:g}"
        if kind == "too_far":
            return f"the UAVs are {distance:.3f} m apart, farther than max_distance {f.max_distance:g}"
        if kind == "outside_border":
            return f"{part} is not inside the border"
        assert obstacle is not None  # a collision names its obstacle
        if kind == "occupied_cells" and self.occupancy is not None:
            row, col, rows, cols = (int(v) for v in self.exact_world.cell_rectangles()[obstacle])
            x0, y0, x1, y1 = self.occupancy.pixel_box(row, col, rows, cols)
            return (
                f"{part} touches occupied cells of {self.occupancy.params.image.name} "
                f"(pixels x {x0}..{x1}, y {y0}..{y1} from the image's top left)"
            )
        where = self.obstacles[obstacle]
        return f"{part} touches obstacles[{obstacle}] (line {where.line})"

    def free_area(self, resolution: float = 0.05) -> float:
        """Area inside the border not covered by obstacles (m²), counted on a grid of cell centres ``resolution``
        apart: the cells whose centre has a positive clearance. Counted in the core, coarse to fine
        (`World::free_cells`: a block of cells far enough from every edge is free as a whole); the count is the fine
        grid's."""
        xmin, ymin, xmax, ymax = self.bounds
        xs = np.arange(xmin + resolution / 2, xmax, resolution)  # the fine grid's cell centres
        ys = np.arange(ymin + resolution / 2, ymax, resolution)
        free = self.exact_world.free_cells(xs, ys, (xmin, ymin), resolution)
        return float(free) * resolution * resolution

    def __repr__(self) -> str:
        grid = f", occupancy {self.occupancy.params.image.name}" if self.occupancy is not None else ""
        return f"Map({self.name!r}, {len(self.obstacles)} obstacles{grid})"
