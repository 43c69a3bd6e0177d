"""The simulated flight as a real flight log would be: an MCAP file laid out as rosbag2 writes it (profile "ros2",
ros2msg schemas, CDR messages, each channel's offered QoS, a "rosbag2" metadata record), which `dualcarry analyze`,
Foxglove and any ROS 2 MCAP reader take as they are.

- `/uavN/odometry`, nav_msgs/msg/Odometry, every control step: position, heading, velocity (body frame);
- `/uavN/tracker/command`, trajectory_msgs/msg/MultiDOFJointTrajectoryPoint, every control step: the tracker's
  model state (position, velocity, acceleration in the map frame), ``time_from_start`` its trajectory time;
- `/uavN/tracker/setpoint_index`, std_msgs/msg/Int32, on change: the setpoint in its horizon (-1 before any);
- `/uavN/tracker/sync`, std_msgs/msg/String, on change: idle, tracking, waiting, peer_lost, stalled;
- `/uavN/gripper/status`, mrs_modules_msgs/msg/GripperDiagnostics, 10 Hz: what the gripper client decoded;
- `/mission/state`, std_msgs/msg/String, on change: the state, and why for a failure;
- for viewers (the Foxglove layout `dualcarry/data/foxglove/simulation.json`): `/distance`, std_msgs/msg/Float64,
  every control step, the horizontal UAV distance; `/distance_limits/min`, `/max`, `/ideal`, the formation's
  distances at the first and the last instant; `/map`, the map's markers, and `/tf_static`, each
  `uavN/world_origin` on `map`, once at the start (with the map at hand).
- `/uavN/thrust_ratio`, std_msgs/msg/Float64, every control step: its thrust over its largest (the step's peak);

with the object's dynamics (`dualcarry.logtopics`):

- `/object/odometry`, nav_msgs/msg/Odometry, every control step: the object's centre (the midpoint of its grip
  points), the bar's direction (grip point 1 to 2) as the orientation, its velocity (in that frame);
- `/object/swing`, std_msgs/msg/Float64, every control step while both grippers hold it: degrees;
- `/uavN/string/force`, geometry_msgs/msg/WrenchStamped, every control step: the string's force on the UAV (N,
  map frame; the step's mean, 0 while the gripper holds nothing); its size is the string's tension;
- `/uavN/string/slack`, std_msgs/msg/Bool, on change: the holding gripper's string went slack in the step.

Times are simulated seconds from 0 (header stamps = log times). Metadata record "dualcarry": the map (name, file,
sha256), the formation's limits, the flight limits, the tracker's rate and horizon, the UAVs' largest thrust, the
object's parameters and the options, written first;
at the end again with the final state and the summary (JSON), and a "rosbag2" record with the bag metadata.

`SimLog` writes the log while the simulation runs (`simulate -o`): each half second of simulated time is encoded
(a whole channel at a time) and written as one chunk, in a `dualcarry.recording` file, so a simulation killed
outright leaves ``NAME.partial`` holding all but its last half second. `write_log` writes a finished run the same
way.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..planfile import PlanDocument

from .. import rosmsgs
from ..logtopics import (
    OBJECT_ODOMETRY_TOPIC,
    OBJECT_SWING_TOPIC,
    STRING_FORCE_TOPIC,
    STRING_SLACK_TOPIC,
    THRUST_RATIO_TOPIC,
)
from ..recording import ChunkedWriter, RecordingFile
from .params import UAVS, SimOptions, TrackerParams
from .result import ObjectTrack, SimResult

ODOMETRY = "nav_msgs/Odometry"
COMMAND = "trajectory_msgs/MultiDOFJointTrajectoryPoint"
INT32 = "std_msgs/Int32"
STRING = "std_msgs/String"
GRIPPER = "mrs_modules_msgs/GripperDiagnostics"
FLOAT64 = "std_msgs/Float64"
BOOL = "std_msgs/Bool"
WRENCH = "geometry_msgs/WrenchStamped"
TOPICS = {
    "odometry": "/{uav}/odometry",
    "command": "/{uav}/tracker/command",
    "setpoint": "/{uav}/tracker/setpoint_index",
    "sync": "/{uav}/tracker/sync",
    "gripper": "/{uav}/gripper/status",
    "thrust": THRUST_RATIO_TOPIC,
    "force": STRING_FORCE_TOPIC,
    "slack": STRING_SLACK_TOPIC,
    "mission": "/mission/state",
    "distance": "/distance",
    "limit_min": "/distance_limits/min",
    "limit_max": "/distance_limits/max",
    "limit_ideal": "/distance_limits/ideal",
    "map": "/map",
    "tf": "/tf_static",
    "object": OBJECT_ODOMETRY_TOPIC,
    "swing": OBJECT_SWING_TOPIC,
}
#: The frame of the object's odometry and of the string forces: the map's (every UAV's world origin is it).
WORLD_FRAME = "world"
MARKER_ARRAY = "visualization_msgs/MarkerArray"
TF = "tf2_msgs/TFMessage"
LIMITS = (("limit_min", "min_distance"), ("limit_max", "max_distance"), ("limit_ideal", "ideal_distance"))
# rosbag2's default QoS for a recorded topic (reliable, volatile, keep last 10), as its MCAP channels carry it.
QOS = (
    "- history: keep_last\n  depth: 10\n  reliability: reliable\n  durability: volatile\n"
    "  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: automatic\n"
    "  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false\n"
)


def _ros2_name(type_name: str) -> str:
    package, name = type_name.split("/")
    return f"{package}/msg/{name}"


def _stamps(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    ns = np.round(np.asarray(t, dtype=np.float64) * 1e9).astype(np.int64)
    return ns, ns // 1_000_000_000, ns % 1_000_000_000


def _odometry(uav: str, t: np.ndarray, state: np.ndarray, heading: float) -> np.ndarray:
    layout = rosmsgs.CdrLayout(
        ODOMETRY, strings={"header.frame_id": f"{uav}/world_origin", "child_frame_id": f"{uav}/fcu"}
    )
    _, sec, nsec = _stamps(t)
    c, s = math.cos(heading), math.sin(heading)
    vx, vy = state[:, 3], state[:, 4]
    return layout.encode(
        len(t),
        {
            "header.stamp.sec": sec,
            "header.stamp.nanosec": nsec,
            "pose.pose.position.x": state[:, 0],
            "pose.pose.position.y": state[:, 1],
            "pose.pose.position.z": state[:, 2],
            "pose.pose.orientation.z": math.sin(heading / 2),
            "pose.pose.orientation.w": math.cos(heading / 2),
            # ROS: the twist is in the child (body) frame.
            "twist.twist.linear.x": c * vx + s * vy,
            "twist.twist.linear.y": -s * vx + c * vy,
            "twist.twist.linear.z": state[:, 5],
        },
    )


def _command(t: np.ndarray, command: np.ndarray, tau: np.ndarray, heading: float) -> np.ndarray:
    layout = rosmsgs.CdrLayout(COMMAND, sequences={"transforms": 1, "velocities": 1, "accelerations": 1})
    _, sec, nsec = _stamps(np.maximum(tau, 0.0))
    values: dict[str, Any] = {
        "transforms.0.rotation.z": math.sin(heading / 2),
        "transforms.0.rotation.w": math.cos(heading / 2),
        "time_from_start.sec": sec,
        "time_from_start.nanosec": nsec,
    }
    for k, axis in enumerate("xyz"):
        values[f"transforms.0.translation.{axis}"] = command[:, k]
        values[f"velocities.0.linear.{axis}"] = command[:, 3 + k]
        values[f"accelerations.0.linear.{axis}"] = command[:, 6 + k]
    return layout.encode(len(t), values)


def _object_odometry(t: np.ndarray, ends: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """The object's pose: its centre, and the rotation taking x onto the bar's direction (yaw, then pitch)."""
    layout = rosmsgs.CdrLayout(ODOMETRY, strings={"header.frame_id": WORLD_FRAME, "child_frame_id": "object"})
    _, sec, nsec = _stamps(t)
    centre = ends.mean(axis=1)
    axis = ends[:, 1] - ends[:, 0]
    axis = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    yaw = np.arctan2(axis[:, 1], axis[:, 0])
    pitch = -np.arcsin(np.clip(axis[:, 2], -1.0, 1.0))
    cy, sy, cp, sp = np.cos(yaw / 2), np.sin(yaw / 2), np.cos(pitch / 2), np.sin(pitch / 2)
    # The velocity in the object's frame (ROS: the twist is in the child frame): Rᵀ v, R = Rz(yaw) Ry(pitch).
    c, s = np.cos(yaw), np.sin(yaw)
    forward = c * velocity[:, 0] + s * velocity[:, 1]
    side = -s * velocity[:, 0] + c * velocity[:, 1]
    ca, sa = np.cos(pitch), np.sin(pitch)
    return layout.encode(
        len(t),
        {
            "header.stamp.sec": sec,
            "header.stamp.nanosec": nsec,
            "pose.pose.position.x": centre[:, 0],
            "pose.pose.position.y": centre[:, 1],
            "pose.pose.position.z": centre[:, 2],
            "pose.pose.orientation.w": cy * cp,
            "pose.pose.orientation.x": -sy * sp,
            "pose.pose.orientation.y": cy * sp,
            "pose.pose.orientation.z": sy * cp,
            "twist.twist.linear.x": ca * forward - sa * velocity[:, 2],
            "twist.twist.linear.y": side,
            "twist.twist.linear.z": sa * forward + ca * velocity[:, 2],
        },
    )


def _wrench(t: np.ndarray, force: np.ndarray) -> np.ndarray:
    _, sec, nsec = _stamps(t)
    layout = rosmsgs.CdrLayout(WRENCH, strings={"header.frame_id": WORLD_FRAME})
    values: dict[str, Any] = {"header.stamp.sec": sec, "header.stamp.nanosec": nsec}
    for k, axis in enumerate("xyz"):
        values[f"wrench.force.{axis}"] = force[:, k]
    return layout.encode(len(t), values)


def _gripper(samples: np.ndarray) -> np.ndarray:
    _, sec, nsec = _stamps(samples[:, 0])
    return rosmsgs.CdrLayout(GRIPPER).encode(
        len(samples),
        {
            "stamp.sec": sec,
            "stamp.nanosec": nsec,
            "gripper_on": samples[:, 1],
            "gripping_object": samples[:, 2],
            "has_hall": 1,
            "hall1_debug": samples[:, 3],
            "hall2_debug": samples[:, 4],
        },
    )


def _encoded(kind: str, message: dict[str, Any]) -> bytes:
    """One message of a variable layout (arrays of messages), by mcap_ros2's encoder."""
    from mcap_ros2._dynamic import serialize_dynamic

    name = _ros2_name(kind)
    return bytes(serialize_dynamic(name, rosmsgs.definition(kind))[name](message))


def _map_markers(m: Any, z: float) -> bytes:
    """The map as the plan's MCAP shows it (`trajectories.exports.map_markers`, frame ``map``), at height ``z``."""
    from ..trajectories.exports import map_markers

    return _encoded(MARKER_ARRAY, map_markers(m, z))


def _frames(ns: int) -> bytes:
    """/tf_static: each UAV's odometry frame (``uavN/world_origin``) is the map's frame, so a 3D view shows the
    pair and the map together."""
    from ..trajectories.exports import FRAME_ID

    stamp = {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}
    transforms = [
        {
            "header": {"stamp": stamp, "frame_id": FRAME_ID},
            "child_frame_id": f"{uav}/world_origin",
            "transform": {
                "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
                "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            },
        }
        for uav in UAVS
    ]
    return _encoded(TF, {"transforms": transforms})


def _strings(texts: list[str]) -> list[bytes]:
    """std_msgs/String messages, one per text (each distinct text encoded once)."""
    cache: dict[str, bytes] = {}
    for text in texts:
        if text not in cache:
            cache[text] = rosmsgs.cdr_message(STRING, {}, {"data": text})
    return [cache[text] for text in texts]


@dataclass
class Steps:
    """Control steps of a run, from some step on (a batch of `SimLog.write`; a whole `SimResult` is one): their
    times, each UAV's state and command (N, 9), trajectory times, setpoints and handshake states (N, 2), the
    gripper samples taken meanwhile (per UAV, (M, 5)) and the mission states entered (events); each UAV's thrust
    ratio (N, 2) and, with the object's dynamics, its `ObjectTrack` over the same steps."""

    t: np.ndarray
    states: tuple[np.ndarray, np.ndarray]
    commands: tuple[np.ndarray, np.ndarray]
    tau: np.ndarray
    setpoint: np.ndarray
    waiting: np.ndarray
    peer_lost: np.ndarray
    stalled: np.ndarray
    grippers: tuple[np.ndarray, np.ndarray]
    events: list[dict[str, Any]] = field(default_factory=list)
    thrust: np.ndarray | None = None
    object: ObjectTrack | None = None

    @classmethod
    def of(cls, r: SimResult) -> Steps:
        return cls(
            r.t,
            (r.uav1, r.uav2),
            (r.command1, r.command2),
            r.tau,
            r.setpoint,
            r.waiting,
            r.peer_lost,
            r.stalled,
            (r.grippers[0], r.grippers[1]),
            [e for e in r.events if e["kind"] == "state"],
            r.thrust if len(r.thrust) == len(r.t) else None,
            r.object,
        )


def sync_status(r: SimResult | Steps, u: int) -> list[str]:
    """Per sample, the handshake's state of UAV ``u``."""
    out = []
    for index, waiting, lost, stalled in zip(r.setpoint[:, u], r.waiting[:, u], r.peer_lost[:, u], r.stalled[:, u]):
        if stalled:
            out.append("stalled")
        elif lost:
            out.append("peer_lost")
        elif waiting:
            out.append("waiting")
        elif index < 0:
            out.append("idle")
        else:
            out.append("tracking")
    return out


def run_metadata(
    m: Any, doc: PlanDocument, tracker: TrackerParams, o: SimOptions, carried: dict[str, Any]
) -> dict[str, str]:
    """The "dualcarry" metadata record as known when the run starts: what the analyzer and a reader need.
    ``carried``: `object_metadata`."""
    f = m.formation
    return {
        "generator": "dualcarry simulate",
        "map_name": str(doc.map_name),
        "map_file": str(doc.map_file),
        "map_sha256": str(doc.map_sha256),
        "ideal_distance": repr(float(f.ideal_distance)),
        "min_distance": repr(float(f.min_distance)),
        "max_distance": repr(float(f.max_distance)),
        "max_speed": repr(float(m.flight.max_speed)),
        "max_acceleration": repr(float(m.flight.max_acceleration)),
        "max_thrust": repr(float(carried["max_thrust"])),
        "object": json.dumps(_clean(carried["geometry"]), allow_nan=False),
        "object_dynamics": "true" if carried["dynamics"] else "false",
        "joints": json.dumps(list(o.joints)),
        "plan_algorithm": str(doc.algorithm),
        "plan_seed": str(doc.seed),
        "dt": repr(float(doc.trajectory.dt)) if doc.trajectory is not None else "",
        "control_rate": repr(tracker.rate),
        "horizon_steps": str(tracker.horizon_steps),
        "mission": o.mission,
        "sync": "true" if o.sync else "false",
        "seed": str(o.seed),
        "start_offset": json.dumps(list(o.start_offset)),
        "stalls": json.dumps([[UAVS[s.uav], s.start, s.duration] for s in o.stalls]),
        "wind": json.dumps([o.wind.mean_x, o.wind.mean_y, o.wind.gust]),
        "gripper_faults": json.dumps(list(o.gripper_faults)),
    }


def object_metadata(geometry: dict[str, float], dynamics: bool, max_thrust: float) -> dict[str, Any]:
    """What `run_metadata` records of the object and the UAVs' thrust."""
    return {"geometry": geometry, "dynamics": dynamics, "max_thrust": max_thrust}


def metadata(r: SimResult) -> dict[str, str]:
    """The "dualcarry" metadata record of a finished run: `run_metadata`, the final state and the summary."""
    carried = object_metadata(r.geometry, r.object is not None, r.max_thrust)
    return {
        **run_metadata(r.map, r.plan, r.tracker, r.options, carried),
        "mission_state": r.mission_state,
        "summary": json.dumps(_clean(r.summary), allow_nan=False),
    }


def _clean(obj: Any) -> Any:
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    return obj


#: The log's channels: key -> (topic, message type); a channel is registered when its first message comes.
CHANNELS = {
    **{
        f"{key}{u}": (TOPICS[key].format(uav=uav), kind)
        for u, uav in enumerate(UAVS)
        for key, kind in (
            ("odometry", ODOMETRY),
            ("command", COMMAND),
            ("setpoint", INT32),
            ("sync", STRING),
            ("gripper", GRIPPER),
            ("thrust", FLOAT64),
            ("force", WRENCH),
            ("slack", BOOL),
        )
    },
    "mission": (TOPICS["mission"], STRING),
    "distance": (TOPICS["distance"], FLOAT64),
    **{key: (TOPICS[key], FLOAT64) for key, _ in LIMITS},
    "map": (TOPICS["map"], MARKER_ARRAY),
    "tf": (TOPICS["tf"], TF),
    "object": (TOPICS["object"], ODOMETRY),
    "swing": (TOPICS["swing"], FLOAT64),
}
#: Simulated time each written batch spans (s): one chunk each, so a kill loses at most this much of the log.
BATCH_PERIOD = 0.5


class SimLog:
    """The flight log of one run, written as it runs: `write` each batch of steps, then `finish` with the result
    (or `discard`). ``headings``: each UAV's (fixed) heading, the plan's first; ``m``: the map, for the viewers'
    topics (its markers, the formation's limits)."""

    def __init__(self, path: str | Path, start_metadata: dict[str, str], headings: tuple[float, float], m: Any = None):
        from mcap.writer import CompressionType, Writer

        self.path = Path(path)
        self.headings = headings
        self.map = m
        self.file = RecordingFile(self.path, "flight log")
        try:
            raw = Writer(self.file.handle, chunk_size=1 << 20, compression=CompressionType.ZSTD)
            raw.start(profile="ros2", library="dualcarry simulate")
            self.writer = ChunkedWriter(raw)
            self.writer.add_metadata("dualcarry", start_metadata)
        except BaseException:
            self.file.discard()
            raise
        self.schemas: dict[str, int] = {}
        self.channels: dict[str, int] = {}
        self.counts = {key: 0 for key in CHANNELS}
        self.last_setpoint: list[int | None] = [None, None]
        self.last_sync: list[str | None] = [None, None]
        self.last_slack: list[bool | None] = [None, None]
        self.first: int | None = None
        self.last = 0

    @classmethod
    def for_simulation(cls, path: str | Path, sim: Any) -> SimLog:
        traj = sim.doc.trajectory
        headings = (float(traj.uav1[0, 3]), float(traj.uav2[0, 3])) if traj is not None else (0.0, 0.0)
        carried = object_metadata(dict(sim.geometry), bool(sim.dynamics), float(sim.max_thrust))
        return cls(path, run_metadata(sim.map, sim.doc, sim.tracker_params, sim.options, carried), headings, sim.map)

    def _channel(self, key: str) -> int:
        if key not in self.channels:
            topic, kind = CHANNELS[key]
            if kind not in self.schemas:
                text = rosmsgs.definition(kind).encode()
                self.schemas[kind] = self.writer.register_schema(_ros2_name(kind), "ros2msg", text)
            self.channels[key] = self.writer.register_channel(
                topic, "cdr", self.schemas[kind], {"offered_qos_profiles": QOS}
            )
        return self.channels[key]

    def _on_change(self, values: list[Any], last: Any) -> list[int]:
        """Indices of ``values`` that differ from the one before (``last`` before the first)."""
        return [i for i, v in enumerate(values) if v != (values[i - 1] if i else last)]

    def write(self, s: Steps) -> None:
        """Encode and write one batch of steps (and the gripper samples and mission states that came with it),
        then close its chunk."""
        ns, _, _ = _stamps(s.t)
        messages: list[tuple[int, str, bytes]] = []  # (log time, channel key, payload)
        for u, uav in enumerate(UAVS):
            if len(s.t):
                odo = _odometry(uav, s.t, s.states[u], self.headings[u])
                cmd = _command(s.t, s.commands[u], s.tau[:, u], self.headings[u])
                messages += [(int(ns[i]), f"odometry{u}", odo[i].tobytes()) for i in range(len(ns))]
                messages += [(int(ns[i]), f"command{u}", cmd[i].tobytes()) for i in range(len(ns))]
            index = s.setpoint[:, u].tolist()
            changed = self._on_change(index, self.last_setpoint[u])
            if changed:
                encoded = rosmsgs.CdrLayout(INT32).encode(len(changed), {"data": [index[i] for i in changed]})
                messages += [(int(ns[i]), f"setpoint{u}", row.tobytes()) for i, row in zip(changed, encoded)]
                self.last_setpoint[u] = index[changed[-1]]
            status = sync_status(s, u)
            changed = self._on_change(status, self.last_sync[u])
            texts = _strings([status[i] for i in changed])
            messages += [(int(ns[i]), f"sync{u}", data) for i, data in zip(changed, texts)]
            if changed:
                self.last_sync[u] = status[changed[-1]]
            samples = s.grippers[u]
            if len(samples):
                grip = _gripper(samples)
                gns, _, _ = _stamps(samples[:, 0])
                messages += [(int(gns[i]), f"gripper{u}", grip[i].tobytes()) for i in range(len(samples))]
            if s.thrust is not None and len(s.t):
                ratio = rosmsgs.CdrLayout(FLOAT64).encode(len(ns), {"data": s.thrust[:, u]})
                messages += [(int(ns[i]), f"thrust{u}", ratio[i].tobytes()) for i in range(len(ns))]
            if s.object is not None and len(s.t):
                force = _wrench(s.t, s.object.string_force[:, u])
                messages += [(int(ns[i]), f"force{u}", force[i].tobytes()) for i in range(len(ns))]
                flags = [bool(f) for f in s.object.slack_flags[:, u]]
                changed = self._on_change(flags, self.last_slack[u])
                if changed:
                    encoded = rosmsgs.CdrLayout(BOOL).encode(len(changed), {"data": [int(flags[i]) for i in changed]})
                    messages += [(int(ns[i]), f"slack{u}", row.tobytes()) for i, row in zip(changed, encoded)]
                    self.last_slack[u] = flags[changed[-1]]
        if len(s.t):
            d = np.hypot(*(s.states[1][:, :2] - s.states[0][:, :2]).T)
            distance = rosmsgs.CdrLayout(FLOAT64).encode(len(ns), {"data": d})
            messages += [(int(ns[i]), "distance", distance[i].tobytes()) for i in range(len(ns))]
            if self.first is None and self.map is not None:  # the first batch: what a viewer needs from the start
                messages += self._limits(int(ns[0]))
                messages.append((int(ns[0]), "map", _map_markers(self.map, float(self.map.flight.altitude))))
                messages.append((int(ns[0]), "tf", _frames(int(ns[0]))))
        if s.object is not None and len(s.t):
            odo = _object_odometry(s.t, s.object.ends, s.object.velocity)
            messages += [(int(ns[i]), "object", odo[i].tobytes()) for i in range(len(ns))]
            held = np.flatnonzero(np.isfinite(s.object.swing))
            swing = rosmsgs.CdrLayout(FLOAT64).encode(len(held), {"data": s.object.swing[held]})
            messages += [(int(ns[i]), "swing", row.tobytes()) for i, row in zip(held, swing)]
        texts = _strings([e["state"] + (f": {e['detail']}" if e["detail"] else "") for e in s.events])
        messages += [(int(round(e["t"] * 1e9)), "mission", data) for e, data in zip(s.events, texts)]
        messages.sort(key=lambda m: m[0])  # stable: equal times keep the order above
        for log_time, key, data in messages:
            self.writer.add_message(self._channel(key), log_time, data, log_time, sequence=self.counts[key])
            self.counts[key] += 1
        if messages:
            self.first = messages[0][0] if self.first is None else self.first
            self.last = max(self.last, messages[-1][0])
        self.writer.close_chunk()

    def _limits(self, log_time: int) -> list[tuple[int, str, bytes]]:
        """The formation's distances, one message each at ``log_time``."""
        f = self.map.formation
        values = {key: float(getattr(f, name)) for key, name in LIMITS}
        return [(log_time, key, rosmsgs.cdr_message(FLOAT64, {"data": value})) for key, value in values.items()]

    def finish(self, r: SimResult) -> Path:
        """The closing records (the bag metadata, the run's metadata with its summary), then the file complete."""
        if self.map is not None and self.first is not None:  # the limits' second end: a line across the flight
            for log_time, key, data in self._limits(self.last):
                self.writer.add_message(self._channel(key), log_time, data, log_time, sequence=self.counts[key])
                self.counts[key] += 1
        start, end = self.first or 0, self.last
        total = sum(self.counts.values())
        info = {
            "version": 9,
            "storage_identifier": "mcap",
            "relative_file_paths": [self.path.name],
            "duration": {"nanoseconds": end - start},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": total,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": CHANNELS[key][0],
                        "type": _ros2_name(CHANNELS[key][1]),
                        "serialization_format": "cdr",
                        "offered_qos_profiles": QOS,
                        "type_description_hash": "",
                    },
                    "message_count": self.counts[key],
                }
                for key in self.channels
            ],
            "compression_format": "",
            "compression_mode": "",
            "files": [
                {
                    "path": self.path.name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": end - start},
                    "message_count": total,
                }
            ],
            "custom_data": None,
            "ros_distro": "dualcarry",
        }
        try:
            # rosbag2 stores its bag metadata as YAML; JSON is YAML too, and much faster to write.
            self.writer.add_metadata("rosbag2", {"serialized_metadata": json.dumps(info)})
            self.writer.add_metadata("dualcarry", metadata(r))
            self.writer.finish()
        except BaseException:
            self.file.discard()
            raise
        return self.file.finish()

    def discard(self) -> None:
        """Remove the file: the run ended without a result (interrupted, or it failed)."""
        self.file.discard()


def write_log(r: SimResult, path: str | Path) -> Path:
    """Writes a finished run to ``path`` (a `dualcarry.recording` file) and returns it."""
    traj = r.plan.trajectory
    headings = (float(traj.uav1[0, 3]), float(traj.uav2[0, 3])) if traj is not None else (0.0, 0.0)
    carried = object_metadata(r.geometry, r.object is not None, r.max_thrust)
    log = SimLog(path, run_metadata(r.map, r.plan, r.tracker, r.options, carried), headings, r.map)
    try:
        log.write(Steps.of(r))
    except BaseException:
        log.discard()
        raise
    return log.finish(r)
