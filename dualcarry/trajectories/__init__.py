"""Trajectories the MPC trackers can fly: shortcut smoothing of the planner's 4-D path, one time axis for both
UAVs within the map's speed and acceleration limits, exports (SPEC §3) and plots. See docs/trajectories.md."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError, JobFailed
from ..maps import resolve_map
from ..planfile import PlanDocument, load_plan

if TYPE_CHECKING:
    from ..maps import Flight, Map
from ..planning.quality import integrated_cost, max_deviation, summed_length, uav_lengths
from .blending import BlendedPath, blend_corners, polyline
from .exports import FORMATS, export, parse_formats, read_mrs, write_csv, write_mcap, write_mrs
from .plot import plot_trajectory
from .report import format_figures, slowdowns, trajectory_figures
from .smoothing import SmoothResult, smooth_path
from .timing import (
    Sampled,
    configs,
    limit_violations,
    plan_trajectory,
    sample_path,
    start_heading,
    time_optimal,
    time_parameterize,
)

__all__ = [
    "FORMATS",
    "BlendedPath",
    "Exported",
    "Sampled",
    "SmoothResult",
    "blend_corners",
    "configs",
    "export",
    "export_plan",
    "finish_plan",
    "format_figures",
    "limit_violations",
    "plan_trajectory",
    "polyline",
    "slowdowns",
    "time_optimal",
    "trajectory_figures",
    "max_deviation",
    "parse_formats",
    "integrated_cost",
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
    `smooth_path` figures) and ``doc.extra["trajectory"]`` (`trajectory_figures`, with the blending counts).
    ``seed`` defaults to the plan's seed. A failed plan is left as it is.
    """
    if not doc.success or len(doc.path) == 0:
        return doc
    doc.smoothed_path = None
    if smooth:
        result = smooth_path(m, doc.path, seed=doc.seed if seed is None else seed, cost=doc.parameters.cost)
        doc.smoothed_path = result.path
        doc.extra["smoothing"] = result.stats
    flight = m.flight if dt is None else replace(m.flight, dt=dt)
    _sample_into(m, doc, flight)
    return doc


def _sample_into(m: Map, doc: PlanDocument, flight: Flight) -> None:
    sampled = plan_trajectory(m, doc.flown_path(), flight=flight)
    doc.trajectory = sampled.trajectory
    doc.extra["trajectory"] = trajectory_figures(
        m,
        sampled.trajectory,
        max_speed=flight.max_speed,
        max_acceleration=flight.max_acceleration,
        raw_path=doc.flown_path(),
        blended=sampled.path,
    )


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
        fl = m.flight
        flight = replace(
            fl,
            dt=fl.dt if dt is None else dt,
            max_speed=fl.max_speed if max_speed is None else max_speed,
            max_acceleration=fl.max_acceleration if max_acceleration is None else max_acceleration,
        )
        _sample_into(m, doc, flight)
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
