"""ROS message definitions (msgdef text) for the MCAP files dualcarry writes, with their dependencies appended
the way rosbag2 stores them, so mcap-ros2-support and mcap-ros1-support (and any viewer) can decode them; and
`CdrLayout`, a vectorized ROS 2 CDR encoder for messages whose strings and sequence lengths are fixed per channel
(odometry at a thousand messages a second is encoded as one numpy array, not message by message)."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

import numpy as np

SEPARATOR = "=" * 80 + "\n"

_COMMON = {
    "geometry_msgs/PoseStamped": "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
    "geometry_msgs/PoseWithCovariance": "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
    "geometry_msgs/TwistWithCovariance": "geometry_msgs/Twist twist\nfloat64[36] covariance\n",
    "geometry_msgs/Pose": "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    "geometry_msgs/Twist": "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Wrench": "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n",
    "geometry_msgs/WrenchStamped": "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
    "nav_msgs/Odometry": "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
    "geometry_msgs/TwistWithCovariance twist\n",
    "nav_msgs/Path": "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
    "std_msgs/Float64": "float64 data\n",
    "std_msgs/Bool": "bool data\n",
    "std_msgs/ColorRGBA": "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    "visualization_msgs/Marker": (
        "int32 LINE_STRIP=4\nint32 CYLINDER=3\nint32 ADD=0\n"
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n"
        "geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\n"
        "bool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring text\n"
        "string mesh_resource\nbool mesh_use_embedded_materials\n"
    ),
    "visualization_msgs/MarkerArray": "visualization_msgs/Marker[] markers\n",
    "geometry_msgs/Transform": "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    "geometry_msgs/TransformStamped": (
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n"
    ),
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
}

# The MRS UAV system's gripper status (mrs_msgs/GripperDiagnostics in ROS 1, mrs_modules_msgs in ROS 2), as its
# packages define it: a bare stamp, no header.
_GRIPPER_FIELDS = (
    "bool gripper_on\nbool gripping_object\nbool has_hall\nint32 hall1_debug\nint32 hall2_debug\n"
    "bool has_ultrasonic\nint32 ultrasonic1_debug\nint32 ultrasonic2_debug\n"
    "bool has_proximity\nint32 proximity1_debug\nint32 proximity2_debug\n"
)

ROS2 = {
    **_COMMON,
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec\n",
    "builtin_interfaces/Duration": "int32 sec\nuint32 nanosec\n",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    "mrs_modules_msgs/GripperDiagnostics": "builtin_interfaces/Time stamp\n" + _GRIPPER_FIELDS,
    "std_msgs/Int32": "int32 data\n",
    "std_msgs/String": "string data\n",
    "geometry_msgs/Transform": "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    "trajectory_msgs/MultiDOFJointTrajectoryPoint": "geometry_msgs/Transform[] transforms\n"
    "geometry_msgs/Twist[] velocities\ngeometry_msgs/Twist[] accelerations\n"
    "builtin_interfaces/Duration time_from_start\n",
}

ROS1 = {
    **_COMMON,
    "std_msgs/Header": "uint32 seq\ntime stamp\nstring frame_id\n",
    "geometry_msgs/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    "mrs_modules_msgs/GripperDiagnostics": "time stamp\n" + _GRIPPER_FIELDS,
}

# Numeric field types and their CDR encoding (little endian).
_PRIMITIVES = {
    "bool": "u1",
    "byte": "u1",
    "char": "u1",
    "uint8": "u1",
    "int8": "i1",
    "int16": "<i2",
    "uint16": "<u2",
    "int32": "<i4",
    "uint32": "<u4",
    "float32": "<f4",
    "int64": "<i8",
    "uint64": "<u8",
    "float64": "<f8",
}
# Built-in field types of ROS 2 .msg files, and ROS 1's `time`/`duration`: never a dependency.
PRIMITIVES = frozenset(_PRIMITIVES) | {"string", "wstring", "time", "duration"}


def dependencies(type_name: str, table: Mapping[str, str]) -> list[str]:
    """The message types ("pkg/Name") that ``type_name``'s fields use, sorted: a type without a package is of
    the package of ``type_name``, as in ROS 2 (``Pose pose`` in a geometry_msgs message)."""
    package = type_name.split("/")[0]
    kinds = {kind for kind, _, _ in _fields(type_name, table) if kind not in PRIMITIVES}
    return sorted(kind if "/" in kind else f"{package}/{kind}" for kind in kinds)


def definition(type_name: str, table: Mapping[str, str] = ROS2) -> str:
    """The complete message definition of `type_name` ("pkg/Name") as rosbag2 writes it (schema encoding
    `ros2msg`): its .msg text, then every message type it uses, depth first with each one's dependencies in
    sorted order and each type once, each after a blank line, a line of 80 `=` and `MSG: pkg/Name`.
    ``table`` maps "pkg/Name" to .msg text (a dict here, or `dualcarry.ros.msgdefs.Installed` for the
    definitions a ROS 2 installation ships); a type it lacks raises KeyError."""
    seen: set[str] = set()

    def visit(name: str) -> str:
        out = table[name]
        for dep in dependencies(name, table):
            if dep not in seen:
                seen.add(dep)
                out += f"\n{SEPARATOR}MSG: {dep}\n" + visit(dep)
        return out

    return visit(type_name)


# --------------------------------------------------------------------------------------------------------------
# ROS 2 CDR (XCDR1, little endian) for fixed layouts

_HEADER = b"\x00\x01\x00\x00"  # CDR, little endian
# A field line: its type (`pkg/Name`, `Name` of the same package, or a primitive), an optional array bound
# (`[]`, `[3]`, `[<=5]`), the field name, then a default value or, with `=`, a constant's value.
_FIELD = re.compile(r"^\s*([A-Za-z_][\w/]*)(\[(<=)?(\d*)\])?\s+(\w+)\s*(.*)$")


def _fields(type_name: str, table: Mapping[str, str]) -> list[tuple[str, str, int | None]]:
    """(type, name, array length: None for a scalar, -1 for a sequence, bounded or not) of each field of the
    .msg text ``table[type_name]`` (comments and constants skipped)."""
    out = []
    for line in table[type_name].splitlines():
        match = _FIELD.match(line.split("#", 1)[0])
        if not match or match.group(6).startswith("="):
            continue  # blank, comment or constant
        kind, array, bounded, size, name = match.group(1, 2, 3, 4, 5)
        out.append((kind, name, None if array is None else (int(size) if size and not bounded else -1)))
    return out


class CdrLayout:
    """The CDR layout of ``type_name`` (a key of ``table``) with every string given in ``strings`` and every
    unbounded sequence's length in ``sequences`` (keys are dotted field paths, sequence elements numbered:
    ``transforms.0.translation.x``). `encode` writes N messages at once from columns of numbers."""

    def __init__(
        self,
        type_name: str,
        *,
        strings: dict[str, str] | None = None,
        sequences: dict[str, int] | None = None,
        table: dict[str, str] = ROS2,
    ) -> None:
        self.type_name = type_name
        self._strings = dict(strings or {})
        self._sequences = dict(sequences or {})
        self.fields: dict[str, tuple[int, np.dtype[Any], int]] = {}
        self._buf = bytearray(_HEADER)
        self._table = table
        self._seen: set[str] = set()
        self._walk(type_name, "")
        self.template = bytes(self._buf)
        self.size = len(self.template)
        unused = (set(self._strings) | set(self._sequences)) - self._seen
        if unused:
            raise KeyError(f"{type_name} has no string or sequence field {sorted(unused)}")

    def _align(self, n: int) -> None:
        while (len(self._buf) - len(_HEADER)) % n:
            self._buf.append(0)

    def _walk(self, type_name: str, prefix: str) -> None:
        for kind, name, length in _fields(type_name, self._table):
            path = prefix + name
            if length == -1:
                if path not in self._sequences:
                    raise KeyError(f"{self.type_name}: give the length of sequence {path!r}")
                self._seen.add(path)
                count = self._sequences[path]
                self._align(4)
                self._buf += int(count).to_bytes(4, "little")
                for i in range(count):
                    self._element(kind, f"{path}.{i}", None)
            else:
                self._element(kind, path, length)

    def _element(self, kind: str, path: str, length: int | None) -> None:
        if kind == "string":
            if length is not None:
                raise ValueError(f"{self.type_name}: string arrays are not supported ({path})")
            if path not in self._strings:
                raise KeyError(f"{self.type_name}: give the value of string {path!r}")
            self._seen.add(path)
            data = self._strings[path].encode() + b"\x00"
            self._align(4)
            self._buf += len(data).to_bytes(4, "little") + data
        elif kind in _PRIMITIVES:
            dtype = np.dtype(_PRIMITIVES[kind])
            self._align(dtype.itemsize)
            self.fields[path] = (len(self._buf), dtype, length or 1)
            self._buf += bytes(dtype.itemsize * (length or 1))
        else:
            for i in range(length or 1):
                self._walk(kind, f"{path}.{i}." if length else f"{path}.")

    def encode(self, count: int, values: dict[str, Any]) -> np.ndarray:
        """``count`` messages as a (count, size) uint8 array: the template (zeros, the fixed strings) with each
        field of ``values`` filled in (a scalar for all messages, or one value per message; fixed arrays take
        (count, length)). Row i's bytes are message i."""
        out = np.tile(np.frombuffer(self.template, dtype=np.uint8), (count, 1))
        for path, value in values.items():
            if path not in self.fields:
                raise KeyError(f"{self.type_name} has no numeric field {path!r}")
            offset, dtype, length = self.fields[path]
            column = np.broadcast_to(np.asarray(value, dtype=dtype).reshape(-1, length), (count, length))
            out[:, offset : offset + dtype.itemsize * length] = np.ascontiguousarray(column).view(np.uint8)
        return out


def cdr_message(type_name: str, values: dict[str, Any], strings: dict[str, str] | None = None) -> bytes:
    """One CDR message (for the odd message with its own strings, e.g. a state name)."""
    return bytes(CdrLayout(type_name, strings=strings).encode(1, values)[0].tobytes())
