"""Thesis figure 5.3: the distance between the UAVs against time, with and without the setpoint synchronization,
the planned distance and the formation's limits drawn; with the object's dynamics, below it the strings'
tensions (against the grippers' holding force) and the object's swing."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import plotstyle as ps
from ..fileio import save_figure
from .result import SimResult

#: Line styles of the runs after the first (the first is solid).
RUN_STYLES = ("-", "--", ":", "-.")


def plot_distance(runs: Sequence[tuple[str, SimResult]], path: str | Path, title: str | None = None) -> Path:
    """One curve per ``(label, result)``; the first run's map gives the ideal distance and the limits, its plan the
    planned distance (on the plan flight's time axis, started when the first UAV started it). Carrying phases of
    the first run are shaded. With the object's dynamics: a panel of both strings' tensions (UAV 1 blue, UAV 2
    orange; the runs by line style) with the holding force, and a panel of the object's swing."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    first = runs[0][1]
    limits = first.summary["limits"]
    physical = [(label, r) for label, r in runs if r.object is not None]
    rows = 3 if physical else 1
    fig, axes = plt.subplots(rows, 1, figsize=(9, 4.5 + 2.6 * (rows - 1)), sharex=True, squeeze=False)
    ax = axes[0, 0]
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
            for row in axes[:, 0]:
                row.axvspan(
                    first.t[a], first.t[b - 1], color=ps.CARRYING_COLOR, alpha=0.08,
                    label="carrying" if i == 0 and row is ax else None,
                )  # fmt: skip
    span = max(limits["max_distance"] - limits["min_distance"], 0.2)
    lo = min(limits["min_distance"] - 0.15 * span, float(np.min([r.distance.min() for _, r in runs])) - 0.05)
    hi = max(limits["max_distance"] + 0.15 * span, float(np.max([r.distance.max() for _, r in runs])) + 0.05)
    ax.set_ylim(lo, hi)
    ax.set_ylabel("distance [m]")
    ax.set_title(title or "Distance between the UAVs, with and without synchronization")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if physical:
        _object_panels(axes[1, 0], axes[2, 0], physical)
    axes[-1, 0].set_xlabel("time [s]")
    return save_figure(fig, path)


def _object_panels(tax: Any, sax: Any, runs: Sequence[tuple[str, SimResult]]) -> None:
    top = 0.0
    for (label, r), style in zip(runs, RUN_STYLES):
        o = r.object
        assert o is not None
        for u, color in ((0, ps.UAV1_COLOR), (1, ps.UAV2_COLOR)):
            shown = np.where(o.holding[:, u], o.tension[:, u], np.nan)
            tax.plot(r.t, shown, color=color, ls=style, lw=1.0, label=f"uav{u + 1}, {label}")
            top = max(top, float(np.nanmax(shown)) if np.isfinite(shown).any() else 0.0)
        sax.plot(r.t, o.swing, color=ps.DISTANCE_COLOR, ls=style, lw=1.0, label=label)
    limit = float(runs[0][1].geometry["holding_force"])
    tax.axhline(limit, color=ps.LIMIT_COLOR, ls=":", lw=1.2, label=f"holding force {limit:g} N")
    tax.set_ylim(0.0, max(limit, top) * 1.1)
    tax.set_ylabel("string tension [N]")
    tax.grid(alpha=0.3)
    tax.legend(loc="upper right", fontsize=7, ncol=2)
    sax.set_ylabel("object swing [°]")
    sax.set_ylim(bottom=0.0)
    sax.grid(alpha=0.3)
    sax.legend(loc="upper right", fontsize=7)
