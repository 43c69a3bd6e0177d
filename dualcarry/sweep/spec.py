"""The sweep file (docs/sweep.md): which maps, planners and parameter grids, seeds and, optionally, simulated
flights with drawn start offsets, stalls and wind. `load_spec` reads and checks all of it before any work starts:
a bad entry is one `InputError` line naming the file, the line and the entry (exit 2)."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError, SafeConstructor

from .._core import PlanParams
from ..errors import InputError
from ..maps.shipped import missing_map_hint, shipped_path
from ..planparams import ALGORITHMS
from ..simulation.params import MISSIONS, parse_uav
from ..yamlio import LOADER, describe_error, one_line

#: The map generators a sweep may name (`dualcarry.maps.generate`).
GENERATORS = ("random",)
_TOP_KEYS = ("name", "seed", "maps", "planners", "seeds", "simulate", "batch_size")
_SIM_KEYS = ("flights", "mission", "sync", "grippers", "start_offset", "stall", "wind", "max_time")
_STALL_KEYS = ("uav", "start", "duration", "probability")
_WIND_KEYS = ("mean_x", "mean_y", "gust")
_DISTRIBUTIONS = ("uniform", "normal", "choice")


@dataclass(frozen=True)
class MapEntry:
    """One map of the sweep: a file (its bytes travel to the workers, so they need no shared folder) or the
    map generator's seed."""

    label: str
    path: str | None = None
    data: bytes | None = None
    generated_seed: int | None = None


@dataclass(frozen=True)
class PlannerConfig:
    """One point of a planner's parameter grid: the fields given (``algorithm`` included) and a label."""

    label: str
    fields: tuple[tuple[str, Any], ...]

    @property
    def algorithm(self) -> str:
        return str(dict(self.fields)["algorithm"])


@dataclass(frozen=True)
class Distribution:
    """A number drawn per flight: ``fixed`` (``value``), ``uniform`` [a, b], ``normal`` (mean, sd) or
    ``choice`` among ``values``."""

    kind: str
    values: tuple[Any, ...]

    def draw(self, rng: Any) -> Any:
        if self.kind == "fixed":
            return self.values[0]
        if self.kind == "uniform":
            return float(rng.uniform(self.values[0], self.values[1]))
        if self.kind == "normal":
            return float(rng.normal(self.values[0], self.values[1]))
        return self.values[int(rng.integers(len(self.values)))]


@dataclass(frozen=True)
class SimulateSpec:
    flights: int
    mission: str
    sync: bool
    grippers: bool
    max_time: float | None
    start_offset: tuple[Distribution, Distribution]
    stall: dict[str, Distribution] | None
    wind: dict[str, Distribution]


@dataclass(frozen=True)
class SweepSpec:
    file: str
    name: str
    seed: int
    maps: tuple[MapEntry, ...]
    planners: tuple[PlannerConfig, ...]
    seeds: int | tuple[int, ...]
    simulate: SimulateSpec | None
    batch_size: int | None
    fingerprint: str = field(default="", compare=False)

    @property
    def seed_count(self) -> int:
        return self.seeds if isinstance(self.seeds, int) else len(self.seeds)


_SCALARS = SafeConstructor()


class _Lines:
    """The YAML line of every entry (``planners[1].algorithm``), for the error messages."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.lines: dict[str, int] = {}

    def value(self, node: yaml.Node, path: str) -> Any:
        self.lines[path] = node.start_mark.line + 1
        if isinstance(node, yaml.MappingNode):
            out: dict[str, Any] = {}
            for key_node, value_node in node.value:
                key = str(key_node.value)
                sub = f"{path}.{key}" if path else key
                if key in out:
                    raise InputError(f"{self.file}:{key_node.start_mark.line + 1}: {sub}: duplicate key")
                out[key] = self.value(value_node, sub)
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.value(item, f"{path}[{i}]") for i, item in enumerate(node.value)]
        try:
            return _SCALARS.construct_object(node)
        except (ConstructorError, ValueError) as err:
            problem = err.problem if isinstance(err, ConstructorError) and err.problem else str(err)
            raise InputError(
                f"{self.file}:{node.start_mark.line + 1}: {path}: unreadable value: {one_line(problem)}"
            ) from None

    def fail(self, path: str, message: str) -> InputError:
        probe = path
        while probe and probe not in self.lines:
            probe = probe.rpartition(".")[0] if "." in probe else probe.rpartition("[")[0]
        line = self.lines.get(probe)
        where = f"{self.file}:{line}" if line is not None else self.file
        return InputError(f"{where}: {path}: {message}")


def _int(lines: _Lines, value: Any, path: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise lines.fail(path, f"must be an integer >= {minimum}, got {value!r}")
    if value >= 2**63:  # the results' integer columns are int64
        raise lines.fail(path, f"must be below 2**63, got {value}")
    return int(value)


def _number(lines: _Lines, value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise lines.fail(path, f"must be a finite number, got {value!r}")
    return float(value)


def _unknown(lines: _Lines, data: dict[str, Any], allowed: tuple[str, ...], path: str) -> None:
    for key in data:
        if key not in allowed:
            where = f"{path}.{key}" if path else key
            raise lines.fail(where, f"unknown key (allowed: {', '.join(allowed)})")


def _maps(lines: _Lines, value: Any, base: Path) -> tuple[MapEntry, ...]:
    from ..maps import MapError, load_map
    from ..maps.generate import random_map

    if not isinstance(value, list) or not value:
        raise lines.fail("maps", "must be a non-empty list of map files, shipped names or generators")
    out: list[MapEntry] = []
    for i, item in enumerate(value):
        path = f"maps[{i}]"
        if isinstance(item, dict):
            _unknown(lines, item, ("generator", "seeds"), path)
            generator = item.get("generator")
            if generator not in GENERATORS:
                raise lines.fail(f"{path}.generator", f"unknown map generator {generator!r} (choose random)")
            seeds = _seed_list(lines, item.get("seeds"), f"{path}.seeds", count_from=0)
            for seed in seeds:
                random_map(seed)  # the generator's own checks (start and goal feasible)
                out.append(MapEntry(label=f"generated-{seed}", generated_seed=seed))
            continue
        if not isinstance(item, str) or not item.strip():
            raise lines.fail(path, f"a map is a file, a shipped name or {{generator: random, seeds: N}}, got {item!r}")
        candidate = base / item
        file = candidate if candidate.exists() else Path(item) if Path(item).exists() else shipped_path(item)
        if file is None:
            raise lines.fail(path, f"{item}: no such map file{missing_map_hint(Path(item))}")
        try:
            m = load_map(file)
            data = file.read_bytes()
        except MapError as err:
            raise lines.fail(path, str(err)) from None
        except OSError as err:
            raise lines.fail(path, f"{file}: cannot read map: {err.strerror or err}") from None
        out.append(MapEntry(label=m.name, path=str(file.resolve()), data=data))
    labels = [m.label for m in out]
    for label in labels:
        if labels.count(label) > 1:
            raise lines.fail("maps", f"the map {label!r} is named twice (map names label the results)")
    return tuple(out)


def _seed_list(lines: _Lines, value: Any, path: str, count_from: int | None) -> tuple[int, ...]:
    if isinstance(value, list):
        if not value:
            raise lines.fail(path, "empty list: nothing to run")
        seeds = tuple(_int(lines, v, f"{path}[{i}]", 0) for i, v in enumerate(value))
        if len(set(seeds)) != len(seeds):
            raise lines.fail(path, "a seed is listed twice")
        return seeds
    count = _int(lines, value, path, 1)
    return tuple(range(count_from or 0, (count_from or 0) + count))


def _label(fields: dict[str, Any]) -> str:
    rest = " ".join(f"{k}={_text(v)}" for k, v in fields.items() if k != "algorithm")
    return f"{fields['algorithm']} {rest}".strip()


def _text(value: Any) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def _planners(lines: _Lines, value: Any) -> tuple[PlannerConfig, ...]:
    if not isinstance(value, list) or not value:
        raise lines.fail("planners", "must be a non-empty list of {algorithm: ..., parameter: value or [grid]}")
    out: list[PlannerConfig] = []
    for i, item in enumerate(value):
        path = f"planners[{i}]"
        if not isinstance(item, dict):
            raise lines.fail(path, f"a planner is a mapping such as {{algorithm: trrt-path}}, got {item!r}")
        algorithm = item.get("algorithm", "trrt-path")
        if not isinstance(algorithm, str) or algorithm.lower() not in ALGORITHMS:
            raise lines.fail(f"{path}.algorithm", f"unknown planner {algorithm!r} (choose {', '.join(ALGORITHMS)})")
        axes: list[tuple[str, list[Any]]] = []
        for key, v in item.items():
            if key == "algorithm":
                continue
            if key == "seed":
                raise lines.fail(f"{path}.seed", "the planner's seed comes from the sweep's `seeds`")
            if key not in PlanParams.field_names():
                raise lines.fail(f"{path}.{key}", "unknown planner parameter (dualcarry plan --list-params)")
            values = v if isinstance(v, list) else [v]
            if not values:
                raise lines.fail(f"{path}.{key}", "empty grid: give at least one value")
            axes.append((key, values))
        for combo in itertools.product(*(values for _, values in axes)):
            fields = {"algorithm": algorithm.lower(), **{k: c for (k, _), c in zip(axes, combo)}}
            try:
                PlanParams.for_algorithm(fields["algorithm"]).replace(
                    **{k: v for k, v in fields.items() if k != "algorithm"}
                )
            except (TypeError, ValueError) as err:
                raise lines.fail(path, str(err)) from None
            out.append(PlannerConfig(label=_label(fields), fields=tuple(fields.items())))
    labels = [p.label for p in out]
    for label in labels:
        if labels.count(label) > 1:
            raise lines.fail("planners", f"the planner {label!r} is given twice")
    return tuple(out)


def _distribution(lines: _Lines, value: Any, path: str, non_negative: bool = True) -> Distribution:
    if isinstance(value, dict):
        if len(value) != 1 or next(iter(value)) not in _DISTRIBUTIONS:
            raise lines.fail(
                path,
                f"a distribution is one of {{uniform: [a, b]}}, {{normal: [mean, sd]}}, "
                f"{{choice: [...]}}, got {value!r}",
            )
        kind, args = next(iter(value.items()))
        if not isinstance(args, list) or not args:
            raise lines.fail(f"{path}.{kind}", f"expected a list, got {args!r}")
        nums = tuple(_number(lines, a, f"{path}.{kind}[{i}]") for i, a in enumerate(args))
        if kind in ("uniform", "normal") and len(nums) != 2:
            raise lines.fail(f"{path}.{kind}", "expected two numbers")
        if kind == "uniform" and nums[0] > nums[1]:
            raise lines.fail(f"{path}.{kind}", f"the lower bound {nums[0]} is above the upper {nums[1]}")
        if kind == "normal" and nums[1] < 0:
            raise lines.fail(f"{path}.{kind}", "the standard deviation cannot be negative")
        if non_negative and kind == "normal":
            raise lines.fail(f"{path}.{kind}", "this value cannot be negative: use uniform or choice")
        if non_negative and min(nums if kind != "normal" else nums[:1]) < 0:
            raise lines.fail(f"{path}.{kind}", "this value cannot be negative")
        return Distribution(kind, nums)
    number = _number(lines, value, path)
    if non_negative and number < 0:
        raise lines.fail(path, f"cannot be negative, got {number}")
    return Distribution("fixed", (number,))


def _uav_choice(lines: _Lines, value: Any, path: str) -> Distribution:
    names = value["choice"] if isinstance(value, dict) and list(value) == ["choice"] else [value]
    if not isinstance(names, list) or not names:
        raise lines.fail(path, "expected uav1, uav2 or {choice: [uav1, uav2]}")
    try:
        uavs = tuple(parse_uav(str(n), path) for n in names)
    except InputError as err:
        raise lines.fail(path, str(err).partition(": ")[2]) from None
    return Distribution("fixed" if len(uavs) == 1 else "choice", uavs)


def _simulate(lines: _Lines, value: Any) -> SimulateSpec | None:
    if value is None:
        return None
    if not isinstance(value, dict):
        raise lines.fail("simulate", "must be a mapping (docs/sweep.md)")
    _unknown(lines, value, _SIM_KEYS, "simulate")
    mission = value.get("mission", "carry")
    if mission not in MISSIONS:
        raise lines.fail("simulate.mission", f"unknown mission {mission!r} (choose {', '.join(MISSIONS)})")
    for key in ("sync", "grippers"):
        if not isinstance(value.get(key, True), bool):
            raise lines.fail(f"simulate.{key}", "must be true or false")
    offsets = value.get("start_offset", {})
    if not isinstance(offsets, dict):
        raise lines.fail("simulate.start_offset", "must be a mapping {uav1: ..., uav2: ...}")
    _unknown(lines, offsets, ("uav1", "uav2"), "simulate.start_offset")
    start = tuple(_distribution(lines, offsets.get(u, 0.0), f"simulate.start_offset.{u}") for u in ("uav1", "uav2"))
    stall = None
    if value.get("stall") is not None:
        raw = value["stall"]
        if not isinstance(raw, dict):
            raise lines.fail("simulate.stall", "must be a mapping {uav, start, duration, probability}")
        _unknown(lines, raw, _STALL_KEYS, "simulate.stall")
        for key in ("uav", "start", "duration"):
            if key not in raw:
                raise lines.fail(f"simulate.stall.{key}", "missing")
        probability = _number(lines, raw.get("probability", 1.0), "simulate.stall.probability")
        if not 0 <= probability <= 1:
            raise lines.fail("simulate.stall.probability", f"must be in [0, 1], got {probability}")
        stall = {
            "uav": _uav_choice(lines, raw["uav"], "simulate.stall.uav"),
            "start": _distribution(lines, raw["start"], "simulate.stall.start"),
            "duration": _distribution(lines, raw["duration"], "simulate.stall.duration"),
            "probability": Distribution("fixed", (probability,)),
        }
        duration = stall["duration"]
        if min(duration.values) <= 0:
            raise lines.fail("simulate.stall.duration", "a stall's duration must be positive")
    wind_raw = value.get("wind", {})
    if not isinstance(wind_raw, dict):
        raise lines.fail("simulate.wind", "must be a mapping {mean_x, mean_y, gust}")
    _unknown(lines, wind_raw, _WIND_KEYS, "simulate.wind")
    wind = {
        key: _distribution(lines, wind_raw.get(key, 0.0), f"simulate.wind.{key}", non_negative=key == "gust")
        for key in _WIND_KEYS
    }
    max_time = value.get("max_time")
    if max_time is not None and not _number(lines, max_time, "simulate.max_time") > 0:
        raise lines.fail("simulate.max_time", "must be positive")
    return SimulateSpec(
        flights=_int(lines, value.get("flights", 1), "simulate.flights", 1),
        mission=mission,
        sync=bool(value.get("sync", True)),
        grippers=bool(value.get("grippers", True)),
        max_time=None if max_time is None else float(max_time),
        start_offset=(start[0], start[1]),
        stall=stall,
        wind=wind,
    )


def parse_spec(text: str, file: str = "<sweep>", base: Path | None = None) -> SweepSpec:
    """Check a sweep given as YAML text; ``base`` is the folder relative map paths start from."""
    lines = _Lines(file)
    try:
        nodes = list(yaml.compose_all(text, Loader=LOADER))
    except yaml.YAMLError as err:
        line, problem = describe_error(err)
        where = f"{file}:{line}" if line is not None else file
        raise InputError(f"{where}: not valid YAML: {problem}") from None
    if not nodes or nodes[0] is None:
        raise InputError(f"{file}: empty sweep file")
    data = lines.value(nodes[0], "")
    if not isinstance(data, dict):
        raise InputError(f"{file}: a sweep file is a mapping with maps, planners and seeds (docs/sweep.md)")
    _unknown(lines, data, _TOP_KEYS, "")
    for key in ("maps", "planners", "seeds"):
        if key not in data:
            raise InputError(f"{file}: {key}: missing (a sweep names maps, planners and seeds)")
    name = data.get("name", Path(file).stem)
    if not isinstance(name, str):
        raise lines.fail("name", "must be text")
    seed = _int(lines, data.get("seed", 0), "seed", 0)
    maps = _maps(lines, data["maps"], base or Path("."))
    planners = _planners(lines, data["planners"])
    seeds: int | tuple[int, ...]
    seeds = (
        _seed_list(lines, data["seeds"], "seeds", None)
        if isinstance(data["seeds"], list)
        else _int(lines, data["seeds"], "seeds", 1)
    )
    simulate = _simulate(lines, data.get("simulate"))
    batch = data.get("batch_size")
    batch_size = None if batch is None else _int(lines, batch, "batch_size", 1)
    spec = SweepSpec(file, name, seed, maps, planners, seeds, simulate, batch_size)
    return _with_fingerprint(spec, data)


def _with_fingerprint(spec: SweepSpec, data: dict[str, Any]) -> SweepSpec:
    """What identifies the sweep's runs (the file's content and the maps' bytes, not the batch size): a resume
    continues only the same sweep."""
    digest = hashlib.sha256()
    digest.update(json.dumps({k: v for k, v in data.items() if k != "batch_size"}, sort_keys=True).encode())
    for m in spec.maps:
        digest.update(hashlib.sha256(m.data or str(m.generated_seed).encode()).digest())
    return SweepSpec(**{**spec.__dict__, "fingerprint": digest.hexdigest()})


def load_spec(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and check a sweep file (docs/sweep.md). Raises `InputError` with one line naming the entry."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"{path}: cannot read the sweep file: {getattr(err, 'strerror', None) or err}") from None
    return parse_spec(text, str(path), path.parent)
