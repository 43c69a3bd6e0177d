"""PNG of a sampled plan: the planned UAV distance over time against the ideal distance and the limits (the
"expected" curves of the thesis's figures 7.2b, 7.9b, 7.16b), and the XY trajectories over the map."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..fileio import atomic_write
from ..planfile import Trajectory

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ..maps import Map


def _draw_map(ax: Axes, m: Map) -> None:
    from ..maps.plot import draw_map

    draw_map(ax, m)


def _title(traj: Trajectory, m: Map | None, path: np.ndarray | None, title: str | None) -> str | None:
    """``title`` and, on a second line, the figures of what is flown: duration, samples, summed UAV length."""
    lengths = [float(np.sum(np.hypot(*np.diff(u[:, :2], axis=0).T))) for u in (traj.uav1, traj.uav2)]
    figures = (
        f"flown: {traj.t[-1]:.1f} s, {len(traj.t)} samples every {traj.dt:g} s, "
        f"UAV1 {lengths[0]:.1f} m + UAV2 {lengths[1]:.1f} m"
        + (f", {len(path)} path nodes" if path is not None and len(path) else "")
    )
    return f"{title}\n{figures}" if title else figures


def plot_trajectory(
    traj: Trajectory, png: str | Path, *, m: Map | None = None, path: np.ndarray | None = None, title: str | None = None
) -> Path:
    """Write the figure to ``png`` (atomically). ``m`` (the map) adds obstacles, border and the formation's
    ideal/min/max distance lines; ``path`` (the flown 4-D path) adds its nodes to the XY view."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from ..plotstyle import (
        IDEAL_STYLE,
        LIMIT_STYLE,
        PAIR_COLOR,
        PLANNED_LABEL,
        PLANNED_STYLE,
        UAV1_COLOR,
        UAV2_COLOR,
        ideal_label,
        legend_outside,
        limits_label,
    )

    png = Path(png)
    fig, (ax_d, ax_xy) = plt.subplots(1, 2, figsize=(15, 5.4), gridspec_kw={"width_ratios": [1, 1.2]})
    try:
        dist = traj.distance()
        ax_d.plot(traj.t, dist, **PLANNED_STYLE, label=PLANNED_LABEL)
        if m is not None:
            f = m.formation
            ax_d.axhline(f.ideal_distance, **IDEAL_STYLE, label=ideal_label(f.ideal_distance))
            ax_d.axhline(f.min_distance, **LIMIT_STYLE, label=limits_label(f.min_distance, f.max_distance))
            ax_d.axhline(f.max_distance, **LIMIT_STYLE)
            span = f.max_distance - f.min_distance
            ax_d.set_ylim(f.min_distance - 0.15 * span, f.max_distance + 0.15 * span)
        ax_d.set_xlabel("time [s]")
        ax_d.set_ylabel("distance between UAVs [m]")
        ax_d.set_title("planned UAV distance")
        ax_d.grid(True, alpha=0.3)
        # below the curve, outside the panel: the curve stays in full view
        ax_d.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=8, frameon=False)

        if m is not None:
            _draw_map(ax_xy, m)
        ax_xy.plot(traj.uav1[:, 0], traj.uav1[:, 1], color=UAV1_COLOR, label="UAV1 trajectory")
        ax_xy.plot(traj.uav2[:, 0], traj.uav2[:, 1], color=UAV2_COLOR, label="UAV2 trajectory")
        if path is not None and len(path):
            ax_xy.plot(path[:, 0], path[:, 1], ".", color=UAV1_COLOR, markersize=5, label="UAV1 path nodes")
            ax_xy.plot(path[:, 2], path[:, 3], ".", color=UAV2_COLOR, markersize=5, label="UAV2 path nodes")
        step = max(1, len(traj.t) // 25)
        shown = list(range(0, len(traj.t), step)) + [len(traj.t) - 1]
        for i in shown:
            ax_xy.plot(
                [traj.uav1[i, 0], traj.uav2[i, 0]],
                [traj.uav1[i, 1], traj.uav2[i, 1]],
                color=PAIR_COLOR,
                linewidth=0.8,
                alpha=0.5,
            )
        every = step * traj.dt
        extra = [
            Line2D([], [], color=PAIR_COLOR, linewidth=0.8, alpha=0.5, label=f"object, every {every:g} s"),
            Line2D([], [], marker="o", color="black", markersize=5, linewidth=1.5, label="pair at the start"),
            Line2D([], [], marker="s", color="black", markersize=5, linewidth=1.5, label="pair at the goal"),
        ]
        for i, marker in ((0, "o"), (-1, "s")):
            ax_xy.plot(
                [traj.uav1[i, 0], traj.uav2[i, 0]],
                [traj.uav1[i, 1], traj.uav2[i, 1]],
                marker,
                color="black",
                markersize=5,
                linestyle="-",
                linewidth=1.5,
            )
        if m is None:  # draw_map sets the aspect and limits otherwise
            ax_xy.set_aspect("equal", adjustable="datalim")
        ax_xy.set_xlabel("x [m]")
        ax_xy.set_ylabel("y [m]")
        ax_xy.set_title("XY trajectories")
        handles, _ = ax_xy.get_legend_handles_labels()
        legend_outside(ax_xy, handles + extra)
        fig.suptitle(_title(traj, m, path, title) or "")
        fig.tight_layout()
        fig.subplots_adjust(top=0.84)  # room for the two-line title
        with atomic_write(png, "wb") as handle:
            fig.savefig(handle, format="png", dpi=110, bbox_inches="tight")
    finally:
        plt.close(fig)
    return png
