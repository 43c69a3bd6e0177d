"""MCAP recordings that survive a kill: the one rule every log the project writes while something runs follows
(`ros record`, `gripper monitor --record`, `simulate -o`; docs/reference.md, "Recordings").

- **Where.** While it is written the file is ``NAME.partial`` beside its final name ``NAME``; only a clean close
  (the summary and footer written, the file synced) renames it to ``NAME``. So a file at its final name is always
  complete, and a ``.partial`` file is a recording that did not finish (killed, power lost): `dualcarry analyze`
  reads it as a log cut short and `dualcarry recover` makes a complete file of it. A recording does not start
  while a ``.partial`` of the same name exists: the data of a killed recording is never overwritten.
- **When.** The chunk in progress is closed, written and flushed to the operating system (`mcap.Writer.flush`)
  before a message ``CHUNK_PERIOD_NS`` of log time or more after the chunk's first one is added; a live
  recording (log time = wall clock) also closes it once its first message is that old on the wall clock, when no
  message follows. A SIGKILL thus loses at most the chunk in progress: under half a second of log time.
"""

from __future__ import annotations

import contextlib
import os
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

from .errors import InputError
from .fileio import _remove_empty, check_output, make_dirs

#: Log time a chunk may span before it is closed (ns): a kill loses at most this much.
CHUNK_PERIOD_NS = 500_000_000
#: How often a live recording looks at the wall clock for a chunk to close (s).
WALL_CHECK_PERIOD = 0.1
PARTIAL_SUFFIX = ".partial"


def partial_path(target: str | os.PathLike[str]) -> Path:
    """Where the recording to ``target`` is while it is being written."""
    target = Path(target)
    return target.with_name(target.name + PARTIAL_SUFFIX)


def final_path(partial: str | os.PathLike[str]) -> Path | None:
    """The final name of a ``.partial`` recording (None for another name)."""
    partial = Path(partial)
    if not partial.name.endswith(PARTIAL_SUFFIX) or partial.name == PARTIAL_SUFFIX:
        return None
    return partial.with_name(partial.name[: -len(PARTIAL_SUFFIX)])


def unfinished_hint(target: str | os.PathLike[str]) -> str | None:
    """For a log path that does not exist: a note naming its ``.partial`` when there is one."""
    partial = partial_path(target)
    if not partial.is_file():
        return None
    return (
        f"{partial} is a recording that did not finish (killed?): analyze it as it is, or "
        f"`dualcarry recover {partial}` writes {Path(target).name} from it"
    )


class RecordingFile:
    """The file of one recording: opened as ``NAME.partial`` (created, never replacing one), renamed to ``NAME`` by
    `finish`, removed by `discard`. Use through `recording_file`."""

    def __init__(self, target: str | os.PathLike[str], what: str = "recording"):
        self.target = check_output(target, what)
        self.partial = partial_path(self.target)
        self._made = make_dirs(self.target.parent, self.target.name)
        try:
            fd = os.open(self.partial, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            _remove_empty(self._made)
            raise InputError(
                f"{self.partial} exists: an earlier {what} to {self.target} did not finish; recover it "
                f"(`dualcarry recover {self.partial}`) or remove it first"
            ) from None
        except OSError as err:
            _remove_empty(self._made)
            raise InputError(f"{self.target}: cannot write the {what}: {err.strerror or err}") from None
        self.handle: IO[bytes] = os.fdopen(fd, "wb")

    def sync(self) -> None:
        """What was written so far, on the disk (not only with the operating system)."""
        self.handle.flush()
        os.fsync(self.handle.fileno())

    def finish(self) -> Path:
        """Close cleanly: synced, then renamed to the final name (which marks a complete file)."""
        self.sync()
        self.handle.close()
        os.replace(self.partial, self.target)
        return self.target

    def discard(self) -> None:
        """Remove the file (and the folders made for it): nothing of it is worth keeping."""
        with contextlib.suppress(OSError):
            self.handle.close()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.partial)
        _remove_empty(self._made)


@contextlib.contextmanager
def recording_file(target: str | os.PathLike[str], what: str = "recording") -> Iterator[RecordingFile]:
    """A `RecordingFile` that is finished when the block ends normally and discarded when it raises; a block that
    wants to keep what it wrote on an exception calls `finish` itself before re-raising."""
    file = RecordingFile(target, what)
    try:
        yield file
    except BaseException:
        if not file.handle.closed:
            file.discard()
        raise
    if not file.handle.closed:
        file.finish()


class ChunkedWriter:
    """An `mcap.writer.Writer` that closes its chunks by log time (`CHUNK_PERIOD_NS`) as well as by size. With
    ``wall_clock`` a thread also closes a chunk whose first message is that old on the wall clock (log time must
    then be wall-clock ns, as for a live recording), and ``on_chunk`` (e.g. `RecordingFile.sync`) runs after each
    chunk is written. Every call is serialized by one lock, so the thread never cuts into a message."""

    def __init__(
        self,
        writer: Any,
        *,
        wall_clock: bool = False,
        on_chunk: Callable[[], None] | None = None,
        period_ns: int = CHUNK_PERIOD_NS,
    ):
        self.writer = writer
        self.period_ns = period_ns
        self.on_chunk = on_chunk
        self.chunks_closed = 0
        self.failure: OSError | None = None  # the wall-clock thread could not write the file
        self._lock = threading.Lock()
        self._open_since: int | None = None  # log time of the first message of the chunk in progress
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        if wall_clock:
            self._thread = threading.Thread(target=self._watch, name="mcap-chunk-clock", daemon=True)
            self._thread.start()

    def _close_chunk(self) -> None:
        self.writer.flush()
        self._open_since = None
        self.chunks_closed += 1
        if self.on_chunk is not None:
            self.on_chunk()

    def _watch(self) -> None:
        while not self._stop.wait(WALL_CHECK_PERIOD):
            with self._lock:
                if self._open_since is not None and time.time_ns() - self._open_since >= self.period_ns:
                    try:
                        self._close_chunk()
                    except OSError as err:  # the disk is full or gone: the next message says so
                        self.failure = err
                        return

    def _check(self) -> None:
        if self.failure is not None:
            raise self.failure

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        with self._lock:
            schema_id: int = self.writer.register_schema(name, encoding, data)
            return schema_id

    def register_channel(
        self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str] | None = None
    ) -> int:
        with self._lock:
            channel_id: int = self.writer.register_channel(topic, message_encoding, schema_id, metadata or {})
            return channel_id

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0) -> None:
        with self._lock:
            self._check()
            if self._open_since is not None and log_time - self._open_since >= self.period_ns:
                self._close_chunk()
            self.writer.add_message(
                channel_id=channel_id, log_time=log_time, data=data, publish_time=publish_time, sequence=sequence
            )
            if self._open_since is None:
                self._open_since = log_time

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        with self._lock:
            self.writer.add_metadata(name, data)

    def close_chunk(self) -> None:
        """Close the chunk in progress now (if it holds a message)."""
        with self._lock:
            if self._open_since is not None:
                self._close_chunk()

    def stop(self) -> None:
        """Stop the wall-clock thread (before `finish`, or when the recording is abandoned)."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join()
        self._thread = None

    def finish(self) -> None:
        """The summary and footer (the file is then complete)."""
        self.stop()
        with self._lock:
            self._check()
            self.writer.finish()  # unannotated in mcap 1.x: allowed by untyped_calls_exclude (pyproject)
