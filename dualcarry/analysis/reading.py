"""Reading flight logs (SPEC §5): UAV poses and gripper states out of an MCAP file, tolerant of damage.

The file is read in one linear pass with the `mcap` library's `StreamReader` (chunks handed over whole). Each
chunk is decompressed here and its records are walked by the Rust scanner (`dualcarry._core.FlightLogScanner`),
which pulls stamps and positions out of the pose messages without decoding them one by one in Python. The few
gripper messages, JSON messages and the first message of every pose channel (to check the fast path against the
reference decoders, mcap-ros2-support and mcap-ros1-support) are decoded in Python.

Damage: the `mcap` library has no recovery mode, so the pass keeps what it read before an error. A chunk that
cannot be decompressed or fails its CRC is skipped (its time span is lost, the rest of the log is kept); a
chunk cut by the end of the file is decompressed as far as it goes and its whole records are kept. Every loss
is described in `FlightLog.damage.warnings`.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, JobFailed
from ..logtopics import (
    GRIPPER_STATUS_TYPES,
    OBJECT_ODOMETRY_TOPIC,
    OBJECT_SERIES_TYPES,
    POSE_TOPIC_RULES,
    gripper_topic_rank,
)

if TYPE_CHECKING:
    from mcap.records import Channel, Chunk, Schema
    from mcap.stream_reader import StreamReader
    from mcap.summary import Summary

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

# Logs at least this large report their reading progress (the CLI shows a bar when stderr is a terminal).
PROGRESS_STEP = 4 * 2**20
# A damaged chunk record at most this far from the end of the file is read back for its readable part.
MAX_CUT_CHUNK = 256 * 2**20
PROGRESS_MIN_BYTES = int(os.environ.get("DUALCARRY_PROGRESS_MIN_BYTES", 16 * 2**20))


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
class Series:
    """One of a simulated log's object topics (`logtopics.OBJECT_SERIES_TYPES`): times (the SPEC §5 rule, sorted)
    and values, (N,) for a number or a flag, (N, 3) for a force."""

    topic: str
    t_ns: np.ndarray
    values: np.ndarray

    def __len__(self) -> int:
        return len(self.t_ns)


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


# --------------------------------------------------------------------------------------------------------------
# The pass over the file


def _decompress(chunk: Chunk, partial: bool) -> bytes:
    """A chunk's records. ``partial``: the chunk was cut by the end of the file, take what decodes."""
    import lz4.frame
    import zstandard

    if chunk.compression == "":
        return bytes(chunk.data)
    if chunk.compression == "zstd":
        if partial:
            return zstandard.ZstdDecompressor().decompressobj().decompress(chunk.data)
        return zstandard.ZstdDecompressor().decompress(chunk.data, max_output_size=chunk.uncompressed_size)
    if chunk.compression == "lz4":
        if partial:
            return bytes(lz4.frame.LZ4FrameDecompressor().decompress(chunk.data))
        return bytes(lz4.frame.decompress(chunk.data))
    raise ValueError(f"unsupported chunk compression {chunk.compression!r}")


def _parse_cut_chunk(raw: bytes) -> tuple[Chunk | None, int]:
    """The header of a chunk record whose content is cut short (``raw`` starts at its opcode)."""
    from mcap.records import Chunk

    head = struct.calcsize("<QQQII")  # start, end, uncompressed size, crc, compression string length
    if len(raw) < 9 + head:
        return None, 0
    declared = int(struct.unpack_from("<Q", raw, 1)[0])
    start, end, usize, crc, clen = struct.unpack_from("<QQQII", raw, 9)
    pos = 9 + head
    compression = raw[pos : pos + clen].decode("utf-8", "replace")
    pos += clen
    if len(raw) < pos + 8:
        return None, declared
    pos += 8
    chunk = Chunk(
        compression=compression,
        data=raw[pos:],
        message_end_time=end,
        message_start_time=start,
        uncompressed_crc=crc,
        uncompressed_size=usize,
    )
    return chunk, declared


@dataclass
class _IndexCount:
    """A Message Index record reduced to what the pass needs: how many messages it indexes."""

    channel_id: int
    count: int


def _stream_reader(handle: IO[bytes], size: int) -> StreamReader:
    """The `mcap` library's StreamReader, except that Message Index records (one entry per message, parsed
    entry by entry in Python by the library: most of the reading time of a large log) are only counted."""
    from mcap.opcode import Opcode
    from mcap.stream_reader import StreamReader

    class _Reader(StreamReader):
        def _read_record(self, opcode: int, length: int) -> Any:
            if opcode != Opcode.MESSAGE_INDEX or length < 6:
                return super()._read_record(opcode, length)
            channel_id, array_bytes = struct.unpack("<HI", self._stream.read(6))
            if length > 6:
                self._stream.read(length - 6)
            return _IndexCount(channel_id, array_bytes // 16)

    return _Reader(handle, emit_chunks=True, record_size_limit=max(size, 1))


def _read_summary(path: Path) -> Summary | None:
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as handle:
            return make_reader(handle).get_summary()
    except Exception:  # a damaged file has no readable summary: the linear pass copes without
        return None


#: What the scanner keeps of one pose channel: log times, stamps, positions, undecodable messages, the first error
#: and the first raw message.
PoseColumns = tuple[NDArray[np.uint64], NDArray[np.int64], NDArray[np.float64], int, str | None, bytes | None]


class _Pass:
    def __init__(self, path: Path, progress: Callable[[int, int], None] | None):
        from .. import _core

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
        self.after_lost_chunk = False  # the Message Index records after a skipped chunk count its messages
        self.messages_lost_known = 0
        self.messages_lost_unknown = False
        self.t_first: int | None = None
        self.data_end_seen = False
        self.metadata: dict[str, dict[str, str]] = {}

    # -- channels ------------------------------------------------------------------------------------------

    def take_poses(self, channel_id: int) -> PoseColumns:
        """The scanner's pose columns of one channel (log times, stamps, positions, undecodable count, first
        error, first raw message)."""
        return self.scanner.take(channel_id)

    def add_schema(self, schema: Schema) -> None:
        self.schemas[schema.id] = schema

    def add_channel(self, channel: Channel) -> None:
        if channel.id in self.channels:
            return
        self.channels[channel.id] = channel
        schema = self.schemas.get(channel.schema_id)
        type_name = schema.name if schema is not None else channel.message_encoding
        info = ChannelInfo(channel.id, channel.topic, type_name, channel.message_encoding)
        kind = IGNORE
        enc = channel.message_encoding
        if (enc, type_name) in POSE_TYPES:
            kind = POSE_TYPES[(enc, type_name)]
            info.role = "pose"
        elif type_name in GRIPPER_STATUS_TYPES and enc in ("cdr", "ros1"):
            kind = RAW
            info.role = "gripper"
        elif enc == "cdr" and OBJECT_SERIES_TYPES.get(channel.topic) == _ros2_type(type_name):
            kind = RAW
            info.role = "series"
        elif enc == "json" or (enc == "cdr" and type_name in STRING_TYPES):
            kind = RAW
            self.json_pending.add(channel.id)
        self.info[channel.id] = info
        self.kinds[channel.id] = kind
        self.scanner.set_channel(channel.id, kind)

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

    # -- records ------------------------------------------------------------------------------------------
    def scan_records(self, data: bytes, where: str) -> tuple[int, int, str | None]:
        """Scans a chunk's records: (messages, bytes of whole records, why the scan stopped early or None)."""
        from mcap.data_stream import ReadDataStream
        from mcap.records import Channel, Schema

        for _ in range(3):
            unknown, messages, consumed, damage, raw = self.scanner.scan(data)
            if not unknown:
                self.damage.messages_read += messages
                self.take_raw(raw)
                return messages, consumed, damage
            for opcode, offset, length in unknown:
                stream = ReadDataStream(io.BytesIO(data[offset : offset + length]))
                try:
                    record = Schema.read(stream) if opcode == 0x03 else Channel.read(stream)
                except Exception as err:  # any malformed record: reported, its channel ignored
                    self.damage.warnings.append(f"{where}: unreadable schema or channel record ({err}); it is ignored")
                    continue
                if opcode == 0x03:
                    self.add_schema(record)
                else:
                    self.add_channel(record)
            for opcode, offset, length in unknown:  # channels whose records could not be registered
                if opcode == 0x04 and length >= 2:
                    cid = struct.unpack_from("<H", data, offset)[0]
                    if not self.scanner.knows(cid):
                        self.scanner.set_channel(cid, IGNORE)
        self.damage.warnings.append(f"{where}: its channel records cannot be registered; the chunk is skipped")
        return 0, 0, None

    def chunk(self, chunk: Chunk, offset: int, partial: bool) -> None:
        where = f"chunk at byte {offset}"
        span = _span(chunk.message_start_time, chunk.message_end_time, self.t_first)
        try:
            data = _decompress(chunk, partial)
        except Exception as err:  # zstandard.ZstdError and lz4's RuntimeError are not McapErrors
            self.skip_chunk(chunk, f"{where} ({span}) cannot be decompressed ({type(err).__name__}: {err})")
            return
        if not partial and chunk.uncompressed_crc != 0:
            from .. import _core

            actual = _core.mcap_crc32(data)
            if actual != chunk.uncompressed_crc:
                self.skip_chunk(
                    chunk, f"{where} ({span}) fails its CRC ({actual:08x}, recorded {chunk.uncompressed_crc:08x})"
                )
                return
        if self.t_first is None:
            self.t_first = chunk.message_start_time
        messages, consumed, damage = self.scan_records(data, where)
        if partial:
            self.damage.warnings.append(
                f"{where} ({span}) is cut by the end of the file: {messages} messages recovered from its "
                f"{len(data)} readable bytes of {chunk.uncompressed_size}; the rest is lost"
            )
            self.damage.bytes_lost += max(chunk.uncompressed_size - len(data), 0)
            self.messages_lost_unknown = True
        elif damage:
            self.damage.warnings.append(f"{where} ({span}): {damage}; the rest of the chunk is lost")
            self.damage.bytes_lost += len(data) - consumed
            self.messages_lost_unknown = True

    def skip_chunk(self, chunk: Chunk, why: str) -> None:
        self.damage.warnings.append(f"{why}: skipped, the messages it holds are lost")
        self.damage.chunks_lost += 1
        self.damage.bytes_lost += chunk.uncompressed_size
        self.after_lost_chunk = True

    def run(self) -> None:
        from mcap.exceptions import InvalidMagic
        from mcap.records import Channel, Chunk, DataEnd, Footer, Message, MessageIndex, Metadata, Schema, Statistics

        summary = _read_summary(self.path)
        if summary is not None and summary.statistics is not None:
            self.damage.messages_expected = summary.statistics.message_count
        if summary is not None:
            for schema in summary.schemas.values():
                self.add_schema(schema)
            for channel in summary.channels.values():
                self.add_channel(channel)

        with open(self.path, "rb", buffering=1 << 20) as handle:
            records = _stream_reader(handle, self.size).records
            last_report = 0
            footer = False
            while True:
                offset = handle.tell()
                try:
                    record = next(records)
                except StopIteration:
                    break
                except InvalidMagic:
                    if offset == 0:
                        raise InputError(f"{self.path}: not an MCAP file (bad magic)") from None
                    self.cut(handle, offset, "the closing magic is damaged")
                    break
                except Exception as err:  # McapError, struct.error, UnicodeDecodeError...: damage, not a crash
                    offset = max(offset, 8)  # the opening magic was read: the first record is damaged
                    self.cut(handle, offset, f"{type(err).__name__}: {err}".rstrip(": "))
                    break
                if isinstance(record, Chunk):
                    self.after_lost_chunk = False
                    self.chunk(record, offset, partial=False)
                elif isinstance(record, (_IndexCount, MessageIndex)):
                    if self.after_lost_chunk:
                        self.messages_lost_known += (
                            record.count if isinstance(record, _IndexCount) else len(record.records)
                        )
                elif isinstance(record, Schema):
                    self.add_schema(record)
                elif isinstance(record, Channel):
                    self.add_channel(record)
                elif isinstance(record, Message):
                    self.after_lost_chunk = False
                    if record.channel_id not in self.info:
                        self.scanner.set_channel(record.channel_id, IGNORE)
                    got = self.scanner.add_message(record.channel_id, record.log_time, record.data)
                    self.damage.messages_read += 1
                    if self.t_first is None:
                        self.t_first = record.log_time
                    if got is not None:
                        self.take_raw([got])
                elif isinstance(record, Metadata):
                    self.metadata[record.name] = dict(record.metadata)
                elif isinstance(record, (DataEnd, Statistics)):
                    self.after_lost_chunk = False
                    self.data_end_seen = True
                elif isinstance(record, Footer):
                    footer = True
                if self.progress is not None and handle.tell() - last_report >= PROGRESS_STEP:
                    last_report = handle.tell()
                    self.progress(last_report, self.size)
            if not footer and not self.damage.truncated:
                self.damage.truncated = True
                self.damage.warnings.append("the log has no footer: it ends without its summary")
        if self.progress is not None:
            self.progress(self.size, self.size)
        counts = self.scanner.counts()
        for cid, info in self.info.items():
            info.messages = int(counts.get(cid, 0))
        self.damage.messages_lost = self.messages_lost_known
        if self.messages_lost_unknown:
            self.damage.messages_lost = None

    def cut(self, handle: IO[bytes], offset: int, why: str) -> None:
        """The pass stopped at ``offset``: recover what a cut chunk still holds, describe the loss."""
        self.damage.truncated = True
        handle.seek(offset)
        rest = handle.read(9)
        if len(rest) == 9 and rest[0] == 0x06 and self.size - offset <= MAX_CUT_CHUNK:
            handle.seek(offset)
            rest = handle.read()
            chunk, declared = _parse_cut_chunk(rest)
            missing = declared + 9 - len(rest)
            if chunk is not None and missing > 0:
                self.damage.warnings.append(
                    f"the log is cut at byte {self.size}, {missing} bytes short of the end of the chunk record "
                    f"that starts at byte {offset}; the summary is lost"
                )
                self.chunk(chunk, offset, partial=True)
                return
        lost = self.size - offset
        if self.data_end_seen:
            self.damage.warnings.append(
                f"the log's summary section is damaged or cut from byte {offset} of {self.size} ({why}); "
                "every message was before it"
            )
            return
        self.damage.bytes_lost += lost
        self.damage.warnings.append(
            f"the log is unreadable from byte {offset} of {self.size} ({why}); the {lost} bytes after it are lost"
        )
        self.messages_lost_unknown = True


def _span(start: int, end: int, t_first: int | None) -> str:
    base = t_first if t_first is not None else start
    return f"log time {(start - base) / 1e9:.3f} to {(end - base) / 1e9:.3f} s"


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
# Decoding the channels the pass collected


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


def _reference_decoder(schema: Schema | None, message_encoding: str) -> Callable[[bytes], Any]:
    """The mcap-ros2-support / mcap-ros1-support decoder of a channel (raises when the schema cannot be parsed)."""
    from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
    from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

    factory = Ros2Decoders() if message_encoding == "cdr" else Ros1Decoders()
    sink = io.StringIO()  # the msg parsers print their parse errors
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        decoder = factory.decoder_for(message_encoding, schema)
    if decoder is None:
        raise ValueError(
            f"no decoder for encoding {message_encoding!r} with schema encoding {getattr(schema, 'encoding', None)!r}"
        )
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


def _collect(p: _Pass, time: str) -> LogScan:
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


def _check_undecodable(p: _Pass) -> None:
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


def scan_log(path: str | Path, *, time: str = "header", progress: Callable[[int, int], None] | None = None) -> LogScan:
    """One pass over ``path``: every pose and gripper channel it holds, decoded, with the damage found."""
    path = Path(path)
    if time not in ("header", "log"):
        raise InputError(f"time must be 'header' or 'log', not {time!r}")
    try:
        size = path.stat().st_size
    except OSError as err:
        raise InputError(f"{path}: cannot read log: {err.strerror or err}") from None
    from .bags import log_kind, scan_bag  # ROS 1 bags and rosbag2 (SQLite, folders): dualcarry/analysis/bags.py

    kind = log_kind(path)
    if kind is not None:
        if kind == "rosbag2":
            size = sum(f.stat().st_size for f in path.iterdir() if f.is_file())
        return scan_bag(path, kind, time=time, progress=progress if size >= PROGRESS_MIN_BYTES else None)
    if not path.is_file():
        raise InputError(f"{path}: not a file")
    if size < 8:
        raise InputError(f"{path}: not an MCAP file (only {size} bytes)")
    p = _Pass(path, progress if size >= PROGRESS_MIN_BYTES else None)
    p.run()
    _check_undecodable(p)
    return _collect(p, time)


# --------------------------------------------------------------------------------------------------------------
# Choosing the topics


def _topic_list(scan: LogScan) -> str:
    items = [
        f"{c.topic} ({c.type}, {c.messages} msgs{', skipped' if c.role == 'skipped' else ''})"
        for c in sorted(scan.channels.values(), key=lambda c: c.topic)
    ]
    return ", ".join(items) if items else "none"


def _by_topic(scan: LogScan, topic: str, role: str) -> Any:
    table = scan.poses if role == "pose" else scan.grippers
    for track in table.values():
        if track.topic == topic:
            return track
    known = [c for c in scan.channels.values() if c.topic == topic]
    if known:
        c = known[0]
        why = c.note or (
            f"it is a {c.type} topic, not a {role} type" if c.role != role else "it holds no readable message"
        )
        raise JobFailed(f"topic {topic} cannot be used as a {role} topic: {why}")
    raise JobFailed(f"topic {topic} is not in the log; it has: {_topic_list(scan)}")


def select_poses(
    scan: LogScan, uav1_topic: str | None = None, uav2_topic: str | None = None
) -> tuple[PoseTrack, PoseTrack, list[str]]:
    """Chooses the two UAV tracks per SPEC §5: overrides first, then by type and name."""
    notes: list[str] = []
    fixed = {
        1: _by_topic(scan, uav1_topic, "pose") if uav1_topic else None,
        2: _by_topic(scan, uav2_topic, "pose") if uav2_topic else None,
    }
    if fixed[1] is not None and fixed[2] is not None:
        if fixed[1].topic == fixed[2].topic:
            raise InputError("--uav1-topic and --uav2-topic name the same topic")
        return fixed[1], fixed[2], notes
    taken = {t.topic for t in fixed.values() if t is not None}
    # A simulated log's object pose is not a UAV's.
    candidates = sorted(
        (t for t in scan.poses.values() if t.topic not in taken and t.topic != OBJECT_ODOMETRY_TOPIC),
        key=lambda t: t.topic,
    )
    if not candidates or len(candidates) + len(taken) < 2:
        have = [t.topic for t in scan.poses.values()]
        raise JobFailed(
            f"{scan.path}: the log has {'only ' + ', '.join(have) if have else 'no'} UAV pose topic "
            f"(Odometry, PoseStamped or JSON x/y/z); it has: {_topic_list(scan)}"
        )
    pair: tuple[Any, Any] | None = None
    for rule in POSE_TOPIC_RULES:
        matched: dict[int, PoseTrack] = {}
        for t in candidates:
            m = re.fullmatch(rule, t.topic)
            if m:
                matched.setdefault(int(m.group(1)), t)
        if fixed[1] is None and fixed[2] is None:
            if 1 in matched and 2 in matched:
                pair = (matched[1], matched[2])
            elif len(matched) == 2:
                a, b = sorted(matched)
                pair = (matched[a], matched[b])
            elif len(matched) > 2:
                raise InputError(
                    "more than two UAV pose topics match "
                    + rule.replace(r"(\d+)", "N")
                    + ": "
                    + ", ".join(t.topic for t in matched.values())
                    + "; choose with --uav1-topic and --uav2-topic"
                )
        else:
            want = 2 if fixed[1] is not None else 1
            if want in matched:
                pair = (fixed[1], matched[want]) if want == 2 else (matched[want], fixed[2])
            elif len(matched) == 1:
                only = next(iter(matched.values()))
                pair = (fixed[1], only) if want == 2 else (only, fixed[2])
        if pair is not None:
            break
    if pair is None:
        if len(candidates) + len(taken) == 2:
            if fixed[1] is not None:
                pair = (fixed[1], candidates[0])
            elif fixed[2] is not None:
                pair = (candidates[0], fixed[2])
            else:
                pair = (candidates[0], candidates[1])
            notes.append(f"UAV topics chosen by type alone: uav1 = {pair[0].topic}, uav2 = {pair[1].topic}")
        else:
            raise InputError(
                "more than two candidate UAV pose topics: "
                + ", ".join(t.topic for t in candidates)
                + "; choose with --uav1-topic and --uav2-topic"
            )
    others = [t.topic for t in candidates if t.topic not in (pair[0].topic, pair[1].topic)]
    if others:
        notes.append("other pose topics not used: " + ", ".join(others))
    return pair[0], pair[1], notes


def select_grippers(scan: LogScan, topics: list[str] | tuple[str, ...] | None = None) -> list[GripperTrack]:
    """The gripper topics: the ones given, else every gripper-typed topic, SPEC §5 names first."""
    if topics:
        return [_by_topic(scan, t, "gripper") for t in topics]

    return sorted(scan.grippers.values(), key=lambda track: (gripper_topic_rank(track.topic), track.topic))


def read_log(
    path: str | Path,
    *,
    uav1_topic: str | None = None,
    uav2_topic: str | None = None,
    gripper_topics: list[str] | tuple[str, ...] | None = None,
    time: str = "header",
    progress: Callable[[int, int], None] | None = None,
) -> FlightLog:
    """Reads a flight log and chooses its UAV and gripper topics (SPEC §5).

    Raises `JobFailed` when the log lacks the needed topics (the message lists the topics it has) and
    `InputError` for a file that is not MCAP or an ambiguous choice of topics.
    """
    scan = scan_log(path, time=time, progress=progress)
    try:
        uav1, uav2, notes = select_poses(scan, uav1_topic, uav2_topic)
    except JobFailed as err:
        if not scan.damage.truncated or not scan.damage.warnings:
            raise
        raise JobFailed(f"{err}; the log is damaged: {scan.damage.warnings[-1]}") from None
    grippers = select_grippers(scan, gripper_topics)
    object_pose = next((t for t in scan.poses.values() if t.topic == OBJECT_ODOMETRY_TOPIC), None)
    return FlightLog(
        Path(path),
        uav1,
        uav2,
        grippers,
        sorted(scan.channels.values(), key=lambda c: c.topic),
        scan.damage,
        time,
        notes,
        scan.metadata,
        scan.series,
        object_pose,
    )
