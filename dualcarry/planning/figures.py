"""The figures of a plan's paths (docs/planning.md, "Path figures"): for the raw path, the smoothed one and the
flown trajectory, the same four numbers, computed once by the core and named the same in the CLI summary,
``plan --json``, the plan file's stats, the plot's title, ``bench`` and the sweep rows."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from ..numfmt import figure

if TYPE_CHECKING:
    from ..maps import Map

#: The figures of one path the pair flies, the same four for each of `STAGES` (docs/planning.md, "Path figures"):
#: max |d − l| anywhere on it, the cost integrated along it, its length σ and its smallest clearance.
FIGURES = ("max_deviation", "integrated_cost", "path_length", "min_clearance")
#: The paths a plan has figures of, in ``stats["figures"]``: ``raw`` the planner's (each edge flown as a straight
#: body motion), ``smoothed`` the body curve the trajectory follows (None without smoothing), ``flown`` the
#: trajectory's samples and the straight lines between them.
STAGES = ("raw", "smoothed", "flown")
#: The raw path's figures also at the top level of `PlanResult.stats` (the keys of earlier versions):
#: ``mean_deviation`` over the nodes and ``cost_per_metre`` = integrated_cost / path_length besides three of
#: `FIGURES`.
PATH_FIGURES = ("max_deviation", "mean_deviation", "path_length", "integrated_cost", "cost_per_metre")


def path_figures(m: Map, path: np.ndarray | None, cost: Any = None) -> dict[str, Any]:
    """The figures of the planner's ``path`` ((K, 4); None or empty: all None) on map ``m`` under cost ``cost``
    (default eq. 6.1): Table 6.1's ``path_cost`` (the node sum), `PATH_FIGURES` and ``figures`` (`STAGES` ->
    `FIGURES`, only ``raw`` set), by the core (`BodyCurve.of_path(...).figures`, `path_statistics`), each zero up
    to rounding as 0."""
    empty: dict[str, Any] = {"path_cost": None, **dict.fromkeys(PATH_FIGURES)}
    if path is None or len(path) == 0:
        return {**empty, "figures": dict.fromkeys(STAGES)}
    q = np.ascontiguousarray(path, dtype=np.float64)
    ideal = float(m.formation.ideal_distance)
    nodes = _core.path_statistics(q, ideal, cost)
    try:
        raw = dict(_core.BodyCurve.of_path(m.world, q).figures(m.exact_world, ideal, cost))
    except _core.CoreJobFailed:  # a path the trajectory layer cannot fly either (it fails there, saying why)
        raw = None
    out: dict[str, float | None] = {
        "path_cost": float(nodes["path_cost"]),
        "mean_deviation": float(nodes["mean_deviation"]),
    }
    if raw is None:
        out.update({k: None for k in PATH_FIGURES if k not in out})
    else:
        length = raw["path_length"]
        out.update(
            max_deviation=raw["max_deviation"],
            path_length=length,
            integrated_cost=raw["integrated_cost"],
            # a path that does not move: its one configuration's cost
            cost_per_metre=raw["integrated_cost"] / length if length > 0 else float(nodes["cost_per_metre"]),
        )
    return {**out, "figures": {"raw": raw, "smoothed": None, "flown": None}}


#: How people read the figures: label and unit of each of `FIGURES`, the same in every printout.
FIGURE_LABELS = {
    "max_deviation": ("max |d - l|", "m"),
    "integrated_cost": ("integrated cost", ""),
    "path_length": ("path length", "m"),
    "min_clearance": ("min clearance", "m"),
}
#: What each of `STAGES` is, for a legend or a table's header.
STAGE_LABELS = {"raw": "raw (planner's)", "smoothed": "smoothed", "flown": "flown (samples)"}


def figures_table(figures: dict[str, Any] | None, indent: str = "  ") -> list[str]:
    """The figures of ``figures`` (`STAGES` -> `FIGURES` dicts or None) as aligned lines: one row per figure,
    one column per stage that has figures (`numfmt.figure`: 0 prints as 0)."""
    if not figures:
        return []
    stages = [s for s in STAGES if figures.get(s)]
    if not stages:
        return []
    rows = [[""] + [STAGE_LABELS[s] for s in stages]]
    for key, (label, unit) in FIGURE_LABELS.items():
        rows.append([label + (f" ({unit})" if unit else "")] + [figure(figures[s].get(key)) for s in stages])
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [
        indent + "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))).rstrip()
        for r in rows
    ]


def figures_sentence(figures: dict[str, Any] | None) -> str:
    """One stage's figures in one line: ``max |d - l| 0.089 m, integrated cost 0.11, ...``."""
    if not figures:
        return "no figures"
    parts = []
    for key, (label, unit) in FIGURE_LABELS.items():
        parts.append(f"{label} {figure(figures.get(key), unit)}")
    return ", ".join(parts)
