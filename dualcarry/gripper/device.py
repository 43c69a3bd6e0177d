"""The computer's side of the gripper link: a client on pyserial with timeouts, retries and read-back checks.

Every request is sent, then the incoming stream is decoded until a frame arrives that *confirms* it (not just
any frame of the right code: unsolicited attached states and Hall values arrive at 10 Hz in between); without
one before ``timeout`` the request is sent again, ``retries`` times. A failure raises ``DeviceError`` (exit 1);
a port that cannot be opened raises ``InputError`` (exit 2: wrong path) or ``DeviceError``.
"""

from __future__ import annotations

import errno
import termios
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

import serial

from ..errors import InputError, JobFailed
from . import protocol as p
from .line import LineQuality
from .rtt import ReplyTimer

T = TypeVar("T")

DEFAULT_BAUD = 115200
DEFAULT_TIMEOUT = 0.5  # s per attempt: a 32-byte AVR EEPROM write alone takes ~110 ms
DEFAULT_RETRIES = 5  # re-sends after the first attempt
IDLE_GAP = 0.02  # s of silence after which a half-received frame is taken as torn
STREAM_WAIT = 0.5  # s at least to wait for the 10 Hz unsolicited frames


def _reason(err: Exception) -> str:
    text = str(err)
    if "returned no data" in text:
        return "the device reports no data"
    if len(err.args) == 2 and isinstance(err.args[1], str):
        return err.args[1]  # termios.error and OSError: (errno, text)
    return getattr(err, "strerror", None) or text


class DeviceError(JobFailed):
    """The gripper did not answer, answered wrongly, or its port failed (exit 1)."""


class WrongAnswer(DeviceError):
    """The gripper answered the request, but not as asked (a write that reads back different...)."""


@dataclass(frozen=True)
class Wrong:
    """What a confirm function returns for a reply to the request that contradicts it."""

    detail: str


class PortGone(DeviceError):
    """The port vanished or failed while in use."""


def open_port(port: str, baud: int = DEFAULT_BAUD) -> serial.SerialBase:
    """Open a device path or a pyserial URL (socket://, loop://, ...) with one-line errors."""
    try:
        return serial.serial_for_url(port, baudrate=baud, timeout=0.01, write_timeout=2.0)
    except serial.SerialException as err:
        code = getattr(err, "errno", None)
        reason = str(err)
        if code == errno.ENOENT or "No such file" in reason:
            raise InputError(f"no serial port at {port} (wrong path? `dualcarry gripper ports` lists them)") from None
        if code in (errno.EACCES, errno.EPERM) or "Permission denied" in reason:
            raise DeviceError(
                f"permission denied opening {port}: add yourself to the group that owns it "
                f"(often `dialout`) or fix its permissions"
            ) from None
        raise DeviceError(f"cannot open {port}: {reason}") from None
    except ValueError as err:
        raise InputError(f"cannot open {port}: {err}") from None
    except OSError as err:
        raise DeviceError(f"cannot open {port}: {err.strerror or err}") from None


@dataclass
class Status:
    gripper_on: bool
    holding: bool
    magnet1: bool
    magnet2: bool
    joint_locked: bool | None
    hall1: int
    hall2: int
    thresholds: p.Thresholds | None
    dialect: str

    @property
    def thresholds_problem(self) -> str | None:
        """Why the thresholds in force cannot work (an EEPROM write or a hand-edited file), or None."""
        return None if self.thresholds is None else threshold_problem(self.thresholds)

    def as_dict(self) -> dict[str, Any]:
        return {
            "dialect": self.dialect,
            "gripper_on": self.gripper_on,
            "holding": self.holding,
            "magnet1": self.magnet1,
            "magnet2": self.magnet2,
            "joint_locked": self.joint_locked,
            "hall1": self.hall1,
            "hall2": self.hall2,
            "thresholds": None if self.thresholds is None else self.thresholds.as_dict(),
            "thresholds_problem": self.thresholds_problem,
        }


@dataclass
class Sample:
    """One status sample of the stream (what `monitor` shows and records)."""

    t: float
    gripper_on: bool
    gripping_object: bool
    hall1: int
    hall2: int
    magnet1: bool = False
    magnet2: bool = False

    def record(self) -> dict[str, Any]:
        """The SPEC §5 JSON form."""
        return {
            "gripper_on": self.gripper_on,
            "gripping_object": self.gripping_object,
            "hall1": self.hall1,
            "hall2": self.hall2,
        }


@dataclass
class Gripper:
    """A gripper on ``port``. ``dialect`` "thesis" or "mrs"; for mrs, ``thresholds`` and ``baseline`` are the
    computer-side decision's parameters (SPEC §4: the MBZIRC gripper has none of its own)."""

    port: str
    baud: int = DEFAULT_BAUD
    dialect: str = "thesis"
    timeout: float = DEFAULT_TIMEOUT
    retries: int = DEFAULT_RETRIES
    thresholds: p.Thresholds | None = None
    baseline: tuple[int, int] | None = None
    on_frame: Callable[[object], None] | None = None
    adaptive_timeout: bool = True
    _ser: serial.SerialBase | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.dialect not in p.DIALECTS:
            raise InputError(f"unknown dialect {self.dialect!r} (thesis or mrs)")
        if self.timeout <= 0 or self.retries < 0:
            raise InputError("timeout must be positive and retries not negative")
        self._decoder = p.Decoder(self.dialect, "host")
        self.attached: p.AttachedState | None = None
        self.hall: p.HallValues | None = None
        self.mrs: p.MrsStatus | None = None
        self._holding = False  # mrs: the computer-side decision
        self.attempts = 0
        self.failed_attempts = 0
        # The reply timeout of each request kind, from the measured round trips (rtt.py); `timeout` is its
        # initial and largest value.
        self.timer = ReplyTimer(self.timeout, adaptive=self.adaptive_timeout)
        # How damaged the gripper's bytes arrive (line.py): a silence on a noisy line is a loss, not a slow reply.
        self.line = LineQuality()
        # Frames sent whose reply never came, and when: a reply to a frame sent again may answer the earlier
        # copy, so it gives no round-trip sample (Karn's rule).
        self._unanswered: dict[bytes, float] = {}
        self._heard_damage = False  # damaged bytes arrived during the last _read_frames
        self.heard_since_last_attempt = False
        self.last_heard = time.monotonic()
        self._ser = open_port(self.port, self.baud)

    def close(self) -> None:
        if self._ser is not None:
            try:
                self._ser.close()
            except (OSError, serial.SerialException, termios.error):
                pass
            self._ser = None

    def __enter__(self) -> Gripper:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------------------------------ transport
    def _write(self, data: bytes) -> None:
        if self._ser is None:
            raise DeviceError("port is closed")
        try:
            self._ser.write(data)
            self._ser.flush()
        except (OSError, serial.SerialException, termios.error) as err:
            raise PortGone(f"port {self.port} vanished or failed while writing (unplugged? {_reason(err)})") from None

    def _read_frames(self, deadline: float, give_up_on_garbage: bool = False) -> Iterator[object]:
        """Typed messages as they arrive until ``deadline``. With ``give_up_on_garbage`` (an attempt of a
        request) it returns early once damaged bytes arrived and the line went quiet after them, at least a
        quarter of the wait after the start: the answer was most likely among the damaged bytes."""
        start = last_byte = time.monotonic()
        wait = deadline - start
        # Half the wait at most, so that a frame held back behind damaged bytes is freed within the attempt
        # (the adaptive wait is >= 10 ms, so the gap >= 5 ms; a whole frame at 115200 baud takes <= 3.3 ms).
        gap = min(IDLE_GAP, wait / 2)
        discarded0 = self._decoder.discarded
        self._heard_damage = False
        ser = self._ser
        if ser is None:
            raise DeviceError("port is closed")
        while True:
            now = time.monotonic()
            self._heard_damage = self._decoder.discarded > discarded0
            if now >= deadline:
                return
            # Never past the deadline (to the ms: setting the timeout reconfigures the port, so only when it changes).
            wait_now = max(0.001, round(min(gap, deadline - now), 3))
            try:
                if ser.timeout != wait_now:
                    ser.timeout = wait_now
                # every pyserial port class has in_waiting; the stubs declare it on Serial only
                chunk = ser.read(max(1, ser.in_waiting))  # type: ignore[attr-defined]
            except (OSError, serial.SerialException, termios.error) as err:
                raise PortGone(
                    f"port {self.port} vanished or failed while reading (unplugged? {_reason(err)})"
                ) from None
            now = time.monotonic()
            if chunk:
                self.heard_since_last_attempt = True
                self.last_heard = last_byte = now
                frames = self._decoder.feed(chunk)
                self._note_line()
            elif self._decoder.pending and now - last_byte >= gap:
                frames = self._decoder.flush()
                self._note_line()
            else:
                frames = []
                if (
                    give_up_on_garbage
                    and self._decoder.discarded > discarded0
                    and now - last_byte >= gap
                    and now - start >= wait / 4
                ):
                    return
            for frame in frames:
                msg = p.parse(frame, self.dialect)
                if msg is None:
                    continue
                self._note(msg)
                yield msg

    def _note_line(self) -> None:
        d = self._decoder
        self.line.note(d.accepted, d.discarded, d.frames)

    def _note(self, msg: object) -> None:
        if isinstance(msg, p.AttachedState):
            self.attached = msg
        elif isinstance(msg, p.HallValues):
            self.hall = msg
        elif isinstance(msg, p.MrsStatus):
            if self.mrs is not None and msg.gripper_on and not self.mrs.gripper_on:
                self.baseline = (msg.hall1, msg.hall2)  # switched on while we watched
            if not msg.gripper_on:
                self._holding = False
            elif self.thresholds is not None:
                self._holding = p.attach_decision(
                    self._holding, True, (msg.hall1, msg.hall2), self.baseline, self.thresholds
                )[0]
            self.mrs = msg
        if self.on_frame is not None:
            self.on_frame(msg)

    def request(self, frame: bytes, confirm: Callable[[object], T | Wrong | None], what: str) -> T:
        """Send ``frame`` until a received message makes ``confirm`` return something other than None.

        Each attempt waits the reply timeout of the frame's kind (its code; see rtt.py). A confirmation of a
        frame sent once is a round-trip sample; one of a frame sent again (by this call or an earlier one that
        got no answer) is not (Karn's rule). An attempt that waited its whole timeout in silence backs the
        timeout off; one that heard damaged bytes (the answer may have come, damaged) or a wrong answer does not,
        nor does one on a line so damaged that the silence is most likely a lost frame (line.py)."""
        if self._ser is None:
            raise DeviceError("port is closed")
        kind = (self.dialect, frame[2])
        now = time.monotonic()
        horizon = 2 * self.timer.maximum  # a reply later than this after its frame no longer counts as one
        self._unanswered = {f: t for f, t in self._unanswered.items() if now - t < horizon}
        resent = frame in self._unanswered
        exposure = len(frame) + p.reply_length(frame, self.dialect)  # bytes on the wire, both ways
        sent = now
        wrong: Wrong | None = None
        for _attempt in range(self.retries + 1):
            self.attempts += 1
            self.heard_since_last_attempt = False
            lossy = self.line.silence_is_loss(exposure)
            wait = self.timer.timeout(kind, lossy)
            sent = time.monotonic()
            self._write(frame)
            answered = False
            for msg in self._read_frames(sent + wait, give_up_on_garbage=True):
                result = confirm(msg)
                if isinstance(result, Wrong):
                    wrong = result  # an answer to this request, but not the one asked for: try again now
                    answered = True
                    break
                if result is not None:
                    self._unanswered.pop(frame, None)
                    if resent:
                        self.timer.answered_resent(kind, time.monotonic() - sent)
                    else:
                        self.timer.measured(kind, time.monotonic() - sent)
                    return result
            self.failed_attempts += 1
            self._unanswered[frame] = sent
            resent = True
            if not answered and not self._heard_damage and not lossy:
                self.timer.timed_out(kind)
        if wrong is not None:
            raise WrongAnswer(f"the gripper on {self.port} answers {what} wrongly: {wrong.detail}")
        raise DeviceError(
            f"no confirmed answer from the gripper on {self.port} to {what} after "
            f"{self.retries + 1} attempts (up to {self.timeout:g} s each)"
        )

    def wait_for(self, confirm: Callable[[object], T | None], what: str, wait: float | None = None) -> T:
        """Wait for an unsolicited message (the 10 Hz stream) that ``confirm`` accepts."""
        wait = max(STREAM_WAIT, self.timeout * (self.retries + 1)) if wait is None else wait
        for msg in self._read_frames(time.monotonic() + wait):
            result = confirm(msg)
            if result is not None:
                return result
        raise DeviceError(
            f"the gripper on {self.port} sent no {what} within {wait:g} s (wrong port, baud rate or dialect?)"
        )

    def _need_thesis(self, what: str) -> None:
        if self.dialect != "thesis":
            raise InputError(
                f"{what} is not available in the mrs dialect (the MBZIRC gripper has no "
                f"{'EEPROM' if 'EEPROM' in what or 'flash' in what or 'dump' in what else 'such command'})"
            )

    # ------------------------------------------------------------------------------------------ commands
    def switch(self, on: bool) -> p.AttachedState | p.MrsStatus:
        """Switch the magnets on or off, confirmed by a state showing it (no status query afterwards: for a
        caller that watches the stream itself). Returns the confirming AttachedState (thesis) or MrsStatus."""
        if self.dialect == "mrs":
            return self.request(
                p.mrs_request(p.MRS_ON_CALIBRATE if on else p.MRS_OFF),
                lambda m: m if isinstance(m, p.MrsStatus) and m.gripper_on == on else None,
                f"switching {'on' if on else 'off'}",
            )
        return self.request(
            p.power_request(on),
            lambda m: m if isinstance(m, p.AttachedState) and m.gripper_on == on else None,
            f"switching {'on' if on else 'off'}",
        )

    def set_power(self, on: bool) -> Status:
        """Switch the magnets on or off; confirmed by a status showing the new state."""
        self.switch(on)
        if self.dialect == "mrs" and on:
            first = self.wait_for(lambda m: m if isinstance(m, p.MrsStatus) and m.gripper_on else None, "status")
            self.baseline = (first.hall1, first.hall2)
        return self.status()

    def lock_joint(self, locked: bool) -> p.AttachedState:
        """Lock or free the joint, confirmed by a state showing it (no status query afterwards: for a caller that
        watches the stream itself, as `switch`). Returns the confirming AttachedState."""
        self._need_thesis("joint")
        return self.request(
            p.joint_request(locked),
            lambda m: m if isinstance(m, p.AttachedState) and m.joint_locked == locked else None,
            f"{'locking' if locked else 'freeing'} the joint",
        )

    def set_joint(self, locked: bool) -> Status:
        self.lock_joint(locked)
        return self.status()

    def get_thresholds(self) -> p.Thresholds:
        if self.dialect == "mrs":
            if self.thresholds is None:
                raise DeviceError(
                    "no computer-side thresholds set for the mrs dialect yet "
                    "(`dualcarry gripper set-thresholds --dialect mrs ...`)"
                )
            return self.thresholds
        return self.request(
            p.thresholds_request(), lambda m: m if isinstance(m, p.Thresholds) else None, "a thresholds query"
        )

    def set_thresholds(self, thresholds: p.Thresholds) -> p.Thresholds:
        """Store thresholds on the gripper; confirmed by the threshold values it answers with."""
        validate_thresholds(thresholds)
        if self.dialect == "mrs":
            self.thresholds = thresholds
            return thresholds

        def confirm(m: object) -> p.Thresholds | Wrong | None:
            if not isinstance(m, p.Thresholds):
                return None
            return m if m == thresholds else Wrong(f"it keeps on={m.on} off={m.off} relative={m.relative}")

        return self.request(p.thresholds_request(thresholds), confirm, "setting the thresholds")

    def status(self) -> Status:
        if self.dialect == "mrs":
            m = self.wait_for(lambda m: m if isinstance(m, p.MrsStatus) else None, "status")
            holding = m.gripping_object if self.thresholds is None else self._holding
            sees = (False, False)
            if self.thresholds is not None and self.baseline is not None and m.gripper_on:
                relative, base = self.thresholds.relative, self.baseline
                sees = (abs(m.hall1 - base[0]) >= relative, abs(m.hall2 - base[1]) >= relative)
            return Status(m.gripper_on, holding, sees[0], sees[1], None, m.hall1, m.hall2, self.thresholds, "mrs")
        thresholds = self.get_thresholds()
        self.attached = self.hall = None
        self.wait_for(
            lambda m: True if self.attached is not None and self.hall is not None else None,
            "attached state and Hall values",
        )
        a, h = self.attached, self.hall
        assert a is not None and h is not None  # what wait_for waited for
        return Status(
            a.gripper_on, a.holding, a.magnet1, a.magnet2, a.joint_locked, h.hall1, h.hall2, thresholds, "thesis"
        )

    def eeprom_read(self, addr: int, count: int) -> bytes:
        """Read ``count`` bytes from ``addr`` in frames of up to 32 bytes."""
        self._need_thesis("EEPROM read")
        check_range(addr, count)
        out = bytearray()
        while len(out) < count:
            n = min(p.MAX_CHUNK, count - len(out))
            out += self._read_chunk(addr + len(out), n)
        return bytes(out)

    def _read_chunk(self, addr: int, n: int) -> bytes:
        return self.request(
            p.eeprom_read_request(addr, n),
            lambda m: m.data if isinstance(m, p.EepromData) and m.addr == addr and len(m.data) == n else None,
            f"reading EEPROM 0x{addr:04X}+{n}",
        )

    def _write_chunk(self, addr: int, data: bytes) -> None:
        def confirm(m: object) -> bool | Wrong | None:
            if not isinstance(m, p.EepromData) or m.addr != addr or len(m.data) != len(data):
                return None
            if m.data == data:
                return True
            bad = [addr + i for i, (a, b) in enumerate(zip(m.data, data)) if a != b]
            return Wrong(
                f"0x{bad[0]:04X} reads back 0x{m.data[bad[0] - addr]:02X} after writing "
                f"0x{data[bad[0] - addr]:02X} ({len(bad)} byte(s) differ)"
            )

        self.request(p.eeprom_write_request(addr, data), confirm, f"writing EEPROM 0x{addr:04X}+{len(data)}")

    def check_threshold_write(self, changes: Mapping[int, int]) -> None:
        """InputError (exit 2) when writing ``changes`` would leave invalid thresholds; reads the six bytes at
        0x0010 first when the write covers only some of them."""
        touched = sum(a in changes for a in THRESHOLD_AREA)
        if not touched:
            return
        whole = touched == len(THRESHOLD_AREA)
        current = None if whole else self.eeprom_read(THRESHOLD_AREA.start, len(THRESHOLD_AREA))
        problem = threshold_write_problem(changes, current)
        if problem is not None:
            raise InputError(problem)

    def eeprom_write(self, addr: int, data: bytes, *, force: bool = False) -> None:
        """Write ``data`` at ``addr`` in frames of up to 32 bytes, each confirmed by its read-back reply. A write
        that would leave invalid thresholds at 0x0010 is refused (InputError) unless ``force``."""
        self._need_thesis("EEPROM write")
        check_range(addr, len(data))
        if not force:
            self.check_threshold_write({addr + i: b for i, b in enumerate(data)})
        for off in range(0, len(data), p.MAX_CHUNK):
            self._write_chunk(addr + off, data[off : off + p.MAX_CHUNK])

    def dump(self) -> bytes:
        self._need_thesis("dump")
        return self.eeprom_read(0, p.EEPROM_SIZE)

    def samples(self, duration: float | None = None, count: int | None = None) -> Iterator[Sample]:
        """The status stream: one Sample per Hall values frame (thesis) or status frame (mrs), until
        ``duration`` seconds or ``count`` samples (None: forever)."""
        t0 = time.monotonic()
        end = float("inf") if duration is None else t0 + duration
        n = 0
        last = t0
        while count is None or n < count:
            now = time.monotonic()
            if now >= end:
                return
            if now - last > max(STREAM_WAIT, self.timeout * (self.retries + 1)):
                raise DeviceError(f"the gripper on {self.port} sends no status (wrong port, baud rate or dialect?)")
            for msg in self._read_frames(min(end, now + 0.1)):
                sample = None
                if isinstance(msg, p.HallValues) and self.attached is not None:
                    a = self.attached
                    sample = Sample(
                        time.monotonic() - t0, a.gripper_on, a.holding, msg.hall1, msg.hall2, a.magnet1, a.magnet2
                    )
                elif isinstance(msg, p.MrsStatus):
                    holding = msg.gripping_object if self.thresholds is None else self._holding
                    sample = Sample(time.monotonic() - t0, msg.gripper_on, holding, msg.hall1, msg.hall2)
                if sample is not None:
                    n += 1
                    last = time.monotonic()
                    yield sample
                    if count is not None and n >= count:
                        return


def threshold_problem(t: p.Thresholds) -> str | None:
    """Why ``t`` cannot work as SPEC §4's attached decision, or None when it can: each a u16, ``relative`` at
    least 1 (0 would have every magnet "see" the object always, so the gripper never lets go), ``on < off``."""
    for name in ("on", "off", "relative"):
        v = getattr(t, name)
        if not isinstance(v, int) or not 0 <= v <= 0xFFFF:
            return f"threshold {name}={v} is not a u16 (0 to 65535)"
    if t.relative < 1:
        return "threshold relative=0 makes every magnet see the object always (the gripper would never let go)"
    if not t.on < t.off:
        return f"threshold on={t.on} must be below off={t.off} (on < off gives the hysteresis)"
    return None


def validate_thresholds(t: p.Thresholds) -> None:
    problem = threshold_problem(t)
    if problem is not None:
        raise InputError(problem)


THRESHOLD_AREA = range(p.THRESHOLDS_ADDR, p.THRESHOLDS_ADDR + 6)


def threshold_write_problem(changes: Mapping[int, int], current: bytes | None) -> str | None:
    """Why writing ``changes`` (address -> byte) would leave invalid thresholds at 0x0010, or None. ``current``
    is what the six bytes there hold now; None when unknown, then only a write covering all six is judged."""
    touched = [a for a in THRESHOLD_AREA if a in changes]
    if not touched:
        return None
    if current is None and len(touched) < len(THRESHOLD_AREA):
        return None
    area = bytes(changes.get(a, current[i] if current else 0) for i, a in enumerate(THRESHOLD_AREA))
    problem = threshold_problem(p.Thresholds.unpack(area))
    if problem is None:
        return None
    return (
        f"this write would leave the thresholds at 0x{p.THRESHOLDS_ADDR:04X} invalid: {problem} "
        f"(bytes {area.hex(' ')}; --force writes it anyway)"
    )


def check_range(addr: int, count: int) -> None:
    if count < 1:
        raise InputError("count must be at least 1")
    if addr < 0 or addr + count > p.EEPROM_SIZE:
        raise InputError(f"EEPROM range 0x{addr:04X}+{count} is outside 0x0000-0x{p.EEPROM_SIZE - 1:04X}")
