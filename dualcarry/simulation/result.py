"""What a simulation returns: the arrays of the run and its summary (the `--json` of `dualcarry simulate`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from ..analysis.metrics import SYNC_MIN_SPEED, Aligned, compare_plan, object_figures, thrust_margins
from ..planfile import PlanDocument
from .params import UAVS, SimOptions, TrackerParams

#: Tolerance of the limit checks on the tracker's model state (rounding only: the tracker clips to the limits).
LIMIT_TOLERANCE = 1e-9
#: Gravity (m/s²), as the core's.
G = 9.81
#: The static check's window: the last this many seconds of the plan flight, the pair stopped on its goal (the
#: object may still swing; its largest speed there is reported).
REST_WINDOW = 1.0


@dataclass
class ObjectTrack:
    """The object through a run, one row per control period as `SimResult`'s.

    ``ends`` (N, 2, 3): its grip points 1 and 2; ``centre`` (N, 3) their midpoint, ``velocity`` (N, 3) its
    velocity; ``string_force`` (N, 2, 3): the force each gripper's string (or locked link) exerted on its UAV (N,
    the period's mean; 0 while that gripper holds nothing), ``tension`` (N, 2) its size; ``slack`` (N, 2): the
    share of the period a holding gripper's string was slack; ``holding`` (N, 2): each gripper's magnets hold it
    (the physics, not the feedback); ``magnet`` (N, 2): the pull through them (N); ``swing`` (N,): degrees, NaN
    unless both hold it (`_core.swing_angles`); ``grounded`` (N, 2): a grip point lies on the ground."""

    ends: np.ndarray
    centre: np.ndarray
    velocity: np.ndarray
    string_force: np.ndarray
    tension: np.ndarray
    slack: np.ndarray
    holding: np.ndarray
    magnet: np.ndarray
    swing: np.ndarray
    grounded: np.ndarray

    @classmethod
    def of(cls, history: dict[str, np.ndarray]) -> ObjectTrack:
        o = history["object"]
        ends = o[:, :6].reshape(-1, 2, 3)
        force = history["link_force"]
        return cls(
            ends=ends,
            centre=ends.mean(axis=1),
            velocity=0.5 * (o[:, 6:9] + o[:, 9:12]),
            string_force=force,
            tension=np.linalg.norm(force, axis=2),
            slack=history["slack"],
            holding=history["holding"] > 0.5,
            magnet=history["magnet"],
            swing=history["swing"],
            grounded=history["grounded"] > 0.5,
        )

    @property
    def height(self) -> np.ndarray:
        """The height of the object's top (its grip points' midpoint), (N,)."""
        return np.asarray(self.centre[:, 2])

    @property
    def slack_flags(self) -> np.ndarray:
        """(N, 2): in each step the string of a gripper holding the object went slack, the object not lying on the
        ground (there its strings hang slack as a matter of course)."""
        lying = np.asarray(self.grounded.all(axis=1))
        return np.asarray(self.holding & (self.slack > 0) & ~lying[:, None])

    @property
    def carried(self) -> np.ndarray:
        """Both grippers hold it and neither grip point touches the ground, (N,)."""
        return np.asarray(self.holding.all(axis=1) & ~self.grounded.any(axis=1))


@dataclass
class SimResult:
    """One run, sampled every control period (row i is the state after step i, at ``t[i]``).

    ``uav1``/``uav2`` (N, 9): position, velocity, acceleration of each UAV (what its odometry says);
    ``command1``/``command2`` (N, 9): its tracker's model state, the command it followed; ``setpoint`` (N, 2) the
    setpoint index in each tracker's horizon (-1 before the first trajectory); ``tau`` (N, 2) each tracker's
    trajectory time; ``waiting``/``peer_lost``/``stalled`` (N, 2) the handshake's and the computers' states;
    ``carrying`` (N,) both grippers report the object; ``state`` (N,) index into ``states``, the mission state;
    ``grippers`` per UAV (M, 5): t, gripper_on, holding, hall1, hall2 as the client decoded them at 10 Hz;
    ``events``: mission states entered and handshake events; ``thrust`` (N, 2): each UAV's thrust over its
    largest (the period's peak); ``object``: the object's `ObjectTrack` (None without object dynamics);
    ``geometry``: the object's parameters with every length decided; ``summary``: the figures (`summarize`)."""

    t: np.ndarray
    uav1: np.ndarray
    uav2: np.ndarray
    command1: np.ndarray
    command2: np.ndarray
    setpoint: np.ndarray
    tau: np.ndarray
    waiting: np.ndarray
    peer_lost: np.ndarray
    stalled: np.ndarray
    carrying: np.ndarray
    state: np.ndarray
    states: tuple[str, ...]
    grippers: list[np.ndarray]
    events: list[dict[str, Any]]
    options: SimOptions
    plan: PlanDocument
    map: Any
    tracker: TrackerParams
    mission_state: str
    failure: str | None
    qp: list[dict[str, int]]
    wall_time: float
    thrust: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    object: ObjectTrack | None = None
    geometry: dict[str, float] = field(default_factory=dict)
    max_thrust: float = 0.0
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.failure is None

    @property
    def distance(self) -> np.ndarray:
        """Horizontal distance between the UAV centres (as the planner and `dualcarry analyze` measure it)."""
        return np.asarray(np.hypot(self.uav2[:, 0] - self.uav1[:, 0], self.uav2[:, 1] - self.uav1[:, 1]))

    def in_state(self, name: str) -> np.ndarray:
        """Mask of the samples taken in mission state ``name``."""
        if name not in self.states:
            return np.zeros(len(self.t), dtype=bool)
        return np.asarray(self.state == self.states.index(name))


def _stats(values: np.ndarray) -> dict[str, float | None]:
    if len(values) == 0:
        return {"rms": None, "max": None}
    return {"rms": float(np.sqrt(np.mean(values**2))), "max": float(np.max(np.abs(values)))}


def _planned_speed(times: np.ndarray, path: np.ndarray, tau: np.ndarray) -> np.ndarray:
    speed = np.hypot(*np.gradient(path[:, :2], times, axis=0).T)
    return np.asarray(np.interp(tau, times, speed))


def observed_lag(r: SimResult) -> dict[str, Any]:
    """The synchronization lag as `dualcarry analyze` measures it from positions alone (each UAV projected onto
    its planned path), with the plan starting when the first tracker started it: what a flight log shows."""
    flight = r.in_state("carry")
    traj = r.plan.trajectory
    if not flight.any() or traj is None or len(r.t) < 2:
        return {"mean": None, "max": None, "mean_signed": None, "samples": 0}
    aligned = Aligned(
        r.t, r.uav1[:, :3], r.uav2[:, :3], np.ones(len(r.t), dtype=bool), r.tracker.control_period, [], {}
    )
    start = float(r.t[np.argmax(flight)]) - r.tracker.control_period
    return dict(compare_plan(aligned, traj, start).sync)


def _by_uav(values: Any) -> dict[str, Any]:
    return {UAVS[u]: values[u] for u in range(2)}


def object_summary(r: SimResult) -> dict[str, Any]:
    """The object's figures (the `object` key of the summary, docs/simulation.md): over the samples in which it is
    carried (both grippers hold it, off the ground)."""
    g = r.geometry
    o = r.object
    out: dict[str, Any] = {
        "dynamics": o is not None,
        "mass": g.get("mass"),
        "length": g.get("length"),
        "string_length": g.get("string_length"),
        "hanging_mass": g.get("hanging_mass"),
        "holding_force": g.get("holding_force"),
        "joints": list(r.options.joints),
    }
    if o is None:
        return out
    # The static hang at the ideal distance: each string's tension when the pair flies as planned, at rest.
    f = r.map.formation
    formation = (float(f.ideal_distance), float(f.min_distance), float(f.max_distance))
    decided = {k: v for k, v in g.items() if k != "hanging_mass"}  # every length given: the run's own object
    hang = _core.object_hang(decided, formation, formation[0])
    out["nominal_tension"] = None if hang is None else float(hang["tension"])
    h = r.tracker.control_period
    carried = o.carried
    out["carried_time"] = float(carried.sum() * h)
    out.update(object_figures(r.t, h, carried, o.tension, o.swing, o.height, o.slack_flags))
    out["magnet_pull_max"] = _by_uav([float(o.magnet[carried, u].max()) for u in range(2)]) if carried.any() else None
    out["static_check"] = static_check(r)
    dropped = [e for e in r.events if e["kind"] == "state" and e["state"] == "object_dropped"]
    out["dropped"] = {"t": dropped[0]["t"], "detail": dropped[0]["detail"]} if dropped else None
    return out


def static_check(r: SimResult) -> dict[str, Any] | None:
    """At the end (the last `REST_WINDOW` s of the plan flight, the object carried): the strings' mean vertical
    forces on the UAVs against the hanging weight. None when the flight did not end carrying it."""
    o = r.object
    if o is None:
        return None
    flight = r.in_state("carry") & o.carried
    if not flight.any():
        return None
    end = float(r.t[flight][-1])
    rest = flight & (r.t > end - REST_WINDOW)
    vertical = float(-o.string_force[rest, :, 2].sum(axis=1).mean())
    weight = float(r.geometry["hanging_mass"]) * G
    return {
        "from": end - REST_WINDOW,
        "to": end,
        "vertical_force": vertical,
        "weight": weight,
        "relative_error": abs(vertical - weight) / weight,
        "object_speed": float(np.linalg.norm(o.velocity[rest], axis=1).max()),
    }


def summarize(r: SimResult) -> dict[str, Any]:
    """The run's figures. Distances are over the plan flight's samples in which both grippers report the object
    (the whole run when it was never carried): picking the object up, the pair stands as far apart as its grip
    points, which no plan asks of it. The synchronization lag is the trackers' own (|tau1 - tau2|, trajectory seconds)
    over the plan flight ("carry") where both planned speeds are at least 0.05 m/s; ``observed_lag`` is the same
    figure measured from the positions as `dualcarry analyze` does (tracking errors show in it)."""
    formation = r.map.formation
    ideal, lo, hi = float(formation.ideal_distance), float(formation.min_distance), float(formation.max_distance)
    d = r.distance
    flown = r.carrying & r.in_state("carry")
    carried = flown if flown.any() else np.ones(len(d), dtype=bool)
    dev = d[carried] - ideal
    inside = (d[carried] >= lo) & (d[carried] <= hi)
    traj = r.plan.trajectory
    assert traj is not None
    flight = r.in_state("carry")
    lag = r.tau[flight, 0] - r.tau[flight, 1]
    if flight.any():
        fast = (_planned_speed(traj.t, traj.uav1, r.tau[flight, 0]) >= SYNC_MIN_SPEED) & (
            _planned_speed(traj.t, traj.uav2, r.tau[flight, 1]) >= SYNC_MIN_SPEED
        )
        lag = lag[fast]
    tracking = {}
    for name, uav, tau in ((UAVS[0], r.uav1, r.tau[flight, 0]), (UAVS[1], r.uav2, r.tau[flight, 1])):
        path = traj.uav1 if name == UAVS[0] else traj.uav2
        ref = np.column_stack([np.interp(tau, traj.t, path[:, k]) for k in range(2)])
        tracking[name] = _stats(np.hypot(*(uav[flight, :2] - ref).T)) if flight.any() else _stats(np.zeros(0))
    commands = np.concatenate([r.command1, r.command2])
    tp = r.tracker
    speed_axis = np.abs(commands[:, 3:6]).max(axis=0) if len(commands) else np.zeros(3)
    accel_axis = np.abs(commands[:, 6:9]).max(axis=0) if len(commands) else np.zeros(3)
    speed_limits = np.array([tp.horizontal_speed, tp.horizontal_speed, tp.vertical_speed])
    accel_limits = np.array([tp.horizontal_acceleration, tp.horizontal_acceleration, tp.vertical_acceleration])
    solves = sum(q["solves"] for q in r.qp)
    phases = []
    state_events = [e for e in r.events if e["kind"] == "state"]
    for i, e in enumerate(state_events):
        end = state_events[i + 1]["t"] if i + 1 < len(state_events) else float(r.t[-1]) if len(r.t) else e["t"]
        phases.append({"state": e["state"], "start": e["t"], "end": end, "detail": e["detail"]})
    duration = float(r.t[-1]) if len(r.t) else 0.0
    return {
        "duration": duration,
        "mission": r.options.mission,
        "mission_state": r.mission_state,
        "mission_ok": r.ok,
        "failure": r.failure,
        "max_deviation": float(np.max(np.abs(dev))) if len(dev) else None,
        "rms_deviation": float(np.sqrt(np.mean(dev**2))) if len(dev) else None,
        "min_distance": float(d[carried].min()) if len(dev) else None,
        "max_distance": float(d[carried].max()) if len(dev) else None,
        "within_limits": bool(inside.all()) if len(dev) else None,
        "within_limits_share": float(inside.mean()) if len(dev) else None,
        "distance_over": "plan flight carrying" if flown.any() else "whole run",
        "carrying_time": float(r.carrying.sum() * tp.control_period),
        "limits": {"ideal_distance": ideal, "min_distance": lo, "max_distance": hi},
        "sync": {
            "enabled": r.options.sync,
            "lag_mean": float(np.mean(np.abs(lag))) if len(lag) else None,
            "lag_max": float(np.max(np.abs(lag))) if len(lag) else None,
            "observed_lag": observed_lag(r),
            "max_setpoint_gap": int(np.max(np.abs(r.setpoint[:, 0] - r.setpoint[:, 1]))) if len(r.t) else 0,
            "waiting_time": {UAVS[u]: float(r.waiting[:, u].sum() * tp.control_period) for u in range(2)},
            "peer_lost_events": sum(1 for e in r.events if e["kind"] == "sync" and "lost" in e["detail"]),
        },
        "tracking": tracking,
        "qp": {
            "solver": "OSQP 0.6 (osqp crate), warm-started",
            "solves": solves,
            "failures": sum(q["failures"] for q in r.qp),
            "iterations_mean": sum(q["iterations"] for q in r.qp) / solves if solves else None,
            "iterations_max": max((q["max_iterations"] for q in r.qp), default=0),
            "max_speed": dict(zip("xyz", map(float, speed_axis))),
            "max_acceleration": dict(zip("xyz", map(float, accel_axis))),
            "max_horizontal_speed": float(np.max(np.hypot(commands[:, 3], commands[:, 4]))) if len(commands) else 0.0,
            "within_limits": bool(
                np.all(speed_axis <= speed_limits + LIMIT_TOLERANCE)
                and np.all(accel_axis <= accel_limits + LIMIT_TOLERANCE)
            ),
        },
        "tracker": {
            "control_rate": tp.rate,
            "horizon_steps": tp.horizon_steps,
            "horizon": tp.control_period + (tp.horizon_steps - 1) * tp.horizon_step,
            "speed_limit": {"horizontal": tp.horizontal_speed, "vertical": tp.vertical_speed},
            "acceleration_limit": {"horizontal": tp.horizontal_acceleration, "vertical": tp.vertical_acceleration},
        },
        "final_positions": {
            UAVS[0]: [float(v) for v in r.uav1[-1, :3]] if len(r.t) else None,
            UAVS[1]: [float(v) for v in r.uav2[-1, :3]] if len(r.t) else None,
        },
        "phases": phases,
        "events": [e for e in r.events if e["kind"] == "sync"],
        "object": object_summary(r),
        "max_thrust": r.max_thrust,
        "thrust_margin": _thrust_margin(r),
        "wall_time": r.wall_time,
        "realtime_factor": duration / r.wall_time if r.wall_time > 0 else None,
    }


def _thrust_margin(r: SimResult) -> dict[str, float | None]:
    """Each UAV's least thrust margin over the samples in which the object is carried, else the whole run."""
    carried = r.object.carried if r.object is not None else np.zeros(len(r.thrust), dtype=bool)
    return thrust_margins(r.thrust, carried)


#: The object's figures of a run as single numbers (a sweep's columns, a bench's table), from its summary: name,
#: unit, meaning. One definition each (`object_numbers`).
OBJECT_NUMBERS = (
    ("peak_tension", "N", "the larger string's largest tension while carried (summary object.tension[*].max)"),
    ("max_swing", "deg", "the object's largest swing while carried (summary object.swing.max_deg)"),
    ("min_thrust_margin", "", "the least of the UAVs' thrust margins (summary thrust_margin[*])"),
    ("slack_time", "s", "both strings' slack time added (summary object.slack_time[*])"),
)


def object_numbers(summary: dict[str, Any]) -> dict[str, float | None]:
    """`OBJECT_NUMBERS` of a run's ``summary``: each None where the summary has no such figure (no object
    dynamics, the object never carried)."""
    o = summary.get("object") or {}
    tension = o.get("tension") or {}
    margins = [m for m in (summary.get("thrust_margin") or {}).values() if m is not None]
    slack = o.get("slack_time")
    return {
        "peak_tension": max((float(t["max"]) for t in tension.values()), default=None),
        "max_swing": None if not o.get("swing") else float(o["swing"]["max_deg"]),
        "min_thrust_margin": min(margins, default=None),
        "slack_time": None if not o.get("dynamics") or slack is None else float(sum(slack.values())),
    }
