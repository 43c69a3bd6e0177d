"""The grid layer (SPEC §6): distance transforms and 8-connected grid search, computed in the Rust core.

Cells are ``(row, col)``; arrays are ``(H, W)``. Moves are 8-connected, orthogonal steps cost 1 and diagonal
ones √2, and a diagonal step needs both cells beside it free (no corner cutting). See docs/grid.md.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ParamSpec, TypeVar

import numpy as np
from numpy.typing import ArrayLike

from . import _core
from .errors import InputError
from .planparams import GUIDES as GUIDE_METHODS
from .planparams import make_params

__all__ = [
    "distance_transform",
    "astar",
    "dijkstra",
    "METHODS",
    "DistanceMap",
    "GuidePath",
    "GuideSearch",
    "Narrowest",
    "distance_map",
    "guide_search",
    "guiding_path",
    "narrowest_way",
    "needed_width",
    "passage_problem",
    "GUIDE_METHODS",
    "draw_distance_map",
    "draw_guide",
    "overlay",
    "passage_error",
    "render_map",
]

METHODS = ("exact", "chamfer3", "chamfer5")


if TYPE_CHECKING:  # matplotlib loads only where something is drawn
    from matplotlib.axes import Axes
    from matplotlib.image import AxesImage
    from matplotlib.lines import Line2D

P = ParamSpec("P")
R = TypeVar("R")


def _grid(a: ArrayLike, name: str) -> np.ndarray:
    arr = np.asarray(a)
    if arr.ndim != 2:
        raise InputError(f"{name} must be a 2-D array, got shape {arr.shape}")
    if arr.dtype != np.bool_:
        if not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.bool_)):
            raise InputError(f"{name} must be a bool array (True/False), got dtype {arr.dtype}")
        arr = arr != 0
    return np.ascontiguousarray(arr)


def _cell(c: Any, shape: tuple[int, ...], name: str) -> tuple[int, int]:
    try:
        r, k = (operator.index(v) for v in c)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a (row, col) pair of integers, got {c!r}") from None
    if not (0 <= r < shape[0] and 0 <= k < shape[1]):
        raise InputError(f"{name} cell ({r}, {k}) lies outside the {shape[0]} × {shape[1]} grid")
    return r, k


def _call(fn: Callable[P, R], *args: P.args, **kwargs: P.kwargs) -> R:
    try:
        return fn(*args, **kwargs)
    except _core.CoreInputError as err:
        raise InputError(str(err)) from None


def distance_transform(occupied: ArrayLike, method: str = "exact") -> np.ndarray:
    """Distance from every cell centre to the nearest occupied cell centre, in cells.

    ``occupied``: (H, W) bool, True = obstacle. ``method``: ``"exact"`` (exact Euclidean, a separable
    linear-time algorithm in integer arithmetic), ``"chamfer3"`` or ``"chamfer5"`` (the thesis's two-pass mask
    transform with 3×3 or 5×5 Euclidean masks: never below the exact value, at most 8.24 % / 2.75 % above it).
    Returns (H, W) float64, 0 on obstacles, ``inf`` everywhere when there is no obstacle.
    """
    if method not in METHODS:
        raise InputError(f"unknown distance transform method {method!r}; choose one of {', '.join(METHODS)}")
    occ = _grid(occupied, "occupied")
    return _call(_core.grid_distance_transform, occ, method)


def astar(free: ArrayLike, start: Any, goal: Any) -> tuple[np.ndarray, float] | None:
    """Shortest 8-connected path from ``start`` to ``goal`` (``(row, col)``) over ``free`` cells (True =
    passable), by A* with the octile heuristic. Returns ``(cells, length)``: a (K, 2) int64 array from start
    to goal inclusive and the length in cells; ``None`` when the goal is unreachable or either end is blocked.
    """
    f = _grid(free, "free")
    return _call(_core.grid_astar, f, _cell(start, f.shape, "start"), _cell(goal, f.shape, "goal"))


def dijkstra(
    free: ArrayLike, start: Any, goal: Any, weights: ArrayLike | None = None
) -> tuple[np.ndarray, float] | None:
    """Dijkstra on the same graph as :func:`astar`; without ``weights`` the same optimal length.

    ``weights``: optional (H, W) array of finite non-negative cell weights; the move from cell u to cell v
    then costs ``step · (w[u] + w[v]) / 2`` with step 1 or √2. The returned length is always the geometric
    length of the path found, in cells.
    """
    f = _grid(free, "free")
    s, g = _cell(start, f.shape, "start"), _cell(goal, f.shape, "goal")
    w = None
    if weights is not None:
        w = np.ascontiguousarray(weights, dtype=np.float64)
        if w.shape != f.shape:
            raise InputError(f"weights have shape {w.shape}, the grid {f.shape}")
    return _call(_core.grid_dijkstra, f, s, g, w)


def _text(path: Path, what: str) -> str:
    """A Moving AI file's text: ASCII in the format, UTF-8 accepted; other bytes are one-line `InputError`."""
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"{path}: not a Moving AI {what}: byte {err.start} is not UTF-8 text") from None


def read_movingai(
    map_file: str | Path, scen_file: str | Path | None = None
) -> tuple[np.ndarray, list[tuple[tuple[int, int], tuple[int, int], float]]]:
    """A Moving AI benchmark map (``.map``) and its scenarios (``.scen``, default: the map's name + ``.scen``),
    read by the core's parser: ``(free (H, W) bool, [((start row, col), (goal row, col), optimal), ...])``.
    ``.``, ``G`` and ``S`` are passable; a stored optimal length of 0 marks an unreachable query."""
    map_path = Path(map_file)
    scen_path = Path(scen_file) if scen_file is not None else map_path.with_name(map_path.name + ".scen")
    try:
        map_text, scen_text = _text(map_path, "map"), _text(scen_path, "scenario file")
    except OSError as err:
        raise InputError(f"{err.filename}: cannot read: {err.strerror or err}") from None
    free, table = _call(_core.grid_read_movingai, map_text, scen_text)
    scenarios = [((int(r[0]), int(r[1])), (int(r[2]), int(r[3])), float(r[4])) for r in table]
    return free, scenarios


# ---------------------------------------------------------------------------------------------------------
# Map-based layer: the conservative occupancy grid of a `dualcarry.maps.Map`, its distance map, and the
# guiding path of the object's centre (docs/grid.md says exactly which cells and which costs).


@dataclass(frozen=True)
class DistanceMap:
    """A map's conservative occupancy grid and exact distance map.

    ``distance[r, c]``: metres from the centre of cell (r, c) to the nearest occupied cell centre (within
    ``resolution / √2`` of the true clearance; 0 on occupied cells). Row r covers
    ``y0 + r·res .. y0 + (r+1)·res`` (rows grow with y, so plot with ``origin="lower"``); the grid has one
    ring of occupied cells around the border's bounding box.
    """

    occupied: np.ndarray
    distance: np.ndarray
    origin: tuple[float, float]
    resolution: float
    #: The grid's rotation about ``origin`` (radians): an occupancy-grid map's yaw, else 0.
    yaw: float = 0.0

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` for matplotlib's ``imshow(..., extent=..., origin="lower")``."""
        h, w = self.distance.shape
        x0, y0 = self.origin
        return (x0, x0 + w * self.resolution, y0, y0 + h * self.resolution)

    def cell_centres(self, cells: ArrayLike) -> np.ndarray:
        """World coordinates (K, 2) of the centres of (K, 2) ``(row, col)`` cells."""
        cells = np.asarray(cells, dtype=float).reshape(-1, 2)
        x0, y0 = self.origin
        u, v = (cells[:, 1] + 0.5) * self.resolution, (cells[:, 0] + 0.5) * self.resolution
        if self.yaw == 0.0:
            return np.column_stack([x0 + u, y0 + v])
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.column_stack([x0 + c * u - s * v, y0 + s * u + c * v])


@dataclass(frozen=True)
class Narrowest:
    """The narrowest place of a way: ``point`` (x, y), its exact ``clearance`` (m), ``width`` = 2 · clearance
    (the free disc centred there: the gap's width where the way passes its middle), and ``needed_width``, the
    narrowest gap the pair can pass at all (turned in line with its motion: the larger of 2 · uav_radius and
    object_width, ``set_by`` which). ``passable`` is the verdict: False when the pair cannot pass there (the grid
    shows it certainly too narrow, or its exact width is less than ``needed_width``; docs/grid.md)."""

    point: tuple[float, float]
    clearance: float
    width: float
    needed_width: float
    passable: bool
    set_by: str = "uav_radius"

    @classmethod
    def from_core(cls, d: dict[str, Any]) -> Narrowest:
        x, y = d["point"]
        return cls(
            (float(x), float(y)),
            float(d["clearance"]),
            float(d["width"]),
            float(d["needed_width"]),
            bool(d["passable"]),
            str(d["set_by"]),
        )

    def describe(self, m: Any = None) -> str:
        """``0.50 m wide at (20.00, 10.00), the pair needs 0.80 m (2 × uav_radius 0.4)``."""
        why = ""
        f = getattr(m, "formation", None)
        if f is not None:  # which term of needed_width it is
            by_uavs = self.set_by == "uav_radius"
            why = f" (2 × uav_radius {f.uav_radius:g})" if by_uavs else f" (object_width {f.object_width:g})"
        x, y = self.point
        return f"{self.width:.2f} m wide at ({x:.2f}, {y:.2f}), the pair needs {self.needed_width:.2f} m{why}"


@dataclass(frozen=True)
class GuidePath:
    """The guiding path of the object's centre.

    ``cells`` (K, 2) grid cells from start to goal; ``points`` (K, 2) world coordinates: the exact start, the
    inner cell centres, the exact goal (2 points when start and goal share a cell); ``length`` of that
    polyline in metres; ``min_clearance``: the smallest distance-map value on the path's cells (metres);
    ``narrowest_point``: where that is (`narrowest_place` measures the way there).
    """

    method: str
    resolution: float
    cells: np.ndarray
    points: np.ndarray
    length: float
    min_clearance: float
    narrowest_point: tuple[float, float] | None = None


@dataclass(frozen=True)
class GuideSearch:
    """What the guide search found: ``path`` (None when there is no guide) and, without a guide, ``narrowest``:
    the narrowest place of the widest way from start to goal (None when nothing connects them);
    ``prepare_time``: seconds of the search (Table 6.1's prepare time)."""

    path: GuidePath | None
    narrowest: Narrowest | None
    prepare_time: float

    def why_none(self, m: Any = None, resolution: float | None = None) -> str:
        """Why there is no guide, in one sentence."""
        n = self.narrowest
        problem = passage_problem(m, n)
        if problem is not None:
            return f"no guiding path: {problem}"
        assert n is not None
        at = f" at guide_resolution {resolution:g} m" if resolution is not None else ""
        return (
            f"no guiding path{at}: the grid closes the narrowest place of the widest way ({n.describe(m)}); "
            "a finer guide_resolution may find it"
        )


def _world(m: Any) -> _core.World:
    world = getattr(m, "exact_world", None)  # the geometry as it is (SPEC §1), not the clearance margin's
    if not isinstance(world, _core.World):
        world = getattr(m, "world", None)
    if not isinstance(world, _core.World):
        raise InputError(f"expected a dualcarry.maps.Map (with a .world), got {type(m).__name__}")
    return world


def _resolution(resolution: Any) -> float:
    try:
        res = float(resolution)
    except (TypeError, ValueError):
        raise InputError(f"resolution must be a number of metres, got {resolution!r}") from None
    if not (np.isfinite(res) and res > 0):
        raise InputError(f"resolution must be a positive number of metres, got {resolution!r}")
    return res


def _grid_resolution(world: Any, res: float) -> tuple[float, float]:
    """(resolution, yaw) the grid layer works at: an occupancy-grid map's own grid, else the one asked for."""
    frame = world.grid_frame
    return (float(frame[2]), float(frame[3][2])) if frame is not None else (res, 0.0)


def distance_map(m: Any, resolution: float | None = None) -> DistanceMap:
    """The conservative occupancy grid of map ``m`` at ``resolution`` metres (default: the guide's,
    `PlanParams().guide_resolution`) and its exact distance map. An occupancy-grid map uses its own grid at its
    own resolution (and yaw) whatever ``resolution`` says."""
    res = _resolution(_core.PlanParams().guide_resolution if resolution is None else resolution)
    world = _world(m)
    occ, dist, origin = _call(_core.grid_world_distance_map, world, res)
    res, yaw = _grid_resolution(world, res)
    return DistanceMap(
        occupied=occ, distance=dist, origin=(float(origin[0]), float(origin[1])), resolution=res, yaw=yaw
    )


def _point(p: Any, default: Any, name: str) -> tuple[float, float]:
    if p is None:
        return (float(default.x), float(default.y))
    arr = np.asarray(p, dtype=float).reshape(-1)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be a finite (x, y) pair, got {p!r}")
    return (float(arr[0]), float(arr[1]))


def guide_search(
    m: Any,
    params: _core.PlanParams | None = None,
    *,
    method: str | None = None,
    resolution: float | None = None,
    start: Any = None,
    goal: Any = None,
) -> GuideSearch:
    """The guiding path of the object's centre on map ``m`` (thesis §6.2), as `plan` follows it and
    `dualcarry map show --guide` draws it: one core function, one set of defaults.

    ``params``: a `PlanParams` whose ``guide`` and ``guide_resolution`` are used (default: `PlanParams()`);
    ``method`` (``"astar"``: the shortest path through the cells where the pair, turned in line with its motion,
    has the clearance it needs; ``"dijkstra"``: the widest path, clearance-weighted) and ``resolution`` change
    them. ``start``, ``goal``: (x, y) of the object's centre, the map's start and goal by default. There is no
    guide when the grid has no way or the pair certainly cannot pass the widest one (docs/grid.md).
    """
    changes = {k: v for k, v in {"guide": method, "guide_resolution": resolution}.items() if v is not None}
    p = make_params(params, **changes)
    world = _world(m)
    s = _point(start, getattr(m, "start", None), "start")
    g = _point(goal, getattr(m, "goal", None), "goal")
    out = _call(_core.guiding_path, world, s, g, p)
    narrowest = None if out["narrowest"] is None else Narrowest.from_core(out["narrowest"])
    path = None
    if out["points"] is not None:
        path = GuidePath(
            method=p.guide.value,
            resolution=_grid_resolution(world, p.guide_resolution)[0],
            cells=out["cells"],
            points=out["points"],
            length=float(out["length"]),
            min_clearance=float(out["min_clearance"]),
            narrowest_point=(float(out["narrowest_point"][0]), float(out["narrowest_point"][1])),
        )
    return GuideSearch(path=path, narrowest=narrowest, prepare_time=float(out["prepare_time"]))


def guiding_path(
    m: Any, method: str | None = None, resolution: float | None = None, start: Any = None, goal: Any = None
) -> GuidePath | None:
    """`guide_search`'s path alone (None when there is none); the defaults are the planner's."""
    return guide_search(m, method=method, resolution=resolution, start=start, goal=goal).path


def narrowest_place(m: Any, point: Any) -> Narrowest:
    """The way's narrowest place at ``point`` (a guide's ``narrowest_point``): the middle of the free space
    across the way there, its width and the width the pair needs."""
    return Narrowest.from_core(_call(_core.narrowest_place, _world(m), _point(point, None, "point")))


def narrowest_way(m: Any, start: Any = None, goal: Any = None, resolution: float | None = None) -> Narrowest | None:
    """Whether the pair can pass from start to goal on map ``m``: the narrowest place of the widest way, measured
    exactly, ``.passable`` the verdict (the one rule of `map check`, the guide and a failed plan's diagnosis;
    docs/grid.md "Can the pair pass at all?"). None when nothing connects them. ``resolution``: the guide grid
    tried first (default: the planner's ``guide_resolution``); the 0.05 m check grid decides what it does not."""
    s = _point(start, getattr(m, "start", None), "start")
    g = _point(goal, getattr(m, "goal", None), "goal")
    res = _resolution(_core.PlanParams().guide_resolution if resolution is None else resolution)
    found = _call(_core.narrowest_way, _world(m), s, g, res)
    return None if found is None else Narrowest.from_core(found)


def passage_problem(m: Any, n: Narrowest | None) -> str | None:
    """What `narrowest_way`'s answer ``n`` on map ``m`` says is wrong, in the words `map check`, `plan` and the guide
    share: nothing connects start and goal, or the pair cannot pass the widest way (where, how wide, what it needs);
    None when the pair can pass."""
    if n is None:
        return "nothing connects start and goal"
    if not n.passable:
        return f"the pair cannot pass from start to goal: the widest way is {n.describe(m)}"
    return None


def needed_width(uav_radius: float, object_width: float) -> float:
    """The narrowest gap a pair with these UAVs and object can pass at all, m (the core's one formula:
    max(2 · uav_radius, object_width), the pair turned in line with its motion)."""
    return float(_core.needed_width(float(uav_radius), float(object_width))[0])


def draw_distance_map(
    ax: Axes, dm: DistanceMap, cmap: str = "viridis", alpha: float = 0.75, colorbar: bool = True
) -> AxesImage:
    """Draw the distance map under the map's outlines (occupied cells blank); returns the image."""
    data = np.ma.masked_where(dm.occupied, dm.distance)
    img = ax.imshow(data, origin="lower", extent=dm.extent, cmap=cmap, alpha=alpha, interpolation="nearest", zorder=0)
    if dm.yaw:
        from matplotlib.transforms import Affine2D

        img.set_transform(Affine2D().rotate_around(dm.origin[0], dm.origin[1], dm.yaw) + ax.transData)
    if colorbar:  # below the map: the legend sits to its right
        ax.figure.colorbar(
            img, ax=ax, orientation="horizontal", shrink=0.6, pad=0.1, label="distance to nearest obstacle [m]"
        )
    return img


def draw_guide(ax: Axes, guide: GuidePath, color: str | None = None, label: str | None = None) -> Line2D:
    """Draw a guiding path as a line through its points."""
    from .plotstyle import GUIDE_COLOR

    color = color or GUIDE_COLOR
    label = label or (f"guide ({guide.method}): {guide.length:.1f} m, min clearance {guide.min_clearance:.2f} m")
    (line,) = ax.plot(guide.points[:, 0], guide.points[:, 1], color=color, linewidth=1.8, label=label, zorder=5)
    return line


def overlay(
    ax: Axes, m: Any, distance: bool = False, guide: str | None = None, resolution: float | None = None
) -> GuidePath | None:
    """The hook for ``dualcarry map show --distance --guide astar|dijkstra``: on an axis already showing map
    ``m`` (``dualcarry.maps.plot.map_figure``), draw its distance map and/or guiding path, at ``resolution``
    (default: the planner's guide resolution, so the guide drawn is the one `plan` follows). Returns the guide
    drawn (None when none was asked for); raises JobFailed, saying why, when a guide was asked for and none
    exists.
    """
    from .errors import JobFailed

    if distance:
        draw_distance_map(ax, distance_map(m, resolution))
    if guide is None:
        return None
    found = guide_search(m, method=guide, resolution=resolution)
    path = found.path
    if path is None:
        res = _core.PlanParams().guide_resolution if resolution is None else resolution
        raise JobFailed(f"map {getattr(m, 'name', '?')}: {found.why_none(m, res)}")
    draw_guide(ax, path)
    return path


def render_map(
    m: Any, output: str | Path, distance: bool = False, guide: str | None = None, resolution: float | None = None
) -> Path:
    """`dualcarry map show`: the map with start and goal, optionally over its distance map and with a
    guiding path (`guide` "astar" or "dijkstra"), as a PNG."""
    import matplotlib.pyplot as plt

    from .maps.plot import map_figure, map_legend, save_figure

    fig, ax = map_figure(m)
    try:
        overlay(ax, m, distance=distance, guide=guide, resolution=resolution)
    except BaseException:
        plt.close(fig)
        raise
    map_legend(ax)
    return save_figure(fig, output)


def passage_error(m: Any) -> tuple[str | None, dict[str, Any] | None]:
    """`map check`'s passage check, the planner's rule (`narrowest_way` at the planner's default guide
    resolution): the error when the pair cannot get from start to goal (nothing connects them, or the widest way is
    narrower than the pair needs), None when it can; and the narrowest place found, for the report."""
    from dataclasses import asdict

    n = narrowest_way(m)
    problem = passage_problem(m, n)
    place = None if n is None else {**asdict(n), "point": list(n.point)}
    return (None if problem is None else f"{m.file or m.name}: {problem}"), place
