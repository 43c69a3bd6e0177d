"""`dualcarry sweep report`: a sweep's results per group (by default map and planner configuration), per plan and
per flight, never mixed: a plan's rate, interval and quantiles count each plan once however many flights it had
(its flights repeat its plan columns), a flight's count each simulated flight. For plans: the success rate with
its Wilson score interval and the quantiles of path cost, planning time and the path figures; for flights: the
mission's success rate and the Monte-Carlo probability of leaving the distance limits, each with its Wilson
interval, and the quantiles of the simulated figures; plots of the same."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..planning.figures import FIGURE_LABELS, FIGURES, STAGE_LABELS, STAGES

#: The two-sided 95% normal quantile of the confidence intervals.
Z95 = 1.959963984540054
QUANTILES = (0.1, 0.5, 0.9)
#: Quantities of a plan (one value per plan) and of a flight (one per simulated flight) the report gives quantiles of.
PLAN_QUANTITIES = ("path_cost", "total_time", *(f"{s}_{f}" for s in STAGES for f in FIGURES))
FLIGHT_QUANTITIES = (
    "sim_max_deviation",
    "sim_min_distance",
    "sim_duration",
    "within_limits_share",
    "sim_peak_tension",
    "sim_max_swing",
    "sim_min_thrust_margin",
    "sim_slack_time",
)


def wilson_interval(successes: int, trials: int, z: float = Z95) -> tuple[float, float] | None:
    """Wilson's score interval for a binomial proportion (good at 0 and 1 counts, unlike the normal one)."""
    if trials <= 0:
        return None
    p = successes / trials
    denom = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def _quantiles(values: list[Any]) -> dict[str, float | None]:
    data = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    out: dict[str, float | None] = {f"p{round(q * 100)}": None for q in QUANTILES}
    out["max"] = None
    if len(data):
        for q, v in zip(QUANTILES, np.quantile(data, QUANTILES)):
            out[f"p{round(q * 100)}"] = float(v)
        out["max"] = float(data.max())
    return out


def read_results(path: str | os.PathLike[str]) -> dict[str, list[Any]]:
    """The columns of a results file (`dualcarry sweep -o`)."""
    from .engine import require_extra

    require_extra("pyarrow")
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except FileNotFoundError:
        raise InputError(f"{path}: no such results file") from None
    except Exception as err:  # noqa: BLE001  # pyarrow's errors for a file that is not Parquet
        raise InputError(f"{path}: not a results file (Parquet): {' '.join(str(err).split())}") from None
    return {name: table.column(name).to_pylist() for name in table.column_names}


def _rate(successes: int, trials: int) -> dict[str, Any]:
    return {
        "count": trials,
        "successes": successes,
        "rate": successes / trials if trials else None,
        "ci95": wilson_interval(successes, trials),
    }


def plan_rows(columns: dict[str, list[Any]], rows: list[int]) -> list[int]:
    """One row per plan among ``rows``: the first row of each plan number (``plan``; results written before the
    column existed: each map, configuration and seed)."""
    if "plan" in columns:
        keys = [columns["plan"][i] for i in rows]
    else:
        keys = [tuple(columns[c][i] for c in ("map", "config", "seed") if c in columns) for i in rows]
    seen: set[Any] = set()
    out = []
    for i, key in zip(rows, keys):
        if key not in seen:
            seen.add(key)
            out.append(i)
    return out


def flight_rows(columns: dict[str, list[Any]], rows: list[int]) -> list[int]:
    """The rows among ``rows`` whose flight was simulated (a failed plan's flights were not)."""
    if "mission_state" not in columns:
        return []
    return [i for i in rows if columns["mission_state"][i] is not None]


def summarize(columns: dict[str, list[Any]], by: tuple[str, ...] = ("map", "config")) -> list[dict[str, Any]]:
    """One entry per group (in order of first appearance): ``runs`` (result rows), ``plans`` (count, successes,
    rate, ci95, errors and the quantiles of `PLAN_QUANTITIES`, one value per plan) and, when the sweep simulated
    flights, ``flights`` (count of simulated flights, ``missions_ok`` and ``left_limits`` each as count,
    successes, rate, ci95, and the quantiles of `FLIGHT_QUANTITIES`)."""
    for name in by:
        if name not in columns:
            raise InputError(f"cannot group by {name!r}: the results have {', '.join(columns)}")
    n = len(next(iter(columns.values()), []))
    groups: dict[tuple[Any, ...], list[int]] = {}
    for i in range(n):
        groups.setdefault(tuple(columns[k][i] for k in by), []).append(i)
    out = []
    for key, rows in groups.items():
        plans = plan_rows(columns, rows)
        ok = [i for i in plans if columns["success"][i]]
        entry: dict[str, Any] = {"group": dict(zip(by, key)), "runs": len(rows)}
        plan: dict[str, Any] = _rate(len(ok), len(plans))
        plan["errors"] = sum(1 for i in plans if columns.get("error") and columns["error"][i])
        for name in PLAN_QUANTITIES:
            if name in columns:
                plan[name] = _quantiles([columns[name][i] for i in ok])
        entry["plans"] = plan
        entry["flights"] = None
        if "flight" in columns:
            flown = flight_rows(columns, rows)
            flights: dict[str, Any] = {"count": len(flown)}
            if "mission_ok" in columns:
                flights["missions_ok"] = _rate(sum(1 for i in flown if columns["mission_ok"][i]), len(flown))
            judged = [i for i in flown if columns.get("left_limits") and columns["left_limits"][i] is not None]
            flights["left_limits"] = _rate(sum(1 for i in judged if columns["left_limits"][i]), len(judged))
            for name in FLIGHT_QUANTITIES:
                if name in columns:
                    flights[name] = _quantiles([columns[name][i] for i in flown])
            entry["flights"] = flights
        out.append(entry)
    return out


def _f(value: float | None) -> str:
    from ..numfmt import figure

    return figure(value, digits=3)


def _percent(r: dict[str, Any]) -> str:
    if not r["count"]:
        return "0/0"
    lo, hi = r["ci95"]
    return f"{r['successes']}/{r['count']} ({r['rate']:.0%}, 95% CI {lo:.0%}-{hi:.0%})"


#: Labels of the quantities in the text report.
_LABELS = {
    "path_cost": ("path cost (node sum)", ""),
    "total_time": ("planning time", " s"),
    **{f"{s}_{f}": (f"{s} {FIGURE_LABELS[f][0]}", f" {FIGURE_LABELS[f][1]}".rstrip()) for s in STAGES for f in FIGURES},
    "sim_max_deviation": ("simulated max |d - l|", " m"),
    "sim_min_distance": ("simulated min d", " m"),
    "sim_duration": ("simulated duration", " s"),
    "within_limits_share": ("within limits", ""),
    "sim_peak_tension": ("simulated peak string tension", " N"),
    "sim_max_swing": ("simulated max swing", " deg"),
    "sim_min_thrust_margin": ("simulated least thrust margin", ""),
    "sim_slack_time": ("simulated slack time", " s"),
}


def _quantile_lines(block: dict[str, Any], names: tuple[str, ...]) -> list[str]:
    lines = []
    width = max(len(_LABELS[n][0]) for n in names)
    for name in names:
        q = block.get(name)
        if q and q["p50"] is not None:
            label, unit = _LABELS[name]
            lines.append(f"    {label:<{width}}  p10 {_f(q['p10'])}  p50 {_f(q['p50'])}  p90 {_f(q['p90'])}{unit}")
    return lines


def text(groups: list[dict[str, Any]]) -> str:
    """The terminal report: per group its plans, then its flights."""
    lines = []
    for g in groups:
        name = " / ".join(str(v) for v in g["group"].values()) or "all"
        p = g["plans"]
        head = f"{name}: {g['runs']} runs"
        lines.append(head)
        plans = f"  plans: {_percent(p)} found a path"
        if p.get("errors"):
            plans += f", {p['errors']} errors"
        lines.append(plans)
        lines += _quantile_lines(p, PLAN_QUANTITIES)
        f = g.get("flights")
        if f is not None:
            parts = [f"  flights: {f['count']} simulated"]
            if "missions_ok" in f:
                parts.append(f"missions completed {_percent(f['missions_ok'])}")
            left = f["left_limits"]
            if left["count"]:
                lo, hi = left["ci95"]
                parts.append(
                    f"left the limits {left['successes']}/{left['count']}: p = {left['rate']:.3f} "
                    f"(95% CI {lo:.3f}-{hi:.3f})"
                )
            lines.append("; ".join(parts))
            lines += _quantile_lines(f, FLIGHT_QUANTITIES)
    return "\n".join(lines)


def _symlog(ax: Any, values: list[float]) -> None:
    """A symmetric-log axis whose linear part reaches the smallest nonzero value: zeros stay visible at 0. Ticks at
    0 and at most some 6 decades (every k-th one) from the smallest value up."""
    from matplotlib.ticker import FixedLocator, NullLocator

    positive = [abs(v) for v in values if v]
    low = min(positive) if positive else 1.0
    high = max(positive) if positive else 1.0
    first, last = math.ceil(math.log10(low)), math.ceil(math.log10(high))
    step = max(1, math.ceil((last - first) / 6))
    # the linear part (0 .. the smallest value) as tall as one labelled step, so 0 and its neighbour never overlap
    ax.set_yscale("symlog", linthresh=low, linscale=step)
    ax.yaxis.set_major_locator(FixedLocator([0.0, *(10.0**k for k in range(first, last + 1, step))]))
    ax.yaxis.set_minor_locator(NullLocator())


def write_plot(columns: dict[str, list[Any]], groups: list[dict[str, Any]], by: tuple[str, ...], path: Path) -> Path:
    """Per group: the plans' success rate (with its interval), box plots over the plans of planning time (log: it is
    never 0), path cost and integrated cost (symlog, so zeros show), max |d − l| and the smallest clearance (linear)
    of each path figured, and with flights the probability of leaving the limits (with its interval)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from ..fileio import save_figure
    from ..plotstyle import LIMIT_COLOR, UAV1_COLOR, UAV2_COLOR

    names = ["\n".join(str(v) for v in g["group"].values()) or "all" for g in groups]
    keys = [tuple(g["group"].values()) for g in groups]
    n = len(columns["success"]) if "success" in columns else 0
    members: list[list[int]] = [[] for _ in groups]
    for i in range(n):
        k = tuple(columns[c][i] for c in by)
        if k in keys:
            members[keys.index(k)].append(i)
    successful = [[i for i in plan_rows(columns, rows) if columns["success"][i]] for rows in members]
    stages = [s for s in STAGES if any(columns.get(f"{s}_max_deviation", [None] * n)[i] is not None for i in range(n))]
    stage_colors = {"raw": "0.55", "smoothed": UAV1_COLOR, "flown": UAV2_COLOR}
    panels: list[tuple[str, str]] = [("success", "plans: success rate (whiskers: 95% Wilson interval)")]
    for name, title in (("total_time", "planning time (s), log"), ("path_cost", "path cost (node sum), symlog")):
        if name in columns:
            panels.append((name, title))
    for figure, title in (
        ("max_deviation", "max |d − l| (m)"),
        ("integrated_cost", "integrated cost, symlog"),
        ("min_clearance", "smallest clearance (m)"),
    ):
        if stages:
            panels.append((figure, title))
    if any(g.get("flights") and g["flights"]["left_limits"]["count"] for g in groups):
        panels.append(("left_limits", "flights: P(leaving the distance limits) (whiskers: 95% Wilson interval)"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(6.0, 1.4 * len(groups) + 2), 2.6 * len(panels)))
    axes = np.atleast_1d(axes)
    x = np.arange(len(groups))
    for ax, (name, title) in zip(axes, panels):
        if name in ("success", "left_limits"):
            rates_of = [g["plans"] if name == "success" else g["flights"]["left_limits"] for g in groups]
            rates = np.array([r["rate"] if r and r["rate"] is not None else np.nan for r in rates_of])
            cis = [r["ci95"] if r and r["ci95"] else (np.nan, np.nan) for r in rates_of]
            # clipped at 0: the interval always holds the rate, but its ends are rounded
            err = np.maximum(
                np.array([[r - c[0] for r, c in zip(rates, cis)], [c[1] - r for r, c in zip(rates, cis)]]), 0.0
            )
            color = UAV1_COLOR if name == "success" else LIMIT_COLOR
            ax.bar(x, rates, color=color, alpha=0.7)
            ax.errorbar(x, rates, yerr=err, fmt="none", ecolor="black", capsize=4)
            ax.set_ylim(0, 1.05)
        elif name in FIGURES:
            width = 0.8 / len(stages)
            shown: list[float] = []
            for j, stage in enumerate(stages):
                column = columns[f"{stage}_{name}"]
                data = []
                for rows in successful:
                    values = [column[i] for i in rows if column[i] is not None]
                    shown += values
                    data.append(values if values else [np.nan])
                box = ax.boxplot(
                    data, positions=x + (j - (len(stages) - 1) / 2) * width, widths=width * 0.8, patch_artist=True
                )
                for patch in box["boxes"]:
                    patch.set_facecolor(stage_colors[stage])
                    patch.set_alpha(0.6)
            if name == "integrated_cost":
                _symlog(ax, shown)
            ax.legend(
                handles=[Patch(facecolor=stage_colors[s], alpha=0.6, label=STAGE_LABELS[s]) for s in stages],
                fontsize="x-small",
                loc="upper left",
                bbox_to_anchor=(1.0, 1.0),
            )
        else:
            data = []
            shown = []
            for rows in successful:
                values = [columns[name][i] for i in rows if columns[name][i] is not None]
                shown += values
                data.append(values if values else [np.nan])
            ax.boxplot(data, positions=x, widths=0.5)
            if name == "total_time":
                ax.set_yscale("log")
            else:
                _symlog(ax, shown)
        ax.set_title(title, fontsize="medium")
        ax.set_xticks(x)
        ax.set_xticklabels(names, fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)
