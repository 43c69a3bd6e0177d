"""`dualcarry convert`: a ROS 1 bag or a rosbag2 SQLite log as a rosbag2-layout MCAP file (profile ``ros2``,
``cdr`` messages, ``ros2msg`` schemas), which Foxglove and `dualcarry analyze` open like any ROS 2 recording.

rosbags reads the source. ROS 1 messages become their ROS 2 forms with rosbags' own converters (the same
wire format, e.g. Odometry, is transcoded byte for byte with ``std_msgs/Header`` losing its ``seq``; a type whose
fields differ is migrated field by field). The schemas of the types dualcarry writes itself come from
`dualcarry.rosmsgs`, the others from rosbags' ROS 2 type store or, for custom types, from the bag's own
definitions. The MCAP is written by the ``mcap`` library, atomically.
"""

from __future__ import annotations

import contextlib
import functools
import io
import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..fileio import atomic_write, check_output
from .bags import text_column

#: QoS profile rosbag2 records for a plain reliable, volatile topic (what `ros2 bag record` writes).
_DEFAULT_QOS = (
    "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 2147483647\n"
    "    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n"
    "  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n  avoid_ros_namespace_conventions: false"
)


@dataclass
class Conversion:
    """What `convert_log` wrote."""

    source: Path
    output: Path
    source_kind: str  # "ros1", "sqlite" or "rosbag2"
    messages: int = 0
    topics: dict[str, str] = field(default_factory=dict)  # topic -> ROS 2 type
    migrated: list[str] = field(default_factory=list)  # types converted field by field

    def summary(self) -> str:
        kind = {"ros1": "ROS 1 bag", "sqlite": "rosbag2 SQLite file", "rosbag2": "rosbag2 folder"}[self.source_kind]
        return (
            f"wrote {self.output}: {self.messages} messages on {len(self.topics)} topics from the {kind} "
            f"{self.source}" + (f" ({', '.join(self.migrated)} migrated field by field)" if self.migrated else "")
        )


def _schema_text(type_name: str, store: Any) -> str:
    from .. import rosmsgs

    short = type_name.replace("/msg/", "/")
    if short in rosmsgs.ROS2:
        return rosmsgs.definition(short)
    return str(store.generate_msgdef(type_name, ros_version=2)[0])


def convert_log(
    source: str | Path, output: str | Path, *, progress: Callable[[int, int], None] | None = None
) -> Conversion:
    """Convert a ROS 1 bag, a rosbag2 folder or a ``.db3`` file to a rosbag2-layout MCAP at ``output``."""
    from .bags import log_kind

    source, output = Path(source), Path(output)
    if not source.exists():
        raise InputError(f"{source}: no such log")
    check_output(output, "MCAP file")
    kind = log_kind(source)
    if kind is None:
        raise InputError(f"{source}: not a ROS 1 bag or a rosbag2 log (an MCAP file needs no conversion)")
    result = Conversion(source, output, kind)
    if kind == "ros1":
        _from_ros1(source, output, result, progress)
    else:
        _from_rosbag2(source, output, result, progress)
    return result


def _unreadable(source: Path, err: Exception) -> InputError:
    why = " ".join(str(err.args[0] if err.args else err).split())
    return InputError(
        f"{source}: rosbags cannot read it ({why}); `dualcarry analyze` reads what is left of a damaged log"
    )


def _writer(handle: Any) -> Any:
    from mcap.writer import CompressionType, Writer

    from .._core import __version__

    writer = Writer(handle, compression=CompressionType.ZSTD, chunk_size=1 << 20)
    writer.start(profile="ros2", library=f"dualcarry {__version__} convert")
    return writer


Progress = Callable[[int, int], None] | None


@functools.lru_cache(maxsize=16)
def _ros1_stores(defined: tuple[tuple[str, str], ...]) -> tuple[Any, Any]:
    """rosbags' ROS 1 and ROS 2 type stores with the bag's own definitions ``defined`` ((type, definition), in
    the bag's order) of the types they lack: made once per process for each such set, since a store compiles a
    type's (de)serializers on its first use (most of the time a small bag takes). A definition rosbags cannot
    parse raises its `TypesysError`."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    src = get_typestore(Stores.ROS1_NOETIC)
    dst = get_typestore(Stores.ROS2_HUMBLE)
    for msgtype, text in defined:
        if msgtype not in src.fielddefs:
            types = get_types_from_msg(text, msgtype)
            src.register(types)
            types.pop("std_msgs/msg/Header", None)
            dst.register({k: v for k, v in types.items() if k not in dst.fielddefs})
    return src, dst


def _from_ros1(source: Path, output: Path, result: Conversion, progress: Progress) -> None:
    from rosbags.convert.converter import generate_message_converter, is_same_wireformat
    from rosbags.rosbag1 import Reader, ReaderError
    from rosbags.serde import SerdeError
    from rosbags.typesys import TypesysError

    try:
        reader = Reader(source)
        reader.open()
    # struct.error: an index record cut short; AssertionError: an index whose size disagrees with its count;
    # UnicodeDecodeError: a record header field name that is not UTF-8 (rosbags reads all three unguarded);
    # ValueError: a record of an unknown type where a chunk should be (`analysis.bags._read_ros1`)
    except (ReaderError, OSError, struct.error, AssertionError, UnicodeDecodeError, ValueError) as err:
        raise _unreadable(source, err) from None
    try:
        base = _ros1_stores(())[0].fielddefs
        defined = tuple(
            (conn.msgtype, conn.msgdef.data)  # the bag's own definitions for the types the stores lack
            for conn in reader.connections
            if conn.msgtype not in base and conn.msgdef.data
        )
        try:
            src, dst = _ros1_stores(defined)
        except TypesysError as err:  # found by fuzzing: a definition rosbags cannot parse (a message of lines)
            raise _unreadable(source, err) from None
        total = reader.message_count
        with atomic_write(output, "wb") as handle:
            writer = _writer(handle)
            channels: dict[int, int] = {}
            converters: dict[int, Callable[[bytes], Any]] = {}
            schemas: dict[str, int] = {}
            for conn in reader.connections:
                name = conn.msgtype
                if name not in schemas:
                    try:
                        text = _schema_text(name, dst)
                    # found by fuzzing: a definition whose field names a type neither the stores nor the bag define
                    except TypesysError as err:
                        raise _unreadable(source, err) from None
                    schemas[name] = writer.register_schema(name, "ros2msg", text.encode())
                latched = getattr(conn.ext, "latching", None)
                qos = _DEFAULT_QOS.replace("durability: 2", "durability: 1") if latched else _DEFAULT_QOS
                topic = text_column(conn.topic)
                channels[conn.id] = writer.register_channel(
                    topic, "cdr", schemas[name], metadata={"offered_qos_profiles": qos}
                )
                if not is_same_wireformat(src, dst, name, name) and name not in result.migrated:
                    result.migrated.append(name)
                with contextlib.redirect_stdout(io.StringIO()):  # rosbags prints what it migrates; the summary says it
                    converters[conn.id] = generate_message_converter(
                        src, dst, name, name, {}, src_is2=False, dst_is2=True
                    )
                result.topics[topic] = name
            try:
                for i, (conn, stamp, raw) in enumerate(reader.messages()):
                    data = bytes(converters[conn.id](raw))
                    writer.add_message(channels[conn.id], log_time=stamp, data=data, publish_time=stamp)
                    result.messages += 1
                    if progress is not None and i % 4096 == 0:
                        progress(i, total)
            # AssertionError: rosbags asserts that a chunk's records agree with its index; RuntimeError: an LZ4
            # chunk that does not decompress; SerdeError: a message that does not decode (all found by fuzzing)
            except (
                ReaderError,
                OSError,
                ValueError,
                KeyError,
                struct.error,
                AssertionError,
                RuntimeError,
                SerdeError,
            ) as err:
                raise _unreadable(source, err) from None
            writer.finish()
    finally:
        reader.close()


@functools.lru_cache(maxsize=16)
def _ros2_store(defined: tuple[tuple[Any, Any], ...]) -> Any:
    """rosbags' ROS 2 type store with the log's own definitions ``defined`` ((type, definition), in the log's
    order) of the types it lacks, made once per process for each such set (as `_ros1_stores`); a definition it
    cannot parse (an IDL one, a damaged one) is left out: its schema is copied as it is."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    for msgtype, text in defined:
        if msgtype not in store.fielddefs:
            try:
                store.register(get_types_from_msg(text, msgtype))
            except Exception:  # an IDL definition or one rosbags cannot parse: copied as it is
                pass
    return store


def _from_rosbag2(source: Path, output: Path, result: Conversion, progress: Progress) -> None:
    from rosbags.rosbag2 import Reader, ReaderError
    from rosbags.rosbag2.metadata import dump_qos_v8

    try:
        reader = Reader(source)
        reader.open()
    except (ReaderError, OSError, KeyError, ValueError, TypeError) as err:
        raise _unreadable(source, err) from None
    try:
        base = _ros2_store(()).fielddefs
        store = _ros2_store(
            tuple((c.msgtype, c.msgdef.data) for c in reader.connections if c.msgtype not in base and c.msgdef.data)
        )
        total = reader.message_count
        with atomic_write(output, "wb") as handle:
            writer = _writer(handle)
            channels: dict[int, int] = {}
            schemas: dict[str, int] = {}
            for conn in reader.connections:
                name = text_column(conn.msgtype)
                if name not in schemas:
                    if conn.msgdef.data and conn.msgdef.format.name == "MSG":
                        text = text_column(conn.msgdef.data)
                    elif name in store.fielddefs:
                        text = _schema_text(name, store)
                    else:
                        text = ""
                    schemas[name] = writer.register_schema(name, "ros2msg", text.encode())
                qos = list(getattr(conn.ext, "offered_qos_profiles", None) or [])
                topic = text_column(conn.topic)
                channels[conn.id] = writer.register_channel(
                    topic,
                    "cdr",
                    schemas[name],
                    metadata={"offered_qos_profiles": dump_qos_v8(qos) or _DEFAULT_QOS},
                )
                result.topics[topic] = name
            try:
                for i, (conn, stamp, raw) in enumerate(reader.messages()):
                    writer.add_message(channels[conn.id], log_time=stamp, data=bytes(raw), publish_time=stamp)
                    result.messages += 1
                    if progress is not None and i % 4096 == 0:
                        progress(i, total)
            except Exception as err:  # apsw's errors are not ReaderErrors
                raise _unreadable(source, err) from None
            writer.finish()
    finally:
        reader.close()
