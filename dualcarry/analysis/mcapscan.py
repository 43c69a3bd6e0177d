"""The MCAP pass (SPEC §5): one linear read with the `mcap` library's `StreamReader` (chunks handed over whole).
Each chunk is decompressed here and its records are walked by the Rust scanner (`dualcarry._core.FlightLogScanner`),
which pulls stamps and positions out of the pose messages without decoding them one by one in Python; the pass's
bookkeeping and the decoding are `channels`'.

Damage: the `mcap` library has no recovery mode, so the pass keeps what it read before an error. A chunk that
cannot be decompressed or fails its CRC is skipped (its time span is lost, the rest of the log is kept); a
chunk cut by the end of the file is decompressed as far as it goes and its whole records are kept. Every loss
is described in `FlightLog.damage.warnings`.
"""

from __future__ import annotations

import io
import struct
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from .. import _core
from ..errors import InputError
from .channels import (
    IGNORE,
    PROGRESS_MIN_BYTES,
    PROGRESS_STEP,
    RAW,
    STRING_TYPES,
    ChannelInfo,
    ChannelPass,
    LogScan,
    check_undecodable,
    collect,
)

if TYPE_CHECKING:
    from mcap.records import Channel, Chunk, Message, Schema
    from mcap.stream_reader import StreamReader
    from mcap.summary import Summary

# A damaged chunk record at most this far from the end of the file is read back for its readable part.
MAX_CUT_CHUNK = 256 * 2**20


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


class McapPass(ChannelPass):
    """The pass over an MCAP file: its schema and channel records, chunks (decompressed, CRC-checked, scanned by
    the Rust scanner), messages outside chunks, metadata, and the damage met on the way."""

    def __init__(self, path: Path, progress: Callable[[int, int], None] | None):
        super().__init__(path, progress)
        self.after_lost_chunk = False  # the Message Index records after a skipped chunk count its messages
        self.t_first: int | None = None
        self.data_end_seen = False

    def add_schema(self, schema: Schema) -> None:
        self.schemas[schema.id] = schema

    def add_channel(self, channel: Channel) -> None:
        if channel.id in self.channels:
            return
        self.channels[channel.id] = channel
        schema = self.schemas.get(channel.schema_id)
        type_name = schema.name if schema is not None else channel.message_encoding
        info = ChannelInfo(channel.id, channel.topic, type_name, channel.message_encoding)
        kind = self.register(info)
        enc = channel.message_encoding
        if kind == IGNORE and (enc == "json" or (enc == "cdr" and type_name in STRING_TYPES)):
            kind = RAW  # JSON poses or gripper states (std_msgs/String carries them too): told apart by content
            self.kinds[channel.id] = kind
            self.json_pending.add(channel.id)
        self.scanner.set_channel(channel.id, kind)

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

    def message(self, record: Message) -> None:
        """A Message record outside any chunk."""
        if record.channel_id not in self.info:
            self.scanner.set_channel(record.channel_id, IGNORE)
        got = self.scanner.add_message(record.channel_id, record.log_time, record.data)
        if got is not None:
            self.take_raw([got])

    def other(self, record: Any) -> None:
        """A record the analysis has no use for (the header, attachments, a metadata record's order...): kept only
        by a pass that copies the log (`analysis.recover`)."""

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
                    self.message(record)
                    self.damage.messages_read += 1
                    if self.t_first is None:
                        self.t_first = record.log_time
                elif isinstance(record, Metadata):
                    self.metadata[record.name] = dict(record.metadata)
                    self.other(record)
                elif isinstance(record, (DataEnd, Statistics)):
                    self.after_lost_chunk = False
                    self.data_end_seen = True
                elif isinstance(record, Footer):
                    footer = True
                else:
                    self.other(record)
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
        if lost == 0 and not self.data_end_seen:
            self.damage.warnings.append(
                f"the log ends at byte {self.size}, after a whole record, without its summary and footer: a "
                "recording that did not finish (killed, or its power lost); what came after is not known"
            )
            self.messages_lost_unknown = True
            return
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


def scan_mcap(path: Path, *, time: str, progress: Callable[[int, int], None] | None = None) -> LogScan:
    """One pass over the MCAP file ``path``: every pose and gripper channel it holds, decoded, with the damage
    found (``time``: "header" or "log"; ``progress`` reports on logs of at least `PROGRESS_MIN_BYTES`)."""
    try:
        size = path.stat().st_size
    except OSError as err:
        raise InputError(f"{path}: cannot read log: {err.strerror or err}") from None
    if not path.is_file():
        raise InputError(f"{path}: not a file")
    if size < 8:
        raise InputError(f"{path}: not an MCAP file (only {size} bytes)")
    p = McapPass(path, progress if size >= PROGRESS_MIN_BYTES else None)
    p.run()
    check_undecodable(p)
    return collect(p, time)
