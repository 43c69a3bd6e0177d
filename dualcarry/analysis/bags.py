"""ROS 1 bags and rosbag2 logs (a rosbag2 folder, or a SQLite ``.db3`` file alone) for `dualcarry analyze`, with
the MCAP reader's topic discovery, time rules, damage report and fast path (docs/analysis.md).

`rosbags` reads them: a ROS 1 bag's index (connections, chunk positions and counts) and a rosbag2 folder's
metadata and SQLite storage. The messages themselves never become Python objects: each ROS 1 chunk is
decompressed and its records walked by the Rust scanner (`FlightLogScanner.scan_ros1`), and SQLite rows are
handed to it in batches (`add_batch`), so Odometry and PoseStamped are decoded in Rust from their ROS 1 or CDR
bytes. Every pose channel's first message is still cross-checked with the reference decoders (`channels.collect`).

Damage, as rosbags meets it and as it is recovered here:

- A ROS 1 bag whose index is missing or unreadable (a recording that was never closed, a truncated file: rosbags
  refuses it) is read by walking its records from the start, chunk by chunk; a chunk cut by the end of the file
  is decompressed as far as its data goes. A chunk that cannot be decompressed is skipped; with an index, the
  messages it held are counted as lost.
- A truncated or damaged SQLite file (rosbags cannot open it: SQLite calls it malformed) is opened with
  ``PRAGMA writable_schema`` so SQLite reads the pages that are there; rows are read in rowid order until a damaged
  page, then the reader tries to resume beyond it.
- A rosbag2 folder whose metadata or storage rosbags cannot open is read file by file from what the folder holds.
"""

from __future__ import annotations

import bz2
import struct
from collections.abc import Callable, Iterable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .channels import (
    IGNORE,
    PROGRESS_STEP,
    ChannelInfo,
    ChannelPass,
    Damage,
    LogScan,
    PoseColumns,
    PoseTrack,
    check_undecodable,
    collect,
)
from .mcapscan import scan_mcap

ROS1_MAGIC = b"#ROSBAG V"
SQLITE_MAGIC = b"SQLite format 3\x00"
#: Rows handed to the Rust scanner at a time.
BATCH = 8192
# ROS 1 record opcodes.
_OP_MSG, _OP_BAG_HEADER, _OP_INDEX, _OP_CHUNK, _OP_CHUNK_INFO, _OP_CONNECTION = 2, 3, 4, 5, 6, 7


def log_kind(path: Path) -> str | None:
    """``"ros1"``, ``"sqlite"`` or ``"rosbag2"`` (a folder) for the logs this module reads, None otherwise (the
    MCAP reader takes it, and says when it is not MCAP either)."""
    if path.is_dir():
        return "rosbag2"
    try:
        with open(path, "rb") as handle:
            head = handle.read(16)
    except OSError:
        return None
    if head.startswith(ROS1_MAGIC):
        return "ros1"
    if head.startswith(SQLITE_MAGIC):
        return "sqlite"
    return None


def scan_bag(
    path: Path, kind: str, *, time: str = "header", progress: Callable[[int, int], None] | None = None
) -> LogScan:
    """One pass over a ROS 1 bag, a rosbag2 folder or a ``.db3`` file (``kind`` from `log_kind`)."""
    if kind == "rosbag2":
        return _scan_folder(path, time, progress)
    p = BagPass(path, progress)
    try:
        if kind == "ros1":
            _read_ros1(p)
        else:
            _read_sqlite(p, path, compressed_messages=False)
        return p.finish(time)
    finally:
        p.close()


class BagPass(ChannelPass):
    """The MCAP pass's bookkeeping (channel infos and kinds, schemas, raw messages, damage, the Rust scanner) fed
    from a bag. The scanner keys messages by the bag's own ids (ROS 1 connection ids; per file and topic id for
    SQLite), which `native` maps to one channel per topic and type: two ROS 1 connections of one topic (two
    publishers) are one channel."""

    def __init__(self, path: Path, progress: Callable[[int, int], None] | None):
        super().__init__(path, progress)
        self.channel_of: dict[tuple[str, str], int] = {}
        self.native: dict[int, int] = {}
        self.sqlite_ids: dict[tuple[str, int], int] = {}
        self.expected = 0
        self.expected_known = True
        self.done_bytes = 0
        self.closers: list[Callable[[], None]] = []

    def take_poses(self, channel_id: int) -> PoseColumns:
        """The pose columns of one dualcarry channel, merged over the bag's own ids that map to it (two ROS 1
        connections of one topic and type are one channel)."""
        natives = [n for n, cid in self.native.items() if cid == channel_id]
        parts = [self.scanner.take(n) for n in natives] or [self.scanner.take(0xFFFFFFFF)]
        if len(parts) == 1:
            return parts[0]
        return (
            np.concatenate([p[0] for p in parts]),
            np.concatenate([p[1] for p in parts]),
            np.concatenate([p[2] for p in parts]),
            sum(int(p[3]) for p in parts),
            next((p[4] for p in parts if p[4]), None),
            next((p[5] for p in parts if p[5] is not None), None),
        )

    def close(self) -> None:
        for close in self.closers:
            close()
        self.closers.clear()

    def channel(self, topic: str, type_name: str, encoding: str, msgdef: str | None) -> int:
        """The channel of (topic, type), registered the first time with its role as the MCAP pass gives it."""
        from mcap.records import Channel, Schema

        key = (topic, type_name)
        if key in self.channel_of:
            return self.channel_of[key]
        cid = len(self.channel_of) + 1
        self.channel_of[key] = cid
        info = ChannelInfo(cid, topic, type_name, encoding)
        self.register(info)
        schema_id = 0
        if msgdef is not None:
            schema_id = cid
            schema_encoding = "ros1msg" if encoding == "ros1" else "ros2msg"
            self.schemas[cid] = Schema(id=cid, name=type_name, encoding=schema_encoding, data=msgdef.encode())
        elif info.role == "other":  # no definition anywhere: said once, not as "schema cannot be decoded"
            info.role, info.note = "skipped", "the log holds no message definition for it"
        self.channels[cid] = Channel(id=cid, topic=topic, message_encoding=encoding, schema_id=schema_id, metadata={})
        return cid

    def bind(self, native_id: int, topic: str, type_name: str, encoding: str, msgdef: str | None) -> None:
        """Points the scanner's id `native_id` (the bag's own) at the (topic, type) channel."""
        cid = self.channel(topic, type_name, encoding, msgdef)
        self.native[native_id] = cid
        self.scanner.set_channel(native_id, self.kinds[cid])

    def take_raw(self, messages: list[tuple[int, int, bytes]]) -> None:
        super().take_raw([(self.native[n], t, d) for n, t, d in messages if n in self.native])

    def report_progress(self, done: int) -> None:
        if self.progress is not None and done - self.done_bytes >= PROGRESS_STEP:
            self.done_bytes = done
            self.progress(done, max(self.size, done))

    def scan_ros1_chunk(self, data: bytes, where: str) -> tuple[int, str | None]:
        """Scans a decompressed ROS 1 chunk, registering the connections it defines: (messages, damage)."""
        for _ in range(3):
            unknown, messages, _consumed, damage, raw = self.scanner.scan_ros1(data)
            if not unknown:
                self.damage.messages_read += messages
                self.take_raw(raw)
                return messages, damage
            for _op, offset, length in unknown:
                try:
                    self.ros1_connection(data[offset : offset + length])
                except (KeyError, ValueError, struct.error, UnicodeDecodeError) as err:
                    self.damage.warnings.append(f"{where}: unreadable connection record ({err}); it is ignored")
            for _op, offset, _length in unknown:  # connections that could not be registered are counted only
                try:
                    conn = _fields(_record(data, offset)[0]).get("conn")
                except (ValueError, struct.error):
                    continue
                if conn is not None and len(conn) == 4 and not self.scanner.knows(_u32(conn)):
                    self.scanner.set_channel(_u32(conn), IGNORE)
        self.damage.warnings.append(f"{where}: its connection records cannot be registered; the chunk is skipped")
        return 0, None

    def ros1_connection(self, record: bytes) -> None:
        """Registers a connection record (header with ``conn`` and ``topic``, data with ``type`` and the
        definition) under the bag's connection id."""
        header, data, _ = _record(record, 0)
        fields, conn_fields = _fields(header), _fields(data)
        topic = conn_fields.get("topic", fields.get("topic", b"")).decode()
        msgdef = conn_fields.get("message_definition", b"").decode() or None
        self.bind(_u32(fields["conn"]), topic, conn_fields["type"].decode(), "ros1", msgdef)

    def finish(self, time: str) -> LogScan:
        """Counts per channel, the summary of the damage, then the MCAP pass's decoding and checks."""
        per_channel: dict[int, int] = {}
        for native, count in self.scanner.counts().items():
            cid = self.native.get(int(native))
            if cid is not None:
                per_channel[cid] = per_channel.get(cid, 0) + int(count)
        for cid, info in self.info.items():
            info.messages = per_channel.get(cid, 0)
        self.damage.messages_expected = self.expected if self.expected_known else None
        self.damage.messages_lost = None if self.messages_lost_unknown else self.messages_lost_known
        if self.progress is not None:
            self.progress(1, 1)
        check_undecodable(self)
        return collect(self, time)


# --------------------------------------------------------------------------------------------------------------
# ROS 1


def _u32(b: bytes) -> int:
    return int(struct.unpack("<I", b)[0])


def _record(data: bytes, pos: int) -> tuple[bytes, bytes, int]:
    """(header, data, next position) of the ROS 1 record at ``pos``; ValueError when it is cut."""
    if pos + 4 > len(data):
        raise ValueError("record header length cut")
    hlen = _u32(data[pos : pos + 4])
    hend = pos + 4 + hlen
    if hend + 4 > len(data):
        raise ValueError("record header cut")
    dlen = _u32(data[hend : hend + 4])
    dend = hend + 4 + dlen
    if dend > len(data):
        raise ValueError("record data cut")
    return data[pos + 4 : hend], data[hend + 4 : dend], dend


def _fields(header: bytes) -> dict[str, bytes]:
    out: dict[str, bytes] = {}
    pos = 0
    while pos < len(header):
        if pos + 4 > len(header):
            raise ValueError("header field length cut")
        n = _u32(header[pos : pos + 4])
        field = header[pos + 4 : pos + 4 + n]
        if len(field) != n or b"=" not in field:
            raise ValueError("malformed header field")
        name, _, value = field.partition(b"=")
        out[name.decode("ascii", "replace")] = value
        pos += 4 + n
    return out


def _decompress_ros1(compression: str, data: bytes, partial: bool) -> bytes:
    if compression == "none":
        return data
    if compression == "bz2":
        return bz2.BZ2Decompressor().decompress(data) if partial else bz2.decompress(data)
    if compression == "lz4":
        import lz4.frame

        out = lz4.frame.LZ4FrameDecompressor().decompress(data) if partial else lz4.frame.decompress(data)
        return bytes(out)
    raise ValueError(f"unsupported chunk compression {compression!r}")


def _read_ros1(p: BagPass) -> None:
    from rosbags.rosbag1 import Reader, ReaderError
    from rosbags.typesys.msg import denormalize_msgtype

    reader = Reader(p.path)
    try:
        reader.open()
    # struct.error: an index record cut short; AssertionError: an index record whose size disagrees with its count;
    # UnicodeDecodeError: a record header field name that is not UTF-8 (rosbags reads all three unguarded);
    # ValueError: a record of an unknown type where rosbags expects a chunk (its message names the type by
    # RecordType(...), which raises for an unknown one; found by fuzzing)
    except (ReaderError, struct.error, AssertionError, UnicodeDecodeError, ValueError) as err:
        why = " ".join(str(err.args[0] if err.args else err).split())
        if "magic" in why or "not supported" in why or "empty" in why:
            raise InputError(f"{p.path}: not a readable ROS 1 bag ({why})") from None
        p.damage.warnings.append(f"the bag's index cannot be read ({why}): its records are read one after another")
        _read_ros1_linear(p)
        return
    try:
        for conn in reader.connections:
            p.bind(conn.id, conn.topic, denormalize_msgtype(conn.msgtype), "ros1", conn.msgdef.data or None)
        infos = sorted(reader.chunk_infos, key=lambda c: c.pos)
        p.expected = sum(sum(c.connection_counts.values()) for c in infos)
        assert reader.bio is not None
        for info in infos:
            chunk = reader.chunks[info.pos]
            where = f"chunk at byte {info.pos}"
            reader.bio.seek(chunk.datapos)
            raw = reader.bio.read(chunk.datasize)
            held = sum(info.connection_counts.values())
            try:
                data = chunk.decompressor(raw)
                if len(raw) != chunk.datasize:
                    raise ValueError(f"only {len(raw)} of {chunk.datasize} bytes")
            except Exception as err:  # bz2's OSError, lz4's RuntimeError, a short read: damage, not a crash
                why = f"{type(err).__name__}: {err}"
                p.damage.warnings.append(
                    f"{where} cannot be decompressed ({why}): skipped, its {held} messages are lost"
                )
                p.damage.chunks_lost += 1
                p.messages_lost_known += held
                continue
            messages, damage = p.scan_ros1_chunk(data, where)
            if damage:
                p.damage.warnings.append(f"{where}: {damage}; the rest of the chunk is lost")
                p.messages_lost_known += max(held - messages, 0)
            p.report_progress(chunk.datapos + chunk.datasize)
    finally:
        reader.close()


def _read_ros1_linear(p: BagPass) -> None:
    """Walks a ROS 1 bag's records from the start: connection records register, chunks are scanned (a chunk cut
    by the end of the file as far as it decompresses), everything else is skipped."""
    p.expected_known = False
    p.messages_lost_unknown = True
    p.damage.truncated = True
    with open(p.path, "rb") as handle:
        data = handle.read()
    pos = data.find(b"\n") + 1
    while pos < len(data):
        where = f"record at byte {pos}"
        try:
            if pos + 4 > len(data):
                raise ValueError("record header length cut")
            hlen = _u32(data[pos : pos + 4])
            if pos + 4 + hlen > len(data):
                raise ValueError("record header cut")
            fields = _fields(data[pos + 4 : pos + 4 + hlen])
            op = fields.get("op", b"\x00")[0]
            dstart = pos + 8 + hlen
            if dstart > len(data):
                raise ValueError("record data length cut")
            dlen = _u32(data[pos + 4 + hlen : dstart])
        except (ValueError, struct.error, IndexError) as err:
            p.damage.warnings.append(f"the bag is unreadable from byte {pos} of {len(data)} ({err})")
            return
        dend = dstart + dlen
        cut = dend > len(data)
        body = data[dstart:dend]
        if op == _OP_CHUNK:
            compression = fields.get("compression", b"none").decode("ascii", "replace")
            where = f"chunk at byte {pos}"
            try:
                chunk = _decompress_ros1(compression, body, partial=cut)
            except Exception as err:  # a broken chunk: skip it, the next record may be whole
                p.damage.warnings.append(f"{where} cannot be decompressed ({type(err).__name__}: {err}): skipped")
                p.damage.chunks_lost += 1
                chunk = None
            if chunk is not None:
                messages, damage = p.scan_ros1_chunk(chunk, where)
                if cut:
                    p.damage.warnings.append(
                        f"{where} is cut by the end of the file: {messages} messages recovered from its "
                        f"{len(chunk)} readable bytes; the rest is lost"
                    )
                elif damage:
                    p.damage.warnings.append(f"{where}: {damage}; the rest of the chunk is lost")
        elif op == _OP_CONNECTION and not cut:
            try:
                conn = _u32(fields["conn"])
                if not p.scanner.knows(conn):
                    p.ros1_connection(data[pos:dend])
            except (KeyError, ValueError, struct.error, UnicodeDecodeError) as err:
                p.damage.warnings.append(f"{where}: unreadable connection record ({err}); it is ignored")
        elif op == _OP_MSG and not cut and "conn" in fields and "time" in fields:
            sec, nsec = struct.unpack("<II", fields["time"])
            got = p.scanner.add_message(_u32(fields["conn"]), sec * 1_000_000_000 + nsec, body)
            p.damage.messages_read += 1
            if got is not None:
                p.take_raw([got])
        if cut:
            if op != _OP_CHUNK:
                p.damage.warnings.append(f"the bag is cut at byte {len(data)}, inside the {where}")
            return
        pos = dend
        p.report_progress(pos)
    p.damage.warnings.append("the bag ends without its index (a recording that was not closed)")


# --------------------------------------------------------------------------------------------------------------
# rosbag2: SQLite files and folders


#: (topic id, topic, type, serialization format, ros2msg definition or None)
_Topic = tuple[int, str, str, str, str | None]
_Row = tuple[Any, Any, Any, Any]  # (id, topic id, timestamp, data) as SQLite returns them, damaged or not


def _sqlite_topics(reader: Any) -> list[_Topic]:
    """(topic id, topic, type, serialization format, ros2msg definition or None) of an open Sqlite3Reader."""
    idl = {m["name"] for m in reader.msgtypes if m.get("encoding") == "ros2idl"}
    # SQLite keeps whatever type a value was written with: a BLOB in a text column comes back as bytes.
    return [
        (
            c.id,
            text_column(c.topic),
            text_column(c.msgtype),
            text_column(getattr(c.ext, "serialization_format", "cdr")),
            None if c.msgtype in idl else (text_column(c.msgdef.data) if c.msgdef.data else None),
        )
        for c in reader.connections
    ]


def _open_sqlite(p: BagPass, path: Path, opened: Any = None) -> tuple[Any, list[_Topic], int | None]:
    """(connection, topics as `_sqlite_topics` gives them, expected count or None). ``opened``: a Sqlite3Reader
    rosbags already opened (a rosbag2 folder's storage)."""
    import apsw
    from rosbags.rosbag2.errors import ReaderError
    from rosbags.rosbag2.storage_sqlite3 import Sqlite3Reader

    if opened is not None:
        return opened.dbconn, _sqlite_topics(opened), opened.metadata.message_count
    reader = Sqlite3Reader(path)
    try:
        reader.open()
    # UnicodeDecodeError: a text column that is not UTF-8; KeyError: a definition encoding rosbags does not know;
    # TypeError, ValueError: a value of the wrong type where rosbags expects a number (a NULL schema version)
    # (all found by fuzzing)
    except (ReaderError, apsw.Error, UnicodeDecodeError, KeyError, TypeError, ValueError) as err:
        why = " ".join(str(err).split())
        p.damage.warnings.append(f"{path.name}: rosbags cannot open it ({why}); reading what SQLite still returns")
        p.damage.truncated = True
    else:
        p.closers.append(reader.close)
        return reader.dbconn, _sqlite_topics(reader), reader.metadata.message_count
    try:
        db = apsw.Connection(f"file:{path}?immutable=1", flags=apsw.SQLITE_OPEN_READONLY | apsw.SQLITE_OPEN_URI)
        db.execute("PRAGMA writable_schema=ON")  # read the pages a truncated file still has
        # Text read as bytes and decoded here: a damaged page's text need not be UTF-8 (apsw would raise).
        rows = [
            (i, *map(text_column, rest))
            for i, *rest in db.execute(
                "SELECT id, CAST(name AS BLOB), CAST(type AS BLOB), CAST(serialization_format AS BLOB) FROM topics"
            )
        ]
    except apsw.Error as err:
        raise InputError(f"{path}: not a readable rosbag2 SQLite file ({' '.join(str(err).split())})") from None
    p.closers.append(db.close)
    msgdefs: dict[str, str] = {}
    try:
        for name, encoding, text in db.execute(
            "SELECT CAST(topic_type AS BLOB), CAST(encoding AS BLOB), CAST(encoded_message_definition AS BLOB) "
            "FROM message_definitions"
        ):
            if text_column(encoding) == "ros2msg" and text:
                msgdefs[text_column(name)] = text_column(text)
    except apsw.Error:  # older bags have no definitions table, or it is damaged: known types still decode
        pass
    return db, [(i, t, ty, f, msgdefs.get(ty)) for i, t, ty, f in rows], None


def text_column(value: Any) -> str:
    """A text column read as bytes (or NULL): decoded, with what is not UTF-8 replaced."""
    if value is None:
        return ""
    return bytes(value).decode("utf-8", "replace") if isinstance(value, (bytes, memoryview)) else str(value)


def _definition(type_name: str, msgdef: str | None) -> str | None:
    """A ros2msg definition for a type: the log's own, else dualcarry's table for the types it reads."""
    if msgdef:
        return msgdef
    from .. import rosmsgs

    short = type_name.replace("/msg/", "/")
    if short in rosmsgs.ROS2:
        return rosmsgs.definition(short)
    return None


def _read_sqlite(p: BagPass, path: Path, compressed_messages: bool, opened: Any = None) -> None:
    """Every row of a rosbag2 SQLite file's messages table, in rowid order, to the scanner in batches. A damaged
    page stops the query: the rows before it are kept and the query resumes a little further on, a few times."""
    import apsw

    db, topics, expected = _open_sqlite(p, path, opened)
    if expected is None:
        p.expected_known = False
    else:
        p.expected += expected
    ids: dict[int, int] = {}
    for tid, topic, type_name, fmt, msgdef in topics:
        if not isinstance(tid, int):  # a damaged page's row: an id of the wrong type (found by fuzzing: NULL)
            p.damage.warnings.append(f"topic {topic!r} has no topic id ({tid!r}): its messages are not read")
            continue
        ids[tid] = _native_id(p, path, tid)
        p.bind(ids[tid], topic, type_name, fmt, _definition(type_name, msgdef))
    decompress = None
    if compressed_messages:
        import zstandard

        decompress = zstandard.ZstdDecompressor().decompress
    reading = _SqliteRows(p, path, ids, decompress)
    query = "SELECT id, topic_id, timestamp, data FROM messages WHERE id > ? ORDER BY id"
    lost_at = None
    for attempt in range(5):
        rows: list[_Row] = []
        try:
            for row in db.execute(query, (reading.last,)):
                rows.append(row)
                if len(rows) == BATCH:
                    reading.take(rows)
                    rows = []
            reading.take(rows)
            break
        except (apsw.Error, ValueError, OSError) as err:
            reading.take(rows)  # the rows SQLite returned before the damaged page
            why = " ".join(str(err).split())
            if lost_at is None:
                p.damage.truncated = True
                p.messages_lost_unknown = True
                p.damage.warnings.append(
                    f"{path.name}: SQLite reports damage after row {reading.last} ({type(err).__name__}: {why}); "
                    "the rows it can still return are kept"
                )
            lost_at = reading.last
            reading.last += 8 ** (attempt + 2)  # step over the damaged pages: rows past them may be readable
    else:
        lost_at = None  # every resumption failed: nothing read past the damage
    if lost_at is not None:
        p.damage.warnings.append(f"{path.name}: reading resumed after row {lost_at}")
    if reading.garbled:
        p.damage.warnings.append(f"{path.name}: {reading.garbled} damaged rows (wrong column types) are skipped")


class _SqliteRows:
    """Hands batches of (id, topic id, timestamp, data) rows to the scanner: whole batches when they are sound,
    row by row (skipping rows a damaged page garbled) when they are not."""

    def __init__(
        self, p: BagPass, path: Path, ids: dict[int, int], decompress: Callable[[bytes], bytes] | None
    ) -> None:
        self.p, self.path, self.ids, self.decompress = p, path, ids, decompress
        self.last = 0
        self.garbled = 0

    def take(self, rows: list[_Row]) -> None:
        if not rows:
            return
        rids, tids, stamps, datas = zip(*rows)
        try:
            if not (rids[0] > self.last and all(a < b for a, b in zip(rids, rids[1:]))):
                raise TypeError("row ids out of order")
            natives = [self.ids[t] for t in tids]
            payloads = [self.decompress(d) for d in datas] if self.decompress is not None else list(datas)
            raw = self.p.scanner.add_batch(natives, list(stamps), payloads)
        except (TypeError, KeyError, OverflowError, ValueError):
            self.careful(rows)
            return
        self.last = rids[-1]
        self.p.damage.messages_read += len(rows)
        self.p.take_raw(raw)

    def careful(self, rows: list[_Row]) -> None:
        channels: list[int] = []
        times: list[int] = []
        payloads: list[bytes] = []
        for rid, tid, stamp, data in rows:
            # a damaged page yields rows of the wrong types, or ids out of order (zero-filled cells)
            if not (isinstance(rid, int) and rid > self.last):
                self.garbled += 1
                continue
            self.last = rid
            if not (isinstance(tid, int) and isinstance(stamp, int) and stamp >= 0 and isinstance(data, bytes)):
                self.garbled += 1
                continue
            if tid not in self.ids:  # a topic id the topics table lacks: counted only
                self.ids[tid] = _native_id(self.p, self.path, tid)
                self.p.scanner.set_channel(self.ids[tid], IGNORE)
            try:
                payload = self.decompress(data) if self.decompress is not None else data
            except Exception:  # zstandard.ZstdError: a garbled compressed message
                self.garbled += 1
                continue
            channels.append(self.ids[tid])
            times.append(stamp)
            payloads.append(payload)
        if channels:
            raw = self.p.scanner.add_batch(channels, times, payloads)
            self.p.damage.messages_read += len(channels)
            self.p.take_raw(raw)


def _native_id(p: BagPass, path: Path, tid: int) -> int:
    """A scanner id for (file, topic id): rosbag2 split files number their topics each on their own."""
    return p.sqlite_ids.setdefault((str(path), int(tid)), len(p.sqlite_ids) + 1)


def _scan_folder(path: Path, time: str, progress: Callable[[int, int], None] | None) -> LogScan:
    """A rosbag2 folder: its storage files as metadata.yaml lists them (through rosbags), else as found."""
    from rosbags.rosbag2 import ReaderError
    from rosbags.rosbag2.reader import DirectoryReader

    warnings: list[str] = []
    files: list[Path] = []
    message_mode = False
    try:
        reader: Any = DirectoryReader(path)
        reader.open()
    except (ReaderError, FileNotFoundError, OSError, KeyError, ValueError, TypeError) as err:
        why = " ".join(str(err).split())
        files = sorted(path.glob("*.db3")) + sorted(path.glob("*.mcap"))
        if not files:
            raise InputError(f"{path}: not a rosbag2 folder ({why}; no .db3 or .mcap file in it)") from None
        warnings.append(f"rosbags cannot open the folder ({why}): reading {', '.join(f.name for f in files)}")
        reader = None
    opened: dict[Path, Any] = {}
    if reader is not None:
        message_mode = reader.metadata.compression_mode == "message"
        files = [Path(s.path) for s in reader.storages]
        opened = {Path(s.path): s for s in reader.storages if hasattr(s, "dbconn")}
    scans: list[LogScan] = []
    sqlite_files = [f for f in files if f.suffix != ".mcap" and log_kind(f) == "sqlite"]
    mcap_files = [f for f in files if f not in sqlite_files]
    try:
        if sqlite_files:
            p = BagPass(path, progress)
            try:
                for f in sqlite_files:
                    _read_sqlite(p, f, compressed_messages=message_mode, opened=opened.get(f))
                scans.append(p.finish(time))
            finally:
                p.close()
        for f in mcap_files:
            scans.append(scan_mcap(f, time=time, progress=progress))
    finally:
        if reader is not None:
            reader.close()
    merged = merge_scans(path, scans)
    merged.damage.warnings[:0] = warnings
    return merged


def _joined(old: Any, new: Any, columns: tuple[str, ...]) -> Any:
    """Track ``old`` (None: none yet) and ``new`` of one topic as one track in time order (stable: ties keep
    file order); ``columns`` are the per-sample arrays besides ``t_ns``."""
    if old is None:
        return new
    t = np.concatenate([old.t_ns, new.t_ns])
    order = np.argsort(t, kind="stable")
    return replace(
        old, t_ns=t[order], **{c: np.concatenate([getattr(old, c), getattr(new, c)])[order] for c in columns}
    )


def merge_scans(path: Path, scans: Iterable[LogScan]) -> LogScan:
    """One scan of several files (a split rosbag2): channels of the same topic and type joined, their tracks
    put back in time order, the damage summed."""
    scans = list(scans)
    if len(scans) == 1:
        return replace(scans[0], path=path)
    damage = Damage()
    channels: dict[int, Any] = {}
    poses: dict[int, PoseTrack] = {}
    grippers: dict[int, Any] = {}
    keys: dict[tuple[str, str], int] = {}
    known_lost = 0
    lost_unknown = False
    for scan in scans:
        d = scan.damage
        damage.truncated |= d.truncated
        damage.messages_read += d.messages_read
        damage.chunks_lost += d.chunks_lost
        damage.bytes_lost += d.bytes_lost
        damage.warnings += d.warnings
        if d.messages_lost is None:
            lost_unknown = True
        else:
            known_lost += d.messages_lost
        for cid, info in scan.channels.items():
            key = (info.topic, info.type)
            new = keys.setdefault(key, len(keys) + 1)
            if new in channels:
                channels[new].messages += info.messages
            else:
                channels[new] = replace(info, id=new)
            if cid in scan.poses:
                track = scan.poses[cid]
                joined = _joined(poses.get(new), track, ("xyz",))
                if new in poses:
                    joined.from_header = poses[new].from_header + track.from_header
                poses[new] = joined
            if cid in scan.grippers:
                grippers[new] = _joined(
                    grippers.get(new), scan.grippers[cid], ("gripper_on", "gripping", "hall1", "hall2")
                )
    expected = [s.damage.messages_expected for s in scans]
    damage.messages_expected = None if any(e is None for e in expected) else sum(e for e in expected if e is not None)
    damage.messages_lost = None if lost_unknown else known_lost
    return LogScan(path, channels, poses, grippers, damage)
