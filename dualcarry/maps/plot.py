"""Drawing maps and the carrying pair with matplotlib (Agg: no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.artist import Artist  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.legend import Legend  # noqa: E402
from matplotlib.patches import Circle as CirclePatch  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402
from numpy.typing import ArrayLike  # noqa: E402

from ..fileio import atomic_write  # noqa: E402
from ..plotstyle import (  # noqa: E402
    GOAL_COLOR,
    OBSTACLE_EDGE,
    OBSTACLE_FACE,
    OCCUPIED_SHADE,
    START_COLOR,
    UNKNOWN_COLOR,
    legend_outside,
    pair_legend_handles,
)
from .model import Circle, Map  # noqa: E402
from .occupancy import OccupancyGrid  # noqa: E402


def draw_occupancy(ax: Axes, grid: OccupancyGrid) -> None:
    """An occupancy grid as map_server's values: free white, occupied cells grey (`plotstyle.OCCUPIED_SHADE`),
    scale mode's graded values in between, unknown cells `plotstyle.UNKNOWN_COLOR` (hatched when they count as
    obstacles); turned by the grid's yaw."""
    from matplotlib.transforms import Affine2D

    values = grid.values.astype(np.float64)
    shade = 1.0 - np.clip(values, 0, 100) / 100.0 * (1.0 - OCCUPIED_SHADE)
    rgb = np.repeat(shade[..., None], 3, axis=2)
    unknown = grid.values == -1
    rgb[unknown] = to_rgb(UNKNOWN_COLOR)
    x0, y0, yaw = grid.origin
    w, h = grid.cols * grid.resolution, grid.rows * grid.resolution
    turn = (Affine2D().rotate_around(x0, y0, yaw) if yaw else Affine2D()) + ax.transData
    image = ax.imshow(
        rgb, origin="lower", extent=(x0, x0 + w, y0, y0 + h), interpolation="nearest", zorder=0, resample=False
    )
    image.set_transform(turn)
    if grid.unknown == "obstacle" and unknown.any():
        ax.contourf(
            x0 + (np.arange(grid.cols) + 0.5) * grid.resolution,
            y0 + (np.arange(grid.rows) + 0.5) * grid.resolution,
            unknown.astype(float),
            levels=[0.5, 1.5],
            colors="none",
            hatches=["////"],
            transform=turn,
            zorder=0.5,
        )


def draw_map(ax: Axes, m: Map) -> None:
    """Border, obstacles (over the occupancy grid of a grid map), equal axes in metres."""
    if m.occupancy is not None:
        draw_occupancy(ax, m.occupancy)
    ax.add_patch(PolygonPatch(m.border, closed=True, fill=False, edgecolor=OBSTACLE_EDGE, linewidth=1.5))
    for ob in m.obstacles:
        if isinstance(ob, Circle):
            ax.add_patch(CirclePatch(tuple(ob.center), ob.radius, facecolor=OBSTACLE_FACE, edgecolor=OBSTACLE_EDGE))
        else:
            ax.add_patch(PolygonPatch(ob.points, closed=True, facecolor=OBSTACLE_FACE, edgecolor=OBSTACLE_EDGE))
    xmin, ymin, xmax, ymax = m.bounds
    pad = 0.03 * max(xmax - xmin, ymax - ymin)
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, linewidth=0.3, alpha=0.6)


def draw_pair(ax: Axes, m: Map, q: ArrayLike, color: str, alpha: float = 1.0, label: str | None = None) -> None:
    """The two UAV discs (UAV1 hollow, UAV2 filled) and the carried object rectangle between them."""
    q = np.asarray(q, dtype=float)
    p1, p2 = q[:2], q[2:]
    axis = p2 - p1
    length = float(np.hypot(*axis))
    direction = axis / length if length > 0 else np.array([1.0, 0.0])
    normal = np.array([-direction[1], direction[0]]) * m.formation.object_width / 2.0
    corners = np.array([p1 + normal, p2 + normal, p2 - normal, p1 - normal])
    ax.add_patch(PolygonPatch(corners, closed=True, facecolor=color, edgecolor=color, alpha=0.45 * alpha))
    r = m.formation.uav_radius
    ax.add_patch(CirclePatch(tuple(p1), r, fill=False, edgecolor=color, linewidth=1.4, alpha=alpha, label=label))
    ax.add_patch(CirclePatch(tuple(p2), r, facecolor=color, edgecolor=color, alpha=0.6 * alpha))


def save_figure(fig: Figure, path: str | Path, dpi: int = 130) -> Path:
    """Write a figure as PNG atomically and close it."""
    path = Path(path)
    try:
        with atomic_write(path, "wb") as handle:
            fig.savefig(handle, format="png", dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    return path


def map_figure(m: Map, title: str | None = None) -> tuple[Figure, Axes]:
    """A figure with the map and the start (green) and goal (purple) pairs; returns (fig, ax). Draw on it,
    then `map_legend(ax)` explains every mark."""
    xmin, ymin, xmax, ymax = m.bounds
    aspect = (ymax - ymin) / max(xmax - xmin, 1e-9)
    fig, ax = plt.subplots(figsize=(10, max(3.5, min(10, 8 * aspect + 1.5))))
    draw_map(ax, m)
    draw_pair(ax, m, m.start_config, START_COLOR)
    draw_pair(ax, m, m.goal_config, GOAL_COLOR)
    ax.set_title(title or f"{m.name}" + (f": {m.description}" if m.description else ""), fontsize=10)
    return fig, ax


def map_legend(ax: Axes, extra: list[Artist] | None = None) -> Legend:
    """The legend outside the map: every labelled line drawn, ``extra`` handles, the start and goal pairs, and
    what the pair drawing means (UAV1 hollow, UAV2 filled, the object between them)."""
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    handles += list(extra or [])
    handles += [
        Patch(facecolor=START_COLOR, alpha=0.6, label="start pair"),
        Patch(facecolor=GOAL_COLOR, alpha=0.6, label="goal pair"),
        *pair_legend_handles(),
    ]
    legend: Legend = legend_outside(ax, handles)
    return legend
