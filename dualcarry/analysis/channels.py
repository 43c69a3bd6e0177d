"""What a pass over a flight log produces, whatever its format (MCAP, a ROS 1 bag, rosbag2): the data model
(`ChannelInfo`, `PoseTrack`, `GripperTrack`, `Damage`, `LogScan`, `FlightLog`), the format-neutral bookkeeping of
one pass (`ChannelPass`: channels, scanner kinds, raw messages, damage, the Rust `FlightLogScanner`), and the
decoding of what a pass collected (`collect`: the pose columns of the fast path, each channel's first message
cross-checked with the reference decoders mcap-ros2-support and mcap-ros1-support, the JSON and gripper
messages in Python; `check_undecodable`). `mcapscan` and `bags` feed it; `reading` chooses the topics.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import os
import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..logtopics import GRIPPER_STATUS_TYPES, OBJECT_SERIES_TYPES

if TYPE_CHECKING:
    from mcap.records import Channel, Schema

# Kind codes understood by the Rust scanner.
IGNORE, ROS2_ODOM, ROS2_POSE, ROS1_ODOM, ROS1_POSE, RAW = 0, 1, 2, 3, 4, 5

POSE_TYPES = {
    ("cdr", "nav_msgs/msg/Odometry"): ROS2_ODOM,
    ("cdr", "nav_msgs/Odometry"): ROS2_ODOM,
    ("cdr", "geometry_msgs/msg/PoseStamped"): ROS2_POSE,
    ("cdr", "geometry_msgs/PoseStamped"): ROS2_POSE,
    ("ros1", "nav_msgs/Odometry"): ROS1_ODOM,
    ("ros1", "geometry_msgs/PoseStamped"): ROS1_POSE,
}
# std_msgs/String carrying the JSON forms (what `dualcarry ros gripper` publishes: no gripper message package
# exists as a ROS 2 wheel): read as JSON channels once the CDR string is unwrapped.
STRING_TYPES = {"std_msgs/msg/String", "std_msgs/String"}
#: Logs at least this large report their reading progress (the CLI shows a bar when stderr is a terminal).
PROGRESS_MIN_BYTES = int(os.environ.get("DUALCARRY_PROGRESS_MIN_BYTES", 16 * 2**20))
#: How often a pass reports its progress (bytes read).
PROGRESS_STEP = 4 * 2**20


@dataclass
class ChannelInfo:
    """One channel of the log: what it is and how many of its messages were read."""

    id: int
    topic: str
    type: str  # schema name, or the message encoding when there is no schema
    message_encoding: str
    role: str = "other"  # "pose", "gripper", "series", "other" or "skipped"
    messages: int = 0
    note: str = ""


@dataclass
class PoseTrack:
    """Positions of one UAV. ``t_ns`` is the time chosen by the SPEC §5 rule (header stamp where it is not
    zero, else log time; all log time with ``--time log``), sorted ascending."""

    topic: str
    type: str
    t_ns: np.ndarray  # int64
    xyz: np.ndarray  # (N, 3) float64
    from_header: int = 0  # how many samples carry the header's stamp

    def __len__(self) -> int:
        return len(self.t_ns)


@dataclass
class GripperTrack:
    """States reported by one gripper topic, sorted by time."""

    topic: str
    t_ns: np.ndarray
    gripper_on: np.ndarray  # bool
    gripping: np.ndarray  # bool
    hall1: np.ndarray  # int64
    hall2: np.ndarray


@dataclass
class Damage:
    truncated: bool = False
    messages_read: int = 0
    messages_expected: int | None = None  # from the summary's statistics, when it could be read
    chunks_lost: int = 0
    messages_lost: int | None = 0  # known from the message indexes of skipped chunks; None when unknown
    bytes_lost: int = 0
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "truncated": self.truncated,
            "messages_read": self.messages_read,
            "messages_expected": self.messages_expected,
            "chunks_lost": self.chunks_lost,
            "messages_lost": self.messages_lost,
            "bytes_lost": self.bytes_lost,
            "warnings": list(self.warnings),
        }


@dataclass
class Series:
    """One of a simulated log's object topics (`logtopics.OBJECT_SERIES_TYPES`): times (the SPEC §5 rule, sorted)
    and values, (N,) for a number or a flag, (N, 3) for a force."""

    topic: str
    t_ns: np.ndarray
    values: np.ndarray

    def __len__(self) -> int:
        return len(self.t_ns)


@dataclass
class LogScan:
    """Everything one pass over a log produced, before the topics are chosen."""

    path: Path
    channels: dict[int, ChannelInfo]
    poses: dict[int, PoseTrack]
    grippers: dict[int, GripperTrack]
    damage: Damage
    #: The log's metadata records by name (e.g. ``dualcarry``: the plan's map, sha256 and distance limits).
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    #: A simulated log's object topics, by topic.
    series: dict[str, Series] = field(default_factory=dict)


@dataclass
class FlightLog:
    path: Path
    uav1: PoseTrack
    uav2: PoseTrack
    grippers: list[GripperTrack]
    channels: list[ChannelInfo]
    damage: Damage
    time_source: str  # "header" or "log"
    notes: list[str] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    #: A simulated log's object topics (`Series` by topic) and the object's pose track (`/object/odometry`).
    series: dict[str, Series] = field(default_factory=dict)
    object_pose: PoseTrack | None = None

    @property
    def t0_ns(self) -> int:
        """Time of the first pose message: the zero of every time in the report."""
        return int(min(self.uav1.t_ns[0], self.uav2.t_ns[0]))


#: What the scanner keeps of one pose channel: log times, stamps, positions, undecodable messages, the first error
#: and the first raw message.
PoseColumns = tuple[NDArray[np.uint64], NDArray[np.int64], NDArray[np.float64], int, str | None, bytes | None]


class ChannelPass:
    """What one pass over a log keeps, whatever its format: the Rust scanner, the channels (infos, scanner kinds,
    schemas and channel records as MCAP describes them), the raw messages of the gripper and JSON channels, and
    the damage. The MCAP pass (`mcapscan.McapPass`) and the bag pass (`bags.BagPass`) feed it; `collect` decodes
    what it holds."""

    def __init__(self, path: Path, progress: Callable[[int, int], None] | None):
        self.path = path
        self.size = path.stat().st_size
        self.progress = progress
        self.scanner = _core.FlightLogScanner()
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.info: dict[int, ChannelInfo] = {}
        self.kinds: dict[int, int] = {}
        self.raw: dict[int, list[tuple[int, bytes]]] = {}
        self.json_pending: set[int] = set()
        self.damage = Damage()
        self.messages_lost_known = 0
        self.messages_lost_unknown = False
        self.metadata: dict[str, dict[str, str]] = {}

    # -- channels ------------------------------------------------------------------------------------------

    def take_poses(self, channel_id: int) -> PoseColumns:
        """The scanner's pose columns of one channel (log times, stamps, positions, undecodable count, first
        error, first raw message)."""
        return self.scanner.take(channel_id)

    def register(self, info: ChannelInfo) -> int:
        """Files a channel under its id and gives it its scanner kind and role by encoding and type: a pose type
        is read by the scanner's fast path, a gripper status type is kept raw for its decoder, anything else is
        ignored (counted only)."""
        kind = IGNORE
        enc, type_name = info.message_encoding, info.type
        if (enc, type_name) in POSE_TYPES:
            kind = POSE_TYPES[(enc, type_name)]
            info.role = "pose"
        elif type_name in GRIPPER_STATUS_TYPES and enc in ("cdr", "ros1"):
            kind = RAW
            info.role = "gripper"
        elif enc == "cdr" and OBJECT_SERIES_TYPES.get(info.topic) == _ros2_type(type_name):
            kind = RAW
            info.role = "series"
        self.info[info.id] = info
        self.kinds[info.id] = kind
        return kind

    def take_raw(self, messages: list[tuple[int, int, bytes]]) -> None:
        for cid, log_time, data in messages:
            if self.info[cid].type in STRING_TYPES and self.info[cid].message_encoding == "cdr":
                data = _cdr_string(data)
            if cid in self.json_pending:
                self.json_pending.discard(cid)
                role = _json_role(data)
                if role is None:
                    self.kinds[cid] = IGNORE
                    self.scanner.set_channel(cid, IGNORE)
                    continue
                self.info[cid].role = role
            if self.kinds.get(cid) == RAW:
                self.raw.setdefault(cid, []).append((log_time, data))


def _cdr_string(data: bytes) -> bytes:
    """The text of a CDR-encoded std_msgs/String (b"" when the bytes are not one)."""
    if len(data) < 8 or data[0] != 0 or data[1] not in (0, 1):
        return b""
    length = struct.unpack_from("<I" if data[1] else ">I", data, 4)[0]
    if length < 1 or 8 + length > len(data):
        return b""
    return bytes(data[8 : 8 + length - 1])


def _json_role(data: bytes) -> str | None:
    try:
        obj = json.loads(data)
    except (ValueError, UnicodeDecodeError):
        return None
    if not isinstance(obj, dict):
        return None
    if all(isinstance(obj.get(k), (int, float)) and not isinstance(obj.get(k), bool) for k in ("x", "y", "z")):
        return "pose"
    if "gripper_on" in obj:
        return "gripper"
    return None


# --------------------------------------------------------------------------------------------------------------
# Decoding the channels a pass collected


def _reference_decoder(schema: Schema | None, message_encoding: str) -> Callable[[bytes], Any]:
    """The mcap-ros2-support / mcap-ros1-support decoder of a channel (raises when the schema cannot be parsed).
    Made once per schema text in a process: building one costs up to 0.3 s for ROS 1 (genpy generates classes),
    which `analyze --table` over many logs of one recorder, or the fuzzer, would pay per log."""
    if schema is None:
        return _decoder_for(message_encoding, None, "", b"")
    return _decoder_for(message_encoding, schema.encoding, schema.name, bytes(schema.data))


@functools.lru_cache(maxsize=64)
def _decoder_for(message_encoding: str, encoding: str | None, name: str, data: bytes) -> Callable[[bytes], Any]:
    from mcap.records import Schema
    from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
    from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

    schema = None if encoding is None else Schema(id=1, name=name, encoding=encoding, data=data)
    factory = Ros2Decoders() if message_encoding == "cdr" else Ros1Decoders()
    sink = io.StringIO()  # the msg parsers print their parse errors
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        decoder = factory.decoder_for(message_encoding, schema)
    if decoder is None:
        raise ValueError(f"no decoder for encoding {message_encoding!r} with schema encoding {encoding!r}")
    return decoder


def _stamp_ns(msg: Any) -> int:
    header = getattr(msg, "header", None)
    stamp = getattr(header, "stamp", None)
    if stamp is None:
        return 0
    sec = getattr(stamp, "sec", getattr(stamp, "secs", 0))
    nsec = getattr(stamp, "nanosec", getattr(stamp, "nsecs", 0))
    return int(sec) * 1_000_000_000 + int(nsec)


def _pose_of(msg: Any) -> tuple[float, float, float]:
    pose = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
    p = pose.position
    return float(p.x), float(p.y), float(p.z)


def _choose_time(log_ns: np.ndarray, stamp_ns: np.ndarray, time: str) -> tuple[np.ndarray, int]:
    if time == "log":
        return log_ns.astype(np.int64), 0
    use = stamp_ns != 0
    return np.where(use, stamp_ns, log_ns.astype(np.int64)), int(use.sum())


def collect(p: ChannelPass, time: str) -> LogScan:
    """Decodes what the pass ``p`` collected into tracks, with ``time`` the time rule ("header" or "log")."""
    poses: dict[int, PoseTrack] = {}
    grippers: dict[int, GripperTrack] = {}
    series: dict[str, Series] = {}
    warnings = p.damage.warnings
    for cid, info in sorted(p.info.items()):
        kind = p.kinds.get(cid, IGNORE)
        channel = p.channels.get(cid)
        schema = p.schemas.get(channel.schema_id) if channel is not None else None
        if info.role == "pose" and kind in (ROS2_ODOM, ROS2_POSE, ROS1_ODOM, ROS1_POSE):
            log_ns, stamp_ns, xyz, bad, first_error, first_raw = p.take_poses(cid)
            if bad:
                warnings.append(f"{info.topic}: {bad} messages could not be decoded ({first_error}); they are skipped")
            if len(log_ns) == 0:
                continue
            try:
                if first_raw is None:
                    raise ValueError("the scanner kept no message to check")
                ref = _reference_decoder(schema, info.message_encoding)(first_raw)
                expected = (_stamp_ns(ref), *_pose_of(ref))
            except Exception as err:
                info.role = "skipped"
                info.note = f"schema cannot be decoded: {err}"
                warnings.append(
                    f"{info.topic} ({info.type}): schema cannot be decoded ({type(err).__name__}: "
                    f"{err}); channel skipped"
                )
                continue
            got = (int(stamp_ns[0]), *map(float, xyz[0]))
            if got != expected:
                info.role = "skipped"
                info.note = "fast path disagrees with the reference decoder"
                warnings.append(
                    f"{info.topic} ({info.type}): the schema's layout differs from the standard one "
                    f"(fast path read {got}, reference decoder {expected}); channel skipped"
                )
                continue
            t_ns, from_header = _choose_time(log_ns, stamp_ns, time)
            poses[cid] = _sorted_track(info, t_ns, np.asarray(xyz), from_header)
        elif info.role == "pose" and kind == RAW:  # JSON poses
            rows = []
            for log_time, data in p.raw.get(cid, []):
                try:
                    obj = json.loads(data)
                    x, y, z = (float(obj[k]) for k in ("x", "y", "z"))
                    stamp = obj.get("stamp")
                    stamp = int(round(float(stamp) * 1e9)) if isinstance(stamp, (int, float)) and stamp else 0
                except (ValueError, TypeError, KeyError, UnicodeDecodeError, AttributeError):
                    continue
                rows.append((log_time, stamp, x, y, z))
            skipped = len(p.raw.get(cid, [])) - len(rows)
            if skipped:
                warnings.append(f"{info.topic}: {skipped} JSON messages are not poses; they are skipped")
            if not rows:
                continue
            arr = np.array(rows, dtype=np.float64)
            log_ns = np.array([r[0] for r in rows], dtype=np.int64)
            stamp_ns = np.array([r[1] for r in rows], dtype=np.int64)
            t_ns, from_header = _choose_time(log_ns, stamp_ns, time)
            poses[cid] = _sorted_track(info, t_ns, arr[:, 2:5], from_header)
        elif info.role == "gripper":
            track = _decode_gripper(info, schema, p.raw.get(cid, []), time, warnings)
            if track is not None:
                grippers[cid] = track
        elif info.role == "series":
            found = _decode_series(info, schema, p.raw.get(cid, []), time, warnings)
            if found is not None:
                series[info.topic] = found
    return LogScan(p.path, p.info, poses, grippers, p.damage, p.metadata, series)


def _ros2_type(type_name: str) -> str:
    """``pkg/Name`` as ``pkg/msg/Name`` (schema names come in both forms)."""
    parts = type_name.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else type_name


def _decode_series(
    info: ChannelInfo, schema: Schema | None, raw: list[tuple[int, bytes]], time: str, warnings: list[str]
) -> Series | None:
    """A simulated log's object topic: a float (Float64), a flag (Bool) or a force (WrenchStamped), each message
    through the reference decoder (a few thousand per log)."""
    if not raw:
        return None
    try:
        decode = _reference_decoder(schema, info.message_encoding)
    except Exception as err:
        info.role = "skipped"
        warnings.append(f"{info.topic} ({info.type}): schema cannot be decoded ({type(err).__name__}); skipped")
        return None
    log_ns, stamps, values, bad = [], [], [], 0
    for log_time, data in raw:
        try:
            msg = decode(data)
            wrench = getattr(msg, "wrench", None)
            value = (wrench.force.x, wrench.force.y, wrench.force.z) if wrench is not None else float(msg.data)
        except Exception:
            bad += 1
            continue
        log_ns.append(log_time)
        stamps.append(_stamp_ns(msg))
        values.append(value)
    if bad:
        warnings.append(f"{info.topic}: {bad} messages could not be decoded; they are skipped")
    if not values:
        return None
    t_ns, _ = _choose_time(np.array(log_ns, dtype=np.int64), np.array(stamps, dtype=np.int64), time)
    order = np.argsort(t_ns, kind="stable")
    return Series(info.topic, t_ns[order].astype(np.int64), np.asarray(values, dtype=np.float64)[order])


def _sorted_track(info: ChannelInfo, t_ns: np.ndarray, xyz: np.ndarray, from_header: int) -> PoseTrack:
    order = np.argsort(t_ns, kind="stable")
    return PoseTrack(info.topic, info.type, t_ns[order].astype(np.int64), np.ascontiguousarray(xyz[order]), from_header)


def _decode_gripper(
    info: ChannelInfo, schema: Schema | None, messages: list[tuple[int, bytes]], time: str, warnings: list[str]
) -> GripperTrack | None:
    rows = []
    decode = None
    if info.message_encoding != "json" and info.type not in STRING_TYPES:
        try:
            decode = _reference_decoder(schema, info.message_encoding)
        except Exception as err:
            info.role = "skipped"
            info.note = f"schema cannot be decoded: {err}"
            warnings.append(
                f"{info.topic} ({info.type}): schema cannot be decoded ({type(err).__name__}: {err}); channel skipped"
            )
            return None
    bad = 0
    for log_time, data in messages:
        try:
            if decode is None:
                obj = json.loads(data)
                stamp = obj.get("stamp")
                stamp = int(round(float(stamp) * 1e9)) if isinstance(stamp, (int, float)) and stamp else 0
                row = (
                    bool(obj["gripper_on"]),
                    bool(obj.get("gripping_object", False)),
                    int(obj.get("hall1", 0)),
                    int(obj.get("hall2", 0)),
                )
            else:
                msg = decode(data)
                stamp = _stamp_ns(msg)
                row = (
                    bool(msg.gripper_on),
                    bool(msg.gripping_object),
                    int(getattr(msg, "hall1_debug", 0)),
                    int(getattr(msg, "hall2_debug", 0)),
                )
        except Exception:  # a message that does not decode is counted and skipped
            bad += 1
            continue
        t = log_time if time == "log" or not stamp else stamp
        rows.append((t, *row))
    if bad:
        warnings.append(f"{info.topic}: {bad} gripper messages could not be decoded; they are skipped")
    if not rows:
        return None
    rows.sort(key=lambda r: r[0])
    cols = list(zip(*rows))
    return GripperTrack(
        info.topic,
        np.array(cols[0], dtype=np.int64),
        np.array(cols[1], dtype=bool),
        np.array(cols[2], dtype=bool),
        np.array(cols[3], dtype=np.int64),
        np.array(cols[4], dtype=np.int64),
    )


def check_undecodable(p: ChannelPass) -> None:
    """Channels whose ROS schema the reference decoders cannot parse are listed with a warning (SPEC §5: they
    are skipped; the pose fast path and the gripper decoder never use them)."""
    for cid, info in sorted(p.info.items()):
        if info.role != "other" or info.message_encoding not in ("cdr", "ros1"):
            continue
        channel = p.channels.get(cid)
        schema = p.schemas.get(channel.schema_id) if channel is not None else None
        try:
            _reference_decoder(schema, info.message_encoding)
        except Exception as err:
            info.role = "skipped"
            info.note = f"schema cannot be decoded: {err}"
            p.damage.warnings.append(
                f"{info.topic} ({info.type}): schema cannot be decoded ({type(err).__name__}); channel skipped"
            )
