"""Flashing an image into the gripper's EEPROM, every byte written, confirmed and verified by a read.

1. Write pass: frames confirmed by the read-back the gripper answers a write with. Their size follows the
   line's damage rate (ChunkSizer: 32 bytes on a clean line, about 10 at 5 % byte damage, back up when it is
   clean again); a range that cannot be confirmed within its attempts is skipped.
2. Verify pass: the whole image is read back (frames sized the same way, for reads) and compared.
3. Bytes that read back wrong or could not be read are written again, and the whole image verified again (up to
   ``rounds`` rounds): success is every byte read back equal after the last write.

Every EEPROM data frame the gripper sends counts, not only the reply to the request in flight (`_Seen`): a late
reply, or one to a frame of another size, confirms the bytes it shows, so only bytes never confirmed are sent
again.

Success means every byte of the image read back equal. Otherwise the report names the verified ranges and the
ones that are not; a port that vanishes stops the flash at once with the same report.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any, TypeVar

from . import protocol as p
from .device import DeviceError, Gripper, PortGone, Wrong, WrongAnswer, check_range
from .image import Image

T = TypeVar("T")


def ranges(addrs: Iterable[int]) -> list[tuple[int, int]]:
    """Sorted addresses as inclusive (first, last) ranges."""
    out: list[list[int]] = []
    for a in sorted(addrs):
        if out and a == out[-1][1] + 1:
            out[-1][1] = a
        else:
            out.append([a, a])
    return [(a, b) for a, b in out]


def format_ranges(rs: list[tuple[int, int]]) -> str:
    return ", ".join(f"0x{a:04X}-0x{b:04X}" for a, b in rs) or "none"


@dataclass
class FlashReport:
    size: int
    verified: list[tuple[int, int]] = field(default_factory=list)
    unverified: list[tuple[int, int]] = field(default_factory=list)
    written: list[tuple[int, int]] = field(default_factory=list)  # write confirmed by its read-back reply
    attempts: int = 0
    failed_attempts: int = 0
    elapsed: float = 0.0
    verify_only: bool = False
    error: str | None = None

    @property
    def ok(self) -> bool:
        return not self.unverified and self.error is None

    def as_dict(self) -> dict[str, Any]:
        def fmt(rs: list[tuple[int, int]]) -> list[list[str]]:
            return [[f"0x{a:04X}", f"0x{b:04X}"] for a, b in rs]

        return {
            "ok": self.ok,
            "size": self.size,
            "verify_only": self.verify_only,
            "verified": fmt(self.verified),
            "unverified": fmt(self.unverified),
            "written_confirmed": fmt(self.written),
            "attempts": self.attempts,
            "failed_attempts": self.failed_attempts,
            "elapsed": round(self.elapsed, 3),
            "error": self.error,
        }

    def summary(self) -> str:
        if self.ok:
            what = "verified" if self.verify_only else "written and verified"
            return f"{self.size} bytes {what}: {format_ranges(self.verified)}"
        parts = []
        if not self.verify_only:
            parts.append(f"written and confirmed by the write's read-back: {format_ranges(self.written)}")
        parts.append(f"verified by reading: {format_ranges(self.verified)}")
        parts.append(f"NOT verified: {format_ranges(self.unverified)}")
        text = "; ".join(parts)
        return f"{self.error}; {text}" if self.error else text


class FlashFailed(DeviceError):
    def __init__(self, message: str, report: FlashReport):
        super().__init__(message)
        self.report = report


#: A chunk is given up when failing that many times in a row is less likely than this on the measured line.
GIVE_UP = 1e-6
#: ... but never after more attempts in a row than this (a line that loses everything is stopped by the silence).
MAX_MISSES = 400


def write_exposure(n: int) -> int:
    """Bytes on the wire of an EEPROM write of ``n`` bytes: the request and its read-back reply, n + 6 each."""
    return 2 * n + 12


def read_exposure(n: int) -> int:
    """Bytes on the wire of an EEPROM read of ``n`` bytes: a 7-byte request and an (n + 6)-byte reply."""
    return n + 13


class ChunkSizer:
    """Chooses the frame size on a noisy line. From the recent attempts (size, success) it estimates the
    per-byte damage rate r by maximum likelihood (an attempt of n data bytes exposes ``exposure(n)`` bytes on
    the wire: `write_exposure` or `read_exposure`) and picks the n from 1 to 32 that confirms the most bytes per
    attempt, n·(1-r)^exposure(n): about 10 for writes and 20 for reads at 5 %. After a run of successes it
    doubles, up to 32."""

    GRID = [10 ** (-4 + 3.5 * k / 48) for k in range(49)]  # 1e-4 .. ~0.3

    def __init__(self, window: int = 24, adaptive: bool = True, exposure: Callable[[int], int] = write_exposure):
        self.rate = 0.0  # the damage rate estimated from the history
        self.window = window
        self.adaptive = adaptive
        self.exposure = exposure
        self.history: list[tuple[int, bool]] = []
        self.size = p.MAX_CHUNK

    def record(self, n: int, ok: bool) -> None:
        if not self.adaptive:
            return
        self.history.append((n, ok))
        del self.history[: -self.window]
        if all(ok for _, ok in self.history):
            self.size = min(p.MAX_CHUNK, self.size * 2)
            return
        best_r, best_ll = self.GRID[0], -math.inf
        for r in self.GRID:
            ll = 0.0
            for size, good in self.history:
                survive = (1.0 - r) ** self.exposure(size)
                ll += math.log(survive) if good else math.log(max(1e-12, 1.0 - survive))
            if ll > best_ll:
                best_r, best_ll = r, ll
        self.rate = best_r
        self.size = max(range(1, p.MAX_CHUNK + 1), key=lambda n: n * (1.0 - best_r) ** self.exposure(n))

    def misses_allowed(self, n: int, floor: int) -> int:
        """Attempts in a row a chunk of ``n`` bytes may fail before it is given up (left for the next round): at
        least ``floor``, and as many as make a run of failures that long less likely than `GIVE_UP` on this line
        (an attempt succeeds with probability (1-r)^exposure(n)): on a clean line ``floor``, at 5 % byte damage
        about 65 for a read of 20 bytes, whose attempts succeed one time in five."""
        survive = (1.0 - self.rate) ** self.exposure(n)
        if survive >= 1.0:
            return floor
        if survive <= 0.0:
            return MAX_MISSES
        return min(MAX_MISSES, max(floor, math.ceil(math.log(GIVE_UP) / math.log1p(-survive))))


class _Seen:
    """What the gripper's EEPROM data frames (0x02) show of its EEPROM, from every such frame that arrives: the
    reply to the request being waited for, a late reply to an earlier one (of another frame size too), a write's
    read-back or a read. A byte the gripper reports holding is confirmed, whichever request made it report it, so
    a range is sent again only while some byte of it has not been reported. Installed as the client's
    ``on_frame`` for the transfer."""

    def __init__(self, gripper: Gripper):
        self.gripper = gripper
        self.bytes: dict[int, int] = {}
        self._chained = gripper.on_frame

    def __call__(self, msg: object) -> None:
        if isinstance(msg, p.EepromData):
            for i, b in enumerate(msg.data):
                self.bytes[msg.addr + i] = b
        if self._chained is not None:
            self._chained(msg)

    def __enter__(self) -> _Seen:
        self.gripper.on_frame = self
        return self

    def __exit__(self, *exc: object) -> None:
        self.gripper.on_frame = self._chained


def _walk(
    addrs: list[int],
    attempt: Callable[[int, int], bool],
    done: Callable[[int], bool],
    sizer: ChunkSizer,
    budget: int,
    progress: Callable[[int], None] | None,
) -> set[int]:
    """Walk ``addrs`` (sorted) in chunks of consecutive addresses not yet ``done``, sized by ``sizer``;
    ``attempt(addr, n)`` sends one request for them and says whether the gripper answered it wrongly (a write that
    reads back different: the line worked, the cell did not). A chunk succeeds when all its addresses are done
    after the attempt (by its own reply or any other). Returns the addresses whose chunk was given up: ``budget``
    wrong answers, or more lost attempts in a row than the line explains (`ChunkSizer.misses_allowed`): skipped,
    for the next round."""
    failed: set[int] = set()
    i, misses, wrongs, passed = 0, 0, 0, 0  # passed: done addresses walked over since progress was last told

    def tell() -> None:
        nonlocal passed
        if progress and passed:
            progress(passed)
        passed = 0

    while i < len(addrs):
        if done(addrs[i]):
            passed += 1
            i += 1
            continue
        tell()
        n = 1
        while n < sizer.size and i + n < len(addrs) and addrs[i + n] == addrs[i] + n and not done(addrs[i + n]):
            n += 1
        wrong = attempt(addrs[i], n)
        ok = all(done(a) for a in range(addrs[i], addrs[i] + n))
        if ok:
            sizer.record(n, True)
            misses = wrongs = 0
            continue  # the loop above counts the chunk's bytes as they are found done
        if wrong:
            wrongs += 1  # not the line's doing: the sizer is not told
        else:
            sizer.record(n, False)
            misses += 1
        if wrongs >= budget or misses >= sizer.misses_allowed(n, budget):
            failed.update(a for a in range(addrs[i], addrs[i] + n) if not done(a))
            passed += n
            i += n
            misses = wrongs = 0
    tell()
    return failed


def _one_attempt(gripper: Gripper) -> Callable[[Callable[[], T]], T | None | WrongAnswer]:
    """A function running one attempt of a request (None on no answer, the WrongAnswer on a wrong one), which
    aborts with DeviceError when the gripper sent no byte at all for a while (it is gone, not just noisy)."""
    silence = max(1.0, gripper.timeout * (gripper.retries + 1))

    def single(request_fn: Callable[[], T]) -> T | None | WrongAnswer:
        saved = gripper.retries
        gripper.retries = 0
        try:
            return request_fn()
        except PortGone:
            raise
        except WrongAnswer as err:
            return err
        except DeviceError:
            if time.monotonic() - gripper.last_heard > silence:
                raise DeviceError(f"the gripper on {gripper.port} stopped sending anything for {silence:g} s") from None
            return None
        finally:
            gripper.retries = saved

    return single


def _read_pass(
    gripper: Gripper,
    addrs: list[int],
    seen: _Seen,
    budget: int,
    progress: Callable[[int], None] | None,
    adaptive: bool = True,
) -> set[int]:
    """Read every address of ``addrs`` into ``seen`` (cleared first); returns those that could not be read."""
    single = _one_attempt(gripper)
    seen.bytes.clear()

    def attempt(addr: int, n: int) -> bool:
        single(
            lambda: gripper.request(
                p.eeprom_read_request(addr, n),
                lambda m: True if all(a in seen.bytes for a in range(addr, addr + n)) else None,
                f"reading EEPROM 0x{addr:04X}+{n}",
            )
        )
        return False

    sizer = ChunkSizer(adaptive=adaptive, exposure=read_exposure)
    return _walk(addrs, attempt, lambda a: a in seen.bytes, sizer, budget, progress)


def read_eeprom(
    gripper: Gripper, addr: int = 0, count: int = p.EEPROM_SIZE, progress: Callable[[int, int, str], None] | None = None
) -> bytes:
    """Read a range with frames sized to the line's noise (see ChunkSizer); DeviceError names what could not
    be read."""
    gripper._need_thesis("EEPROM read")
    check_range(addr, count)
    budget = max(6, 3 * (gripper.retries + 1))
    done = [0]

    def step(n: int) -> None:
        done[0] += n
        if progress:
            progress(done[0], count, "read")

    with _Seen(gripper) as seen:
        missing = _read_pass(gripper, list(range(addr, addr + count)), seen, budget, step)
        got = dict(seen.bytes)
    if missing:
        raise DeviceError(f"could not read EEPROM {format_ranges(ranges(missing))} from {gripper.port}")
    return bytes(got[a] for a in range(addr, addr + count))


def flash(
    gripper: Gripper,
    image: Image,
    *,
    verify_only: bool = False,
    rounds: int = 3,
    progress: Callable[[int, int, str], None] | None = None,
    adaptive: bool = True,
    force: bool = False,
) -> FlashReport:
    """Write (unless ``verify_only``) and verify ``image``; raises FlashFailed (exit 1) unless every byte of
    the image reads back equal. ``progress(done, total, phase)`` is called as bytes are handled.
    ``adaptive=False`` keeps every frame at 32 bytes (the benchmark's baseline). An image that would leave
    invalid thresholds at 0x0010 is refused before anything is written (InputError) unless ``force``."""
    want = image.byte_map()
    if not verify_only and not force:
        gripper.check_threshold_write(want)
    report = FlashReport(size=len(want), verify_only=verify_only)
    t0 = time.monotonic()
    verified: set[int] = set()
    confirmed: set[int] = set()
    budget = max(6, 3 * (gripper.retries + 1))
    attempts0, failed0 = gripper.attempts, gripper.failed_attempts
    single = _one_attempt(gripper)

    def stepper(phase: str, total: int) -> Callable[[int], None]:
        done = [0]

        def step(n: int) -> None:
            done[0] += n
            if progress:
                progress(done[0], total, phase)

        return step

    def write_pass(todo: list[int], seen: _Seen, step: Callable[[int], None]) -> None:
        seen.bytes.clear()

        def written(a: int) -> bool:
            return seen.bytes.get(a) == want[a]

        def attempt(addr: int, n: int) -> bool:
            data = bytes(want[addr + i] for i in range(n))

            def confirm(m: object) -> bool | Wrong | None:
                if all(written(a) for a in range(addr, addr + n)):
                    return True
                if isinstance(m, p.EepromData) and m.addr == addr and len(m.data) == n:
                    bad = [addr + i for i, (a, b) in enumerate(zip(m.data, data)) if a != b]
                    return Wrong(
                        f"0x{bad[0]:04X} reads back 0x{m.data[bad[0] - addr]:02X} after writing "
                        f"0x{data[bad[0] - addr]:02X} ({len(bad)} byte(s) differ)"
                    )
                return None

            answer = single(
                lambda: gripper.request(p.eeprom_write_request(addr, data), confirm, f"writing EEPROM 0x{addr:04X}+{n}")
            )
            return isinstance(answer, WrongAnswer)

        _walk(todo, attempt, written, ChunkSizer(adaptive=adaptive, exposure=write_exposure), budget, step)
        confirmed.update(a for a in todo if written(a))

    try:
        with _Seen(gripper) as seen:
            todo = sorted(want)
            for rnd in range(rounds):
                if not verify_only:
                    write_pass(todo, seen, stepper("write" if rnd == 0 else f"rewrite {rnd}", len(todo)))
                # The whole image, after every write round: a write the gripper decoded out of damaged bytes (the
                # one-byte checksum passes about one in 256 damaged frames) may have changed a byte verified before.
                step = stepper("verify" if rnd == 0 else f"verify {rnd}", len(want))
                _read_pass(gripper, sorted(want), seen, budget, step, adaptive)
                verified = {a for a in want if seen.bytes.get(a) == want[a]}
                todo = sorted(set(want) - verified)
                if not todo or verify_only:
                    break
    except DeviceError as err:
        report.error = str(err)
    report.verified = ranges(verified)
    report.unverified = ranges(set(want) - verified)
    report.written = ranges(confirmed)
    report.attempts = gripper.attempts - attempts0
    report.failed_attempts = gripper.failed_attempts - failed0
    report.elapsed = time.monotonic() - t0
    if not report.ok:
        head = "verify failed" if verify_only else "flash failed"
        raise FlashFailed(f"{head}: {report.summary()}", report)
    return report
