"""The plan as a PNG in the manner of thesis figures 6.1/6.2: the search tree, the guiding path, both UAV
paths and the carried object drawn at intervals along the path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.artist import Artist
from matplotlib.collections import LineCollection

from ..maps.plot import draw_pair, map_figure, map_legend, save_figure
from ..plotstyle import GOAL_COLOR, GUIDE_COLOR, PAIR_COLOR, START_COLOR, UAV1_COLOR, UAV2_COLOR
from .core import PlanResult
from .quality import integrated_cost, max_deviation, summed_length


def _tree_segments(nodes: np.ndarray, parents: np.ndarray, k: int) -> np.ndarray:
    child = np.flatnonzero(parents >= 0)
    return np.stack([nodes[parents[child]][:, k : k + 2], nodes[child][:, k : k + 2]], axis=1)


def _along(path: np.ndarray, fraction: float) -> np.ndarray:
    """The configuration a `fraction` of the way along `path`, by the summed length both UAVs travel."""
    steps = np.hypot(*np.diff(path[:, :2], axis=0).T) + np.hypot(*np.diff(path[:, 2:], axis=0).T)
    travelled = np.concatenate([[0.0], np.cumsum(steps)])
    if travelled[-1] == 0.0:
        return np.asarray(path[0])
    return np.array([float(np.interp(fraction * travelled[-1], travelled, path[:, k])) for k in range(4)])


def _title(result: PlanResult, flown: np.ndarray, smoothed: bool, duration: float | None) -> str:
    """Map, planner, seed; then the figures of the path the UAVs fly (the smoothed one when there is one)."""
    m = result.map
    head = (
        f"{m.name}: {result.algorithm}"
        + (f" ({result.guide} guide)" if result.guide else "")
        + f", seed {result.seed}, tree {result.stats['tree_nodes']} nodes"
    )
    if not result.success or not len(flown):
        return f"{head}\nno path: {result.reason}"
    ideal = m.formation.ideal_distance
    which = "smoothed path (flown)" if smoothed else "path (flown, not smoothed)"
    figures = (
        f"{which}: {len(flown)} nodes, summed UAV length {summed_length(flown):.1f} m, "
        f"integrated cost {integrated_cost(flown, ideal, result.parameters.cost):.1f}, "
        f"max |d - l| {max_deviation(flown, ideal):.2f} m" + (f", {duration:.1f} s" if duration is not None else "")
    )
    return f"{head}\n{figures}"


def plot_plan(
    result: PlanResult,
    output: str | Path,
    pairs: int = 12,
    smoothed: np.ndarray | None = None,
    duration: float | None = None,
) -> Path:
    """Write the plot of ``result`` to ``output`` (PNG, atomically); ``pairs``: how many intermediate pair
    drawings along the flown path. With ``smoothed`` (the path after shortcutting) the tree path is drawn thin
    and the smoothed one, which the UAVs fly, bold; the title gives the flown path's figures (and ``duration``,
    the trajectory's length in seconds, when given)."""
    m = result.map
    path = result.path
    flown = smoothed if smoothed is not None and len(path) else path
    fig, ax = map_figure(m, title=_title(result, flown, smoothed is not None, duration))
    extra: list[Artist] = []
    nodes, parents = result.tree_nodes, result.tree_parents
    if len(nodes) > 1:
        from matplotlib.lines import Line2D

        for k, color, uav in ((0, UAV1_COLOR, "UAV1"), (2, UAV2_COLOR, "UAV2")):
            ax.add_collection(
                LineCollection(
                    list(_tree_segments(nodes, parents, k)), colors=color, linewidths=0.5, alpha=0.35, zorder=1
                )
            )
            extra.append(
                Line2D(
                    [],
                    [],
                    color=color,
                    linewidth=0.5,
                    alpha=0.6,
                    label=f"{uav} in the search tree ({len(nodes)} nodes)",
                )
            )
    if result.guide_path is not None and len(result.guide_path):
        g = result.guide_path
        ax.plot(
            g[:, 0], g[:, 1], "--", color=GUIDE_COLOR, linewidth=1.0, label="guiding path (object centre)", zorder=2
        )
    if smoothed is not None and len(path):
        for k, color, uav in ((0, UAV1_COLOR, "UAV1"), (2, UAV2_COLOR, "UAV2")):
            ax.plot(
                *path[:, k : k + 2].T, "-", color=color, lw=0.8, alpha=0.6, label=f"{uav} raw planner path", zorder=3
            )
    if len(flown):
        which = "smoothed path (flown)" if smoothed is not None else "path"
        ax.plot(flown[:, 0], flown[:, 1], "-", color=UAV1_COLOR, linewidth=2.0, label=f"UAV1 {which}", zorder=3)
        ax.plot(flown[:, 2], flown[:, 3], "-", color=UAV2_COLOR, linewidth=2.0, label=f"UAV2 {which}", zorder=3)
        for s in np.linspace(0.0, 1.0, pairs + 2)[1:-1]:
            draw_pair(ax, m, _along(flown, s), PAIR_COLOR, alpha=0.45)
        from matplotlib.patches import Patch

        extra.append(Patch(facecolor=PAIR_COLOR, alpha=0.3, label=f"the pair at {pairs} points along the path"))
    draw_pair(ax, m, m.start_config, START_COLOR)
    draw_pair(ax, m, m.goal_config, GOAL_COLOR)
    map_legend(ax, extra)
    return save_figure(fig, output)
