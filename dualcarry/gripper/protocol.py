"""The gripper's serial protocol (SPEC §4): frame encoder, incremental decoder and typed messages.

Two dialects share one checksum (the sum of every byte before it, modulo 256):

- ``thesis``: ``[dir][len][code][data...][cs]`` with ``len = 1 + len(data) + 1`` (code, data and checksum);
  ``dir`` is 0x61 ('a') towards the gripper and 0x62 ('b') from it.
- ``mrs``: ``[0x62][len][id][data...][cs]`` with ``len = 1 + len(data)`` (id and data, not the checksum);
  receivers accept 0x61 as the start byte too.

The decoder is told which side it listens on (``role="host"`` decodes what a gripper sends, ``role="device"``
what a computer sends). It only accepts frames whose code is known for that side and whose data length fits
that code, so random bytes seldom pass for a frame, and it never consumes the bytes of a candidate that fails:
after garbage, a bad checksum or a torn frame it resumes one byte after the bogus start byte.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from typing import Any

TO_GRIPPER = 0x61
FROM_GRIPPER = 0x62

DIALECTS = ("thesis", "mrs")

# thesis codes towards the gripper
CMD_POWER = 0x01
CMD_EEPROM_WRITE = 0x02
CMD_EEPROM_READ = 0x03
CMD_JOINT = 0x04
CMD_THRESHOLDS = 0x05
# thesis codes from the gripper
MSG_ATTACHED = 0x01
MSG_EEPROM = 0x02
MSG_HALL = 0x03
MSG_THRESHOLDS = 0x04
# mrs ids
MRS_ON_CALIBRATE = 0x40
MRS_OFF = 0x41
MRS_ON_NO_CALIBRATION = 0x42
MRS_STATUS = 0x43

EEPROM_SIZE = 1024
THRESHOLDS_ADDR = 0x0010
MAX_CHUNK = 32

# data lengths each code may carry: (min, max) or a set of allowed lengths
_LENGTHS = {
    ("thesis", "host"): {
        MSG_ATTACHED: {1},
        MSG_EEPROM: set(range(3, 3 + MAX_CHUNK)),
        MSG_HALL: {4},
        MSG_THRESHOLDS: {6},
    },
    ("thesis", "device"): {
        CMD_POWER: {1},
        CMD_EEPROM_WRITE: set(range(3, 3 + MAX_CHUNK)),
        CMD_EEPROM_READ: {3},
        CMD_JOINT: {1},
        CMD_THRESHOLDS: {0, 6},
    },
    ("mrs", "host"): {MRS_STATUS: {6}},
    ("mrs", "device"): {MRS_ON_CALIBRATE: {0}, MRS_OFF: {0}, MRS_ON_NO_CALIBRATION: {0}},
}


def checksum(data: bytes | bytearray) -> int:
    """Sum of the bytes modulo 256."""
    return sum(data) & 0xFF


@dataclass(frozen=True)
class Frame:
    """One decoded frame: its start byte, code (message id) and data bytes."""

    start: int
    code: int
    data: bytes = b""


def encode(code: int, data: bytes = b"", *, dialect: str = "thesis", start: int | None = None) -> bytes:
    """The bytes of one frame. ``start`` defaults to 0x61 (thesis, towards the gripper) or 0x62 (mrs)."""
    data = bytes(data)
    if dialect == "thesis":
        start = TO_GRIPPER if start is None else start
        length = 1 + len(data) + 1
    elif dialect == "mrs":
        start = FROM_GRIPPER if start is None else start
        length = 1 + len(data)
    else:
        raise ValueError(f"unknown dialect {dialect!r}")
    if length > 0xFF:
        raise ValueError("frame too long")
    body = bytes([start, length, code]) + data
    return body + bytes([checksum(body)])


def encode_frame(frame: Frame, dialect: str = "thesis") -> bytes:
    return encode(frame.code, frame.data, dialect=dialect, start=frame.start)


@dataclass
class Decoder:
    """Incremental decoder: ``feed(chunk)`` returns the complete valid frames found so far, in order.

    ``discarded`` counts the bytes dropped as garbage, ``rejected`` the candidates that failed their checksum,
    ``frames`` the frames returned and ``accepted`` their bytes (what the line's damage is measured against).
    """

    dialect: str = "thesis"
    role: str = "host"
    discarded: int = 0
    rejected: int = 0
    frames: int = 0
    accepted: int = 0
    _buf: bytearray = field(default_factory=bytearray, repr=False)

    def __post_init__(self) -> None:
        if (self.dialect, self.role) not in _LENGTHS:
            raise ValueError(f"unknown dialect/role {self.dialect}/{self.role}")
        self._lengths = _LENGTHS[(self.dialect, self.role)]
        if self.dialect == "thesis":
            self._starts = {FROM_GRIPPER} if self.role == "host" else {TO_GRIPPER}
            self._overhead = 1  # len counts the checksum too
        else:
            self._starts = {TO_GRIPPER, FROM_GRIPPER}
            self._overhead = 0

    def reset(self) -> None:
        self._buf.clear()

    def feed(self, chunk: bytes) -> list[Frame]:
        buf = self._buf
        buf.extend(chunk)
        out: list[Frame] = []
        i = 0
        n = len(buf)
        while i < n:
            if buf[i] not in self._starts:
                i += 1
                self.discarded += 1
                continue
            if i + 1 >= n:
                break  # need the length byte
            data_len = buf[i + 1] - 1 - self._overhead
            if data_len < 0 or data_len > 3 + MAX_CHUNK:
                i += 1
                self.discarded += 1
                continue
            if i + 2 >= n:
                break  # need the code
            allowed = self._lengths.get(buf[i + 2])
            if allowed is None or data_len not in allowed:
                i += 1
                self.discarded += 1
                continue
            end = i + 3 + data_len  # index of the checksum
            if end >= n:
                break  # torn or still arriving: wait, a later failure resumes at i + 1
            if checksum(buf[i:end]) != buf[end]:
                self.rejected += 1
                self.discarded += 1
                i += 1
                continue
            out.append(Frame(buf[i], buf[i + 2], bytes(buf[i + 3 : end])))
            self.frames += 1
            self.accepted += end + 1 - i
            i = end + 1
        del buf[:i]
        return out

    @property
    def pending(self) -> int:
        """Bytes held back as the start of a frame not yet complete."""
        return len(self._buf)

    def flush(self) -> list[Frame]:
        """Call when the line has gone quiet: whatever is pending can only be a torn frame or garbage, so
        drop it byte by byte and return the complete frames that were hiding behind it."""
        out: list[Frame] = []
        while self._buf:
            del self._buf[0]
            self.discarded += 1
            out.extend(self.feed(b""))
        return out


# ---------------------------------------------------------------------------------------------- typed messages


@dataclass(frozen=True)
class AttachedState:
    """Thesis 0x01 from the gripper."""

    flags: int

    @property
    def holding(self) -> bool:
        return bool(self.flags & 0x01)

    @property
    def magnet1(self) -> bool:
        return bool(self.flags & 0x02)

    @property
    def magnet2(self) -> bool:
        return bool(self.flags & 0x04)

    @property
    def gripper_on(self) -> bool:
        return bool(self.flags & 0x08)

    @property
    def joint_locked(self) -> bool:
        return bool(self.flags & 0x10)

    @staticmethod
    def make(
        holding: bool = False,
        magnet1: bool = False,
        magnet2: bool = False,
        gripper_on: bool = False,
        joint_locked: bool = False,
    ) -> AttachedState:
        return AttachedState(
            int(holding) | int(magnet1) << 1 | int(magnet2) << 2 | int(gripper_on) << 3 | int(joint_locked) << 4
        )


@dataclass(frozen=True)
class EepromData:
    """Thesis 0x02 from the gripper: bytes read (or just written) from ``addr``."""

    addr: int
    data: bytes


@dataclass(frozen=True)
class HallValues:
    hall1: int
    hall2: int


@dataclass(frozen=True)
class Thresholds:
    on: int
    off: int
    relative: int

    def pack(self) -> bytes:
        return struct.pack(">HHH", self.on, self.off, self.relative)

    @staticmethod
    def unpack(data: bytes) -> Thresholds:
        return Thresholds(*struct.unpack(">HHH", data))

    def as_dict(self) -> dict[str, int]:
        return {"on": self.on, "off": self.off, "relative": self.relative}


@dataclass(frozen=True)
class MrsStatus:
    """mrs 0x43: the MBZIRC gripper's status."""

    gripper_on: bool
    gripping_object: bool
    hall1: int
    hall2: int


def parse(frame: Frame, dialect: str = "thesis") -> Any:
    """Typed message of a frame received from the gripper, or None for one the host has no use for."""
    d = frame.data
    if dialect == "mrs":
        if frame.code == MRS_STATUS and len(d) == 6:
            h1, h2 = struct.unpack(">hh", d[2:6])
            return MrsStatus(bool(d[0]), bool(d[1]), h1, h2)
        return None
    if frame.code == MSG_ATTACHED and len(d) == 1:
        return AttachedState(d[0])
    if frame.code == MSG_EEPROM and len(d) >= 3:
        return EepromData(struct.unpack(">H", d[:2])[0], bytes(d[2:]))
    if frame.code == MSG_HALL and len(d) == 4:
        return HallValues(*struct.unpack(">hh", d))
    if frame.code == MSG_THRESHOLDS and len(d) == 6:
        return Thresholds.unpack(d)
    return None


# ------------------------------------------------------------------------------------------ request builders


def reply_length(request: bytes, dialect: str = "thesis") -> int:
    """The bytes of the frame a gripper answers ``request`` (an encoded frame to it) with (SPEC §4): what the
    request puts on the line besides its own bytes. mrs requests are answered by the status stream (8 bytes)."""
    if dialect == "mrs":
        return 8
    code = request[2]
    if code in (CMD_POWER, CMD_JOINT):
        return 5  # attached state
    if code == CMD_EEPROM_WRITE:
        return len(request)  # the bytes written, read back: the same length
    if code == CMD_EEPROM_READ:
        return 6 + request[5]  # addr, count
    return 10  # thresholds


def power_request(on: bool) -> bytes:
    return encode(CMD_POWER, bytes([1 if on else 0]))


def joint_request(locked: bool) -> bytes:
    return encode(CMD_JOINT, bytes([1 if locked else 0]))


def eeprom_write_request(addr: int, data: bytes) -> bytes:
    if not 1 <= len(data) <= MAX_CHUNK:
        raise ValueError("an EEPROM write carries 1 to 32 bytes")
    return encode(CMD_EEPROM_WRITE, struct.pack(">H", addr) + bytes(data))


def eeprom_read_request(addr: int, count: int) -> bytes:
    if not 1 <= count <= MAX_CHUNK:
        raise ValueError("an EEPROM read asks for 1 to 32 bytes")
    return encode(CMD_EEPROM_READ, struct.pack(">HB", addr, count))


def thresholds_request(thresholds: Thresholds | None = None) -> bytes:
    return encode(CMD_THRESHOLDS, b"" if thresholds is None else thresholds.pack())


def mrs_request(command: int) -> bytes:
    return encode(command, b"", dialect="mrs")


def mrs_status_frame(status: MrsStatus) -> bytes:
    data = bytes([int(status.gripper_on), int(status.gripping_object)]) + struct.pack(">hh", status.hall1, status.hall2)
    return encode(MRS_STATUS, data, dialect="mrs")


def attach_decision(
    holding: bool, gripper_on: bool, hall: tuple[int, int], baseline: tuple[int, int] | None, thresholds: Thresholds
) -> tuple[bool, bool, bool]:
    """SPEC §4's attached decision: returns (holding, magnet1 sees, magnet2 sees) after one sample.

    ``baseline`` is the Hall values when the gripper was last switched on (None: unknown, the relative rule is
    not applied). A gripper that is off holds nothing and sees nothing."""
    if not gripper_on:
        return False, False, False
    if baseline is None:
        sees = (False, False)
    else:
        sees = (abs(hall[0] - baseline[0]) >= thresholds.relative, abs(hall[1] - baseline[1]) >= thresholds.relative)
    s = hall[0] + hall[1]
    if not holding:
        holding = s <= thresholds.on or any(sees)
    else:
        holding = not (s >= thresholds.off and not any(sees))
    return holding, sees[0], sees[1]
