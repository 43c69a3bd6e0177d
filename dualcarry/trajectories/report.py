"""Figures of a sampled trajectory: what `dualcarry export --report` / ``--json`` print and what a plan keeps in
``extra["trajectory"]``.

All speeds and accelerations are the finite differences of the samples (UAVs at rest before and after), the
way the trackers see them. The lower bound is the time no timing of the same path can beat: the longer UAV
path over ``max_speed``, plus ``max_speed / max_acceleration`` to start from and come back to rest. A slow-down
is a run of samples, between the first and the last sample where the faster UAV moves at ``SLOW`` × max_speed
or more, in which it moves slower than that.

The flown figures (`flown_figures`: max |d − l|, integrated cost, path length, smallest clearance) are those of the
samples and the straight lines between them, what a tracker interpolates (the core's
`planning::quality::polyline_figures`); ``max_deviation.samples`` and ``min_clearance`` are the same two numbers.
``max_deviation.raw_path`` is that of the path the trajectory was made from (the smoothed one when there is
one) flown as straight body motions (`body`), before blending.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from ..planfile import Trajectory
from ..planning.quality import CostLike
from .blending import TimedPath
from .timing import configs, limit_violations

if TYPE_CHECKING:
    from ..maps import Map

SLOW = 0.3  # fraction of max_speed below which the faster UAV counts as slowed down


def slowdowns(traj: Trajectory, max_speed: float) -> int:
    """How often the faster UAV's speed falls below ``SLOW · max_speed`` between start and goal."""
    if len(traj.t) < 2:
        return 0
    speed = np.maximum(*(np.hypot(*np.diff(u[:, :2], axis=0).T) / traj.dt for u in (traj.uav1, traj.uav2)))
    fast = np.flatnonzero(speed >= SLOW * max_speed)
    if len(fast) == 0:
        return 0
    slow = speed[fast[0] : fast[-1] + 1] < SLOW * max_speed
    return int(np.sum(slow[1:] & ~slow[:-1]))


def flown_figures(m: Map, traj: Trajectory, cost: CostLike = None) -> dict[str, float]:
    """The flown figures of ``traj`` on map ``m`` under the configuration cost ``cost`` (default eq. 6.1): its
    samples and the straight lines between them (`_core.polyline_figures`; docs/planning.md, "Path figures")."""
    q = np.ascontiguousarray(configs(traj))
    return dict(_core.polyline_figures(m.exact_world, q, float(m.formation.ideal_distance), cost))


def trajectory_figures(
    m: Map | None,
    traj: Trajectory,
    *,
    max_speed: float,
    max_acceleration: float,
    raw_path: np.ndarray | None = None,
    blended: TimedPath | None = None,
    path_length: tuple[float, float] | None = None,
    cost: CostLike = None,
) -> dict[str, Any]:
    """The figures of ``traj`` on map ``m`` (None: no clearance, no flown figures) under the plan's cost kind
    ``cost``. The UAV path lengths come from ``blended`` (along its curves), else ``path_length``, else the
    polyline through the samples (a little shorter)."""
    q = configs(traj)
    dt = traj.dt
    per_uav: dict[str, dict[str, float]] = {"max_speed": {}, "max_acceleration": {}}
    for name, uav in (("uav1", traj.uav1), ("uav2", traj.uav2)):
        speed, accel, _, _ = limit_violations(uav[:, :2], dt, max_speed, max_acceleration)
        per_uav["max_speed"][name] = float(speed.max(initial=0.0))
        per_uav["max_acceleration"][name] = float(accel.max(initial=0.0))
    if blended is not None:
        lengths, length_source = blended.uav_lengths(), "blended path"
    elif path_length is not None:
        lengths, length_source = (float(path_length[0]), float(path_length[1])), "stored"
    else:
        steps = np.diff(q, axis=0)
        lengths = (float(np.hypot(*steps[:, :2].T).sum()), float(np.hypot(*steps[:, 2:].T).sum()))
        length_source = "samples"
    flight = float(traj.t[-1]) if len(traj.t) else 0.0
    lower = max(lengths) / max_speed + (max_speed / max_acceleration if max(lengths) > 0 else 0.0)
    out: dict[str, Any] = {
        "flight_time": flight,
        "samples": len(traj.t),
        "dt": dt,
        "limits": {"max_speed": max_speed, "max_acceleration": max_acceleration},
        "path_length": {"uav1": lengths[0], "uav2": lengths[1], "source": length_source},
        "lower_bound": lower,
        "lower_bound_ratio": flight / lower if lower > 0 else 1.0,
        **per_uav,
        "slowdowns": slowdowns(traj, max_speed),
        "max_deviation": {"samples": None, "raw_path": None},
        "min_clearance": None,
    }
    blending = dict(blended.blending) if isinstance(blended, _core.BodyCurve) else None
    if m is not None:
        ideal = float(m.formation.ideal_distance)
        flown = flown_figures(m, traj, cost)
        out["max_deviation"]["samples"] = flown["max_deviation"]
        before: float | None = None
        if isinstance(blended, _core.BodyCurve) and blending is not None and "max_deviation_path" in blending:
            before, nodes = float(blending["max_deviation_path"]), blended.nodes
        elif raw_path is not None:
            nodes = np.ascontiguousarray(raw_path, dtype=np.float64)
            lo, hi = _core.BodyCurve.straight(nodes).distance_range()
            before = float(max(hi - ideal, ideal - lo))
        if before is not None:
            # zero up to rounding is 0, by the core's rule, as for every other figure
            before = _core.zero_if_rounding(before, _core.rounding_limits(ideal, nodes, cost)[0])
            out["max_deviation"]["raw_path"] = before
            if blending is not None and "max_deviation_path" in blending:
                blending["max_deviation_path"] = before
        out["min_clearance"] = flown["min_clearance"]
        out["flown"] = flown
    if blending is not None:
        out["blending"] = blending
    return out


def format_figures(fig: dict[str, Any]) -> str:
    """The human form of `trajectory_figures`, a few lines."""

    def pair(key: str, unit: str) -> str:
        return f"UAV1 {fig[key]['uav1']:.3f}, UAV2 {fig[key]['uav2']:.3f} {unit}"

    lim = fig["limits"]
    longer = max(fig["path_length"]["uav1"], fig["path_length"]["uav2"])
    lines = [
        f"flight time {fig['flight_time']:.1f} s ({fig['samples']} samples every {fig['dt']:g} s); lower bound "
        f"{fig['lower_bound']:.1f} s (longer UAV path {longer:.2f} m"
        f" / {lim['max_speed']:g} m/s + {lim['max_speed'] / lim['max_acceleration']:g} s): "
        f"{fig['lower_bound_ratio']:.3f}x",
        f"max speed {pair('max_speed', 'm/s')} (limit {lim['max_speed']:g})",
        f"max acceleration {pair('max_acceleration', 'm/s²')} (limit {lim['max_acceleration']:g})",
        f"slow-downs below {SLOW:g} x max speed between start and goal: {fig['slowdowns']}",
    ]
    flown = fig.get("flown")
    if flown:
        from ..numfmt import figure
        from ..planning.figures import figures_sentence

        lines.append(f"flown (the samples and the lines between them): {figures_sentence(flown)}")
        dev = fig["max_deviation"]["raw_path"]
        if dev is not None:
            lines.append(f"max |d - l| of the path before blending {figure(dev, 'm')}")
    blend = fig.get("blending")
    if blend:
        lines.append(
            f"corners {blend['corners']}: {blend['blended']} blended ({blend['shrunk']} shrunk), {blend['raw']} raw "
            f"(passed at rest); {blend.get('kinks_dropped', 0)} kink nodes dropped"
        )
    return "\n".join(lines)
