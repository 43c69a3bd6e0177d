"""The plan document (SPEC §3 `json`): what `dualcarry plan` writes and every other command reads back.

One JSON object, written through `atomic_write`. Floats are written with Python's shortest round-trip repr,
so `load_plan(save_plan(doc))` gives back the same numbers bit for bit.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._core import PlanParams
from .errors import InputError
from .fileio import atomic_write

FORMAT = "dualcarry-plan"
FORMAT_VERSION = 1


@dataclass
class Trajectory:
    """Both UAVs on one time axis: sample i of uav1 and of uav2 is the same instant ``t[i]``.

    ``uav1`` and ``uav2`` are (N, 4) arrays of ``x, y, z, heading`` (metres, radians), ``t`` is (N,) seconds.
    """

    dt: float
    t: np.ndarray
    uav1: np.ndarray
    uav2: np.ndarray

    def distance(self) -> np.ndarray:
        """Planned distance between the UAV centres at each sample (horizontal, metres)."""
        return np.asarray(np.hypot(self.uav2[:, 0] - self.uav1[:, 0], self.uav2[:, 1] - self.uav1[:, 1]))

    def to_dict(self) -> dict[str, Any]:
        return {"dt": self.dt, "t": self.t.tolist(), "uav1": self.uav1.tolist(), "uav2": self.uav2.tolist()}

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "trajectory") -> Trajectory:
        dt = _number(data, "dt", where)
        t = _array(data, "t", where, (None,))
        uav1 = _array(data, "uav1", where, (None, 4))
        uav2 = _array(data, "uav2", where, (None, 4))
        if not (len(t) == len(uav1) == len(uav2)):
            raise InputError(f"{where}: t, uav1 and uav2 have different lengths ({len(t)}, {len(uav1)}, {len(uav2)})")
        return cls(dt=dt, t=t, uav1=uav1, uav2=uav2)


@dataclass
class PlanDocument:
    """A planning run and what was made of it. ``path`` is the planner's raw tree path (K, 4) of
    ``x1, y1, x2, y2``; ``smoothed_path`` the path after shortcutting (None with ``--no-smooth``);
    ``trajectory`` the time-parameterized samples (None until sampled)."""

    map_name: str
    map_sha256: str
    map_file: str
    algorithm: str
    guide: str | None
    seed: int
    parameters: PlanParams
    success: bool
    reason: str
    stats: dict[str, Any]
    path: np.ndarray
    guide_path: np.ndarray | None = None
    smoothed_path: np.ndarray | None = None
    trajectory: Trajectory | None = None
    dualcarry_version: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if isinstance(self.parameters, dict):  # the plain dict of earlier versions
            self.parameters = _parameters({"parameters": self.parameters, "guide": self.guide}, "plan")

    def flown_path(self) -> np.ndarray:
        """The path the trajectory follows: the smoothed one when there is one."""
        return self.smoothed_path if self.smoothed_path is not None else self.path

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "dualcarry_version": self.dualcarry_version,
            "map": {"name": self.map_name, "sha256": self.map_sha256, "file": self.map_file},
            "algorithm": self.algorithm,
            "guide": self.guide,
            "seed": self.seed,
            "parameters": self.parameters.to_dict(),
            "success": self.success,
            "reason": self.reason,
            "stats": self.stats,
            "path": self.path.tolist(),
            "guide_path": None if self.guide_path is None else self.guide_path.tolist(),
            "smoothed_path": None if self.smoothed_path is None else self.smoothed_path.tolist(),
            "trajectory": None if self.trajectory is None else self.trajectory.to_dict(),
            "extra": self.extra,
        }

    @classmethod
    def from_dict(cls, data: Any, where: str = "plan") -> PlanDocument:
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise InputError(f'{where}: not a dualcarry plan (no "format": "{FORMAT}")')
        if data.get("format_version") != FORMAT_VERSION:
            raise InputError(f"{where}: plan format_version {data.get('format_version')!r} is not {FORMAT_VERSION}")
        map_info = _get(data, "map", where, dict)
        return cls(
            map_name=_get(map_info, "name", f"{where}: map", str),
            map_sha256=_get(map_info, "sha256", f"{where}: map", str),
            map_file=_get(map_info, "file", f"{where}: map", str),
            algorithm=_get(data, "algorithm", where, str),
            guide=_get(data, "guide", where, (str, type(None))),
            seed=_get(data, "seed", where, int),
            parameters=_parameters(data, where),
            success=_get(data, "success", where, bool),
            reason=_get(data, "reason", where, str),
            stats=_get(data, "stats", where, dict),
            path=_array(data, "path", where, (None, 4)),
            guide_path=None if data.get("guide_path") is None else _array(data, "guide_path", where, (None, 2)),
            smoothed_path=None
            if data.get("smoothed_path") is None
            else _array(data, "smoothed_path", where, (None, 4)),
            trajectory=None
            if data.get("trajectory") is None
            else Trajectory.from_dict(_get(data, "trajectory", where, dict), f"{where}: trajectory"),
            dualcarry_version=_get(data, "dualcarry_version", where, str),
            extra=data.get("extra") or {},
        )


def save_plan(doc: PlanDocument, path: str | Path) -> Path:
    """Write ``doc`` as JSON to ``path`` atomically and return the path."""
    path = Path(path)
    with atomic_write(path, "w", encoding="utf-8") as handle:
        json.dump(doc.to_dict(), handle, allow_nan=False)
        handle.write("\n")
    return path


def load_plan(path: str | Path) -> PlanDocument:
    """Read a plan written by `save_plan`; a missing, truncated or foreign file raises `InputError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise InputError(f"{path}: cannot read plan: {err.strerror or err}") from None
    except UnicodeDecodeError as err:
        raise InputError(f"{path}: not a plan: byte {err.start} is not UTF-8 text") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: line {err.lineno}: not valid JSON: {err.msg}") from None
    return PlanDocument.from_dict(data, where=str(path))


def _parameters(data: dict[str, Any], where: str) -> PlanParams:
    """The plan's `PlanParams`. Files written before the parameters were one object stored ``guide_resolution``
    as null for the unguided planners and the guide method only at the top level; both are read as meant."""
    stored = dict(_get(data, "parameters", where, dict))
    if "guide_resolution" in stored and stored["guide_resolution"] is None:
        del stored["guide_resolution"]
    if "guide" not in stored and isinstance(data.get("guide"), str):
        stored["guide"] = data["guide"]
    try:
        return PlanParams.from_dict(stored)
    except (TypeError, ValueError) as err:
        raise InputError(f"{where}: parameters: {err}") from None


def _get(data: dict[str, Any], key: str, where: str, kind: type | tuple[type, ...]) -> Any:
    if key not in data:
        raise InputError(f"{where}: missing key {key!r}")
    value = data[key]
    if kind is int and isinstance(value, bool) or not isinstance(value, kind):
        raise InputError(f"{where}: key {key!r} has the wrong type ({type(value).__name__})")
    return value


def _number(data: dict[str, Any], key: str, where: str) -> float:
    value = _get(data, key, where, (int, float))
    if isinstance(value, bool) or not math.isfinite(value):
        raise InputError(f"{where}: key {key!r} is not a finite number")
    return float(value)


def _array(data: dict[str, Any], key: str, where: str, shape: tuple[int | None, ...]) -> np.ndarray:
    raw = _get(data, key, where, list)
    try:
        arr = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{where}: key {key!r} is not an array of numbers") from None
    if len(raw) == 0:
        arr = arr.reshape((0,) + tuple(int(n or 0) for n in shape[1:]))
    if arr.ndim != len(shape) or any(want is not None and got != want for got, want in zip(arr.shape, shape)):
        raise InputError(f"{where}: key {key!r} has shape {arr.shape}, expected {shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{where}: key {key!r} holds a non-finite number")
    return arr
