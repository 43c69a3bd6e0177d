"""The emulated gripper's console: control commands as single keys on a terminal or one a line on stdin,
read only while stdin is usable, so that `dualcarry gripper emulate &` runs in the background without
touching the terminal.

- A terminal is usable while this process is in its foreground process group (after `fg`); in the background
  it is neither read nor switched to single-key (cbreak) mode, so the shell never stops the emulator for
  terminal input or a mode change. SIGTTOU and SIGTTIN are ignored meanwhile: a line written from the
  background goes through even with `stty tostop`, and a read that races a move to the background fails with
  EIO instead of stopping the process.
- Ctrl-Z gives the terminal back as it was before stopping; after `fg` single keys work again.
- Every line that arrives is read to its end (the last one even without a newline). When stdin ends (a pipe
  closed, `< /dev/null`, a FIFO's writer gone) the emulator keeps running, says once on the echo channel
  (stderr) that stdin ended, and keeps looking: what arrives later (a FIFO's next writer, lines appended to a
  file) is read too, so a script can drive it with one `echo attach > ctl.fifo` after another.
"""

from __future__ import annotations

import codecs
import contextlib
import errno
import os
import select
import signal
import sys
import termios
import threading
import tty
from collections.abc import Callable, Iterator
from typing import IO, Any

from .emulator import Emulator

POLL = 0.2  # s between looks at stdin and at the terminal's foreground group
EOF_KEY = "\x04"  # Ctrl-D: in single-key mode the terminal hands it over as a byte; it ends nothing (q quits)
STDIN_ENDED = (
    "stdin ended: the emulator keeps running and reads any command that arrives later (q, Ctrl-C or SIGTERM stops it)"
)


def _foreground(fd: int) -> bool:
    """Whether this process may read the terminal ``fd`` and change its mode without being stopped."""
    try:
        return os.tcgetpgrp(fd) == os.getpgrp()
    except OSError:
        return True  # not our controlling terminal: job control does not apply to it


class _SingleKeys:
    """Cbreak mode on a terminal while we are in its foreground, the terminal's own mode restored after."""

    def __init__(self, fd: int):
        self.fd = fd
        self.saved: list[Any] | None = None

    def engage(self) -> None:
        if self.saved is None:
            self.saved = termios.tcgetattr(self.fd)
            tty.setcbreak(self.fd, termios.TCSANOW)

    def restore(self) -> None:
        if self.saved is not None and _foreground(self.fd):
            with contextlib.suppress(termios.error):
                termios.tcsetattr(self.fd, termios.TCSADRAIN, self.saved)
        self.saved = None

    def forget(self) -> None:
        """We were moved to the background: the shell owns the terminal's mode now."""
        self.saved = None


@contextlib.contextmanager
def _signals(handlers: dict[int, Any]) -> Iterator[None]:
    """Install ``handlers`` (main thread only: Python delivers signals there), restore the old ones after."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = {signum: signal.signal(signum, handler) for signum, handler in handlers.items()}
    try:
        yield
    finally:
        for signum, old in saved.items():
            signal.signal(signum, old)


def never_stopped_by_the_terminal() -> contextlib.AbstractContextManager[None]:
    """SIGTTOU and SIGTTIN ignored for the block: a background job's output goes through even with
    `stty tostop`, and a read from the background fails with EIO instead of stopping the process."""
    return _signals({signal.SIGTTOU: signal.SIG_IGN, signal.SIGTTIN: signal.SIG_IGN})


def _stdin_fd(stdin: IO[str] | None) -> int | None:
    try:
        fd = (sys.stdin if stdin is None else stdin).fileno()
        os.fstat(fd)
    except (AttributeError, OSError, ValueError):
        return None  # no stdin at all (closed, or a test runner's buffer)
    return fd


def run_console(emulator: Emulator, stdin: IO[str] | None = None, echo: Callable[[str], None] = print) -> None:
    """Control ``emulator`` from stdin until `q`/`quit` or until its port vanishes; stdin's end keeps it
    running (the caller stops it on Ctrl-C or SIGTERM)."""
    fd = _stdin_fd(stdin)
    terminal = fd is not None and os.isatty(fd)
    keys = _SingleKeys(fd) if terminal and fd is not None else None
    decoder = codecs.getincrementaldecoder("utf-8")(errors="replace")
    line = ""
    ended = said = False  # at the end of stdin now; said so once

    def on_stop(signum: int, frame: object) -> None:  # Ctrl-Z: give the terminal back, then stop for real
        if keys is not None:
            keys.restore()
        signal.signal(signal.SIGTSTP, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTSTP)
        signal.signal(signal.SIGTSTP, on_stop)  # continued (fg or bg)

    def on_continue(signum: int, frame: object) -> None:
        if keys is not None:
            keys.forget()  # the loop engages single keys again if we are in the foreground now

    handlers: dict[int, Any] = {signal.SIGTSTP: on_stop, signal.SIGCONT: on_continue} if keys is not None else {}
    with never_stopped_by_the_terminal(), _signals(handlers):
        if fd is None:
            echo(STDIN_ENDED)
        try:
            while not emulator.vanished.is_set():
                if fd is None:
                    emulator.vanished.wait(POLL)
                    continue
                if keys is not None:
                    if not _foreground(fd):
                        keys.forget()
                        emulator.vanished.wait(POLL)
                        continue
                    keys.engage()
                if ended:  # at the end of stdin a read answers at once: look again a poll later
                    emulator.vanished.wait(POLL)
                try:
                    ready, _, _ = select.select([fd], [], [], POLL)
                    chunk = os.read(fd, 256) if ready else None
                except InterruptedError:
                    continue
                except OSError as err:
                    if err.errno == errno.EIO and keys is not None and not _foreground(fd):
                        continue  # moved to the background between the look and the read
                    chunk = b""  # EIO on a hung-up terminal: stdin is gone
                if chunk is None:
                    continue
                text = decoder.decode(chunk, final=not chunk)
                if not chunk:
                    decoder.reset()
                if keys is not None:
                    commands = [ch for ch in text if not ch.isspace() and ch != EOF_KEY]
                else:
                    line += text
                    *commands, line = line.split("\n")
                    if not chunk and line:
                        commands, line = [*commands, line], ""  # the last line had no newline
                for command in commands:
                    command = command.strip()
                    if command in ("q", "quit"):
                        return
                    if command:
                        echo(emulator.control(command))
                ended = not chunk
                if ended and not said:
                    echo(STDIN_ENDED)
                    said = True
        finally:
            if keys is not None:
                keys.restore()
