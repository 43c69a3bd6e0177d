"""Fly before flying (thesis chapter 5): a plan flown by two MPC trackers with the setpoint handshake between them,
optionally the whole attach/detach mission of figure 5.1 with two emulated gripper boards. See docs/simulation.md.

    import dualcarry as dc
    from dualcarry.simulation import SimOptions
    r = dc.simulate("np1.plan.json", SimOptions(start_offset=(0.0, 0.6)))
    r.summary["max_deviation"], r.t, r.uav1[:, :3], r.setpoint
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..planfile import PlanDocument, load_plan
from .handshake import Announcement, InProcessLink, SetpointSync, SetpointTransport, SyncSettings, SyncStep
from .mission import MissionFailed, line_trajectories
from .params import (
    GRIPPER_FAULTS,
    JOINTS,
    MISSIONS,
    MissionParams,
    ObjectParams,
    PlantParams,
    SimOptions,
    Stall,
    TrackerParams,
    Wind,
)
from .result import ObjectTrack, SimResult

__all__ = [
    "GRIPPER_FAULTS",
    "JOINTS",
    "MISSIONS",
    "Announcement",
    "InProcessLink",
    "MissionFailed",
    "MissionParams",
    "ObjectParams",
    "ObjectTrack",
    "PlantParams",
    "SetpointSync",
    "SetpointTransport",
    "SimOptions",
    "SimResult",
    "Stall",
    "SyncSettings",
    "SyncStep",
    "TrackerParams",
    "Wind",
    "line_trajectories",
    "simulate",
]


def simulate(
    plan: PlanDocument | str | Path,
    options: SimOptions | None = None,
    *,
    map: Any = None,
    progress: Callable[[float, float], None] | None = None,
    log: str | Path | None = None,
) -> SimResult:
    """Flies ``plan`` (a `PlanDocument` or a plan file) with ``options`` and returns the run's arrays and
    summary. ``map``: the loaded map or its file (default: the plan's map file, whose sha256 must match the
    plan's). ``progress(simulated, limit)`` is called about once per simulated second. A failed mission is not
    an exception: ``result.ok`` is False and ``result.summary["mission_state"]`` names the state. ``log``: write
    the flight log (ROS 2 MCAP) there as the run goes (docs/simulation.md, "The log")."""
    from ..errors import JobFailed
    from ..maps import resolve_map
    from .runner import simulate as run

    plan_file = None
    if not isinstance(plan, PlanDocument):
        plan_file = Path(plan)
        plan = load_plan(plan_file)
    if not plan.success:
        raise JobFailed(f"the plan failed ({plan.reason}); there is nothing to fly")
    if map is None or isinstance(map, (str, Path)):
        map = resolve_map(plan, plan_file, map)
    return run(plan, map, options, progress, log)
