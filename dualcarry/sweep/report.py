"""`dualcarry sweep report`: a sweep's results per group (by default map and planner configuration): success rates,
quantiles of path cost, planning time and max |d − l|, and for simulated flights the Monte-Carlo probability of
leaving the distance limits with its Wilson score interval; plots of the same."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError

#: The two-sided 95% normal quantile of the confidence intervals.
Z95 = 1.959963984540054
QUANTILES = (0.1, 0.5, 0.9)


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


def summarize(columns: dict[str, list[Any]], by: tuple[str, ...] = ("map", "config")) -> list[dict[str, Any]]:
    """One entry per group (in order of first appearance)."""
    for name in by:
        if name not in columns:
            raise InputError(f"cannot group by {name!r}: the results have {', '.join(columns)}")
    n = len(next(iter(columns.values()), []))
    groups: dict[tuple[Any, ...], list[int]] = {}
    for i in range(n):
        groups.setdefault(tuple(columns[k][i] for k in by), []).append(i)
    out = []
    for key, rows in groups.items():
        success = [bool(columns["success"][i]) for i in rows]
        ok = [i for i, s in zip(rows, success) if s]

        def col(name: str, picked: list[int] = ok) -> list[Any]:
            return [columns[name][i] for i in picked] if name in columns else []

        entry: dict[str, Any] = {"group": dict(zip(by, key)), "runs": len(rows), "successes": len(ok)}
        entry["success_rate"] = len(ok) / len(rows)
        entry["success_ci95"] = wilson_interval(len(ok), len(rows))
        for name in ("path_cost", "total_time", "max_distance_error", "duration", "sync_lag_max", "rms_deviation"):
            if name in columns:
                entry[name] = _quantiles(col(name))
        errors = [columns["error"][i] for i in rows if columns.get("error") and columns["error"][i]]
        entry["errors"] = len(errors)
        if "left_limits" in columns:
            flown = [i for i in rows if columns["left_limits"][i] is not None]
            left = sum(1 for i in flown if columns["left_limits"][i])
            entry["flights"] = len(flown)
            entry["left_limits"] = left
            entry["p_leave_limits"] = left / len(flown) if flown else None
            entry["p_leave_limits_ci95"] = wilson_interval(left, len(flown))
            if "sim_max_deviation" in columns:
                entry["sim_max_deviation"] = _quantiles(col("sim_max_deviation", flown))
            if "mission_ok" in columns:
                entry["missions_ok"] = sum(1 for i in flown if columns["mission_ok"][i])
        out.append(entry)
    return out


def _f(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def text(groups: list[dict[str, Any]]) -> str:
    """The terminal table."""
    lines = []
    for g in groups:
        name = " / ".join(str(v) for v in g["group"].values()) or "all"
        ci = g["success_ci95"]
        head = (
            f"{name}: {g['successes']}/{g['runs']} succeeded ({g['success_rate']:.0%}, 95% CI {ci[0]:.0%}-{ci[1]:.0%})"
        )
        if g.get("errors"):
            head += f", {g['errors']} errors"
        lines.append(head)
        for key, label, unit in (
            ("path_cost", "path cost", ""),
            ("total_time", "time", " s"),
            ("max_distance_error", "max |d-l|", " m"),
            ("sim_max_deviation", "flown max |d-l|", " m"),
            ("sync_lag_max", "sync lag max", " s"),
        ):
            q = g.get(key)
            if q and q["p50"] is not None:
                lines.append(f"  {label:<16} p10 {_f(q['p10'])}  p50 {_f(q['p50'])}  p90 {_f(q['p90'])}{unit}")
        if g.get("flights"):
            lo, hi = g["p_leave_limits_ci95"]
            lines.append(
                f"  left the limits  {g['left_limits']}/{g['flights']} flights: p = {g['p_leave_limits']:.3f} "
                f"(95% CI {lo:.3f}-{hi:.3f})"
            )
    return "\n".join(lines)


def write_plot(columns: dict[str, list[Any]], groups: list[dict[str, Any]], by: tuple[str, ...], path: Path) -> Path:
    """Success rate (with its interval), box plots of planning time, path cost and max |d − l| per group, and with
    flights the probability of leaving the limits."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..fileio import save_figure
    from ..plotstyle import LIMIT_COLOR, UAV1_COLOR

    names = ["\n".join(str(v) for v in g["group"].values()) or "all" for g in groups]
    keys = [tuple(g["group"].values()) for g in groups]
    n = len(columns["success"]) if "success" in columns else 0
    members: list[list[int]] = [[] for _ in groups]
    for i in range(n):
        k = tuple(columns[c][i] for c in by)
        if k in keys:
            members[keys.index(k)].append(i)
    panels: list[tuple[str, str]] = [("success", "success rate (whiskers: 95% Wilson interval)")]
    for name, title in (
        ("total_time", "planning time (s)"),
        ("path_cost", "path cost"),
        ("max_distance_error", "max |d − l| of the path (m)"),
    ):
        if name in columns:
            panels.append((name, title))
    if any(g.get("flights") for g in groups):
        panels.append(("left_limits", "P(leaving the distance limits) (whiskers: 95% Wilson interval)"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(6.0, 1.2 * len(groups) + 2), 2.6 * len(panels)))
    axes = np.atleast_1d(axes)
    x = np.arange(len(groups))
    for ax, (name, title) in zip(axes, panels):
        if name in ("success", "left_limits"):
            rate_key, ci_key = (
                ("success_rate", "success_ci95") if name == "success" else ("p_leave_limits", "p_leave_limits_ci95")
            )
            rates = np.array([g.get(rate_key) if g.get(rate_key) is not None else np.nan for g in groups])
            cis = [g.get(ci_key) or (np.nan, np.nan) for g in groups]
            # clipped at 0: the interval always holds the rate, but its ends are rounded
            err = np.maximum(
                np.array([[r - c[0] for r, c in zip(rates, cis)], [c[1] - r for r, c in zip(rates, cis)]]), 0.0
            )
            color = UAV1_COLOR if name == "success" else LIMIT_COLOR
            ax.bar(x, rates, color=color, alpha=0.7)
            ax.errorbar(x, rates, yerr=err, fmt="none", ecolor="black", capsize=4)
            ax.set_ylim(0, 1.05)
        else:
            data = []
            for rows in members:
                values = [columns[name][i] for i in rows if columns["success"][i] and columns[name][i] is not None]
                data.append(values if values else [np.nan])
            ax.boxplot(data, positions=x, widths=0.5)
            if name in ("total_time", "path_cost"):  # both span orders of magnitude between planners
                ax.set_yscale("log")
        ax.set_title(title, fontsize="medium")
        ax.set_xticks(x)
        ax.set_xticklabels(names, fontsize="small")
    return save_figure(fig, path)
