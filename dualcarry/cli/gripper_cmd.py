"""`dualcarry gripper ...`: the magnetic gripper over UART (docs/reference.md, "Gripper serial protocol"). Thin:
parse, call dualcarry.gripper, print."""

from __future__ import annotations

import functools
import json
import re
import sys
import time
from collections.abc import Callable
from typing import Any

import click

from ..errors import InputError, JobFailed
from ..fileio import atomic_write, check_output
from ..gripper import device as dev
from ..gripper import flashing, hostconfig, record
from ..gripper import image as img
from ..gripper import ports as portmod
from ..gripper import tune as tunemod
from ..gripper.console import never_stopped_by_the_terminal, run_console
from ..gripper.emulator import KEYS_HELP, Emulator
from ..gripper.protocol import EEPROM_SIZE, Thresholds
from ..signals import TERMINATED_EXIT, SignalGuard, Terminated, stdout_gone
from .options import choice

#: What a device command gets: a function that opens the gripper (after the command checked its arguments).
Connect = Callable[[], dev.Gripper]


def _int(text: str, what: str) -> int:
    try:
        return int(text, 0)
    except ValueError:
        raise InputError(f"{what}: not a number: {text!r} (decimal, or hex like 0x10)") from None


def _open(connect: Connect) -> dev.Gripper:
    """Open the gripper for the running command; it is closed when the command ends."""
    gripper: dev.Gripper = click.get_current_context().with_resource(connect())
    return gripper


def _emit(ctx_json: bool, data: Any, text: str) -> None:
    click.echo(json.dumps(data, sort_keys=True) if ctx_json else text)


def device_options(func: Callable[..., None]) -> Callable[..., None]:
    """--port/--baud/--dialect/--timeout/--retries/--json; the command gets ``connect()``, which opens the
    Gripper (after the command has checked its own arguments)."""

    @click.option(
        "--port",
        "-p",
        default=None,
        metavar="PORT",
        help="Serial device or pyserial URL (socket://, loop://). Default: $DUALCARRY_PORT, else the "
        "one USB serial adapter present.",
    )
    @click.option("--baud", default=dev.DEFAULT_BAUD, show_default=True, type=click.IntRange(min=1))
    @click.option("--dialect", type=choice(["thesis", "mrs"]), default="thesis", show_default=True)
    @click.option(
        "--timeout",
        default=dev.DEFAULT_TIMEOUT,
        show_default=True,
        type=click.FloatRange(min=0.001),
        help="Seconds to wait for a reply at first and at most; the wait then follows the measured round trips "
        "(RFC 6298, see docs/gripper.md).",
    )
    @click.option(
        "--retries",
        default=dev.DEFAULT_RETRIES,
        show_default=True,
        type=click.IntRange(min=0),
        help="Times a request is sent again after no confirmed answer.",
    )
    @click.option("--json", "as_json", is_flag=True, help="Print JSON for scripts.")
    @functools.wraps(func)
    def wrapper(
        port: str | None, baud: int, dialect: str, timeout: float, retries: int, as_json: bool, **kwargs: Any
    ) -> None:
        def connect() -> dev.Gripper:
            found = portmod.find_port(port)
            thresholds = baseline = None
            if dialect == "mrs":
                thresholds = hostconfig.thresholds()
                baseline = hostconfig.baseline(found)
            return dev.Gripper(
                found,
                baud=baud,
                dialect=dialect,
                timeout=timeout,
                retries=retries,
                thresholds=thresholds,
                baseline=baseline,
            )

        func(connect=connect, as_json=as_json, **kwargs)

    return wrapper


def _status_text(s: dev.Status) -> str:

    def yn(b: bool | None) -> str:
        return "yes" if b else "no"

    lines = [
        f"gripper   {'on' if s.gripper_on else 'off'}",
        f"holding   {yn(s.holding)} (magnet 1 sees object: {yn(s.magnet1)}, magnet 2: {yn(s.magnet2)})",
    ]
    if s.joint_locked is not None:
        lines.append(f"joint     {'locked' if s.joint_locked else 'free'}")
    lines.append(f"hall      {s.hall1} {s.hall2} (sum {s.hall1 + s.hall2})")
    t = s.thresholds
    lines.append(
        "thresholds "
        + (
            f"on={t.on} off={t.off} relative={t.relative}"
            if t
            else "none set on this computer (mrs: the gripper's own decision is shown)"
        )
        + (f"  INVALID: {s.thresholds_problem}" if s.thresholds_problem else "")
    )
    return "\n".join(lines)


def _warn_thresholds(t: Thresholds | None) -> None:
    """Invalid thresholds in force (an EEPROM write with --force, a hand-edited file) are said on stderr, so that
    they are seen with --json too."""
    problem = None if t is None else dev.threshold_problem(t)
    if problem is not None:
        click.echo(
            f"warning: the thresholds in force are invalid: {problem}; set valid ones with "
            f"`dualcarry gripper set-thresholds --on N --off N --relative N`",
            err=True,
        )


@click.group("gripper")
def gripper() -> None:
    """Drive the magnetic gripper over UART: status, on/off, joint, thresholds, EEPROM, monitor, and an
    emulated gripper to try it all without hardware. The protocol: `dualcarry docs gripper serial
    protocol`.

    \b
    Example:
      dualcarry gripper emulate &          # prints a device path, e.g. /dev/pts/3
      dualcarry gripper status --port /dev/pts/3
    """


@gripper.command("ports")
@click.option("--json", "as_json", is_flag=True, help="Print JSON for scripts.")
def ports_cmd(as_json: bool) -> None:
    """List serial ports; USB adapters are the auto-detect candidates.

    \b
    Example:
      dualcarry gripper ports
    """
    found = portmod.list_ports()
    if as_json:
        click.echo(json.dumps(found, sort_keys=True))
        return
    if not found:
        click.echo("no serial ports found")
    for p in found:
        mark = "usb" if p["usb"] else "   "
        ids = f" [{p['vid']}:{p['pid']}]" if p["usb"] else ""
        click.echo(f"{mark} {p['device']}  {p['description']}{ids}")


@gripper.command("status")
@device_options
def status_cmd(connect: Connect, as_json: bool) -> None:
    """Show on/off, holding (per magnet), joint, Hall values and thresholds.

    \b
    Example:
      dualcarry gripper status --port /dev/ttyUSB0 --json
    """
    gripper = _open(connect)
    s = gripper.status()
    _emit(as_json, s.as_dict(), _status_text(s))
    if as_json:  # the text marks them INVALID itself
        _warn_thresholds(s.thresholds)


def _power(on: bool) -> Callable[..., None]:
    def cmd(connect: Connect, as_json: bool) -> None:
        gripper = _open(connect)
        s = gripper.set_power(on)
        if gripper.dialect == "mrs" and on and gripper.baseline is not None:
            hostconfig.store(gripper.port, baseline=gripper.baseline)
        _emit(as_json, s.as_dict(), f"gripper switched {'on' if on else 'off'}\n{_status_text(s)}")

    return cmd


gripper.command(
    "on",
    help="Switch the magnets on (mrs: with calibration).\n\n\b\nExample:\n  dualcarry gripper on --port /dev/ttyUSB0",
)(device_options(_power(True)))
gripper.command(
    "off",
    help="Switch the magnets off (the object drops).\n\n\b\nExample:\n  dualcarry gripper off --port /dev/ttyUSB0",
)(device_options(_power(False)))


@gripper.command("joint")
@click.argument("state", type=choice(["lock", "free"]))
@device_options
def joint_cmd(connect: Connect, as_json: bool, state: str) -> None:
    """Lock the joint (single-UAV carrying) or free it (hanging on its string, for two UAVs).

    \b
    Example:
      dualcarry gripper joint free --port /dev/ttyUSB0
    """
    gripper = _open(connect)
    s = gripper.set_joint(state == "lock")
    _emit(as_json, s.as_dict(), f"joint {'locked' if state == 'lock' else 'free'}\n{_status_text(s)}")


def _thr_text(t: Thresholds) -> str:
    return f"on={t.on} off={t.off} relative={t.relative}"


@gripper.command("get-thresholds")
@device_options
def get_thresholds_cmd(connect: Connect, as_json: bool) -> None:
    """Print the attach thresholds in force (mrs: the ones kept on this computer).

    \b
    Example:
      dualcarry gripper get-thresholds --port /dev/ttyUSB0
    """
    gripper = _open(connect)
    t = gripper.get_thresholds()
    _emit(as_json, t.as_dict(), _thr_text(t))
    _warn_thresholds(t)


@gripper.command("set-thresholds")
@click.option("--on", "on_", required=True, type=int, help="Sum of Hall values at or below which it holds.")
@click.option("--off", required=True, type=int, help="Sum at or above which it lets go (needs on < off).")
@click.option("--relative", required=True, type=int, help="Change of one magnet's value that means 'sees it'.")
@device_options
def set_thresholds_cmd(connect: Connect, as_json: bool, on_: int, off: int, relative: int) -> None:
    """Store the attach thresholds (read back and confirmed; mrs: kept on this computer).

    \b
    Example:
      dualcarry gripper set-thresholds --on 600 --off 850 --relative 150 --port /dev/ttyUSB0
    """
    dev.validate_thresholds(Thresholds(on_, off, relative))
    gripper = _open(connect)
    t = gripper.set_thresholds(Thresholds(on_, off, relative))
    where = "gripper EEPROM 0x0010"
    if gripper.dialect == "mrs":
        where = str(hostconfig.store(thresholds=t))
    _emit(as_json, {**t.as_dict(), "stored_in": where}, f"thresholds set and confirmed: {_thr_text(t)} ({where})")


@gripper.group("eeprom")
def eeprom() -> None:
    """Read or write EEPROM bytes (thesis dialect).

    \b
    Example:
      dualcarry gripper eeprom read 0x10 6 --port /dev/ttyUSB0
    """


def _hexdump(addr: int, data: bytes) -> str:
    lines = []
    for off in range(0, len(data), 16):
        chunk = data[off : off + 16]
        lines.append(f"{addr + off:04X}  {chunk.hex(' ')}")
    return "\n".join(lines)


@eeprom.command("read")
@click.argument("addr")
@click.argument("count", required=False, default="1")
@device_options
def eeprom_read_cmd(connect: Connect, as_json: bool, addr: str, count: str) -> None:
    """Read COUNT bytes (default 1) from ADDR.

    \b
    Example:
      dualcarry gripper eeprom read 0x0010 6 --port /dev/ttyUSB0
    """
    a, n = _int(addr, "ADDR"), _int(count, "COUNT")
    dev.check_range(a, n)
    gripper = _open(connect)
    data = flashing.read_eeprom(gripper, a, n)
    _emit(as_json, {"addr": a, "data": data.hex()}, _hexdump(a, data))


def _parse_hex(text: str) -> bytes:
    clean = re.sub(r"[\s,:]|0x", "", text.strip().lower())
    try:
        data = bytes.fromhex(clean)
    except ValueError:
        raise InputError(f"HEXBYTES: not hexadecimal bytes: {text!r} (e.g. 'de ad be ef' or deadbeef)") from None
    if not data:
        raise InputError("HEXBYTES: no bytes given")
    return data


FORCE_HELP = "Write even when the thresholds at 0x0010 would be left invalid (on >= off, relative 0)."


def _refuse_bad_thresholds(changes: dict[int, int], force: bool) -> None:
    """Before the port is opened: a write covering all of 0x0010-0x0015 is judged on its own bytes (a partial
    one is judged by the library against what the gripper holds)."""
    problem = None if force else dev.threshold_write_problem(changes, None)
    if problem is not None:
        raise InputError(problem)


@eeprom.command("write")
@click.argument("addr")
@click.argument("hexbytes", nargs=-1, required=True)
@click.option("--force", is_flag=True, help=FORCE_HELP)
@device_options
def eeprom_write_cmd(connect: Connect, as_json: bool, addr: str, hexbytes: tuple[str, ...], force: bool) -> None:
    """Write HEXBYTES at ADDR, each 32-byte frame confirmed by its read-back. A write that would leave the
    thresholds at 0x0010-0x0015 invalid is refused (exit 2) unless --force.

    \b
    Example:
      dualcarry gripper eeprom write 0x0100 de ad be ef --port /dev/ttyUSB0
    """
    a = _int(addr, "ADDR")
    data = _parse_hex(" ".join(hexbytes))
    dev.check_range(a, len(data))
    _refuse_bad_thresholds({a + i: b for i, b in enumerate(data)}, force)
    gripper = _open(connect)
    gripper.eeprom_write(a, data, force=force)
    _emit(as_json, {"addr": a, "written": len(data)}, f"wrote and confirmed {len(data)} bytes at 0x{a:04X}")


class _Progress:
    """Progress of a long transfer on stderr: a bar on a terminal, else one line per tenth of each phase
    (write, verify, ...), so a log or CI output shows it too. A context manager; the callback is ``update``."""

    def __init__(self, label: str):
        self.label = label
        self.terminal = sys.stderr.isatty()
        self.bar: Any = None
        self.phase: str | None = None
        self.done = 0
        self.tenths = 0
        self.t0 = time.monotonic()

    def update(self, done: int, total: int, phase: str) -> None:
        if phase != self.phase:
            self.close()
            self.phase, self.done, self.tenths = phase, 0, 0
            if self.terminal:
                self.bar = click.progressbar(length=total, label=f"{self.label} {phase}", file=sys.stderr)
        if self.bar is not None:
            self.bar.update(done - self.done)
        else:
            tenths = 10 * done // max(total, 1)
            if tenths > self.tenths:
                self.tenths = tenths
                click.echo(
                    f"{self.label} {phase}: {10 * tenths}% ({done}/{total} bytes, {time.monotonic() - self.t0:.1f} s)",
                    err=True,
                )
        self.done = done

    def close(self) -> None:
        if self.bar is not None:
            self.bar.render_finish()
            self.bar = None

    def __enter__(self) -> _Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@gripper.command("dump")
@click.argument("file", type=click.Path(dir_okay=False))
@device_options
def dump_cmd(connect: Connect, as_json: bool, file: str) -> None:
    """Save the whole 1024-byte EEPROM to FILE (raw; Intel HEX when FILE ends in .hex).

    \b
    Example:
      dualcarry gripper dump eeprom.bin --port /dev/ttyUSB0
    """
    check_output(file)
    gripper = _open(connect)
    with _Progress("dump") as progress:
        data = flashing.read_eeprom(gripper, 0, EEPROM_SIZE, progress=progress.update)
    as_hex = img.is_hex_path(file)
    with atomic_write(file, "w" if as_hex else "wb") as fh:
        fh.write(img.to_intel_hex(data) if as_hex else data)
    _emit(
        as_json,
        {"file": file, "size": len(data), "format": "hex" if as_hex else "raw"},
        f"saved {len(data)} bytes to {file}",
    )


@gripper.command("flash")
@click.argument("image", type=click.Path(dir_okay=False))
@click.option("--verify-only", is_flag=True, help="Only compare the EEPROM with IMAGE, write nothing.")
@click.option("--format", "fmt", type=choice(["auto", "raw", "hex"]), default="auto", show_default=True)
@click.option("--base", default="0", help="Address a raw image starts at.", show_default=True)
@click.option("--force", is_flag=True, help=FORCE_HELP)
@device_options
def flash_cmd(connect: Connect, as_json: bool, image: str, verify_only: bool, fmt: str, base: str, force: bool) -> None:
    """Write IMAGE (raw binary or Intel HEX) into the EEPROM and verify every byte; on failure name the
    verified and the unverified address ranges (exit 1). An image that would leave the thresholds at
    0x0010-0x0015 invalid is refused (exit 2) unless --force.

    \b
    Example:
      dualcarry gripper flash settings.hex --port /dev/ttyUSB0
    """
    im = img.load_image(image, base=_int(base, "--base"), fmt=fmt)
    if not verify_only:
        _refuse_bad_thresholds(im.byte_map(), force)
    gripper = _open(connect)
    try:
        with _Progress("flash") as progress:
            rep = flashing.flash(gripper, im, verify_only=verify_only, progress=progress.update, force=force)
    except flashing.FlashFailed as err:
        if as_json:
            click.echo(json.dumps(err.report.as_dict(), sort_keys=True))
        raise
    _emit(
        as_json,
        rep.as_dict(),
        rep.summary() + f" ({rep.attempts} frames, {rep.failed_attempts} retried, {rep.elapsed:.1f} s)",
    )


@gripper.command("monitor")
@click.option(
    "--record",
    "record_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also record the status to this MCAP file (JSON on /gripper/status, as `dualcarry analyze` reads it).",
)
@click.option("--duration", type=click.FloatRange(min=0), default=None, help="Stop after this many seconds.")
@click.option("--count", type=click.IntRange(min=1), default=None, help="Stop after this many samples.")
@device_options
def monitor_cmd(
    connect: Connect, as_json: bool, record_path: str | None, duration: float | None, count: int | None
) -> None:
    """Show the live Hall values and attached state until Ctrl-C (or --duration/--count). The recording is
    finished and kept however the monitor ends: exit 0 also when the reader of stdout goes away (`| head`),
    130 on Ctrl-C, 143 on SIGTERM.

    \b
    Example:
      dualcarry gripper monitor --record hall.mcap --port /dev/ttyUSB0
    """
    if record_path is not None:
        check_output(record_path)
    gripper = _open(connect)

    def show(sample: dev.Sample) -> None:
        if as_json:
            click.echo(
                json.dumps(
                    {"t": round(sample.t, 3), **sample.record(), "magnet1": sample.magnet1, "magnet2": sample.magnet2},
                    sort_keys=True,
                )
            )
        else:
            click.echo(
                f"{sample.t:8.2f} s  hall {sample.hall1:6d} {sample.hall2:6d}  sum {sample.hall1 + sample.hall2:6d}"
                f"  {'on ' if sample.gripper_on else 'off'}  {'HOLDING' if sample.gripping_object else 'free'}"
            )

    rec: record.StatusRecorder | None = None
    try:
        with SignalGuard():  # SIGTERM as Terminated, with or without a recording
            if record_path is None:
                for sample in gripper.samples(duration, count):
                    show(sample)
                return
            with record.recording(record_path) as rec:
                for sample in gripper.samples(duration, count):
                    rec.write(sample.record())
                    show(sample)
    except BrokenPipeError:
        # The reader of stdout went away (`--json | head -1`): it has what it wanted, like --count; exit 0.
        stdout_gone()
    except Terminated:
        _recorded(rec, record_path)
        click.echo("terminated", err=True)
        sys.exit(TERMINATED_EXIT)
    except dev.DeviceError as err:
        if rec is None or not rec.count:
            raise
        raise type(err)(f"{err}; the {rec.count} samples before it are recorded in {record_path}") from None
    except KeyboardInterrupt:
        _recorded(rec, record_path)
        raise
    _recorded(rec, record_path)


def _recorded(rec: record.StatusRecorder | None, path: str | None) -> None:
    if rec is not None:
        click.echo(f"recorded {rec.count} samples to {path}", err=True)


@gripper.command("tune")
@click.argument("log", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print JSON for scripts.")
def tune_cmd(log: str, as_json: bool) -> None:
    """Suggest on/off/relative thresholds from Hall values recorded with and without the object, and the
    margins they leave. The Hall sums may form more than two groups (the object under both magnets, under one);
    the highest is taken as free, every lower one as with the object, and the groups found are printed.

    \b
    Example:
      dualcarry gripper monitor --record hall.mcap --duration 20   # hold the object, then take it away
      dualcarry gripper tune hall.mcap
    """
    warnings: list[str] = []
    sug = tunemod.suggest(record.read_status(log, warnings))
    for w in warnings:
        click.echo(f"warning: {w}", err=True)
    t = sug.thresholds
    if as_json:
        click.echo(json.dumps(sug.as_dict(), sort_keys=True))
        return
    click.echo(f"suggested thresholds: on={t.on} off={t.off} relative={t.relative}")
    click.echo(f"  {tunemod.describe_groups(sug.groups)}")
    click.echo(
        f"  {sug.samples_with} samples with the object (sum up to {sug.sum_with_max:.0f}), "
        f"{sug.samples_without} without (sum down to {sug.sum_without_min:.0f})"
    )
    click.echo(
        f"  margins: on {sug.on_margin:g} above the object's sums, off {sug.off_margin:g} below the free "
        f"sums, hysteresis {sug.hysteresis}"
    )
    click.echo(
        f"  relative: magnet noise up to {sug.noise:g}, object changes a magnet by at least "
        f"{sug.attach_deviation:g}: margin {sug.relative_margin:g} each side"
        + ("  (WARNING: no margin, the relative rule will misfire)" if sug.relative_margin <= 0 else "")
    )
    click.echo(f"  apply: dualcarry gripper set-thresholds --on {t.on} --off {t.off} --relative {t.relative}")


@gripper.command("emulate")
@click.option("--dialect", type=choice(["thesis", "mrs"]), default="thesis", show_default=True)
@click.option(
    "--eeprom",
    "eeprom_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="Load the EEPROM from FILE and keep it there (1024 bytes; created if missing).",
)
@click.option(
    "--faults",
    type=click.FloatRange(0, 1),
    default=0.0,
    show_default=True,
    help="Share of bytes each way dropped, bit-flipped or followed by garbage; also of late replies.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the noise and the faults.")
@click.option(
    "--link",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also make a symlink to the device at this path (a stable --port).",
)
def emulate_cmd(dialect: str, eeprom_path: str | None, faults: float, seed: int, link: str | None) -> None:
    """Run an emulated gripper on a pseudo-terminal; prints its device path (first line of stdout).
    Control it with keys (terminal) or lines on stdin: attach [1|2], detach [1|2], toggle 1|2, faults RATE,
    state, vanish, quit. Runs in the background too (`emulate &`: keys are read after `fg`); when stdin ends
    it keeps running. Ctrl-C (exit 130) or SIGTERM (143) stop it.

    \b
    Example:
      dualcarry gripper emulate --eeprom gripper.eeprom --faults 0.01
    """
    if eeprom_path:
        check_output(eeprom_path)
    emu = Emulator(dialect, eeprom_path=eeprom_path, faults=faults, seed=seed, link=link)
    emu.start()
    try:
        # SIGTERM raises Terminated, so the clean-up below runs for it too; `emulate &` is never stopped by the
        # terminal, not even for its first lines under `stty tostop`
        with SignalGuard(), never_stopped_by_the_terminal():
            click.echo(emu.port)
            sys.stdout.flush()
            click.echo(
                f"emulated {dialect} gripper on {emu.port}"
                + (f" (link {link})" if link else "")
                + f"; {KEYS_HELP}; Ctrl-C stops",
                err=True,
            )
            run_console(emu, echo=lambda text: click.echo(text, err=True))
    except Terminated:
        sys.exit(TERMINATED_EXIT)  # `kill %1`: the port, the link and the EEPROM file are in order (finally)
    finally:
        emu.stop()
    if emu.vanished.is_set():
        raise JobFailed("the emulated port was closed (vanish)")
