"""Fuzz targets: one per parser of dualcarry's inputs, each through the Python entry point a user's input reaches
(the Rust core reached through it), for `benches/fuzz.py` (atheris, coverage-guided) and the regression tests
(`tests/test_fuzz_regressions.py`).

The property every target checks on every input: the entry point returns a result, or raises one of the
package's own errors (`InputError`: exit 2, `JobFailed`: exit 1, both `DualcarryError`) whose message is one
non-empty line; a damaged log gives its partial report (a result). Anything else (another exception, a Rust
panic, a message of several lines) is raised out of the target: a crash. Hangs (over 1 s an input) and memory
over 1 GiB are the fuzzer's to catch (`benches/fuzz.py` sets libFuzzer's -timeout and -rss_limit_mb).

Nothing from dualcarry is imported at this module's top level: `benches/fuzz.py` imports each target's modules
inside `atheris.instrument_imports()` (the `setup` functions), so their code is instrumented for coverage.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import struct
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "fuzz" / "corpus"
REGRESSIONS = ROOT / "fuzz" / "regressions"

#: The modules whose Python code is instrumented for coverage (dualcarry, and the libraries that parse its
#: inputs for it).
INSTRUMENTED = ("dualcarry", "mcap", "mcap_ros1", "mcap_ros2", "rosbags", "intelhex")


class PropertyViolation(AssertionError):
    """The entry point answered, but not as the property demands (e.g. an error message of several lines)."""


def check_error(err: BaseException) -> None:
    """An error the property allows: dualcarry's own, with a one-line, non-empty message."""
    text = str(err)
    if not text.strip() or "\n" in text.strip():
        raise PropertyViolation(f"{type(err).__name__} without a one-line message: {text!r}") from err


@contextlib.contextmanager
def allowed() -> Iterator[None]:
    """Let the package's own errors pass (checked to be one line); anything else propagates."""
    from dualcarry.errors import DualcarryError

    try:
        yield
    except DualcarryError as err:
        check_error(err)


def _workdir(name: str) -> Path:
    """A private folder for one target's files, on tmpfs when there is one (inputs are written there)."""
    base = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None
    return Path(tempfile.mkdtemp(prefix=f"dualcarry-fuzz-{name}-", dir=base))


def _clear(folder: Path) -> None:
    for entry in folder.iterdir():
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()


def split(data: bytes, parts: int) -> list[bytes]:
    """``data`` cut at the first ``parts - 1`` occurrences of `SEPARATOR` (missing parts are empty): how the
    targets that read several files take them from one input."""
    pieces = data.split(SEPARATOR, parts - 1)
    return pieces + [b""] * (parts - len(pieces))


SEPARATOR = b"\n#--dualcarry-fuzz-next-file--\n"


@dataclass(frozen=True)
class Target:
    name: str
    doc: str
    #: returns the function that takes one input; imports what it needs (instrumented when fuzzing)
    setup: Callable[[], Callable[[bytes], None]]
    max_len: int = 4096


TARGETS: dict[str, Target] = {}


def target(name: str, doc: str, max_len: int = 4096) -> Callable[[Callable[[], Callable[[bytes], None]]], Any]:
    def register(setup: Callable[[], Callable[[bytes], None]]) -> Callable[[], Callable[[bytes], None]]:
        TARGETS[name] = Target(name, doc, setup, max_len)
        return setup

    return register


# ---------------------------------------------------------------------------------------------------------------
# Maps


@target("map_yaml", "a map file (SPEC §1) as `load_map` reads it: YAML, validation, the core's world")
def _map_yaml() -> Callable[[bytes], None]:
    import dualcarry as dc

    work = _workdir("map")
    path = work / "map.yaml"

    def one(data: bytes) -> None:
        path.write_bytes(data)
        with allowed():
            m = dc.load_map(path)
            m.feasible(m.start_config[None, :])

    return one


GRID_MAP = """name: fuzzed-grid
occupancy: grid.yaml
formation: {ideal_distance: 1.0, min_distance: 0.6, max_distance: 1.4, uav_radius: 0.1, object_width: 0.05}
start: {x: 1.0, y: 1.0, yaw_deg: 0}
goal: {x: 2.0, y: 2.0, yaw_deg: 90}
"""


@target(
    "occupancy_grid",
    "a map_server grid: its YAML, then its image (PGM or PNG), read by `load_occupancy` and by a map file that "
    "references it (`load_map`: the grid's world in the core)",
    max_len=16384,
)
def _occupancy_grid() -> Callable[[bytes], None]:
    import dualcarry as dc
    from dualcarry.maps.occupancy import load_occupancy

    work = _workdir("grid")
    (work / "map.yaml").write_text(GRID_MAP)

    def one(data: bytes) -> None:
        grid_yaml, image = split(data, 2)
        (work / "grid.yaml").write_bytes(grid_yaml)
        (work / "map.pgm").write_bytes(image)
        (work / "map.png").write_bytes(image)
        with allowed():
            load_occupancy(work / "grid.yaml", unknown="free")
        with allowed():
            dc.load_map(work / "map.yaml")

    return one


@target("movingai", "a Moving AI benchmark map and its scenarios, read by the core's parser (`grid.read_movingai`)")
def _movingai() -> Callable[[bytes], None]:
    from dualcarry import grid

    work = _workdir("movingai")

    def one(data: bytes) -> None:
        map_text, scen = split(data, 2)
        (work / "m.map").write_bytes(map_text)
        (work / "m.map.scen").write_bytes(scen)
        with allowed():
            grid.read_movingai(work / "m.map")

    return one


# ---------------------------------------------------------------------------------------------------------------
# Planning inputs


@target("params_file", "a planner parameter file (`--params`: YAML, JSON or a plan), read by `read_parameters`")
def _params_file() -> Callable[[bytes], None]:
    from dualcarry.planning.paramfile import read_parameters

    work = _workdir("params")

    def one(data: bytes) -> None:
        for name in ("p.yaml", "p.json"):
            (work / name).write_bytes(data)
            with allowed():
                read_parameters(work / name)

    return one


@target("sweep_file", "a sweep file (docs/sweep.md): `load_spec` checks it entry by entry, `expand` orders its runs")
def _sweep_file() -> Callable[[bytes], None]:
    from dualcarry.sweep.runs import expand
    from dualcarry.sweep.spec import load_spec

    work = _workdir("sweep")
    path = work / "sweep.yaml"

    def one(data: bytes) -> None:
        path.write_bytes(data)
        with allowed():
            spec = load_spec(path)
            expand(spec)

    return one


#: A small, valid log every plan is analysed against (`analyze --plan`): two UAVs for 2 s at 10 Hz.
def _write_pair_log(path: Path) -> None:
    import numpy as np

    from dualcarry.analysis.synth import LogSpec, Track, write_flight_log

    t = np.arange(0.0, 2.0, 0.1)
    uav1 = np.column_stack([1.0 + 0.1 * t, np.full_like(t, 1.5), np.full_like(t, 2.5)])
    uav2 = np.column_stack([4.0 + 0.1 * t, np.full_like(t, 1.5), np.full_like(t, 2.5)])
    write_flight_log(path, LogSpec([Track("/uav1/odometry", t, uav1), Track("/uav2/odometry", t, uav2)]))


@target(
    "plan_json",
    "a plan file as `export` (every format), `simulate` (2 s simulated, without boards) and `analyze --plan` read it",
    max_len=16384,
)
def _plan_json() -> Callable[[bytes], None]:
    import dualcarry as dc
    from dualcarry.analysis import analyze
    from dualcarry.simulation import SimOptions
    from dualcarry.trajectories import FORMATS, export_plan

    work = _workdir("plan")
    log = work / "pair.mcap"
    _write_pair_log(log)
    plan = work / "p.plan.json"
    out = work / "out"
    short = SimOptions(grippers=False, max_time=2.0)

    def one(data: bytes) -> None:
        plan.write_bytes(data)
        with allowed():
            export_plan(plan, ",".join(FORMATS), out)
        with allowed():
            dc.simulate(plan, short)
        with allowed():
            analyze(log, plan=plan).to_dict()
        if out.exists():
            shutil.rmtree(out)

    return one


# ---------------------------------------------------------------------------------------------------------------
# Flight logs


@target(
    "mcap",
    "an MCAP flight log: `analyze` (its report, damage included), `recover` (a complete copy, read back) and the "
    "gripper log reader of `tune`",
    max_len=65536,
)
def _mcap() -> Callable[[bytes], None]:
    from dualcarry.analysis import analyze
    from dualcarry.analysis.recover import recover_log
    from dualcarry.gripper.record import read_status

    work = _workdir("mcap")
    path = work / "log.mcap"
    out = work / "recovered.mcap"

    def one(data: bytes) -> None:
        path.write_bytes(data)
        with allowed():
            analyze(path).to_dict()
        with allowed():
            recover_log(path, out)
        out.unlink(missing_ok=True)
        with allowed():
            read_status(path, warnings=[])

    return one


def _bag_target(name: str, suffix: str) -> Callable[[], Callable[[bytes], None]]:
    def setup() -> Callable[[bytes], None]:
        from dualcarry.analysis import analyze
        from dualcarry.analysis.convert import convert_log

        work = _workdir(name)
        path = work / f"log{suffix}"
        out = work / "converted.mcap"

        def one(data: bytes) -> None:
            path.write_bytes(data)
            with allowed():
                analyze(path).to_dict()
            with allowed():
                convert_log(path, out)
            out.unlink(missing_ok=True)

        return one

    return setup


target("ros1_bag", "a ROS 1 bag: `analyze` (damage recovered) and `convert` (to a rosbag2 MCAP)", max_len=65536)(
    _bag_target("ros1", ".bag")
)
target("rosbag2_sqlite", "a rosbag2 SQLite file (.db3): `analyze` and `convert`", max_len=65536)(
    _bag_target("sqlite", ".db3")
)


# ---------------------------------------------------------------------------------------------------------------
# Gripper


@target("flash_image", "an EEPROM image as `gripper flash` loads it: Intel HEX or raw, and the threshold check")
def _flash_image() -> Callable[[bytes], None]:
    from dualcarry.gripper.device import threshold_write_problem
    from dualcarry.gripper.image import load_image

    work = _workdir("image")

    def one(data: bytes) -> None:
        for name, fmt in (("image.hex", "auto"), ("image.bin", "auto"), ("image.bin", "raw"), ("image.dat", "hex")):
            (work / name).write_bytes(data)
            with allowed():
                image = load_image(work / name, fmt=fmt)
                threshold_write_problem(image.byte_map(), None)

    return one


class VirtualClock:
    """The gripper client's clock in the frames target: time moves only when the port has nothing to read (by
    the read's timeout), so a request's waits cost no real time."""

    def __init__(self) -> None:
        self.now = 1000.0

    def monotonic(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += max(seconds, 0.0)

    def time(self) -> float:
        return self.now


class ScriptedPort:
    """A serial port whose device answers with the fuzzer's bytes: each read takes the script's next piece
    (a length byte, then that many bytes; length 0: nothing arrives within the read's timeout)."""

    def __init__(self, script: bytes, clock: VirtualClock):
        self.script = script
        self.pos = 0
        self.clock = clock
        self.timeout: float | None = 0.01
        self.written = bytearray()

    @property
    def in_waiting(self) -> int:
        return self.script[self.pos] if self.pos < len(self.script) else 0

    def read(self, size: int = 1) -> bytes:
        if self.pos >= len(self.script):
            raise _ScriptEnded
        n = self.script[self.pos]
        self.pos += 1
        chunk = self.script[self.pos : self.pos + n]
        self.pos += n
        self.clock.now += 0.0005 if chunk else (self.timeout or 0.01)
        return chunk

    def write(self, data: bytes) -> int:
        self.written += data
        return len(data)

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass


class _ScriptEnded(Exception):
    """The fuzzer's bytes are used up: the device is gone (ends the input)."""


def _gripper_commands() -> list[Callable[[Any], Any]]:
    from dualcarry.gripper import flashing
    from dualcarry.gripper.image import Image
    from dualcarry.gripper.protocol import Thresholds

    return [
        lambda g: g.status(),
        lambda g: g.set_power(True),
        lambda g: g.set_joint(False),
        lambda g: g.get_thresholds(),
        lambda g: g.set_thresholds(Thresholds(500, 800, 100)),
        lambda g: g.eeprom_read(0x10, 40),
        lambda g: g.eeprom_write(0x100, bytes(range(40))),
        lambda g: list(g.samples(count=20)),
        lambda g: flashing.read_eeprom(g, 0, 64),
        lambda g: flashing.flash(g, Image([(0x200, bytes(range(48)))]), force=True),
    ]


@target(
    "gripper_frames",
    "bytes a gripper board answers with, both dialects: the decoder (any chunking; every frame it returns must be "
    "in the input), and the client's request loop (each command) reading them",
)
def _gripper_frames() -> Callable[[bytes], None]:
    from dualcarry.gripper import device, flashing, protocol

    commands = _gripper_commands()
    clock = VirtualClock()

    def decoder_property(data: bytes, dialect: str, role: str) -> None:
        dec = protocol.Decoder(dialect, role)
        frames: list[protocol.Frame] = []
        pos = 0
        step = 1 + (data[0] % 7 if data else 0)
        while pos < len(data):
            frames += dec.feed(data[pos : pos + step])
            pos += step
            step = step % 13 + 1
        frames += dec.flush()
        for frame in frames:
            raw = protocol.encode_frame(frame, dialect)
            if raw not in data:
                raise PropertyViolation(f"decoded frame {raw.hex()} is not in the input")
            protocol.parse(frame, dialect)

    def one(data: bytes) -> None:
        if len(data) < 2:
            return
        dialect = "mrs" if data[0] & 0x80 else "thesis"
        for role in ("host", "device"):
            decoder_property(data[2:], dialect, role)
        command = commands[data[1] % len(commands)]
        g = device.Gripper("loop://", dialect=dialect, timeout=0.2, retries=data[0] & 0x03)
        g._ser = ScriptedPort(data[2:], clock)  # type: ignore[assignment]
        # The client's module clocks run on the virtual clock during the input only (the harness's, not a product
        # change): left in place, they stopped time for every later real device in the process (the regression
        # tests run this target inside pytest's workers; a real flash then waited forever for its deadline).
        device.time, flashing.time = clock, clock  # type: ignore[assignment]
        try:
            with allowed():
                try:
                    command(g)
                except _ScriptEnded:
                    pass
        finally:
            device.time, flashing.time = time, time

    return one


# ---------------------------------------------------------------------------------------------------------------
# ROS 2 node inputs (the `ros` extra): the callbacks called directly, as rclpy calls them, on nodes of a private
# context (no other participant ever joins it: a domain of its own, localhost only)


#: What a target's setup opened for the whole run (contexts, emulators): kept alive here, closed at exit.
_OPEN = contextlib.ExitStack()


@contextlib.contextmanager
def _ros_context() -> Iterator[Any]:
    os.environ.setdefault("ROS_DOMAIN_ID", "231")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        rclpy.shutdown(context=context)


def _sync_flight() -> Any:
    """The flight the target's sync node flies: UAV 1 of a straight 20-setpoint trajectory."""
    import hashlib

    import numpy as np

    from dualcarry.ros.flight import Flight

    t = np.arange(20) * 0.2
    uav1 = np.column_stack([1.0 + 0.1 * t, np.full(20, 1.0), np.full(20, 2.5), np.zeros(20)])
    uav2 = uav1 + np.array([2.0, 0.0, 0.0, 0.0])
    both = np.vstack([uav1, uav2])
    digest = hashlib.sha256(uav1.tobytes() + uav2.tobytes()).hexdigest()[:16]
    return Flight(uav1, 0.2, digest, both[:, :3].min(axis=0), both[:, :3].max(axis=0))


def _unpack_messages(data: bytes, long: bool = False) -> Iterator[tuple[int, bytes]]:
    """The input as messages: a kind byte, a length byte, then that many bytes. With ``long``, a kind byte whose
    high bit is set is followed by a length of two bytes (big-endian): room for a message's CDR (an Odometry's
    is ~700 bytes)."""
    pos = 0
    while pos + 2 <= len(data):
        kind, n, head = data[pos], data[pos + 1], 2
        if long and kind & 0x80:
            n = int.from_bytes(data[pos + 1 : pos + 3], "big")
            head = 3
        yield kind, data[pos + head : pos + head + n]
        pos += head + n


class _Publisher:
    """A ROS target's publisher: what the node publishes is serialized by rclpy (a message rclpy could not send
    fails as it would), not sent (no other participant would read it)."""

    def __init__(self, kind: Any):
        self.kind = kind

    def publish(self, msg: Any) -> None:
        from rclpy.serialization import serialize_message

        if not isinstance(msg, self.kind):
            raise PropertyViolation(f"published a {type(msg).__name__} on a {self.kind.__name__} publisher")
        serialize_message(msg)


class _ReusedNode:
    """The rclpy node of a ROS target, for a node object made afresh for every input: publishers serialize what
    they are handed (`_Publisher`); subscriptions, services and timers are not made, since the target calls
    their callbacks itself, as rclpy's executor calls them. Everything else is the real node's (its logger, its
    clock, its parameters)."""

    def __init__(self, node: Any):
        self._node = node

    def create_publisher(self, kind: Any, topic: str, qos: Any, **options: Any) -> _Publisher:
        return _Publisher(kind)

    def create_subscription(self, *args: Any, **options: Any) -> None:
        return None

    def create_service(self, *args: Any, **options: Any) -> None:
        return None

    def create_timer(self, *args: Any, **options: Any) -> None:
        return None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._node, name)


@target(
    "ros_sync",
    "the sync node's inputs as its callbacks receive them: the peer's announcements (std_msgs/String JSON) and "
    "odometry (nav_msgs/Odometry), each built from fields or deserialized from CDR bytes by rclpy, then the "
    "handshake's step",
    max_len=2048,
)
def _ros_sync() -> Callable[[bytes], None]:
    from nav_msgs.msg import Odometry
    from rclpy.logging import LoggingSeverity
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import String

    from dualcarry.ros.sync import SyncNode, SyncNodeOptions

    context = _OPEN.enter_context(_ros_context())
    import rclpy

    flight = _sync_flight()
    # A horizon of 4 reference points (40 by default): the same message made and published at every step, a
    # tenth of the points (each a handful of rclpy message objects: the step's cost).
    options = SyncNodeOptions(uav="uav1", peer="uav2", trajectory=Path("fuzz.plan.json"), horizon=4)

    def odometry(payload: bytes) -> Any:
        msg = Odometry()
        frame_len = payload[0] % 8 if payload else 0
        msg.header.frame_id = payload[1 : 1 + frame_len].decode("latin-1")
        rest = payload[1 + frame_len :]
        values = list(struct.unpack(f"<{len(rest) // 8}d", rest[: len(rest) // 8 * 8]))[:6]
        values += [0.0] * (6 - len(values))
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        p.x, p.y, p.z, v.x, v.y, v.z = values
        return msg

    def deserialized(payload: bytes, kind: Any) -> Any:
        """The message rclpy deserializes from CDR ``payload`` as a subscription does (None: rclpy refuses it,
        as the middleware drops a message it cannot deserialize)."""
        try:
            return deserialize_message(payload, kind)
        except Exception:  # noqa: BLE001 - rclpy's refusal of malformed CDR (RuntimeError, ValueError, ...)
            return None

    # One rclpy node for the run (making a node costs ~25 ms, its entities ~2 ms an input); each input gets a
    # SyncNode of its own on it (`_ReusedNode`), so that no input's state leaks into the next.
    node = rclpy.create_node("fuzz_sync", namespace="/uav1", context=context)
    node.get_logger().set_level(LoggingSeverity.ERROR)  # each refusal is a warning: not worth a line per input
    reused = _ReusedNode(node)

    def one(data: bytes) -> None:
        sync = SyncNode(reused, options, flight)
        for kind, payload in _unpack_messages(data, long=True):
            if kind % 5 == 0:
                sync.link._receive(String(data=payload.decode("utf-8", "replace")))
            elif kind % 5 == 1:
                sync._odometry(odometry(payload))
            elif kind % 5 == 2:
                with allowed():
                    sync.start()
            elif kind % 5 == 3:
                if (msg := deserialized(payload, String)) is not None:
                    sync.link._receive(msg)
            elif (msg := deserialized(payload, Odometry)) is not None:
                sync._odometry(msg)
            sync.tick()

    return one


#: The thresholds the board of the ros_gripper target starts every input with.
_FACTORY = (600, 850, 150)


def _parameter_values(payload: bytes) -> Iterator[tuple[str, Any]]:
    """(name, value) pairs for `set_parameters` from the fuzzer's bytes: a name (the three thresholds, or one the
    node does not declare), then a value of a type chosen by the bytes (ints of any size, floats, text, bools)."""
    names = ["thresholds.on", "thresholds.off", "thresholds.relative", "thresholds.other", "use_sim_time"]
    pos = 0
    while pos + 2 <= len(payload):
        name, kind = names[payload[pos] % len(names)], payload[pos + 1] % 5
        raw = payload[pos + 2 : pos + 10].ljust(8, b"\0")
        pos += 10
        if kind == 0:
            yield name, int.from_bytes(raw[:2], "big")
        elif kind == 1:
            yield name, int.from_bytes(raw, "big", signed=True)
        elif kind == 2:
            yield name, struct.unpack("<d", raw)[0]
        elif kind == 3:
            yield name, raw.decode("latin-1")
        else:
            yield name, bool(raw[0] & 1)


class _BoardPort:
    """A serial port to an emulated board in this process (`Emulator` not started: no pty, no thread): what the
    client writes, the board handles at once; its replies are then there to read. Time moves on the virtual
    clock by the read's timeout when nothing is there, so a request's waits cost no real time."""

    def __init__(self, board: Any, clock: VirtualClock):
        self.board = board
        self.clock = clock
        self.timeout: float | None = 0.01
        self.pending = bytearray()

    @property
    def in_waiting(self) -> int:
        return len(self.pending)

    def read(self, size: int = 1) -> bytes:
        if not self.pending:
            self.clock.now += self.timeout or 0.01
            return b""
        chunk = bytes(self.pending[:size])
        del self.pending[:size]
        self.clock.now += 0.0005
        return chunk

    def write(self, data: bytes) -> int:
        self.board._receive(data)
        for _, reply in self.board._out:
            self.pending += reply
        self.board._out.clear()
        return len(data)

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass


@target(
    "ros_gripper",
    "the gripper node's inputs as rclpy hands them over: threshold parameter changes (any name, type and value, "
    "one by one and atomically) and power service requests, on a node whose driver asks an emulated board",
    max_len=256,
)
def _ros_gripper() -> Callable[[bytes], None]:
    import rclpy
    from rclpy.exceptions import ParameterException
    from rclpy.logging import LoggingSeverity
    from rclpy.parameter import Parameter
    from std_srvs.srv import SetBool

    from dualcarry.gripper import Emulator, device
    from dualcarry.gripper import protocol as p
    from dualcarry.ros.gripper import Driver, GripperNode, GripperNodeOptions

    context = _OPEN.enter_context(_ros_context())
    clock = VirtualClock()
    device.time = clock  # type: ignore[assignment]  # the client's waits on the virtual clock (the harness's)
    board = Emulator("thesis", seed=1)  # never started: `_BoardPort` hands it the client's bytes

    class InlineDriver(Driver):
        """The node's driver with the board in this process: a request runs at once on the caller's thread
        (the link thread's work, `Driver._serve_requests`, without the thread) on a `_BoardPort`."""

        def connect(self) -> None:
            opt = self.options
            gripper = device.Gripper("loop://", dialect=opt.dialect, timeout=opt.timeout, retries=opt.retries)
            gripper._ser = _BoardPort(board, clock)  # type: ignore[assignment]
            self.gripper = gripper

        def call(self, work: Callable[[Any], Any]) -> Any:
            if self.gripper is None:
                raise device.DeviceError(f"the gripper on {self.options.port} is not connected")
            return work(self.gripper)

    node = rclpy.create_node("gripper", namespace="/uav1", context=context)
    node.get_logger().set_level(LoggingSeverity.ERROR)  # each refusal is a warning: not worth a line per input
    options = GripperNodeOptions(port="board://fuzz", uav="uav1", timeout=0.1, retries=1)
    ros = GripperNode(node, options, driver_factory=InlineDriver)
    ros.driver.connect()
    factory = p.Thresholds(*_FACTORY)

    def one(data: bytes) -> None:
        board.eeprom[p.THRESHOLDS_ADDR : p.THRESHOLDS_ADDR + 6] = factory.pack()
        ros.driver.syncing = True
        ros.on_connect(factory)
        ros.driver.syncing = False
        for kind, payload in _unpack_messages(data[:64]):
            if kind % 3 == 2:
                ros.set_power(SetBool.Request(data=bool(payload[:1] and payload[0] & 1)), SetBool.Response())
                continue
            params = [Parameter(name, value=value) for name, value in _parameter_values(payload)]
            try:
                if kind % 3 == 0:
                    node.set_parameters(params)
                else:
                    node.set_parameters_atomically(params)
            except ParameterException:
                pass  # rclpy's own refusal (undeclared name, wrong type) before the node's callback is asked

    return one


__all__ = ["TARGETS", "Target", "check_error", "allowed", "split", "SEPARATOR", "PropertyViolation"]
