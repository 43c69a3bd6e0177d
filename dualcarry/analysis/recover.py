"""`dualcarry recover`: a complete MCAP file from one that did not close (a recording killed outright, a file cut or
damaged in transit): every record that can still be read, copied into a new file with its summary and footer.

The damaged file is read by the flight-log scan's MCAP pass (`mcapscan.McapPass`: a chunk that fails to decompress
or its CRC is skipped, a chunk cut by the end of the file is decompressed as far as it goes, the pass stops at a
record whose framing is broken), with its chunks' records parsed here instead of scanned for poses. The header's
profile and library, the schemas, the channels (their metadata included), the messages (log and publish time,
sequence, data), the metadata records and the attachments are written, in the order read, by the `mcap` library's
writer; the result is read back with the library's indexed reader (summary and footer) before it is kept.
"""

from __future__ import annotations

import io
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import InputError, JobFailed
from ..fileio import atomic_write
from ..recording import final_path
from .channels import Damage
from .mcapscan import McapPass


@dataclass
class Recovery:
    """What a recovery kept and what it could not."""

    source: Path
    output: Path
    messages: int = 0
    channels: int = 0
    metadata: int = 0
    attachments: int = 0
    #: messages whose channel record was lost with the damage (they cannot be written without a topic)
    orphans: int = 0
    damage: Damage = field(default_factory=Damage)
    removed_source: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {
            "source": str(self.source),
            "output": str(self.output),
            "messages": self.messages,
            "channels": self.channels,
            "metadata": self.metadata,
            "attachments": self.attachments,
            "orphans": self.orphans,
            "removed_source": self.removed_source,
            "damage": self.damage.to_dict(),
        }

    def summary(self) -> str:
        d = self.damage
        state = "was complete" if not d.truncated and not d.chunks_lost else "was damaged: " + "; ".join(d.warnings)
        lost = f"; {self.orphans} messages without their channel record dropped" if self.orphans else ""
        return f"{self.source}: {self.messages} messages on {self.channels} channels recovered{lost} ({state})"


class _Salvage(McapPass):
    """The flight-log pass, copying every record into ``writer`` instead of scanning poses."""

    def __init__(self, path: Path, writer: Any):
        super().__init__(path, None)
        self.writer = writer
        self.started = False
        self.written_schemas: dict[int, int] = {}  # source schema id -> written id
        self.written_channels: dict[int, int] = {}
        self.result = {"messages": 0, "metadata": 0, "attachments": 0, "orphans": 0}

    def _start(self, profile: str = "", library: str = "") -> None:
        if not self.started:
            note = f"recovered by dualcarry {__version__}"
            self.writer.start(profile=profile, library=f"{library} ({note})" if library else note)
            self.started = True

    def _channel(self, channel_id: int) -> int | None:
        if channel_id in self.written_channels:
            return self.written_channels[channel_id]
        channel = self.channels.get(channel_id)
        if channel is None:
            return None
        schema_id = 0
        if channel.schema_id:
            schema = self.schemas.get(channel.schema_id)
            if schema is None:
                return None
            if schema.id not in self.written_schemas:
                self.written_schemas[schema.id] = self.writer.register_schema(schema.name, schema.encoding, schema.data)
            schema_id = self.written_schemas[schema.id]
        written: int = self.writer.register_channel(
            channel.topic, channel.message_encoding, schema_id, dict(channel.metadata)
        )
        self.written_channels[channel_id] = written
        return written

    def _copy(self, channel_id: int, log_time: int, publish_time: int, sequence: int, data: bytes) -> None:
        self._start()
        written = self._channel(channel_id)
        if written is None:
            self.result["orphans"] += 1
            return
        self.writer.add_message(written, log_time=log_time, data=data, publish_time=publish_time, sequence=sequence)
        self.result["messages"] += 1

    def message(self, record: Any) -> None:
        self._copy(record.channel_id, record.log_time, record.publish_time, record.sequence, bytes(record.data))

    def other(self, record: Any) -> None:
        from mcap.records import Attachment, Header, Metadata

        if isinstance(record, Header):
            self._start(record.profile, record.library)
        elif isinstance(record, Metadata):
            self._start()
            self.writer.add_metadata(record.name, dict(record.metadata))
            self.result["metadata"] += 1
        elif isinstance(record, Attachment):
            self._start()
            self.writer.add_attachment(
                record.create_time, record.log_time, record.name, record.media_type, bytes(record.data)
            )
            self.result["attachments"] += 1

    def scan_records(self, data: bytes, where: str) -> tuple[int, int, str | None]:
        """The records of one decompressed chunk, copied; a record cut short ends the chunk."""
        from mcap.data_stream import ReadDataStream
        from mcap.records import Channel, Message, Schema

        pos, messages = 0, 0
        while pos < len(data):
            if pos + 9 > len(data):
                return messages, pos, f"a record header is cut at byte {pos}"
            opcode, length = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
            end = pos + 9 + length
            if end > len(data):
                return messages, pos, f"a record of {length} bytes at byte {pos} runs past the chunk's end"
            stream = ReadDataStream(io.BytesIO(data[pos + 9 : end]))
            try:
                if opcode == 0x03:
                    self.add_schema(Schema.read(stream))
                elif opcode == 0x04:
                    self.add_channel(Channel.read(stream))
                elif opcode == 0x05:
                    record = Message.read(stream, length)
                    self.message(record)
                    messages += 1
                    self.damage.messages_read += 1
            except Exception as err:  # a record whose fields do not parse: the rest of the chunk is not trusted
                return messages, pos, f"an unreadable record at byte {pos} ({type(err).__name__}: {err})"
            pos = end
        return messages, pos, None


def default_output(source: Path) -> Path:
    """``NAME`` for a ``NAME.partial`` recording, else ``NAME.recovered.mcap`` beside the source."""
    final = final_path(source)
    if final is not None:
        return final
    stem = source.name[: -len(".mcap")] if source.name.endswith(".mcap") else source.name
    return source.with_name(stem + ".recovered.mcap")


def recover_log(source: str | Path, output: str | Path | None = None) -> Recovery:
    """Write a complete MCAP file at ``output`` (default: `default_output`) holding everything readable in
    ``source``. Without an explicit ``output`` an existing file there is not replaced (InputError), and a
    ``.partial`` source is removed once its recovery is written and read back: the recording is then finished.
    A file that is not MCAP is an InputError; one with no readable record, JobFailed."""
    from mcap.reader import make_reader
    from mcap.writer import CompressionType, Writer

    source = Path(source)
    if not source.is_file():
        raise InputError(f"{source}: no such file")
    with open(source, "rb") as handle:
        if handle.read(8) != b"\x89MCAP0\r\n":
            raise InputError(f"{source}: not an MCAP file (bad magic)")
    explicit = output is not None
    target = Path(output) if output is not None else default_output(source)
    if not explicit and target.exists():
        raise InputError(f"{target} exists: give the recovered file another name with -o")
    if target.resolve() == source.resolve():
        raise InputError(f"{target}: the recovered file cannot replace its source")
    result = Recovery(source, target)
    with atomic_write(target, "w+b") as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        salvage = _Salvage(source, writer)
        salvage.run()
        salvage._start()
        if not salvage.result["messages"] and not salvage.channels:
            raise JobFailed(f"{source}: nothing recoverable: {'; '.join(salvage.damage.warnings) or 'no records'}")
        writer.finish()  # unannotated in mcap 1.x: allowed by untyped_calls_exclude (pyproject)
        out.flush()
        out.seek(0)
        summary = make_reader(out).get_summary()  # what `mcap doctor` checks first: summary and footer readable
        if (
            summary is None
            or summary.statistics is None
            or summary.statistics.message_count != salvage.result["messages"]
        ):
            raise JobFailed(f"{target}: the recovered file does not read back complete")
        out.seek(0, io.SEEK_END)
    result.messages = salvage.result["messages"]
    result.metadata = salvage.result["metadata"]
    result.attachments = salvage.result["attachments"]
    result.orphans = salvage.result["orphans"]
    result.channels = len(salvage.written_channels)
    result.damage = salvage.damage
    if not explicit and final_path(source) is not None:
        source.unlink()
        result.removed_source = True
    return result
