"""`dualcarry ros record`: topics of a ROS 2 graph into one MCAP file laid out as rosbag2 writes it.

No rosbag2 wheel exists, so this is the recorder: raw subscriptions hand over each message's serialized CDR
bytes as they came off the wire (no decode and re-encode); each topic is one channel (message encoding `cdr`,
metadata `offered_qos_profiles` and `topic_type_hash` as rosbag2 writes them) with its type's complete
`ros2msg` definition as schema (`msgdefs`); log time is the receive time, publish time the sender's stamp; a
`rosbag2` metadata record carries the bag metadata (version 9), so `ros2 bag info` and rosbags read the single
file as a bag. Topics are subscribed as they appear on the graph (polled every `discovery_period`), with the
QoS their publishers offer (reliable unless one of them is best effort; transient local when all are).

The file is a `dualcarry.recording` file: it appears at its path complete when the recording ends (`duration`,
SIGINT or SIGTERM); until then it is ``NAME.partial``, its chunks closed and synced at least every half second.
A recorder killed outright (SIGKILL) leaves that ``.partial``: `dualcarry analyze` reads it up to the last chunk
and `dualcarry recover` makes a complete file of it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .._core import __version__
from ..errors import InputError
from ..fileio import check_output
from ..recording import ChunkedWriter, recording_file
from . import msgdefs, require_ros, runtime

BAG_VERSION = 9  # rosbag2 metadata version (QoS policies as strings)
ROS_DISTRO = "kilted"
PROGRESS_PERIOD = 5.0  # s between progress lines
COMPRESSIONS = ("zstd", "lz4", "none")


@dataclass(frozen=True)
class RecordOptions:
    """What to record and how. ``topics`` empty: every topic on the graph (but hidden ones, as rosbag2's
    `--all`). ``duration`` None: until SIGINT/SIGTERM."""

    output: Path
    topics: tuple[str, ...] = ()
    duration: float | None = None
    compression: str = "zstd"
    chunk_size: int = 1 << 20
    discovery_period: float = 0.2
    node_name: str = "dualcarry_recorder"

    def __post_init__(self) -> None:
        if self.compression not in COMPRESSIONS:
            raise InputError(f"compression {self.compression!r}: one of {', '.join(COMPRESSIONS)}")
        runtime.check_duration(self.duration)


@dataclass
class Summary:
    """What a recording holds: messages per topic, and the topics asked for that never appeared."""

    path: Path
    messages: dict[str, int] = field(default_factory=dict)
    types: dict[str, str] = field(default_factory=dict)
    never_seen: list[str] = field(default_factory=list)
    duration: float = 0.0
    signal: int | None = None  # the SIGINT/SIGTERM that ended it (the file is complete all the same)

    def to_dict(self) -> dict[str, Any]:
        return {
            "file": str(self.path),
            "messages": dict(self.messages),
            "types": dict(self.types),
            "never_seen": list(self.never_seen),
            "duration": self.duration,
            "signal": self.signal,
        }


def normalize_topics(topics: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """Absolute, validated topic names (a relative name is taken from the root namespace)."""
    require_ros()
    from rclpy.validate_topic_name import validate_topic_name

    out = []
    for name in topics:
        full = name if name.startswith("/") else "/" + name
        try:
            validate_topic_name(full)
        except Exception as err:  # InvalidTopicNameException: its first line names the fault
            reason = str(err).splitlines()[0].removeprefix("Invalid topic name: ").rstrip(":")
            raise InputError(f"topic {name!r} is not a valid ROS 2 topic name: {reason}") from None
        if full not in out:
            out.append(full)
    return tuple(out)


def _rmw_time(duration: Any) -> dict[str, int]:
    sec, nsec = divmod(int(duration.nanoseconds), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def qos_dict(qos: Any) -> dict[str, Any]:
    """One offered QoS profile as rosbag2 serializes it (metadata version 9)."""
    return {
        "history": qos.history.name.lower(),
        "depth": int(qos.depth),
        "reliability": qos.reliability.name.lower(),
        "durability": qos.durability.name.lower(),
        "deadline": _rmw_time(qos.deadline),
        "lifespan": _rmw_time(qos.lifespan),
        "liveliness": qos.liveliness.name.lower(),
        "liveliness_lease_duration": _rmw_time(qos.liveliness_lease_duration),
        "avoid_ros_namespace_conventions": bool(qos.avoid_ros_namespace_conventions),
    }


def subscription_qos(offered: list[Any]) -> Any:
    """The QoS to subscribe with, adapted to the publishers as rosbag2 does: reliable unless one offers
    only best effort, transient local when every one is (so a latched message is not missed)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    reliable = all(q.reliability != ReliabilityPolicy.BEST_EFFORT for q in offered)
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


@dataclass
class _Topic:
    name: str
    type: str
    channel: int
    qos: list[dict[str, Any]]
    type_hash: str
    count: int = 0
    first_ns: int | None = None
    subscription: Any = None


class Recorder:
    """The recording node's work: discovery, subscriptions, the MCAP writer (``start``/``finish``)."""

    def __init__(self, node: Any, writer: Any, options: RecordOptions):
        self.node = node
        self.writer = writer
        self.options = options
        self.topics: dict[str, _Topic] = {}
        self.refused: set[str] = set()  # topics whose type cannot be recorded (warned once)
        self._schemas: dict[str, int] = {}
        self.start_ns = time.time_ns()
        self.last_ns: int | None = None

    def discover(self) -> None:
        wanted = set(self.options.topics)
        for name, types in self.node.get_topic_names_and_types():
            if name in self.topics or name in self.refused:
                continue
            if wanted and name not in wanted:
                continue
            if not wanted and any(part.startswith("_") for part in name.split("/")):
                continue  # hidden topics, as rosbag2 --all
            if len(types) != 1:
                self.refused.add(name)
                self.node.get_logger().warning(f"not recording {name}: it carries several types ({', '.join(types)})")
                continue
            self._subscribe(name, types[0])

    def _subscribe(self, name: str, type_name: str) -> None:
        log = self.node.get_logger()
        try:
            cls = msgdefs.message_class(type_name)
            text = msgdefs.definition(type_name)
        except (InputError, KeyError) as err:
            self.refused.add(name)
            log.warning(f"not recording {name} ({type_name}): its definition is not installed ({err})")
            return
        infos = self.node.get_publishers_info_by_topic(name)
        offered = [info.qos_profile for info in infos]
        type_hash = str(infos[0].topic_type_hash) if infos else ""
        if type_name not in self._schemas:
            self._schemas[type_name] = self.writer.register_schema(type_name, "ros2msg", text.encode("utf-8"))
        qos = [qos_dict(q) for q in offered]
        channel = self.writer.register_channel(
            name,
            "cdr",
            self._schemas[type_name],
            metadata={
                "offered_qos_profiles": yaml.safe_dump(qos, sort_keys=False) if qos else "",
                "topic_type_hash": type_hash,
            },
        )
        topic = _Topic(name, type_name, channel, qos, type_hash)

        def on_message(data: bytes, info: Any) -> None:
            self._write(topic, data, info)

        topic.subscription = self.node.create_subscription(cls, name, on_message, subscription_qos(offered), raw=True)
        self.topics[name] = topic
        log.info(f"recording {name} ({type_name})")

    def _write(self, topic: _Topic, data: bytes, info: Any) -> None:
        received = int(info.get("received_timestamp") or 0) if info else 0
        sent = int(info.get("source_timestamp") or 0) if info else 0
        log_ns = received or time.time_ns()
        self.writer.add_message(
            topic.channel, log_time=log_ns, publish_time=sent or log_ns, sequence=topic.count, data=bytes(data)
        )
        topic.count += 1
        if topic.first_ns is None:
            topic.first_ns = log_ns
        self.last_ns = log_ns if self.last_ns is None else max(self.last_ns, log_ns)

    def bag_metadata(self) -> dict[str, Any]:
        """The rosbag2 BagMetadata (version 9) that rosbag2's MCAP plugin stores in its `rosbag2` record."""
        firsts = [t.first_ns for t in self.topics.values() if t.first_ns is not None]
        start = min(firsts) if firsts else self.start_ns
        duration = (self.last_ns - start) if self.last_ns is not None else 0
        count = sum(t.count for t in self.topics.values())
        name = self.options.output.name
        return {
            "version": BAG_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": t.name,
                        "type": t.type,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": t.qos,
                        "type_description_hash": t.type_hash,
                    },
                    "message_count": t.count,
                }
                for t in self.topics.values()
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [name],
            "files": [
                {
                    "path": name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": count,
                }
            ],
            "custom_data": None,
            "ros_distro": ROS_DISTRO,
        }

    def summary(self) -> Summary:
        return Summary(
            path=self.options.output,
            messages={t.name: t.count for t in self.topics.values()},
            types={t.name: t.type for t in self.topics.values()},
            never_seen=[name for name in self.options.topics if name not in self.topics],
            duration=(time.time_ns() - self.start_ns) / 1e9,
        )


def record(options: RecordOptions) -> Summary:
    """Record until ``options.duration`` has passed or SIGINT/SIGTERM came (``Summary.signal``); the
    file is finished and kept either way."""
    from mcap.writer import CompressionType, Writer

    check_output(options.output, "recording")
    compression = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
    with runtime.session(interrupt=False) as sess:
        node = sess.node(options.node_name)
        with recording_file(options.output, "recording") as file:
            raw = Writer(file.handle, chunk_size=options.chunk_size, compression=compression[options.compression])
            raw.start(profile="ros2", library=f"dualcarry {__version__} (rosbag2 layout)")
            writer = ChunkedWriter(raw, wall_clock=True, on_chunk=file.sync)
            recorder = Recorder(node, writer, options)
            try:
                recorder.discover()
                node.create_timer(options.discovery_period, recorder.discover)

                def progress() -> None:
                    total = sum(t.count for t in recorder.topics.values())
                    node.get_logger().info(f"{total} messages on {len(recorder.topics)} topics so far")

                node.create_timer(PROGRESS_PERIOD, progress)
                sess.spin(duration=options.duration)
            finally:
                # Stop taking messages, then close the file, however the recording ended.
                for topic in recorder.topics.values():
                    node.destroy_subscription(topic.subscription)
                metadata = yaml.safe_dump(recorder.bag_metadata(), sort_keys=False)
                writer.add_metadata("rosbag2", {"serialized_metadata": metadata})
                writer.finish()
                file.finish()
            result = recorder.summary()
            result.signal = sess.signal
        for name in result.never_seen:
            node.get_logger().warning(f"{name}: no publisher appeared during the recording")
        node.get_logger().info(
            f"wrote {options.output}: {sum(result.messages.values())} messages on {len(result.messages)} topics"
        )
    return result
