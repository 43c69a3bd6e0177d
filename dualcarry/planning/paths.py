"""The 4-D path (x1, y1, x2, y2) of the pair as the trajectory code takes it: validated, without repeats."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError


def as_path(path: ArrayLike, where: str = "path") -> np.ndarray:
    """``path`` as a finite (K, 4) float array, K >= 1."""
    arr = np.asarray(path, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 4 or arr.shape[0] < 1:
        raise InputError(f"{where}: expected a (K, 4) array of x1, y1, x2, y2 with K >= 1, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{where}: holds a non-finite number")
    return arr


def drop_repeats(path: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Remove nodes that repeat the node before them (neither UAV moves)."""
    if len(path) < 2:
        return path
    step = np.maximum(np.hypot(*(path[1:, 0:2] - path[:-1, 0:2]).T), np.hypot(*(path[1:, 2:4] - path[:-1, 2:4]).T))
    keep = np.concatenate([[True], step > eps])
    out = path[keep]
    if not np.array_equal(out[-1], path[-1]):  # keep the exact goal
        out[-1] = path[-1]
    return np.asarray(out)


def start_heading(path: np.ndarray) -> float:
    """Default heading: the start yaw of the object, the direction from UAV1 to UAV2 at the first node."""
    return math.atan2(path[0, 3] - path[0, 1], path[0, 2] - path[0, 0])
