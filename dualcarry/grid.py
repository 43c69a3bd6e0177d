"""The grid layer (SPEC §6): distance transforms and 8-connected grid search, computed in the Rust core.

Cells are ``(row, col)``; arrays are ``(H, W)``. Moves are 8-connected, orthogonal steps cost 1 and diagonal
ones √2, and a diagonal step needs both cells beside it free (no corner cutting). See docs/grid.md.
"""

from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from . import _core
from .errors import InputError

__all__ = ["distance_transform", "astar", "dijkstra", "METHODS"]

METHODS = ("exact", "chamfer3", "chamfer5")


def _grid(a, name: str) -> np.ndarray:
    arr = np.asarray(a)
    if arr.ndim != 2:
        raise InputError(f"{name} must be a 2-D array, got shape {arr.shape}")
    if arr.dtype != np.bool_:
        if not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.bool_)):
            raise InputError(f"{name} must be a bool array (True/False), got dtype {arr.dtype}")
        arr = arr != 0
    return np.ascontiguousarray(arr)


def _cell(c, shape, name: str) -> Tuple[int, int]:
    try:
        r, k = (int(v) for v in c)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a (row, col) pair of integers, got {c!r}") from None
    if not (0 <= r < shape[0] and 0 <= k < shape[1]):
        raise InputError(f"{name} cell ({r}, {k}) lies outside the {shape[0]} × {shape[1]} grid")
    return r, k


def _call(fn, *args):
    try:
        return fn(*args)
    except _core.CoreInputError as err:
        raise InputError(str(err)) from None


def distance_transform(occupied, method: str = "exact") -> np.ndarray:
    """Distance from every cell centre to the nearest occupied cell centre, in cells.

    ``occupied``: (H, W) bool, True = obstacle. ``method``: ``"exact"`` (exact Euclidean, Meijster's
    algorithm), ``"chamfer3"`` or ``"chamfer5"`` (the thesis's two-pass mask transform with 3×3 or 5×5
    Euclidean masks: never below the exact value, at most 8.24 % / 2.75 % above it). Returns (H, W) float64,
    0 on obstacles, ``inf`` everywhere when there is no obstacle.
    """
    if method not in METHODS:
        raise InputError(f"unknown distance transform method {method!r}; choose one of {', '.join(METHODS)}")
    occ = _grid(occupied, "occupied")
    return _call(_core.grid_distance_transform, occ, method)


def astar(free, start, goal) -> Optional[Tuple[np.ndarray, float]]:
    """Shortest 8-connected path from ``start`` to ``goal`` (``(row, col)``) over ``free`` cells (True =
    passable), by A* with the octile heuristic. Returns ``(cells, length)``: a (K, 2) int64 array from start
    to goal inclusive and the length in cells; ``None`` when the goal is unreachable or either end is blocked.
    """
    f = _grid(free, "free")
    return _call(_core.grid_astar, f, _cell(start, f.shape, "start"), _cell(goal, f.shape, "goal"))


def dijkstra(free, start, goal, weights=None) -> Optional[Tuple[np.ndarray, float]]:
    """Dijkstra on the same graph as :func:`astar`; without ``weights`` the same optimal length.

    ``weights``: optional (H, W) array of finite non-negative cell weights; the move from cell u to cell v
    then costs ``step · (w[u] + w[v]) / 2`` with step 1 or √2. The returned length is always the geometric
    length of the path found, in cells.
    """
    f = _grid(free, "free")
    s, g = _cell(start, f.shape, "start"), _cell(goal, f.shape, "goal")
    w = None
    if weights is not None:
        w = np.ascontiguousarray(weights, dtype=np.float64)
        if w.shape != f.shape:
            raise InputError(f"weights have shape {w.shape}, the grid {f.shape}")
    return _call(_core.grid_dijkstra, f, s, g, w)
