"""What the analysis computes from a `FlightLog`: the common time base, the distance between the UAVs against
the ideal, planned and limit values, tracking errors and synchronization lag against a plan, gripper events
and the carrying phase. The methods are described in docs/analysis.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, JobFailed
from .channels import FlightLog, GripperTrack

if TYPE_CHECKING:
    from ..maps import Map
    from ..planfile import Trajectory

GAP_FACTOR = 5.0  # an interval longer than GAP_FACTOR x the track's median interval is a gap
SYNC_WINDOW = 10.0  # s: how far from the expected trajectory time the projection searches
MAX_SAMPLES = 50_000_000  # about 5 days at 100 Hz
SYNC_MIN_SPEED = 0.05  # m/s: below this planned speed the time along a trajectory is ambiguous


@dataclass
class Limits:
    ideal: float | None = None
    min: float | None = None
    max: float | None = None
    source: str = "none"


@dataclass
class Gap:
    topic: str
    start: float  # s since the first pose message
    end: float

    def to_dict(self) -> dict[str, Any]:
        return {"topic": self.topic, "start": self.start, "end": self.end, "duration": self.end - self.start}


@dataclass
class Aligned:
    """Both tracks on one uniform time base. ``valid`` is False where either track has a gap: those samples
    carry interpolated numbers but no statistic uses them."""

    t: np.ndarray
    uav1: np.ndarray  # (N, 3)
    uav2: np.ndarray
    valid: np.ndarray
    dt: float
    gaps: list[Gap]
    max_gap: dict[str, float]

    @property
    def distance(self) -> np.ndarray:
        """Horizontal distance between the UAV centres (metres)."""
        return np.asarray(np.hypot(self.uav2[:, 0] - self.uav1[:, 0], self.uav2[:, 1] - self.uav1[:, 1]))


def _unique_times(t: np.ndarray, xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drops repeated stamps (the last sample of a stamp wins)."""
    keep = np.ones(len(t), dtype=bool)
    keep[:-1] = t[1:] != t[:-1]
    return t[keep], xyz[keep]


def align(log: FlightLog, max_gap: float | None = None) -> Aligned:
    """Resamples both UAV tracks linearly onto a uniform grid over the time both cover.

    The grid step is the smaller of the two tracks' median sample intervals. An interval between consecutive
    samples of a track longer than ``max_gap`` (default GAP_FACTOR x that track's median interval) is a gap:
    grid samples inside it are marked invalid and the gap is reported, never bridged.
    """
    t0 = log.t0_ns
    tracks = []
    for tr in (log.uav1, log.uav2):
        t = (tr.t_ns - t0) / 1e9
        t, xyz = _unique_times(t, tr.xyz)
        if len(t) < 2:
            raise JobFailed(f"{tr.topic}: fewer than two distinct pose times; nothing to analyse")
        tracks.append((tr.topic, t, xyz))
    start = max(tracks[0][1][0], tracks[1][1][0])
    end = min(tracks[0][1][-1], tracks[1][1][-1])
    if end <= start:
        raise JobFailed(f"{log.uav1.topic} and {log.uav2.topic} do not overlap in time")
    medians = [float(np.median(np.diff(t))) for _, t, _ in tracks]
    dt = max(min(medians), 1e-4)
    n = int(np.floor((end - start) / dt + 1e-9)) + 1
    if n > MAX_SAMPLES:
        raise JobFailed(
            f"the tracks overlap for {end - start:.1f} s at a {dt:g} s step: more than {MAX_SAMPLES} "
            "samples; check the stamps (--time log uses the log time)"
        )
    grid = start + dt * np.arange(n)
    valid = np.ones(n, dtype=bool)
    gaps: list[Gap] = []
    out = []
    limits = {}
    for (topic, t, xyz), med in zip(tracks, medians):
        limit = max_gap if max_gap is not None else GAP_FACTOR * med
        limits[topic] = limit
        out.append(np.column_stack([np.interp(grid, t, xyz[:, k]) for k in range(3)]))
        steps = np.diff(t)
        for i in np.flatnonzero(steps > limit):
            gaps.append(Gap(topic, float(t[i]), float(t[i + 1])))
            eps = 1e-6 * dt  # a grid sample on a track sample (up to rounding) is not inside the gap
            valid &= ~((grid > t[i] + eps) & (grid < t[i + 1] - eps))
    gaps.sort(key=lambda g: (g.start, g.topic))
    return Aligned(grid, out[0], out[1], valid, dt, gaps, limits)


def distance_stats(d: np.ndarray, limits: Limits) -> dict[str, Any]:
    """Mean, RMS deviation from the ideal, min, max and the share of samples within the limits."""
    if len(d) == 0:
        return {"mean": None, "rms_deviation": None, "min": None, "max": None, "within_limits": None, "samples": 0}
    stats: dict[str, Any] = {"mean": float(d.mean()), "min": float(d.min()), "max": float(d.max())}
    stats["samples"] = int(len(d))
    stats["rms_deviation"] = None if limits.ideal is None else float(np.sqrt(np.mean((d - limits.ideal) ** 2)))
    if limits.min is None or limits.max is None:
        stats["within_limits"] = None
    else:
        stats["within_limits"] = float(np.mean((d >= limits.min) & (d <= limits.max)))
    return stats


# --------------------------------------------------------------------------------------------------------------
# Gripper


@dataclass
class GripperEvent:
    t: float
    topic: str
    event: str  # "attach", "detach", "on", "off"

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t, "topic": self.topic, "event": self.event}


def gripper_events(grippers: list[GripperTrack], t0_ns: int) -> list[GripperEvent]:
    """Changes of the state flags between consecutive messages. A flag holds its value until the next
    message says otherwise; the first message sets the initial state without an event."""
    events = []
    for g in grippers:
        t = (g.t_ns - t0_ns) / 1e9
        for flag, up, down in ((g.gripping, "attach", "detach"), (g.gripper_on, "on", "off")):
            change = np.flatnonzero(flag[1:] != flag[:-1]) + 1
            for i in change:
                events.append(GripperEvent(float(t[i]), g.topic, up if flag[i] else down))
    events.sort(key=lambda e: (e.t, e.topic, e.event))
    return events


def carrying_phases(grippers: list[GripperTrack], t0_ns: int, t_end: float) -> list[tuple[float, float]]:
    """Intervals during which every gripper topic reports ``gripping_object`` (states held between messages;
    before a topic's first message its state is unknown and counts as not gripping)."""
    if not grippers:
        return []
    times = np.unique(np.concatenate([(g.t_ns - t0_ns) / 1e9 for g in grippers]))
    state = np.ones(len(times), dtype=bool)
    for g in grippers:
        t = (g.t_ns - t0_ns) / 1e9
        idx = np.searchsorted(t, times, side="right") - 1
        state &= (idx >= 0) & g.gripping[np.clip(idx, 0, None)]
    phases = []
    start = None
    for ti, s in zip(times, state):
        if s and start is None:
            start = float(ti)
        elif not s and start is not None:
            phases.append((start, float(ti)))
            start = None
    if start is not None:
        phases.append((start, max(float(t_end), start)))
    return phases


# --------------------------------------------------------------------------------------------------------------
# Plan comparison


@dataclass
class PlanComparison:
    offset: float  # log time (s since the first pose) at which the plan's t = 0 falls
    offset_source: str  # "given" or "fitted"
    window: tuple[float, float]
    planned_distance: np.ndarray  # on the aligned grid (plan clamped to its ends outside its window)
    in_window: np.ndarray
    error1: np.ndarray  # horizontal tracking errors on the grid
    error2: np.ndarray
    tracking: dict[str, Any]
    sync_t: np.ndarray
    sync_lag: np.ndarray  # s, positive: UAV1 ahead along its trajectory
    sync: dict[str, Any]


def _plan_at(traj: Trajectory, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    tt = traj.t
    tau = np.clip(tau, tt[0], tt[-1])
    p1 = np.column_stack([np.interp(tau, tt, traj.uav1[:, k]) for k in range(2)])
    p2 = np.column_stack([np.interp(tau, tt, traj.uav2[:, k]) for k in range(2)])
    return p1, p2


def fit_offset(al: Aligned, traj: Trajectory) -> float:
    """The plan start (log time) that minimises the mean squared horizontal tracking error of both UAVs, the
    plan held at its first and last samples outside its span: a coarse scan, then golden-section refinement."""
    sel = np.flatnonzero(al.valid)
    if len(sel) > 4000:
        sel = sel[np.linspace(0, len(sel) - 1, 4000).astype(int)]
    t = al.t[sel]
    a, b = al.uav1[sel, :2], al.uav2[sel, :2]

    def cost(off: float) -> float:
        p1, p2 = _plan_at(traj, t - off)
        return float(np.mean(np.sum((a - p1) ** 2, axis=1) + np.sum((b - p2) ** 2, axis=1)))

    T = float(traj.t[-1] - traj.t[0])
    lo, hi = float(al.t[0] - T), float(al.t[-1])
    grid = np.linspace(lo, hi, 401)
    costs = [cost(o) for o in grid]
    k = int(np.argmin(costs))
    step = grid[1] - grid[0]
    x0, x1 = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    g = (np.sqrt(5) - 1) / 2
    c, d = x1 - g * (x1 - x0), x0 + g * (x1 - x0)
    fc, fd = cost(c), cost(d)
    while x1 - x0 > min(1e-4, step):
        if fc < fd:
            x1, d, fd = d, c, fc
            c = x1 - g * (x1 - x0)
            fc = cost(c)
        else:
            x0, c, fc = c, d, fd
            d = x0 + g * (x1 - x0)
            fd = cost(d)
    return float((x0 + x1) / 2)


def _time_along(
    points: np.ndarray, t_expected: np.ndarray, tt: np.ndarray, path: np.ndarray, window: float
) -> np.ndarray:
    """For each point, the trajectory time of its nearest point on the trajectory polyline, searched among
    the segments within ``window`` seconds of ``t_expected``."""
    dt = float(np.median(np.diff(tt)))
    half = int(np.ceil(window / dt))
    seg_a, seg_b = path[:-1], path[1:]
    out = np.empty(len(points))
    for i, (p, te) in enumerate(zip(points, t_expected)):
        k = int(np.clip(np.searchsorted(tt, te), 0, len(tt) - 1))
        lo, hi = max(k - half, 0), min(k + half, len(seg_a))
        a, b = seg_a[lo:hi], seg_b[lo:hi]
        ab = b - a
        den = np.sum(ab * ab, axis=1)
        u = np.where(den > 0, np.sum((p - a) * ab, axis=1) / np.where(den > 0, den, 1), 0.0)
        u = np.clip(u, 0, 1)
        q = a + ab * u[:, None]
        j = int(np.argmin(np.sum((q - p) ** 2, axis=1)))
        out[i] = tt[lo + j] + u[j] * (tt[lo + j + 1] - tt[lo + j])
    return out


def compare_plan(al: Aligned, traj: Trajectory | None, offset: float | None = None) -> PlanComparison:
    """Tracking errors and synchronization lag against a plan's trajectory (see docs/analysis.md)."""
    if traj is None or len(traj.t) < 2:
        raise InputError("the plan has no sampled trajectory to compare with")
    source = "given"
    if offset is None:
        offset = fit_offset(al, traj)
        source = "fitted"
    T0, T1 = float(traj.t[0]), float(traj.t[-1])
    tau = al.t - offset
    p1, p2 = _plan_at(traj, tau)
    planned = np.hypot(p2[:, 0] - p1[:, 0], p2[:, 1] - p1[:, 1])
    in_window = (tau >= T0) & (tau <= T1)
    e1 = np.hypot(*(al.uav1[:, :2] - p1).T)
    e2 = np.hypot(*(al.uav2[:, :2] - p2).T)
    use = in_window & al.valid
    tracking = {}
    for name, e in (("uav1", e1), ("uav2", e2)):
        sel = e[use]
        tracking[name] = (
            {"rms": float(np.sqrt(np.mean(sel**2))), "max": float(sel.max())}
            if len(sel)
            else {"rms": None, "max": None}
        )
    # Synchronization: sampled at the plan's own step inside the window.
    step = max(int(round(traj.dt / al.dt)), 1)
    idx = np.flatnonzero(use)[::step]
    sync_t = al.t[idx]
    lag = np.full(len(idx), np.nan)
    if len(idx):
        te = sync_t - offset
        tau1 = _time_along(al.uav1[idx, :2], te, traj.t, traj.uav1[:, :2], SYNC_WINDOW)
        tau2 = _time_along(al.uav2[idx, :2], te, traj.t, traj.uav2[:, :2], SYNC_WINDOW)
        v1 = _planned_speed(traj, traj.uav1, tau1)
        v2 = _planned_speed(traj, traj.uav2, tau2)
        ok = (v1 >= SYNC_MIN_SPEED) & (v2 >= SYNC_MIN_SPEED)
        lag = np.where(ok, tau1 - tau2, np.nan)
    good = lag[np.isfinite(lag)]
    sync = (
        {
            "mean": float(np.mean(np.abs(good))),
            "max": float(np.max(np.abs(good))),
            "mean_signed": float(np.mean(good)),
            "samples": int(len(good)),
        }
        if len(good)
        else {"mean": None, "max": None, "mean_signed": None, "samples": 0}
    )
    return PlanComparison(
        offset, source, (offset + T0, offset + T1), planned, in_window, e1, e2, tracking, sync_t, lag, sync
    )


def _planned_speed(traj: Trajectory, path: np.ndarray, tau: np.ndarray) -> np.ndarray:
    v = np.hypot(*np.gradient(path[:, :2], traj.t, axis=0).T)
    return np.asarray(np.interp(tau, traj.t, v))


# --------------------------------------------------------------------------------------------------------------
# The carried object (a simulated flight's; `dualcarry simulate`'s summary and `dualcarry analyze` both)

UAV_NAMES = ("uav1", "uav2")


def _intervals(mask: np.ndarray, t: np.ndarray, period: float) -> list[tuple[float, float]]:
    """The runs of True in ``mask`` as (start, end) times: sample i covers (t[i] - period, t[i]]."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], np.asarray(mask, dtype=np.int8), [0]])))
    return [(float(t[a] - period), float(t[b - 1])) for a, b in zip(edges[::2], edges[1::2])]


def object_figures(
    t: np.ndarray,
    period: float,
    over: np.ndarray,
    tension: np.ndarray,
    swing: np.ndarray,
    height: np.ndarray,
    slack: np.ndarray,
) -> dict[str, Any]:
    """The object's figures: per UAV its string's tension (max, mean, min), the swing (max, rms; degrees) and the height
    of the object's top (min, max) over the samples ``over``; the slack intervals (``slack`` (N, 2): a holding
    gripper's string went slack in the sample, each sample covering ``period`` s up to its time) and each
    string's slack time over the whole flight."""
    out: dict[str, Any] = {"tension": None, "swing": None, "height": None}
    if over.any():
        tn = tension[over]
        out["tension"] = {
            UAV_NAMES[u]: {"max": float(tn[:, u].max()), "mean": float(tn[:, u].mean()), "min": float(tn[:, u].min())}
            for u in range(2)
        }
        sw = swing[over]
        sw = sw[np.isfinite(sw)]
        if len(sw):
            out["swing"] = {"max_deg": float(sw.max()), "rms_deg": float(np.sqrt(np.mean(sw**2)))}
        out["height"] = {"min": float(height[over].min()), "max": float(height[over].max())}
    out["slack_intervals"] = [
        {"uav": UAV_NAMES[u], "start": a, "end": b} for u in range(2) for a, b in _intervals(slack[:, u], t, period)
    ]
    out["slack_time"] = {UAV_NAMES[u]: float(slack[:, u].sum() * period) for u in range(2)}
    return out


def thrust_margins(thrust_ratio: np.ndarray, over: np.ndarray) -> dict[str, float | None]:
    """Each UAV's least thrust margin, 1 - thrust / its largest thrust, over the samples ``over`` (all of them
    when none is)."""
    if len(thrust_ratio) == 0:
        return {u: None for u in UAV_NAMES}
    rows = over if over.any() else np.ones(len(thrust_ratio), dtype=bool)
    return {UAV_NAMES[u]: float(1.0 - thrust_ratio[rows, u].max()) for u in range(2)}


def log_object(log: FlightLog, phases: list[tuple[float, float]]) -> dict[str, Any] | None:
    """The object's figures from a simulated log's object topics (`logtopics`), over the carrying phases the
    grippers report (the whole log without gripper topics); None when the log has none of them."""
    from ..logtopics import OBJECT_SWING_TOPIC, STRING_FORCE_TOPIC, STRING_SLACK_TOPIC, THRUST_RATIO_TOPIC

    series = log.series
    forces = [series.get(STRING_FORCE_TOPIC.format(uav=u)) for u in UAV_NAMES]
    if forces[0] is None or forces[1] is None or not len(forces[0]):
        return None
    base = forces[0].t_ns
    t0 = log.t0_ns
    t = (base - t0) / 1e9
    period = float(np.median(np.diff(t))) if len(t) > 1 else 0.0

    def at_base(track_t: np.ndarray, values: np.ndarray, fill: Any) -> np.ndarray:
        """Each base sample's value from a track stamped with the same times (missing: ``fill``)."""
        out = np.full((len(base),) + values.shape[1:], fill, dtype=np.float64)
        idx = np.searchsorted(track_t, base)
        ok = idx < len(track_t)
        ok[ok] = track_t[idx[ok]] == base[ok]
        out[ok] = values[idx[ok]]
        return out

    def held(track: Any) -> np.ndarray:
        """An on-change flag held until its next message (False before the first)."""
        if track is None or not len(track):
            return np.zeros(len(base), dtype=bool)
        idx = np.searchsorted(track.t_ns, base, side="right") - 1
        return np.asarray((idx >= 0) & (track.values[np.clip(idx, 0, None)] > 0.5))

    tension = np.column_stack([np.linalg.norm(at_base(f.t_ns, f.values, 0.0), axis=1) for f in forces if f is not None])
    swing_track = series.get(OBJECT_SWING_TOPIC)
    swing = (
        at_base(swing_track.t_ns, swing_track.values, np.nan) if swing_track is not None else np.full(len(base), np.nan)
    )
    pose = log.object_pose
    height = at_base(pose.t_ns, pose.xyz[:, 2], np.nan) if pose is not None else np.full(len(base), np.nan)
    slack = np.column_stack([held(series.get(STRING_SLACK_TOPIC.format(uav=u))) for u in UAV_NAMES])
    over = np.zeros(len(base), dtype=bool)
    for a, b in phases:
        over |= (t >= a) & (t <= b)
    if not phases and not log.grippers:
        over[:] = True
    out = object_figures(t, period, over & np.isfinite(height), tension, swing, height, slack)
    ratios = [series.get(THRUST_RATIO_TOPIC.format(uav=u)) for u in UAV_NAMES]
    if all(r is not None and len(r) for r in ratios):
        ratio = np.column_stack([at_base(r.t_ns, r.values, np.nan) for r in ratios if r is not None])
        good = np.isfinite(ratio).all(axis=1)
        out["thrust_margin"] = thrust_margins(ratio[good], over[good])
    out["over"] = "carrying" if phases else "whole log"
    out["topics"] = sorted(series) + ([pose.topic] if pose is not None else [])
    return out


@dataclass
class Analysis:
    """The result of `dualcarry.analysis.analyze`; `to_dict` is the `--json` report (SPEC §5 keys and more)."""

    log: FlightLog
    aligned: Aligned
    limits: Limits
    distance: dict[str, Any]
    distance_carrying: dict[str, Any] | None
    events: list[GripperEvent]
    carrying: list[tuple[float, float]]
    plan: PlanComparison | None = None
    plan_distance: dict[str, Any] | None = None
    map: Map | None = None  # the loaded map, for the XY plot
    plan_trajectory: Trajectory | None = None
    notes: list[str] = field(default_factory=list)
    #: A simulated log's object figures (`log_object`), None for a log without object topics.
    object: dict[str, Any] | None = None

    @property
    def duration(self) -> float:
        t0 = self.log.t0_ns
        return float((max(self.log.uav1.t_ns[-1], self.log.uav2.t_ns[-1]) - t0) / 1e9)

    def to_dict(self) -> dict[str, Any]:
        al = self.aligned
        out = {
            "duration": self.duration,
            "file": str(self.log.path),
            "time_source": self.log.time_source,
            "topics": {
                "uav1": self.log.uav1.topic,
                "uav2": self.log.uav2.topic,
                "gripper": [g.topic for g in self.log.grippers],
            },
            "samples": {
                "uav1": len(self.log.uav1),
                "uav2": len(self.log.uav2),
                "aligned": int(len(al.t)),
                "aligned_valid": int(al.valid.sum()),
                "dt": al.dt,
            },
            "limits": {
                "ideal_distance": self.limits.ideal,
                "min_distance": self.limits.min,
                "max_distance": self.limits.max,
                "source": self.limits.source,
            },
            "distance": self.distance,
            "distance_carrying": self.distance_carrying,
            "gaps": [g.to_dict() for g in al.gaps],
            "gripper_events": [e.to_dict() for e in self.events],
            "carrying": [{"start": a, "end": b} for a, b in self.carrying],
            "damage": self.log.damage.to_dict(),
            "notes": list(self.log.notes) + list(self.notes),
        }
        if self.object is not None:
            out["object"] = self.object
        if self.plan is not None:
            out["tracking"] = self.plan.tracking
            out["sync_lag"] = self.plan.sync
            out["plan"] = {
                "offset": self.plan.offset,
                "offset_source": self.plan.offset_source,
                "window": list(self.plan.window),
                "distance_vs_planned": self.plan_distance,
            }
        return out
