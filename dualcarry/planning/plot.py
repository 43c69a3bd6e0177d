"""The plan as a PNG in the manner of thesis figures 6.1/6.2: the search tree, the guiding path, the planner's raw
path, and what the pair flies: both UAVs' trajectories (the exported samples) with the carried object drawn at
intervals along them; the title gives the flown figures (`planning.figures`, the same numbers as the summary,
the plan file and ``bench``)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.artist import Artist
from matplotlib.collections import LineCollection

from ..maps.plot import draw_pair, map_figure, map_legend, save_figure
from ..plotstyle import GOAL_COLOR, GUIDE_COLOR, PAIR_COLOR, START_COLOR, UAV1_COLOR, UAV2_COLOR
from .core import PlanResult
from .figures import figures_sentence

if TYPE_CHECKING:
    from ..planfile import PlanDocument


def _tree_segments(nodes: np.ndarray, parents: np.ndarray, k: int) -> np.ndarray:
    child = np.flatnonzero(parents >= 0)
    return np.stack([nodes[parents[child]][:, k : k + 2], nodes[child][:, k : k + 2]], axis=1)


def _title(result: PlanResult, document: PlanDocument | None) -> str:
    """Map, planner, seed; then the flown figures and the flight time."""
    m = result.map
    head = (
        f"{m.name}: {result.algorithm}"
        + (f" ({result.guide} guide)" if result.guide else "")
        + f", seed {result.seed}, tree {result.stats['tree_nodes']} nodes"
    )
    if not result.success:
        return f"{head}\nno path: {result.reason}"
    figures = (document.stats.get("figures") or {}) if document is not None else {}
    if document is None or document.trajectory is None or not figures.get("flown"):
        return f"{head}\nraw path (not flown): {figures_sentence(result.stats['figures']['raw'])}"
    smoothed = "smoothed, " if document.smoothed_path is not None else "not smoothed, "
    duration = float(document.trajectory.t[-1])
    return f"{head}\nflown ({smoothed}{duration:.1f} s): {figures_sentence(figures['flown'])}"


def plot_plan(result: PlanResult, output: str | Path, pairs: int = 12, document: PlanDocument | None = None) -> Path:
    """Write the plot of ``result`` to ``output`` (PNG, atomically): the tree, the guiding path, the planner's raw
    path (thin) and the flown trajectories of ``document`` (bold; the plan as
    `dualcarry plan` makes it) with ``pairs`` drawings of the pair at even times along them. A failed run shows
    its tree."""
    m = result.map
    traj = document.trajectory if document is not None else None
    fig, ax = map_figure(m, title=_title(result, document))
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
    path = result.path
    if len(path):
        for k, color, uav in ((0, UAV1_COLOR, "UAV1"), (2, UAV2_COLOR, "UAV2")):
            ax.plot(
                *path[:, k : k + 2].T,
                ":" if traj is not None else "-",
                color=color,
                lw=1.0,
                alpha=0.8,
                label=f"{uav} planner's path (raw, {len(path)} nodes)",
                zorder=3,
            )
    if traj is not None:
        for samples, color, name in ((traj.uav1, UAV1_COLOR, "UAV1"), (traj.uav2, UAV2_COLOR, "UAV2")):
            ax.plot(*samples[:, :2].T, "-", color=color, lw=2.0, label=f"{name} flown (trajectory samples)", zorder=4)
        q = np.column_stack([traj.uav1[:, :2], traj.uav2[:, :2]])
        for i in np.linspace(0, len(q) - 1, pairs + 2)[1:-1].round().astype(int):
            draw_pair(ax, m, q[i], PAIR_COLOR, alpha=0.45)
        from matplotlib.patches import Patch

        extra.append(Patch(facecolor=PAIR_COLOR, alpha=0.3, label=f"the pair flown, at {pairs} even times"))
    draw_pair(ax, m, m.start_config, START_COLOR)
    draw_pair(ax, m, m.goal_config, GOAL_COLOR)
    map_legend(ax, extra)
    return save_figure(fig, output)
