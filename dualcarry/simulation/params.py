"""The simulator's options, each group one frozen dataclass. The tracker's, the plant's and the object's defaults
come from the Rust core (`_core.simulation_defaults()`), the one place they are defined; docs/simulation.md
explains them."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from typing import Any

from .. import _core
from ..errors import InputError

_DEFAULTS: dict[str, dict[str, Any]] = _core.simulation_defaults()
_T = _DEFAULTS["tracker"]
_P = _DEFAULTS["plant"]
_W = _DEFAULTS["wind"]
_O = _DEFAULTS["object"]
#: A gripper's magnets touch the object within this horizontal distance of its grip point, and this close to its
#: height (m; the core's rule, rust/simulation/pair.rs).
CAPTURE_RADIUS: float = _DEFAULTS["contact"]["capture_radius"]
CONTACT_TOLERANCE: float = _DEFAULTS["contact"]["tolerance"]

UAVS = ("uav1", "uav2")
MISSIONS = ("carry", "full")
GRIPPER_FAULTS = ("never-attach",)
JOINTS = ("free", "locked")


@dataclass(frozen=True)
class TrackerParams:
    """The MPC tracker (rust/simulation/mpc.rs). The horizontal speed and acceleration limits are replaced by the
    map's flight limits unless given (`SimOptions.tracker` overrides)."""

    control_period: float = _T["control_period"]
    horizon_steps: int = _T["horizon_steps"]
    horizon_step: float = _T["horizon_step"]
    position_weight: float = _T["position_weight"]
    velocity_weight: float = _T["velocity_weight"]
    acceleration_weight: float = _T["acceleration_weight"]
    jerk_weight: float = _T["jerk_weight"]
    horizontal_speed: float = _T["horizontal_speed"]
    horizontal_acceleration: float = _T["horizontal_acceleration"]
    horizontal_jerk: float = _T["horizontal_jerk"]
    vertical_speed: float = _T["vertical_speed"]
    vertical_acceleration: float = _T["vertical_acceleration"]
    vertical_jerk: float = _T["vertical_jerk"]
    limit_margin: float = _T["limit_margin"]
    rho: float = _T["rho"]
    eps_abs: float = _T["eps_abs"]
    eps_rel: float = _T["eps_rel"]
    max_iterations: int = _T["max_iterations"]
    check_every: int = _T["check_every"]

    @property
    def rate(self) -> float:
        """Control rate, Hz."""
        return 1.0 / self.control_period

    def to_core(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class PlantParams:
    """The UAV's own dynamics and its feedback controller (rust/simulation/plant.rs)."""

    integration_step: float = _P["integration_step"]
    response_time: float = _P["response_time"]
    drag: float = _P["drag"]
    position_gain: float = _P["position_gain"]
    velocity_gain: float = _P["velocity_gain"]
    integral_gain: float = _P["integral_gain"]
    integral_limit: float = _P["integral_limit"]
    max_tilt_deg: float = _P["max_tilt_deg"]
    mass: float = _P["mass"]
    thrust_to_weight: float = _P["thrust_to_weight"]
    landing_height: float = _P["landing_height"]

    def to_core(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Wind:
    """Mean horizontal wind (m/s) and gusts: standard deviation ``gust`` (m/s) per horizontal axis, correlation
    time ``gust_time`` (s). Each UAV meets its own gusts (seeded), the worst case for the pair's distance."""

    mean_x: float = _W["mean_x"]
    mean_y: float = _W["mean_y"]
    gust: float = _W["gust"]
    gust_time: float = _W["gust_time"]

    def to_core(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class ObjectParams:
    """The carried object and the grippers holding it (rust/simulation/load.rs): a rigid bar of ``mass`` (kg) whose
    grip points ``length`` apart hang from the grippers on strings of ``string_length`` (m); None derives them
    from the map's formation (docs/simulation.md, "The object"); ``inertia`` about its centre across its length
    (kg·m²; None: a uniform thin bar). `of_map` starts from the map's `object:` block."""

    mass: float = _O["mass"]
    length: float | None = _O["length"]
    string_length: float | None = _O["string_length"]
    inertia: float | None = _O["inertia"]
    height: float = _O["height"]
    gripper_mass: float = _O["gripper_mass"]
    holding_force: float = _O["holding_force"]
    locked_length: float = _O["locked_length"]
    max_string_angle_deg: float = _O["max_string_angle_deg"]
    drag: float = _O["drag"]

    def to_core(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def of_map(cls, m: Any, **changes: Any) -> ObjectParams:
        """The map's `object:` block over the defaults, then ``changes``."""
        given = getattr(m, "object", None)
        values = {k: v for k, v in (given or {}).items() if v is not None}
        return replace(cls(**values), **changes)


@dataclass(frozen=True)
class MissionParams:
    """Geometry and tolerances of the figure 5.1 mission (metres, seconds). Where the magnets hang below a UAV
    and where they touch the object is the object's (`ObjectParams`, the core's pair)."""

    start_spread: float = 0.40  # full mission: each UAV starts up to this far from its endpoint, at altitude
    align_tolerance: float = 0.05  # aligned over the endpoint: this close ...
    align_speed: float = 0.05  # ... and this slow (m/s)
    align_timeout: float = 15.0
    landing_speed: float = 0.3  # m/s, the landing and take-off trajectories
    landing_acceleration: float = 0.5  # m/s²
    landing_press: float = 0.05  # the landing trajectory ends this far below the contact height
    attach_timeout: float = 3.0  # on the object this long without both grippers attached: the mission stops
    drop_clearance: float = 0.05  # the object's bottom above the ground when it is released
    drop_timeout: float = 2.0  # released but a gripper still reports the object: the mission stops
    settle_distance: float = 0.10  # a flight phase ends when both UAVs are this close to their last setpoint ...
    settle_speed: float = 0.10  # ... and this slow
    phase_margin: float = 30.0  # a phase may take its trajectory's duration plus this before it fails


@dataclass(frozen=True)
class Stall:
    """UAV ``uav`` (0 or 1)'s computer stops for ``duration`` seconds at simulated time ``start``."""

    uav: int
    start: float
    duration: float


@dataclass(frozen=True)
class SimOptions:
    """Everything a simulation run takes besides the plan.

    ``mission``: "carry" (fly the plan holding the object) or "full" (figure 5.1: approach, land on the object,
    attach, take off, fly the plan, descend, release, confirm, take off). ``sync``: the setpoint handshake
    (False: figure 5.2's independent trajectories); ``sync_ramp``: its time scaling, the seconds over which the
    trajectory time's rate grows from rest to 1 (`SyncSettings.ramp`, docs/simulation.md "The handshake"; 0: the
    thesis's step). ``start_offset[u]``: UAV u starts every trajectory that many
    seconds late. ``gripper_faults[u]``: None or "never-attach". Both also take a mapping by UAV
    (``start_offset={"uav2": 0.6}``) or the command line's words (``["uav2=0.6"]``), ``wind`` the command line's
    ``"VX,VY[,GUST]"``; they are stored as the pair. ``tracker``: None takes the defaults with the
    map's flight limits. ``grippers``: run the emulated boards (off only for tests of the flight alone).
    ``object``: None takes the map's `object:` block (`ObjectParams.of_map`). ``object_dynamics``: the object is
    a body on the grippers' strings (False: it has no mass and follows the grippers, the model before issue
    #24, for studies of the trackers alone). ``joints[u]``: gripper u's joint, "free" (on its string) or
    "locked" (a rigid link), set through the gripper protocol at the start."""

    mission: str = "carry"
    sync: bool = True
    sync_timeout: float = 1.0
    sync_ramp: float = 1.5
    link_latency: float = 0.005
    start_offset: tuple[float, float] = (0.0, 0.0)
    stalls: tuple[Stall, ...] = ()
    wind: Wind = field(default_factory=Wind)
    gripper_faults: tuple[str | None, str | None] = (None, None)
    seed: int = 0
    tracker: TrackerParams | None = None
    plant: PlantParams = field(default_factory=PlantParams)
    mission_params: MissionParams = field(default_factory=MissionParams)
    object: ObjectParams | None = None
    object_dynamics: bool = True
    joints: tuple[str, str] = ("free", "free")
    grippers: bool = True
    max_time: float | None = None  # simulated seconds before giving up (default: from the plan's duration)

    def __post_init__(self) -> None:
        # The command line's forms too, so that the API and `dualcarry simulate` take the same words:
        # start_offset={"uav2": 0.6} or ["uav2=0.6"], gripper_faults={"uav2": "never-attach"} or
        # ["uav2=never-attach"], wind="2,0,0.5".
        offsets = _per_uav(self.start_offset, 0.0, parse_start_offsets, "start_offset")
        try:
            object.__setattr__(self, "start_offset", (float(offsets[0]), float(offsets[1])))
        except (TypeError, ValueError):
            raise InputError(f"start offsets must be numbers of seconds, got {self.start_offset!r}") from None
        faults = _per_uav(self.gripper_faults, None, parse_gripper_faults, "gripper_faults")
        object.__setattr__(self, "gripper_faults", faults)
        if isinstance(self.wind, str):
            object.__setattr__(self, "wind", parse_wind(self.wind))
        if self.mission not in MISSIONS:
            raise InputError(f"unknown mission {self.mission!r} (choose carry or full)")
        if not (math.isfinite(self.sync_timeout) and self.sync_timeout > 0):
            raise InputError(f"the sync timeout must be positive, got {self.sync_timeout}")
        if not (math.isfinite(self.link_latency) and self.link_latency >= 0):
            raise InputError(f"the link latency must not be negative, got {self.link_latency}")
        if not (math.isfinite(self.sync_ramp) and self.sync_ramp >= 0):
            raise InputError(f"the sync ramp must be a non-negative number of seconds, got {self.sync_ramp}")
        if len(self.start_offset) != 2 or any(not (math.isfinite(s) and s >= 0) for s in self.start_offset):
            raise InputError(f"start offsets must be two non-negative numbers of seconds, got {self.start_offset}")
        for stall in self.stalls:
            if stall.uav not in (0, 1) or not (stall.start >= 0 and stall.duration > 0):
                raise InputError(f"a stall needs a UAV, a start >= 0 and a positive duration, got {stall}")
            if not (math.isfinite(stall.start) and math.isfinite(stall.duration)):
                raise InputError(f"a stall's start and duration must be finite, got {stall}")
        for fault in self.gripper_faults:
            if fault is not None and fault not in GRIPPER_FAULTS:
                raise InputError(f"unknown gripper fault {fault!r} (choose {', '.join(GRIPPER_FAULTS)})")
        if any(self.gripper_faults) and not self.grippers:
            raise InputError("a gripper fault needs the emulated grippers")
        if self.max_time is not None and not self.max_time > 0:
            raise InputError(f"max_time must be positive, got {self.max_time}")
        if len(self.joints) != 2 or any(j not in JOINTS for j in self.joints):
            raise InputError(f"joints must be two of {', '.join(JOINTS)}, got {self.joints}")
        if self.mission == "carry" and self.object_dynamics and "locked" in self.joints:
            raise InputError("the carry mission starts with the object hanging on both strings: joints must be free")


def _per_uav(value: Any, default: Any, parse: Any, what: str) -> tuple[Any, Any]:
    """A per-UAV option as the pair (uav1's, uav2's): a pair already, a mapping {"uav2": value} (keys as the
    command line spells UAVs: uav1, UAV2, 1, 2), or the command line's words ("uav2=0.6" or a list of them)."""
    if isinstance(value, str):
        value = [value]
    if isinstance(value, Mapping):
        out = [default, default]
        for key, item in value.items():
            out[parse_uav(str(key), what)] = item
        return out[0], out[1]
    items = list(value)
    if items and all(isinstance(item, str) and "=" in item for item in items):
        parsed: tuple[Any, Any] = parse(items)
        return parsed
    if len(items) != 2:
        raise InputError(f"{what}: expected two values (uav1's, uav2's), a mapping {{'uav2': ...}} or 'uav2=...'")
    return items[0], items[1]


# --------------------------------------------------------------------------------------------------------------
# The command line's forms (`dualcarry simulate`), parsed here so the Python API and the CLI share one reading.


def parse_uav(text: str, what: str) -> int:
    """``uav1``/``UAV2``/``1``/``2`` -> 0 or 1."""
    key = text.strip().lower()
    key = key[3:] if key.startswith("uav") else key
    if key not in ("1", "2"):
        raise InputError(f"{what}: unknown UAV {text.strip()!r} (uav1 or uav2)")
    return int(key) - 1


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{what}: {text.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{what}: {text.strip()!r} is not a finite number")
    return value


def _split(spec: str, what: str, form: str) -> tuple[int, str]:
    uav, sep, rest = spec.partition("=")
    if not sep or not rest.strip():
        raise InputError(f"{what} {spec!r}: expected {form}")
    return parse_uav(uav, what), rest.strip()


def parse_start_offsets(specs: tuple[str, ...] | list[str]) -> tuple[float, float]:
    """``["uav2=0.6"]`` -> (0.0, 0.6)."""
    out = [0.0, 0.0]
    for spec in specs:
        u, rest = _split(spec, "--start-offset", "UAV=SECONDS, e.g. uav2=0.6")
        value = _number(rest, "--start-offset")
        if value < 0:
            raise InputError(f"--start-offset {spec!r}: the offset cannot be negative")
        out[u] = value
    return out[0], out[1]


def parse_stalls(specs: tuple[str, ...] | list[str]) -> tuple[Stall, ...]:
    """``["uav1=12:1"]`` -> (Stall(0, 12.0, 1.0),): UAV, start time, duration."""
    out = []
    for spec in specs:
        u, rest = _split(spec, "--stall", "UAV=T:S, e.g. uav1=12:1 (at 12 s for 1 s)")
        start, sep, duration = rest.partition(":")
        if not sep:
            raise InputError(f"--stall {spec!r}: expected UAV=T:S, e.g. uav1=12:1 (at 12 s for 1 s)")
        t, d = _number(start, "--stall"), _number(duration, "--stall")
        if t < 0 or d <= 0:
            raise InputError(f"--stall {spec!r}: the start cannot be negative and the duration must be positive")
        out.append(Stall(u, t, d))
    return tuple(out)


def parse_wind(spec: str | None) -> Wind:
    """``"2,0.5"`` or ``"2,0.5,0.8"``: mean wind VX, VY (m/s) and optionally the gusts' standard deviation."""
    if spec is None:
        return Wind()
    parts = [p for p in spec.split(",")]
    if len(parts) not in (2, 3):
        raise InputError(f"--wind {spec!r}: expected VX,VY or VX,VY,GUST (m/s)")
    values = [_number(p, "--wind") for p in parts]
    if len(values) == 3 and values[2] < 0:
        raise InputError(f"--wind {spec!r}: the gust cannot be negative")
    return Wind(mean_x=values[0], mean_y=values[1], gust=values[2] if len(values) == 3 else 0.0)


def _parse_choices(
    specs: tuple[str, ...] | list[str], option: str, noun: str, choices: tuple[str, ...], default: str | None
) -> list[str | None]:
    """``UAV=CHOICE`` words, one per UAV (case-insensitive), over ``default`` for a UAV not named."""
    out: list[str | None] = [default, default]
    for spec in specs:
        u, rest = _split(spec, option, f"UAV={noun.upper()}, {noun.upper()} one of {', '.join(choices)}")
        choice = rest.lower()
        if choice not in choices:
            raise InputError(f"{option} {spec!r}: unknown {noun} {rest!r} (choose {', '.join(choices)})")
        out[u] = choice
    return out


def parse_gripper_faults(specs: tuple[str, ...] | list[str]) -> tuple[str | None, str | None]:
    """``["uav2=never-attach"]`` -> (None, "never-attach")."""
    out = _parse_choices(specs, "--gripper-fault", "fault", GRIPPER_FAULTS, None)
    return out[0], out[1]


def parse_joints(specs: tuple[str, ...] | list[str]) -> tuple[str, str]:
    """``["uav1=locked"]`` -> ("locked", "free")."""
    first, second = _parse_choices(specs, "--joint", "joint", JOINTS, "free")
    assert first is not None and second is not None  # the default is a joint
    return first, second


def parse_object(specs: tuple[str, ...] | list[str]) -> dict[str, float]:
    """``["mass=2.5", "string_length=0.5"]`` -> {"mass": 2.5, "string_length": 0.5}: any `ObjectParams` field."""
    from dataclasses import fields

    known = [f.name for f in fields(ObjectParams)]
    out: dict[str, float] = {}
    for spec in specs:
        key, sep, value = spec.partition("=")
        key = key.strip().lower()
        if not sep or not value.strip():
            raise InputError(f"--object {spec!r}: expected KEY=VALUE, e.g. mass=2.5")
        if key not in known:
            raise InputError(f"--object {spec!r}: unknown key {key!r} (known: {', '.join(known)})")
        out[key] = _number(value, f"--object {key}")
    return out
