"""Trajectories the MPC trackers can fly: shortcut smoothing of the planner's 4-D path, one time axis for both
UAVs within the map's speed and acceleration limits, exports (SPEC §3) and plots. See docs/trajectories.md."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from ..errors import InputError, JobFailed
from ..maps import resolve_map
from ..planfile import PlanDocument, Trajectory, load_plan

if TYPE_CHECKING:
    from ..maps import Flight, Map
from ..planning.quality import max_deviation, summed_length, uav_lengths
from .blending import Polyline, blend_corners, polyline
from .body import curve_of_path
from .exports import FORMATS, export, parse_formats, read_mrs, write_csv, write_mcap, write_mrs
from .plot import plot_trajectory
from .report import flown_figures, format_figures, slowdowns, trajectory_figures
from .smoothing import SmoothResult, smooth_path
from .timing import (
    Sampled,
    check_chords,
    configs,
    limit_violations,
    plan_trajectory,
    sample_path,
    start_heading,
    time_optimal,
    time_parameterize,
)

__all__ = [
    "check_chords",
    "clearance_report",
    "FORMATS",
    "Exported",
    "Polyline",
    "Sampled",
    "SmoothResult",
    "blend_corners",
    "configs",
    "curve_of_path",
    "export",
    "export_plan",
    "finish_plan",
    "flown_figures",
    "format_figures",
    "limit_violations",
    "plan_trajectory",
    "polyline",
    "slowdowns",
    "time_optimal",
    "trajectory_figures",
    "max_deviation",
    "parse_formats",
    "plan_stem",
    "plot_trajectory",
    "stored_limits",
    "read_mrs",
    "sample_path",
    "smooth_path",
    "start_heading",
    "summed_length",
    "time_parameterize",
    "uav_lengths",
    "write_csv",
    "write_mcap",
    "write_mrs",
]


def finish_plan(
    m: Map, doc: PlanDocument, *, smooth: bool = True, seed: int | None = None, dt: float | None = None
) -> PlanDocument:
    """Smooth (unless ``smooth`` is False), blend and time ``doc``'s path on map ``m``, in place; returns ``doc``.

    Sets ``doc.smoothed_path`` (None without smoothing), ``doc.trajectory``, ``doc.extra["smoothing"]`` (the
    `smooth_path` figures), ``doc.extra["trajectory"]`` (`trajectory_figures`, with the blending counts) and the
    smoothed and flown figures in ``doc.stats["figures"]`` (docs/planning.md, "Path figures"). ``seed`` defaults
    to the plan's seed. A failed plan is left as it is.
    """
    if not doc.success or len(doc.path) == 0:
        return doc

    def made(on: Map, smoothing: bool = smooth) -> None:
        doc.smoothed_path = None
        doc.extra.pop("smoothing", None)
        if smoothing:
            result = smooth_path(on, doc.path, seed=doc.seed if seed is None else seed, cost=doc.parameters.cost)
            doc.smoothed_path = result.path
            doc.extra["smoothing"] = result.stats
        _sample_into(on, doc, on.flight if dt is None else replace(on.flight, dt=dt))

    _along_first(m, doc, made, unsmoothed=(lambda on: made(on, False)) if smooth else None, smoothing=smooth)
    return doc


def _along_first(
    m: Map,
    doc: PlanDocument,
    made: Callable[[Map], None],
    unsmoothed: Callable[[Map], None] | None = None,
    *,
    smoothing: bool = True,
) -> None:
    """``made(m.along(raw path))`` on a map without a clearance margin (the curve keeps the chord allowance where
    the raw path does, the lines between samples checked for contact); when a line touches, again with the
    smoothing's shortcuts keeping the whole allowance (the raw path's tight stretches left as they are; the plan's
    ``stats["clearance"]["strict_shortcuts"]``), then ``unsmoothed`` (the raw path blended and timed as it is;
    the plan's ``stats["clearance"]["unsmoothed"]``); then ``made(m)`` as SPEC §1 plans when that fails too (or
    the raw path is no way with the allowance). Without ``smoothing`` (``made`` smooths nothing) the strict
    shortcuts change nothing and are not tried."""
    tries = [(False, made)] + ([(True, made)] if smoothing else []) + ([(False, unsmoothed)] if unsmoothed else [])
    for strict, make in tries:
        kept = m.along(doc.path, strict=strict)
        if kept is None:
            break
        try:
            make(kept)
        except JobFailed:
            continue
        if make is unsmoothed:
            doc.stats["clearance"]["unsmoothed"] = True
        elif strict:
            doc.stats["clearance"]["strict_shortcuts"] = True
        return
    made(m)


def _sample_into(m: Map, doc: PlanDocument, flight: Flight) -> None:
    from ..planning.figures import path_figures

    sampled = plan_trajectory(m, doc.flown_path(), flight=flight)
    curve = sampled.path
    assert isinstance(curve, _core.BodyCurve)  # a map's trajectory follows a body curve
    doc.trajectory = sampled.trajectory
    cost = doc.parameters.cost
    figures = trajectory_figures(
        m,
        sampled.trajectory,
        max_speed=flight.max_speed,
        max_acceleration=flight.max_acceleration,
        raw_path=doc.flown_path(),
        blended=sampled.path,
        cost=cost,
    )
    doc.extra["trajectory"] = figures
    stored = doc.stats.get("figures")
    raw = stored.get("raw") if isinstance(stored, dict) else None
    ideal = float(m.formation.ideal_distance)
    doc.stats["figures"] = {
        "raw": raw if raw is not None else path_figures(m, doc.path, cost)["figures"]["raw"],
        "smoothed": None if doc.smoothed_path is None else dict(curve.figures(m.exact_world, ideal, cost)),
        "flown": figures["flown"],
    }
    doc.stats["clearance"] = clearance_report(m, sampled.trajectory)


def clearance_report(m: Map, traj: Trajectory) -> dict[str, Any]:
    """The clearance margin the map asks for and where the trajectory keeps less (the narrowed places it passes:
    within a place's radius of the UAV-to-UAV segment at some sample), each ``{"place": [x, y], "margin": kept}``.
    The smallest clearance flown is ``stats["figures"]["flown"]["min_clearance"]``."""
    q = configs(traj)
    asked = m.flight.clearance_margin
    narrowed = []
    if m.margin_relaxed:  # given up along the whole way: each run of samples nearer than the margin, at its nearest
        near = m.pair_distance(q)
        low = near < asked
        edges = np.flatnonzero(np.diff(np.concatenate([[0], low.astype(np.int8), [0]])))
        ideal = float(m.formation.ideal_distance)
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            k = a + int(np.argmin(near[a:b]))
            place = [round(float(q[k, 0] + q[k, 2]) / 2, 3), round(float(q[k, 1] + q[k, 3]) / 2, 3)]
            run = np.ascontiguousarray(q[max(a - 1, 0) : min(b + 1, len(q))])  # with the lines into and out of it
            kept = float(_core.polyline_figures(m.exact_world, run, ideal, None)["min_clearance"])
            narrowed.append({"place": place, "margin": float(np.floor(kept * 1e4) / 1e4)})
    else:
        for p in m.narrowed:
            if p.margin < asked and _segment_distance(q, p.x, p.y).min() <= p.radius:
                narrowed.append({"place": [round(p.x, 3), round(p.y, 3)], "margin": round(p.margin, 4)})
    out: dict[str, Any] = {"clearance_margin": asked, "relaxed": m.margin_relaxed, "narrowed": narrowed}
    if m.allowance_relaxed:
        out["allowance_relaxed"] = True
    if m.allowance_along:
        out["allowance_along"] = True
    return out


def _segment_distance(q: np.ndarray, x: float, y: float) -> np.ndarray:
    """(N,) metres from (x, y) to each configuration's UAV-to-UAV segment."""
    a, b = q[:, :2], q[:, 2:]
    d = b - a
    len2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    t = np.clip(np.einsum("ij,ij->i", np.array([x, y]) - a, d) / len2, 0.0, 1.0)
    return np.asarray(np.hypot(*(a + t[:, None] * d - (x, y)).T))


def plan_stem(plan_file: str | Path) -> str:
    """Output stem of a plan file: ``runs/np1.plan.json`` -> ``np1``, ``np1.json`` -> ``np1``."""
    name = Path(plan_file).name
    for suffix in (".json", ".plan"):
        if name.endswith(suffix) and len(name) > len(suffix):
            name = name[: -len(suffix)]
    return name


@dataclass
class Exported:
    """What `export_plan` wrote, and the trajectory's figures (`trajectory_figures`)."""

    files: list[Path]
    figures: dict[str, Any]


def export_plan(
    plan_file: str | Path,
    formats: str | Iterable[str],
    out_dir: str | Path | None = None,
    *,
    dt: float | None = None,
    max_speed: float | None = None,
    max_acceleration: float | None = None,
    map_file: str | Path | None = None,
    stem: str | None = None,
    plot: str | Path | None = None,
) -> Exported:
    """What ``dualcarry export`` does: read the plan; re-sample its trajectory on the map when ``dt`` differs
    from the stored one, a limit is given, or no trajectory is stored; write the formats and optionally the
    PNG. The figures are the re-sampled trajectory's, else the ones the plan stored, else computed from the
    stored samples (on the map when it is at hand)."""
    chosen = parse_formats(formats)
    plan_path = Path(plan_file)
    doc = load_plan(plan_path)
    if not doc.success:
        raise JobFailed(f"{plan_path}: the plan failed ({doc.reason}); there is no trajectory to export")
    resample = (
        doc.trajectory is None
        or (dt is not None and dt != doc.trajectory.dt)
        or max_speed is not None
        or max_acceleration is not None
    )
    stored = doc.extra.get("trajectory") if isinstance(doc.extra.get("trajectory"), dict) else None
    m: Map | None = None
    if resample or plot is not None:
        m = resolve_map(doc, plan_path, map_file)
    elif "mcap" in chosen or stored is None:
        try:  # only for the obstacles and the distances in the MCAP, and the clearance in the figures
            m = resolve_map(doc, plan_path, map_file)
        except InputError:
            m = None
    if resample:
        assert m is not None  # resampling resolved the map above, or failed
        clearance = doc.stats.get("clearance")
        if isinstance(clearance, dict) and clearance.get("relaxed"):  # planned without the margin: so re-made
            m = m.relaxed() or m
            if clearance.get("allowance_relaxed"):
                m = m.relaxed() or m
        fl = m.flight
        flight = replace(
            fl,
            dt=fl.dt if dt is None else dt,
            max_speed=fl.max_speed if max_speed is None else max_speed,
            max_acceleration=fl.max_acceleration if max_acceleration is None else max_acceleration,
        )
        _along_first(m, doc, lambda on: _sample_into(on, doc, flight), smoothing=False)  # re-timed, not smoothed
        figures = doc.extra["trajectory"]
    elif stored is not None:
        figures = stored
    else:
        assert doc.trajectory is not None  # else it was resampled
        limits = stored_limits(doc, m)
        figures = trajectory_figures(
            m,
            doc.trajectory,
            raw_path=doc.flown_path() if m else None,
            max_speed=limits["max_speed"],
            max_acceleration=limits["max_acceleration"],
        )
    folder = plan_path.parent if out_dir is None else Path(out_dir)
    written = export(doc, chosen, folder, stem or plan_stem(plan_path), m=m)
    if plot is not None:
        assert doc.trajectory is not None
        written.append(
            plot_trajectory(
                doc.trajectory,
                plot,
                m=m,
                path=doc.flown_path(),
                title=f"{doc.map_name}: {doc.algorithm}, seed {doc.seed}",
            )
        )
    return Exported(files=written, figures=figures)


def stored_limits(doc: PlanDocument, m: Map | None) -> dict[str, float]:
    """The limits a stored trajectory was made with: the map's when it is at hand, else SPEC §1's defaults."""
    from ..maps.model import Flight

    fl = m.flight if m is not None else Flight()
    return {"max_speed": fl.max_speed, "max_acceleration": fl.max_acceleration}
