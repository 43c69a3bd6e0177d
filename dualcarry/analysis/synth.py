"""Synthetic flight logs with known ground truth, for tests, benchmarks and trying the analysis out.

`write_flight_log` writes two UAV pose topics (and optionally gripper status) as ROS 2 CDR through
mcap-ros2-support's writer, as ROS 1 through mcap-ros1-support's, or as JSON through the plain `mcap` writer.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from .. import rosmsgs
from ..fileio import atomic_write

ROS2_ODOMETRY = rosmsgs.definition("nav_msgs/Odometry")
ROS2_POSE_STAMPED = rosmsgs.definition("geometry_msgs/PoseStamped")
ROS2_GRIPPER = rosmsgs.definition("mrs_modules_msgs/GripperDiagnostics")
ROS1_ODOMETRY = rosmsgs.definition("nav_msgs/Odometry", rosmsgs.ROS1)
ROS1_POSE_STAMPED = rosmsgs.definition("geometry_msgs/PoseStamped", rosmsgs.ROS1)
ROS1_GRIPPER = rosmsgs.definition("mrs_modules_msgs/GripperDiagnostics", rosmsgs.ROS1)

EPOCH_NS = 1_700_000_000 * 1_000_000_000


@dataclass
class Track:
    """One pose topic to write: times in seconds (from the log's start) and (N, 3) positions."""

    topic: str
    t: np.ndarray
    xyz: np.ndarray
    frame_id: str = "uav/world_origin"
    child_frame_id: str = "uav/fcu"
    stamp_offset: float = 0.0  # header stamp minus log time, seconds (0 and zero_stamps=False: equal)
    zero_stamps: bool = False  # header stamp left at zero: readers use the log time


@dataclass
class GripperStates:
    topic: str
    t: np.ndarray
    gripper_on: np.ndarray
    gripping: np.ndarray
    hall1: np.ndarray | None = None
    hall2: np.ndarray | None = None


@dataclass
class LogSpec:
    tracks: list[Track]
    grippers: list[GripperStates] = field(default_factory=list)
    pose_type: str = "odometry"  # or "pose_stamped"
    encoding: str = "ros2"  # "ros2", "ros1" or "json"
    compression: str = "zstd"  # "zstd", "lz4" or "none"
    chunk_size: int = 256 * 1024


def header_stamp(t_s: float, track: Track) -> tuple[int, int]:
    """The header stamp (sec, nanosec) of ``track``'s sample at ``t_s`` (0, 0 for a track of zero stamps)."""
    if track.zero_stamps:
        return 0, 0
    ns = EPOCH_NS + int(round((t_s + track.stamp_offset) * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def _pose_message(track: Track, i: int, pose_type: str, ros1: bool) -> dict[str, Any]:
    sec, nsec = header_stamp(float(track.t[i]), track)
    x, y, z = (float(v) for v in track.xyz[i])
    stamp = {"secs": sec, "nsecs": nsec} if ros1 else {"sec": sec, "nanosec": nsec}
    header: dict[str, Any] = {"stamp": stamp, "frame_id": track.frame_id}
    if ros1:
        header["seq"] = i
    pose = {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}
    if pose_type == "pose_stamped":
        return {"header": header, "pose": pose}
    return {
        "header": header,
        "child_frame_id": track.child_frame_id,
        "pose": {"pose": pose, "covariance": [0.0] * 36},
        "twist": {
            "twist": {"linear": {"x": 0.0, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 0.0}},
            "covariance": [0.0] * 36,
        },
    }


def log_events(spec: LogSpec) -> list[tuple[int, int, Any, int]]:
    """All messages in log-time order: (log_ns, kind, object, index)."""
    out: list[tuple[int, int, Any, int]] = []
    for tr in spec.tracks:
        for i, t in enumerate(tr.t):
            out.append((EPOCH_NS + int(round(float(t) * 1e9)), 0, tr, i))
    for g in spec.grippers:
        for i, t in enumerate(g.t):
            out.append((EPOCH_NS + int(round(float(t) * 1e9)), 1, g, i))
    out.sort(key=lambda e: (e[0], e[1]))
    return out


def write_flight_log(path: str | Path, spec: LogSpec) -> Path:
    """Writes ``spec`` to ``path`` (atomically) and returns the path."""
    from mcap.writer import CompressionType

    path = Path(path)
    compression = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}[
        spec.compression
    ]
    with atomic_write(path, "wb") as handle:
        if spec.encoding == "ros2":
            _write_ros2(handle, spec, compression)
        elif spec.encoding == "ros1":
            _write_ros1(handle, spec, compression)
        elif spec.encoding == "json":
            _write_json(handle, spec, compression)
        else:
            raise ValueError(f"unknown encoding {spec.encoding!r}")
    return path


def _write_ros2(handle: IO[bytes], spec: LogSpec, compression: Any) -> None:
    from mcap_ros2.writer import Writer

    writer = Writer(handle, chunk_size=spec.chunk_size, compression=compression)
    if spec.pose_type == "odometry":
        pose_schema = writer.register_msgdef("nav_msgs/msg/Odometry", ROS2_ODOMETRY)
    else:
        pose_schema = writer.register_msgdef("geometry_msgs/msg/PoseStamped", ROS2_POSE_STAMPED)
    grip_schema: Any = (
        writer.register_msgdef("mrs_modules_msgs/msg/GripperDiagnostics", ROS2_GRIPPER) if spec.grippers else None
    )
    for log_ns, kind, obj, i in log_events(spec):
        if kind == 0:
            writer.write_message(
                obj.topic,
                pose_schema,
                _pose_message(obj, i, spec.pose_type, False),
                log_time=log_ns,
                publish_time=log_ns,
            )
        else:
            writer.write_message(
                obj.topic, grip_schema, _gripper_message(obj, i, log_ns, False), log_time=log_ns, publish_time=log_ns
            )
    writer.finish()


def _gripper_message(g: GripperStates, i: int, log_ns: int, ros1: bool) -> dict[str, Any]:
    sec, nsec = divmod(log_ns, 1_000_000_000)
    stamp = {"secs": sec, "nsecs": nsec} if ros1 else {"sec": sec, "nanosec": nsec}
    return {
        "stamp": stamp,
        "gripper_on": bool(g.gripper_on[i]),
        "gripping_object": bool(g.gripping[i]),
        "has_hall": True,
        "hall1_debug": int(g.hall1[i]) if g.hall1 is not None else 0,
        "hall2_debug": int(g.hall2[i]) if g.hall2 is not None else 0,
    }


def _write_ros1(handle: IO[bytes], spec: LogSpec, compression: Any) -> None:
    from mcap.writer import Writer as McapWriter
    from mcap_ros1._vendor.genpy import dynamic

    writer = McapWriter(handle, chunk_size=spec.chunk_size, compression=compression)
    writer.start(profile="ros1", library="dualcarry synth")
    name, text = (
        ("nav_msgs/Odometry", ROS1_ODOMETRY)
        if spec.pose_type == "odometry"
        else ("geometry_msgs/PoseStamped", ROS1_POSE_STAMPED)
    )
    pose_type = dynamic.generate_dynamic(name, text)[name]
    pose_schema = writer.register_schema(name, "ros1msg", text.encode())
    grip_name = "mrs_msgs/GripperDiagnostics"
    grip_type: Any = dynamic.generate_dynamic(grip_name, ROS1_GRIPPER)[grip_name] if spec.grippers else None
    grip_schema: Any = writer.register_schema(grip_name, "ros1msg", ROS1_GRIPPER.encode()) if spec.grippers else None
    channels: dict[str, int] = {}
    for tr in spec.tracks:
        channels[tr.topic] = writer.register_channel(tr.topic, "ros1", pose_schema)
    for g in spec.grippers:
        channels[g.topic] = writer.register_channel(g.topic, "ros1", grip_schema)
    for log_ns, kind, obj, i in log_events(spec):
        msg_type = pose_type if kind == 0 else grip_type
        data = _pose_message(obj, i, spec.pose_type, True) if kind == 0 else _gripper_message(obj, i, log_ns, True)
        buf = _BytesSink()
        _fill(msg_type(), data).serialize(buf)
        writer.add_message(channels[obj.topic], log_time=log_ns, data=buf.value(), publish_time=log_ns)
    writer.finish()


class _BytesSink:
    def __init__(self) -> None:
        self.parts: list[bytes] = []

    def write(self, b: bytes) -> None:
        self.parts.append(bytes(b))

    def value(self) -> bytes:
        return b"".join(self.parts)


def _fill(msg: Any, data: dict[str, Any]) -> Any:
    """Sets a genpy message's fields from a nested dict (ROS 1 time fields from secs/nsecs)."""
    for key, value in data.items():
        current = getattr(msg, key)
        if isinstance(value, dict):
            if hasattr(current, "secs"):
                current.secs, current.nsecs = value["secs"], value["nsecs"]
            else:
                _fill(current, value)
        else:
            setattr(msg, key, value)
    return msg


def _write_json(handle: IO[bytes], spec: LogSpec, compression: Any) -> None:
    from mcap.writer import Writer as McapWriter

    writer = McapWriter(handle, chunk_size=spec.chunk_size, compression=compression)
    writer.start(profile="", library="dualcarry synth")
    channels: dict[str, int] = {}
    for tr in spec.tracks:
        channels[tr.topic] = writer.register_channel(tr.topic, "json", 0)
    for g in spec.grippers:
        channels[g.topic] = writer.register_channel(g.topic, "json", 0)
    for log_ns, kind, obj, i in log_events(spec):
        if kind == 0:
            x, y, z = (float(v) for v in obj.xyz[i])
            msg: dict[str, Any] = {"x": x, "y": y, "z": z}
            if not obj.zero_stamps:
                msg["stamp"] = (log_ns - EPOCH_NS) / 1e9 + obj.stamp_offset + EPOCH_NS / 1e9
        else:
            msg = {
                "gripper_on": bool(obj.gripper_on[i]),
                "gripping_object": bool(obj.gripping[i]),
                "hall1": int(obj.hall1[i]) if obj.hall1 is not None else 0,
                "hall2": int(obj.hall2[i]) if obj.hall2 is not None else 0,
            }
        writer.add_message(channels[obj.topic], log_time=log_ns, data=json.dumps(msg).encode(), publish_time=log_ns)
    writer.finish()


def pair_flight(
    duration: float = 20.0, rate: float = 50.0, ideal: float = 2.6, wobble: float = 0.2, lag: float = 0.0, seed: int = 1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Two UAVs flying side by side along x with a sinusoidal distance change: (t, uav1_xyz, uav2_xyz).
    UAV2 runs ``lag`` seconds behind along the same time law."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration, 1.0 / rate)
    s1 = np.clip(t / duration, 0, 1)
    s2 = np.clip((t - lag) / duration, 0, 1)
    d = ideal + wobble * np.sin(2 * np.pi * t / 7.0)
    uav1 = np.column_stack([10 * s1, np.zeros_like(t), np.full_like(t, 2.0)])
    uav2 = np.column_stack([10 * s2, d, np.full_like(t, 2.0)])
    uav1[:, 2] += rng.normal(0, 0.01, len(t))
    return t, uav1, uav2
