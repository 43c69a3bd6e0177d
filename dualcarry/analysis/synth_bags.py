"""Synthetic flight logs as ROS 1 bags and rosbag2 logs, written by `rosbags` (an independent writer), from the
same `synth.LogSpec` as the MCAP ones: for the tests and the bag benchmark."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .. import rosmsgs
from .synth import EPOCH_NS, GripperStates, LogSpec, Track, header_stamp, log_events

GRIPPER_ROS1 = "mrs_msgs/msg/GripperDiagnostics"
GRIPPER_ROS2 = "mrs_modules_msgs/msg/GripperDiagnostics"


def _typestore(ros1: bool) -> Any:
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    name = GRIPPER_ROS1 if ros1 else GRIPPER_ROS2
    table = rosmsgs.ROS1 if ros1 else rosmsgs.ROS2
    store.register(get_types_from_msg(table["mrs_modules_msgs/GripperDiagnostics"], name))
    return store


def _pose(store: Any, spec: LogSpec, track: Track, i: int, ros1: bool) -> tuple[str, Any]:
    T = store.types
    sec, nsec = header_stamp(float(track.t[i]), track)
    stamp = T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec)
    header = T["std_msgs/msg/Header"](**({"seq": i} if ros1 else {}), stamp=stamp, frame_id=track.frame_id)
    x, y, z = (float(v) for v in track.xyz[i])
    point = T["geometry_msgs/msg/Point"](x=x, y=y, z=z)
    pose = T["geometry_msgs/msg/Pose"](
        position=point, orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    )
    if spec.pose_type == "pose_stamped":
        return "geometry_msgs/msg/PoseStamped", T["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)
    v3 = T["geometry_msgs/msg/Vector3"]
    twist = T["geometry_msgs/msg/Twist"](linear=v3(x=0.0, y=0.0, z=0.0), angular=v3(x=0.0, y=0.0, z=0.0))
    return "nav_msgs/msg/Odometry", T["nav_msgs/msg/Odometry"](
        header=header,
        child_frame_id=track.child_frame_id,
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)),
    )


def _gripper(store: Any, g: GripperStates, i: int, log_ns: int, ros1: bool) -> tuple[str, Any]:
    """The MRS gripper status as `synth` writes it to MCAP: its stamp the log time, Hall values only."""
    T = store.types
    name = GRIPPER_ROS1 if ros1 else GRIPPER_ROS2
    sec, nsec = divmod(log_ns, 1_000_000_000)
    return name, T[name](
        stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec),
        gripper_on=bool(g.gripper_on[i]),
        gripping_object=bool(g.gripping[i]),
        has_hall=True,
        hall1_debug=int(g.hall1[i]) if g.hall1 is not None else 0,
        hall2_debug=int(g.hall2[i]) if g.hall2 is not None else 0,
        has_ultrasonic=False,
        ultrasonic1_debug=0,
        ultrasonic2_debug=0,
        has_proximity=False,
        proximity1_debug=0,
        proximity2_debug=0,
    )


def write_bag(path: str | Path, spec: LogSpec, storage: str = "ros1", compression: str = "none") -> Path:
    """Writes ``spec`` as a ROS 1 bag (``storage="ros1"``, compression none, bz2 or lz4) or a rosbag2 folder
    (``"sqlite3"`` or ``"mcap"``, compression none or zstd per message), with the same messages and times as
    `synth.write_flight_log` writes to MCAP. ``path`` must not exist (rosbags never overwrites)."""
    path = Path(path)
    ros1 = storage == "ros1"
    store = _typestore(ros1)
    if ros1:
        from rosbags.rosbag1 import Writer as Ros1Writer

        writer: Any = Ros1Writer(path)
        if compression != "none":
            writer.set_compression(
                {"bz2": Ros1Writer.CompressionFormat.BZ2, "lz4": Ros1Writer.CompressionFormat.LZ4}[compression]
            )
        if spec.chunk_size:
            writer.chunk_threshold = spec.chunk_size
        serialize = store.serialize_ros1
    else:
        from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin
        from rosbags.rosbag2 import Writer as Ros2Writer

        plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]
        writer = Ros2Writer(path, version=9, storage_plugin=plugin)
        if compression == "zstd":
            writer.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
        serialize = store.serialize_cdr
    with writer:
        connections: dict[str, Any] = {}
        for log_ns, kind, obj, i in log_events(spec):
            name, msg = _pose(store, spec, obj, i, ros1) if kind == 0 else _gripper(store, obj, i, log_ns, ros1)
            if obj.topic not in connections:
                connections[obj.topic] = writer.add_connection(obj.topic, name, typestore=store)
            writer.write(connections[obj.topic], log_ns, serialize(msg, name))
    return path


__all__ = ["write_bag", "EPOCH_NS"]
