"""Thesis figure 5.3: the distance between the UAVs against time, with and without the setpoint synchronization,
the planned distance and the formation's limits drawn."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .. import plotstyle as ps
from ..fileio import save_figure
from .result import SimResult


def plot_distance(runs: Sequence[tuple[str, SimResult]], path: str | Path, title: str | None = None) -> Path:
    """One curve per ``(label, result)``; the first run's map gives the ideal distance and the limits, its plan the
    planned distance (on the plan flight's time axis, started when the first UAV started it). Carrying phases of
    the first run are shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    first = runs[0][1]
    limits = first.summary["limits"]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    colors = [ps.DISTANCE_COLOR, ps.UAV2_COLOR, ps.UAV1_COLOR, ps.GOAL_COLOR]
    for (label, r), color in zip(runs, colors):
        ax.plot(r.t, r.distance, color=color, lw=1.3, label=label)
    traj = first.plan.trajectory
    flight = first.in_state("carry")
    if traj is not None and flight.any():
        start = float(first.t[np.argmax(flight)])
        ax.plot(start + traj.t, traj.distance(), **ps.PLANNED_STYLE, label=ps.PLANNED_LABEL)
    ideal = limits["ideal_distance"]
    ax.axhline(ideal, **ps.IDEAL_STYLE, label=ps.ideal_label(ideal))
    for key in ("min_distance", "max_distance"):
        ax.axhline(limits[key], **ps.LIMIT_STYLE)
    ax.plot([], [], **ps.LIMIT_STYLE, label=ps.limits_label(limits["min_distance"], limits["max_distance"]))
    carrying = first.carrying
    if carrying.any() and not carrying.all():
        edges = np.flatnonzero(np.diff(np.concatenate([[0], carrying.astype(int), [0]])))
        for i, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
            ax.axvspan(
                first.t[a], first.t[b - 1], color=ps.CARRYING_COLOR, alpha=0.08, label="carrying" if i == 0 else None
            )
    span = max(limits["max_distance"] - limits["min_distance"], 0.2)
    lo = min(limits["min_distance"] - 0.15 * span, float(np.min([r.distance.min() for _, r in runs])) - 0.05)
    hi = max(limits["max_distance"] + 0.15 * span, float(np.max([r.distance.max() for _, r in runs])) + 0.05)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("distance [m]")
    ax.set_title(title or "Distance between the UAVs, with and without synchronization")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return save_figure(fig, path)
