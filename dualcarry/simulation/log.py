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
- `/uavN/thrust_ratio`, std_msgs/msg/Float64, every control step: its thrust over its largest (the step's peak);

with the object's dynamics (`dualcarry.logtopics`):

- `/object/odometry`, nav_msgs/msg/Odometry, every control step: the object's centre (the midpoint of its grip
  points), the bar's direction (grip point 1 to 2) as the orientation, its velocity (in that frame);
- `/object/swing`, std_msgs/msg/Float64, every control step while both grippers hold it: degrees;
- `/uavN/string/force`, geometry_msgs/msg/WrenchStamped, every control step: the string's force on the UAV (N,
  map frame; the step's mean, 0 while the gripper holds nothing); its size is the string's tension;
- `/uavN/string/slack`, std_msgs/msg/Bool, on change: the holding gripper's string went slack in the step.

Times are simulated seconds from 0 (header stamps = log times). Metadata record "dualcarry": the map (name, file,
sha256), the formation's limits, the flight limits, the tracker's rate and horizon, the UAV's largest thrust, the
object's parameters, the options and the summary (JSON).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import rosmsgs
from ..fileio import atomic_write
from ..logtopics import (
    OBJECT_ODOMETRY_TOPIC,
    OBJECT_SWING_TOPIC,
    STRING_FORCE_TOPIC,
    STRING_SLACK_TOPIC,
    THRUST_RATIO_TOPIC,
)
from .params import UAVS
from .result import SimResult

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
    "object": OBJECT_ODOMETRY_TOPIC,
    "swing": OBJECT_SWING_TOPIC,
}
#: The frame of the object's odometry and of the string forces: the map's (every UAV's world origin is it).
WORLD_FRAME = "world"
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


def _strings(texts: list[str]) -> list[bytes]:
    """std_msgs/String messages, one per text (each distinct text encoded once)."""
    cache: dict[str, bytes] = {}
    for text in texts:
        if text not in cache:
            cache[text] = rosmsgs.cdr_message(STRING, {}, {"data": text})
    return [cache[text] for text in texts]


def _changes(values: list[Any]) -> list[int]:
    """Indices where the value differs from the one before (the first included)."""
    return [i for i, v in enumerate(values) if i == 0 or v != values[i - 1]]


def sync_status(r: SimResult, u: int) -> list[str]:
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


def metadata(r: SimResult) -> dict[str, str]:
    """The "dualcarry" metadata record: what the analyzer and a reader of the log need to know."""
    m, doc, tp, o = r.map, r.plan, r.tracker, r.options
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
        "max_thrust": repr(float(r.max_thrust)),
        "object": json.dumps(_clean(r.geometry), allow_nan=False),
        "object_dynamics": "true" if r.object is not None else "false",
        "joints": json.dumps(list(o.joints)),
        "plan_algorithm": str(doc.algorithm),
        "plan_seed": str(doc.seed),
        "dt": repr(float(doc.trajectory.dt)) if doc.trajectory is not None else "",
        "control_rate": repr(tp.rate),
        "horizon_steps": str(tp.horizon_steps),
        "mission": o.mission,
        "sync": "true" if o.sync else "false",
        "seed": str(o.seed),
        "start_offset": json.dumps(list(o.start_offset)),
        "stalls": json.dumps([[UAVS[s.uav], s.start, s.duration] for s in o.stalls]),
        "wind": json.dumps([o.wind.mean_x, o.wind.mean_y, o.wind.gust]),
        "gripper_faults": json.dumps(list(o.gripper_faults)),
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


def write_log(r: SimResult, path: str | Path) -> Path:
    """Writes the run to ``path`` (atomically) and returns it."""
    from mcap.writer import CompressionType, Writer

    path = Path(path)
    traj = r.plan.trajectory
    headings = (float(traj.uav1[0, 3]), float(traj.uav2[0, 3])) if traj is not None else (0.0, 0.0)
    ns, _, _ = _stamps(r.t)
    # (log time, channel key, payload), every message of the run
    messages: list[tuple[int, str, bytes]] = []
    for u, uav in enumerate(UAVS):
        state, command = (r.uav1, r.command1) if u == 0 else (r.uav2, r.command2)
        odo = _odometry(uav, r.t, state, headings[u])
        cmd = _command(r.t, command, r.tau[:, u], headings[u])
        messages += [(int(ns[i]), f"odometry{u}", odo[i].tobytes()) for i in range(len(ns))]
        messages += [(int(ns[i]), f"command{u}", cmd[i].tobytes()) for i in range(len(ns))]
        index = r.setpoint[:, u].tolist()
        changed = _changes(index)
        encoded = rosmsgs.CdrLayout(INT32).encode(len(changed), {"data": [index[i] for i in changed]})
        messages += [(int(ns[i]), f"setpoint{u}", row.tobytes()) for i, row in zip(changed, encoded)]
        status = sync_status(r, u)
        changed = _changes(status)
        texts = _strings([status[i] for i in changed])
        messages += [(int(ns[i]), f"sync{u}", data) for i, data in zip(changed, texts)]
        samples = r.grippers[u]
        if len(samples):
            grip = _gripper(samples)
            gns, _, _ = _stamps(samples[:, 0])
            messages += [(int(gns[i]), f"gripper{u}", grip[i].tobytes()) for i in range(len(samples))]
        if len(r.thrust) == len(ns):
            ratio = rosmsgs.CdrLayout(FLOAT64).encode(len(ns), {"data": r.thrust[:, u]})
            messages += [(int(ns[i]), f"thrust{u}", ratio[i].tobytes()) for i in range(len(ns))]
        if r.object is not None:
            force = _wrench(r.t, r.object.string_force[:, u])
            messages += [(int(ns[i]), f"force{u}", force[i].tobytes()) for i in range(len(ns))]
            flags = r.object.slack_flags[:, u].tolist()
            changed = _changes(flags)
            encoded = rosmsgs.CdrLayout(BOOL).encode(len(changed), {"data": [int(flags[i]) for i in changed]})
            messages += [(int(ns[i]), f"slack{u}", row.tobytes()) for i, row in zip(changed, encoded)]
    if r.object is not None:
        odo = _object_odometry(r.t, r.object.ends, r.object.velocity)
        messages += [(int(ns[i]), "object", odo[i].tobytes()) for i in range(len(ns))]
        held = np.flatnonzero(np.isfinite(r.object.swing))
        swing = rosmsgs.CdrLayout(FLOAT64).encode(len(held), {"data": r.object.swing[held]})
        messages += [(int(ns[i]), "swing", row.tobytes()) for i, row in zip(held, swing)]
    states = [e for e in r.events if e["kind"] == "state"]
    texts = _strings([e["state"] + (f": {e['detail']}" if e["detail"] else "") for e in states])
    messages += [(int(round(e["t"] * 1e9)), "mission", data) for e, data in zip(states, texts)]
    messages.sort(key=lambda m: m[0])  # stable: equal times keep the order above

    topics = {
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
        "object": (TOPICS["object"], ODOMETRY),
        "swing": (TOPICS["swing"], FLOAT64),
    }
    used = {m[1] for m in messages}
    counts = {key: 0 for key in topics}
    with atomic_write(path, "wb") as handle:
        writer = Writer(handle, chunk_size=1 << 20, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="dualcarry simulate")
        schemas: dict[str, int] = {}
        channels: dict[str, int] = {}
        for key, (topic, kind) in topics.items():
            if key not in used:
                continue
            if kind not in schemas:
                schemas[kind] = writer.register_schema(_ros2_name(kind), "ros2msg", rosmsgs.definition(kind).encode())
            channels[key] = writer.register_channel(topic, "cdr", schemas[kind], {"offered_qos_profiles": QOS})
        for log_time, key, data in messages:
            writer.add_message(channels[key], log_time, data, log_time, sequence=counts[key])
            counts[key] += 1
        start = messages[0][0] if messages else 0
        end = messages[-1][0] if messages else 0
        info = {
            "version": 9,
            "storage_identifier": "mcap",
            "relative_file_paths": [path.name],
            "duration": {"nanoseconds": end - start},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": len(messages),
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": topics[key][0],
                        "type": _ros2_name(topics[key][1]),
                        "serialization_format": "cdr",
                        "offered_qos_profiles": QOS,
                        "type_description_hash": "",
                    },
                    "message_count": counts[key],
                }
                for key in channels
            ],
            "compression_format": "",
            "compression_mode": "",
            "files": [
                {
                    "path": path.name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": end - start},
                    "message_count": len(messages),
                }
            ],
            "custom_data": None,
            "ros_distro": "dualcarry",
        }
        # rosbag2 stores its bag metadata as YAML; JSON is YAML too, and much faster to write.
        writer.add_metadata("rosbag2", {"serialized_metadata": json.dumps(info)})
        writer.add_metadata("dualcarry", metadata(r))
        writer.finish()  # unannotated in mcap 1.x: allowed by untyped_calls_exclude (pyproject)
    return path
