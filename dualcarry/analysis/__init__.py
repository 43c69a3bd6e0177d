"""Flight-log analysis (`dualcarry analyze`): read an MCAP log, put both UAVs on one time base, compare their
distance with the ideal, planned and limit values, the tracking with a plan, and find the gripper events.

    from dualcarry.analysis import analyze
    a = analyze("flight.mcap", plan="plan.json", limits=(2.0, 3.2))
    a.to_dict()["distance"]["within_limits"]
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from .channels import FlightLog
from .metrics import (
    Aligned,
    Analysis,
    GripperEvent,
    Limits,
    align,
    carrying_phases,
    compare_plan,
    distance_stats,
    gripper_events,
    log_object,
)
from .reading import read_log, scan_log

if TYPE_CHECKING:  # the maps and the plan file load only when an analysis needs them
    from ..maps import Formation, Map
    from ..planfile import PlanDocument
    from .gripperlog import GripperAnalysis

__all__ = [
    "analyze",
    "analyze_log",
    "read_log",
    "scan_log",
    "align",
    "Analysis",
    "Aligned",
    "FlightLog",
    "GripperEvent",
    "Limits",
    "resolve_limits",
]


def _formation_limits(formation: Formation, source: str) -> Limits:
    return Limits(float(formation.ideal_distance), float(formation.min_distance), float(formation.max_distance), source)


def _load_map(path: str | Path) -> Map:
    from ..maps import load_map

    return load_map(path)


def resolve_limits(
    limits: tuple[float, float] | None = None,
    ideal: float | None = None,
    map_obj: Map | None = None,
    plan_doc: PlanDocument | None = None,
    plan_path: str | Path | None = None,
) -> tuple[Limits, Map | None]:
    """The distance limits, in order: ``limits=(min, max)`` given, the map's formation, the plan's map
    (its recorded file, relative to the working directory or to the plan), else none. ``ideal`` overrides the
    ideal distance (default: the map's, else the middle of the given limits). Returns (limits, map or None)."""
    m = map_obj
    unusable = None  # why the plan's recorded map could not give the limits, said where the limits are shown
    if m is None and plan_doc is not None and plan_doc.map_file:
        for cand in (Path(plan_doc.map_file), Path(plan_path).parent / plan_doc.map_file if plan_path else None):
            if cand is not None and cand.is_file():
                try:
                    m = _load_map(cand)
                    break
                except InputError as err:  # the plan's map was edited into a broken file since: say so, go on
                    unusable = f"none: the plan's map {cand} cannot be read: {err}"
                    m = None
    if m is not None:
        lim = _formation_limits(m.formation, f"map {getattr(m, 'file', '') or getattr(m, 'name', '')}")
    else:
        lim = Limits(source=unusable or "none")
    if limits is not None:
        lo, hi = (float(v) for v in limits)
        if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0 or hi < lo:
            raise InputError(f"--limits: need 0 <= MIN <= MAX, got {lo} {hi}")
        lim = Limits(lim.ideal if lim.ideal is not None else (lo + hi) / 2, lo, hi, "--limits")
    if ideal is not None:
        if not np.isfinite(ideal) or ideal <= 0:
            raise InputError(f"--ideal must be a positive distance, got {ideal}")
        lim = Limits(float(ideal), lim.min, lim.max, lim.source)
    return lim, m


def _metadata_limits(log: FlightLog, ideal: float | None) -> Limits | None:
    """The distance limits an exported plan's MCAP stores in its ``dualcarry`` metadata record, or None."""
    meta = log.metadata.get("dualcarry", {})
    try:
        lo, hi = float(meta["min_distance"]), float(meta["max_distance"])
        mid = float(meta["ideal_distance"]) if "ideal_distance" in meta else (lo + hi) / 2
    except (KeyError, ValueError):
        return None
    if not (np.isfinite(lo) and np.isfinite(hi) and np.isfinite(mid)) or not 0 <= lo <= hi:
        return None
    return Limits(float(ideal) if ideal is not None else mid, lo, hi, "log metadata")


def check_plan_matches_log(plan_doc: PlanDocument, plan_path: str | Path | None, log: FlightLog) -> None:
    """Refuse (`InputError`) a plan made on another map than the one the log records (its ``dualcarry``
    metadata's ``map_sha256``): the comparison would measure the distance between two different flights."""
    meta = log.metadata.get("dualcarry", {})
    logged = meta.get("map_sha256")
    if not logged or logged == plan_doc.map_sha256:
        return
    plan_name = plan_path if plan_path is not None else "the plan"
    raise InputError(
        f"{plan_name} was made on map {plan_doc.map_name!r} (sha256 {plan_doc.map_sha256[:12]}), but {log.path} "
        f"was recorded for map {meta.get('map_name', '?')!r} (sha256 {logged[:12]}); give --force to compare anyway"
    )


def analyze_log(
    log: str | Path,
    **options: Any,
) -> Analysis | GripperAnalysis:
    """What `dualcarry analyze` does with one log: `analyze` (``options`` are its keywords), or, for a log with
    gripper status and no UAV poses (`gripper monitor --record`) when neither a plan nor a UAV topic is asked for,
    its gripper events and Hall statistics (`gripperlog.GripperAnalysis`)."""
    from .gripperlog import GripperAnalysis
    from .reading import NoPoses, select_grippers

    try:
        return analyze(log, **options)
    except NoPoses as err:
        wanted = [options.get(k) for k in ("plan", "uav1_topic", "uav2_topic", "limits", "map")]
        if not err.scan.grippers or any(w is not None for w in wanted) or err.scan.poses:
            raise
        grippers = select_grippers(err.scan, options.get("gripper_topics"))
        channels = sorted(err.scan.channels.values(), key=lambda c: c.topic)
        return GripperAnalysis(Path(log), grippers, channels, err.scan.damage)


def analyze(
    log: str | Path | FlightLog,
    *,
    plan: str | Path | PlanDocument | None = None,
    map: str | Path | Map | None = None,
    limits: tuple[float, float] | None = None,
    ideal: float | None = None,
    plan_offset: float | None = None,
    max_gap: float | None = None,
    uav1_topic: str | None = None,
    uav2_topic: str | None = None,
    gripper_topics: list[str] | None = None,
    time: str = "header",
    progress: Callable[[int, int], None] | None = None,
    force: bool = False,
) -> Analysis:
    """Analyses a flight log. ``plan``: a path or `PlanDocument`; ``map``: a path (or shipped map name) or
    loaded map; ``plan_offset``: log time (s since the first pose) at which the plan starts (default: fitted).
    Without limits, map or plan map, the limits stored in the log's ``dualcarry`` metadata (an exported plan's
    MCAP) are used. A plan made on another map than the log's metadata names is refused unless ``force``."""
    from ..planfile import PlanDocument, load_plan

    plan_path = None
    plan_doc = plan if isinstance(plan, PlanDocument) or plan is None else None
    if plan is not None and not isinstance(plan, PlanDocument):
        plan_path = Path(plan)
        plan_doc = load_plan(plan_path)
    given_map = _load_map(map) if isinstance(map, (str, Path)) else map
    if max_gap is not None and not max_gap > 0:
        raise InputError(f"--max-gap must be positive, got {max_gap}")
    lim, map_obj = resolve_limits(limits, ideal, given_map, plan_doc, plan_path)
    if not isinstance(log, FlightLog):
        log = read_log(
            log,
            uav1_topic=uav1_topic,
            uav2_topic=uav2_topic,
            gripper_topics=gripper_topics,
            time=time,
            progress=progress,
        )
    if plan_doc is not None and not force:
        check_plan_matches_log(plan_doc, plan_path, log)
    if lim.min is None and limits is None:
        lim = _metadata_limits(log, ideal) or lim
    al = align(log, max_gap)
    ok = al.valid
    d = al.distance
    stats = distance_stats(d[ok], lim)
    t_end = float(al.t[-1])
    events = gripper_events(log.grippers, log.t0_ns)
    phases = carrying_phases(log.grippers, log.t0_ns, t_end)
    carrying = None
    if phases:
        inside = np.zeros(len(al.t), dtype=bool)
        for a, b in phases:
            inside |= (al.t >= a) & (al.t <= b)
        carrying = distance_stats(d[ok & inside], lim)
    notes: list[str] = []
    if lim.min is None:
        notes.append("no distance limits (give --map, a plan with its map, or --limits MIN MAX): within_limits is null")
    comparison = None
    plan_distance = None
    planned = plan_doc.trajectory if plan_doc is not None else None
    if plan_doc is not None:
        comparison = compare_plan(al, planned, plan_offset)  # a plan without a trajectory is an InputError
        sel = ok & comparison.in_window
        if sel.any():
            dev = d[sel] - comparison.planned_distance[sel]
            plan_distance = {"rms": float(np.sqrt(np.mean(dev**2))), "max": float(np.max(np.abs(dev)))}
    return Analysis(
        log=log,
        aligned=al,
        limits=lim,
        distance=stats,
        distance_carrying=carrying,
        events=events,
        carrying=phases,
        plan=comparison,
        plan_distance=plan_distance,
        map=map_obj,
        plan_trajectory=planned,
        notes=notes,
        object=log_object(log, phases),
    )
