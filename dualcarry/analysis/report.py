"""Output of an `Analysis`: terminal summary, JSON report, CSV of the aligned series, PNG plot.
Every file goes through `atomic_write`."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..fileio import atomic_write
from ..numfmt import LENGTH_DECIMALS, TIME_DECIMALS, fixed
from .metrics import Analysis


def fmt(v: float | None, unit: str = "", digits: int = 3) -> str:
    """``v`` rounded to ``digits`` decimals with its unit ("n/a" for None), as the summaries print figures."""
    return "n/a" if v is None else f"{round(v, digits) + 0.0:.{digits}f}{unit}"  # + 0.0: never "-0.000"


def summary(a: Analysis) -> str:
    """The readable terminal summary."""
    r = a.to_dict()
    d = r["distance"]
    time_source = "header stamps" if r["time_source"] == "header" else "log time"
    lines = [
        f"log       {r['file']} ({r['duration']:.2f} s, time from {time_source})",
        f"uav1      {r['topics']['uav1']} ({r['samples']['uav1']} poses)",
        f"uav2      {r['topics']['uav2']} ({r['samples']['uav2']} poses)",
        f"gripper   {', '.join(r['topics']['gripper']) or 'none'}",
    ]
    lim = r["limits"]
    lines.append(
        f"limits    ideal {fmt(lim['ideal_distance'], ' m', 2)}, [{fmt(lim['min_distance'], '', 2)}, "
        f"{fmt(lim['max_distance'], '', 2)}] m ({lim['source']})"
    )
    within = "n/a" if d["within_limits"] is None else f"{100 * d['within_limits']:.1f} %"
    lines.append(
        f"distance  mean {fmt(d['mean'], ' m')}, rms deviation {fmt(d['rms_deviation'], ' m')}, "
        f"min {fmt(d['min'], ' m')}, max {fmt(d['max'], ' m')}, within limits {within}"
    )
    if r["distance_carrying"]:
        c = r["distance_carrying"]
        within = "n/a" if c["within_limits"] is None else f"{100 * c['within_limits']:.1f} %"
        lines.append(
            f"carrying  {len(r['carrying'])} phase(s): mean {fmt(c['mean'], ' m')}, min {fmt(c['min'], ' m')}, "
            f"max {fmt(c['max'], ' m')}, within limits {within}"
        )
    if "tracking" in r:
        t = r["tracking"]
        lines.append(
            f"plan      starts at t = {round(r['plan']['offset'], 2) + 0.0:.2f} s ({r['plan']['offset_source']})"
        )
        lines.append(
            f"tracking  uav1 rms {fmt(t['uav1']['rms'], ' m')} max {fmt(t['uav1']['max'], ' m')}; "
            f"uav2 rms {fmt(t['uav2']['rms'], ' m')} max {fmt(t['uav2']['max'], ' m')}"
        )
        s = r["sync_lag"]
        lines.append(
            f"sync lag  mean {fmt(s['mean'], ' s')}, max {fmt(s['max'], ' s')} "
            f"(signed mean {fmt(s['mean_signed'], ' s')}, positive: uav1 ahead)"
        )
    for e in r["gripper_events"]:
        lines.append(f"event     {e['t']:9.3f} s  {e['event']:<6} {e['topic']}")
    for g in r["gaps"]:
        lines.append(
            f"gap       {g['topic']}: {g['start']:.3f} to {g['end']:.3f} s ({g['duration']:.3f} s) not bridged"
        )
    for n in r["notes"]:
        lines.append(f"note      {n}")
    for w in r["damage"]["warnings"]:
        lines.append(f"warning   {w}")
    return "\n".join(lines)


def _clean(obj: Any) -> Any:
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_clean(v) for v in obj]
    return obj


def write_json(a: Analysis, path: str | Path, extra: dict[str, Any] | None = None) -> None:
    """The report, with ``extra`` keys added (e.g. ``compare``)."""
    with atomic_write(path, "w", encoding="utf-8") as h:
        json.dump(_clean({**a.to_dict(), **(extra or {})}), h, indent=2, allow_nan=False)
        h.write("\n")


def series(a: Analysis) -> tuple[list[str], np.ndarray]:
    """The aligned series as (header, rows): what `--csv` writes."""
    al = a.aligned
    cols = {"t": al.t}
    for name, p in (("uav1", al.uav1), ("uav2", al.uav2)):
        for k, axis in enumerate("xyz"):
            cols[f"{name}_{axis}"] = p[:, k]
    cols["distance"] = al.distance
    cols["valid"] = al.valid.astype(float)
    if a.plan is not None:
        cols["planned_distance"] = np.where(a.plan.in_window, a.plan.planned_distance, np.nan)
        cols["uav1_tracking_error"] = np.where(a.plan.in_window, a.plan.error1, np.nan)
        cols["uav2_tracking_error"] = np.where(a.plan.in_window, a.plan.error2, np.nan)
    if a.log.grippers:
        carrying = np.zeros(len(al.t))
        for s, e in a.carrying:
            carrying[(al.t >= s) & (al.t <= e)] = 1
        cols["carrying"] = carrying
    return list(cols), np.column_stack(list(cols.values()))


def write_csv(a: Analysis, path: str | Path) -> None:
    """The aligned series in the number style of every dualcarry CSV (`dualcarry.numfmt`): times to 1 µs (the
    grid step of a log is seldom a round number), lengths to 1 µm, the 0/1 flags as integers, missing values
    empty."""
    header, rows = series(a)
    flags = {"valid", "carrying"}
    decimals = [0 if name in flags else TIME_DECIMALS if name == "t" else LENGTH_DECIMALS for name in header]
    with atomic_write(path, "w", encoding="utf-8", newline="") as h:
        w = csv.writer(h, lineterminator="\n")
        w.writerow(header)
        for row in rows:
            w.writerow([fixed(v, d) for v, d in zip(row, decimals)])


def write_plot(a: Analysis, path: str | Path) -> None:
    """Distance over time with ideal, planned distance and limits, gripper events and carrying phases
    marked, gaps shaded (figures 5.3 and 7.2b of the thesis); with a map also the XY tracks over it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plotstyle import (
        CARRYING_COLOR,
        DISTANCE_COLOR,
        EVENT_COLORS,
        IDEAL_STYLE,
        LIMIT_STYLE,
        PLANNED_LABEL,
        PLANNED_STYLE,
        UAV1_COLOR,
        UAV2_COLOR,
        ideal_label,
        legend_outside,
        limits_label,
    )

    al = a.aligned
    with_map = a.map is not None
    fig, axes = plt.subplots(
        1,
        2 if with_map else 1,
        figsize=(16 if with_map else 10, 5.4),
        gridspec_kw={"width_ratios": [3, 2]} if with_map else None,
    )
    ax = axes[0] if with_map else axes
    d = np.where(al.valid, al.distance, np.nan)
    ax.plot(al.t, d, color=DISTANCE_COLOR, lw=1.2, label="measured distance")
    if a.plan is not None:
        ax.plot(
            al.t,
            np.where(a.plan.in_window, a.plan.planned_distance, np.nan),
            **PLANNED_STYLE,
            label=PLANNED_LABEL,
        )
    lim = a.limits
    if lim.ideal is not None:
        ax.axhline(lim.ideal, **IDEAL_STYLE, label=ideal_label(lim.ideal))
    for v in (lim.min, lim.max):
        if v is not None:
            ax.axhline(v, **LIMIT_STYLE)
    if lim.min is not None and lim.max is not None:
        ax.plot([], [], **LIMIT_STYLE, label=limits_label(lim.min, lim.max))
    elif lim.min is not None or lim.max is not None:
        (name, v) = ("min", lim.min) if lim.min is not None else ("max", lim.max)
        ax.plot([], [], **LIMIT_STYLE, label=f"{name} limit {v:g} m")
    for begin, end in a.carrying:
        ax.axvspan(
            begin, end, color=CARRYING_COLOR, alpha=0.12, label="carrying" if begin == a.carrying[0][0] else None
        )
    for i, g in enumerate(al.gaps):
        ax.axvspan(g.start, g.end, color="grey", alpha=0.3, label="gap (no data)" if i == 0 else None)
    seen = set()
    for e in a.events:
        ax.axvline(
            e.t,
            color=EVENT_COLORS[e.event],
            lw=0.8,
            ls="-." if e.event in ("on", "off") else "-",
            label=f"gripper {e.event}" if e.event not in seen else None,
        )
        seen.add(e.event)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("distance [m]")
    d_stats = a.distance
    within = d_stats.get("within_limits")
    ax.set_title(
        "Distance between UAVs"
        + (f": mean {d_stats['mean']:.2f} m" if d_stats.get("mean") is not None else "")
        + (f", within limits {100 * within:.1f} % of the time" if within is not None else "")
    )
    ax.grid(alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4, fontsize=8, frameon=False)
    if a.map is not None:
        from ..maps.plot import draw_map

        ax2 = axes[1]
        draw_map(ax2, a.map)
        if a.plan_trajectory is not None:
            tr = a.plan_trajectory
            ax2.plot(tr.uav1[:, 0], tr.uav1[:, 1], color=UAV1_COLOR, lw=0.8, ls="--", label="UAV1 planned")
            ax2.plot(tr.uav2[:, 0], tr.uav2[:, 1], color=UAV2_COLOR, lw=0.8, ls="--", label="UAV2 planned")
        for p, name, c in ((al.uav1, "UAV1 flown", UAV1_COLOR), (al.uav2, "UAV2 flown", UAV2_COLOR)):
            ax2.plot(
                np.where(al.valid, p[:, 0], np.nan), np.where(al.valid, p[:, 1], np.nan), color=c, lw=1.2, label=name
            )
        ax2.set_title("Tracks")
        legend_outside(ax2)
    with atomic_write(path, "wb") as h:
        fig.savefig(h, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
