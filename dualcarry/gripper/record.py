"""Gripper status logs in MCAP: written by `monitor --record` (SPEC §5 JSON form on /gripper/status), read
by `tune` (that form, or mrs GripperDiagnostics in ROS 2 CDR, on any of SPEC §5's gripper topics)."""

from __future__ import annotations

import io
import json
import os
import struct
import time
import warnings as _warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from ..errors import InputError, JobFailed
from ..logtopics import GRIPPER_STATUS_TOPIC, GRIPPER_STATUS_TYPES, describe_gripper_topics, is_gripper_topic
from ..signals import SignalGuard

SCHEMA = {
    "title": "dualcarry gripper status",
    "type": "object",
    "properties": {
        "gripper_on": {"type": "boolean"},
        "gripping_object": {"type": "boolean"},
        "hall1": {"type": "integer"},
        "hall2": {"type": "integer"},
    },
    "required": ["gripper_on", "gripping_object", "hall1", "hall2"],
}


class StatusRecorder:
    """Writes status records; use through ``recording(path)``."""

    def __init__(self, writer: Any, guard: SignalGuard):
        self._writer = writer
        self._guard = guard
        schema = writer.register_schema("dualcarry/GripperStatus", "jsonschema", json.dumps(SCHEMA).encode())
        self._channel = writer.register_channel(GRIPPER_STATUS_TOPIC, "json", schema)
        self.count = 0
        self.failed = False  # a write to the file failed: what is in it cannot be trusted

    def write(self, record: dict[str, Any], log_time_ns: int | None = None) -> None:
        t = time.time_ns() if log_time_ns is None else log_time_ns
        data = json.dumps(record, separators=(",", ":")).encode()
        with self._guard.deferred():  # Ctrl-C or SIGTERM between two messages, never inside the writer
            try:
                self._writer.add_message(self._channel, t, data, t, sequence=self.count)
            except BaseException:
                self.failed = True
                raise
        self.count += 1


@contextmanager
def recording(path: str | os.PathLike[str]) -> Iterator[StatusRecorder]:
    """An MCAP file that appears complete at ``path`` when the block ends, however it ends: normally, by
    Ctrl-C (KeyboardInterrupt), SIGTERM (``signals.Terminated``), a broken pipe, or a device that fails. The file is
    finished (summary, footer) and renamed into place, then the exception goes on. Only when writing the file
    itself failed does nothing appear at ``path``. While the block runs, SIGINT and SIGTERM are taken over
    (main thread only) so that they never land inside the MCAP writer; the old handlers come back after.

    While it runs the file is ``path.partial`` (`dualcarry.recording`), a chunk closed and synced to the disk at
    least every half second of the wall clock: a recording killed outright (SIGKILL, power lost) keeps all but the
    last half second there, for `analyze` and `dualcarry recover`."""
    from mcap.writer import Writer

    from ..recording import ChunkedWriter, recording_file

    guard = SignalGuard()
    guard.install()
    ended: BaseException | None = None
    try:
        with recording_file(path, "recording") as file:
            with guard.deferred():
                writer = ChunkedWriter(Writer(file.handle), wall_clock=True, on_chunk=file.sync)
                writer.writer.start(profile="", library="dualcarry")
                rec = StatusRecorder(writer, guard)
            try:
                yield rec
            except BaseException as err:  # noqa: BLE001 - every way out keeps what was recorded, see below
                if rec.failed:
                    writer.stop()
                    raise  # the file is damaged: recording_file removes it
                ended = err
            guard.hold()  # from here to the rename, a signal only asks for what is happening anyway
            writer.finish()
    finally:
        guard.restore()
    pending = guard.take_pending()
    if ended is not None:
        raise ended
    if pending is not None:
        guard._raise(pending)


@dataclass
class Record:
    t: float
    topic: str
    gripper_on: bool
    gripping_object: bool
    hall1: int
    hall2: int


# What the mcap library's linear reader raises on a damaged file: its own errors (EndOfFile, bad records...),
# struct.error on a record cut short, zstandard.ZstdError (a ZstdError is not an McapError) and lz4's RuntimeError
# on a corrupt chunk, ValueError (UnicodeDecodeError included) on garbled strings, OverflowError on a record
# length inside a chunk beyond what an index can hold (found by fuzzing: fuzz/regressions/mcap/).
def _damage_errors() -> tuple[type[BaseException], ...]:
    import zstandard
    from mcap.exceptions import McapError

    return (McapError, struct.error, zstandard.ZstdError, RuntimeError, ValueError, EOFError, OverflowError)


# What decoding one gripper message can raise: a schema the ros2msg parser cannot read (McapROS2DecodeError is an
# McapError; ValueError, NotImplementedError), a message shorter or other than its schema (struct.error,
# IndexError, UnicodeDecodeError) or without a field it needs (AttributeError), JSON that is not the SPEC §5
# form (ValueError, KeyError, TypeError).
def _decode_errors() -> tuple[type[BaseException], ...]:
    from mcap.exceptions import McapError

    return (McapError, ValueError, NotImplementedError, struct.error, IndexError, KeyError, TypeError, AttributeError)


def read_status(path: str | os.PathLike[str], warnings: list[str] | None = None) -> list[Record]:
    """Every gripper status in the log, sorted by log time. JobFailed when it has none.

    The file is read linearly, so a log cut short (a recording that lost power) yields what it holds up to
    the damage. Damage, and messages on a gripper topic that do not decode, are noted in ``warnings`` (one
    line each); without a list they are issued as Python warnings (``UserWarning``), never dropped."""
    from mcap.reader import NonSeekingReader

    notes: list[str] = []

    try:
        fh = open(path, "rb")
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except OSError as err:
        raise InputError(f"{path}: {err.strerror}") from None
    out: list[Record] = []
    with fh:
        # Read whole (status logs are small: an hour at 10 Hz is ~3 MB), so that a damaged length field claiming
        # more than the file holds costs what the file holds: reading a file stream allocates the whole length first.
        data = fh.read()
    with io.BytesIO(data) as log:
        if log.read(8) != b"\x89MCAP0\r\n":
            raise InputError(f"{path}: not an MCAP file")
        log.seek(0)
        cdr_decoders: dict[int, Any] = {}
        skipped: dict[str, tuple[int, str]] = {}  # topic -> (messages skipped, the first reason)
        try:
            for schema, channel, message in NonSeekingReader(log).iter_messages(log_time_order=False):
                if not is_gripper_topic(channel.topic):
                    continue
                try:
                    rec = _decode(schema, channel, message, cdr_decoders)
                except _decode_errors() as err:
                    count, reason = skipped.get(channel.topic, (0, f"{type(err).__name__}: {err}"))
                    skipped[channel.topic] = (count + 1, reason)
                    continue
                if rec is not None:
                    out.append(Record(message.log_time / 1e9, channel.topic, *rec))
        except _damage_errors() as err:  # keep what came before the damage
            notes.append(f"{path}: damaged after {len(out)} gripper messages ({type(err).__name__}: {err})")
        for topic, (count, reason) in skipped.items():
            notes.append(f"{path}: skipped {count} message(s) on {topic} that do not decode ({reason})")
    for note in notes:
        if warnings is not None:
            warnings.append(note)
        else:
            _warnings.warn(note, stacklevel=2)
    if not out:
        raise JobFailed(f"{path}: no gripper status messages (looked for {describe_gripper_topics()})")
    out.sort(key=lambda r: r.t)
    return out


def _decode(
    schema: Any, channel: Any, message: Any, cdr_decoders: dict[int, Any]
) -> tuple[bool, bool, int, int] | None:
    """(gripper_on, gripping_object, hall1, hall2) of one message; None for an encoding or type that is not a
    gripper status; raises one of ``_decode_errors()`` for a gripper status that does not decode."""
    if channel.message_encoding == "json":
        obj = json.loads(message.data)
        return bool(obj["gripper_on"]), bool(obj["gripping_object"]), int(obj["hall1"]), int(obj["hall2"])
    if channel.message_encoding == "cdr" and schema is not None and schema.name in GRIPPER_STATUS_TYPES:
        from mcap_ros2.decoder import DecoderFactory

        dec = cdr_decoders.get(schema.id)
        if dec is None:
            try:
                dec = DecoderFactory().decoder_for("cdr", schema)
            except Exception as err:  # the ros2msg parser raises classes of its own (InvalidValue...) on a bad text
                raise ValueError(f"its schema {schema.name!r} does not parse ({type(err).__name__}: {err})") from None
            if dec is None:
                raise ValueError(f"schema encoding {schema.encoding!r} is not ros2msg")
            cdr_decoders[schema.id] = dec
        msg = dec(message.data)
        return bool(msg.gripper_on), bool(msg.gripping_object), int(msg.hall1_debug), int(msg.hall2_debug)
    return None
