#!/usr/bin/env python3
"""The least deformation a map demands of the pair (issue #21): a resolution-complete lattice search, bracketed.

    python3 benches/deformation_reference.py MAP_OR_KIND:SEED ... [--resolution XY_M THETA_DEG] [--json] [--plot PNG]

At a fixed UAV distance d the pair is a rigid body (centre x, y and heading θ). Its states on a lattice (centres
every XY_M metres, headings every THETA_DEG degrees over [0, π): the two UAVs are alike, so the pair turned by π
covers the same ground) are labelled free or not from the exact signed clearance of the map's free region,
sampled every XY_M / 2 metres by the independent checker (tests/reference_geometry.py) and read through its
1-Lipschitz bound. Free states are joined into connected components (θ periodic) slice by slice with a union-find;
a path passes at d when the start's state and the goal's are in one component. Bisection on d, closing up from the
ideal distance l (and stretching, where the band allows it and a stretched pair passes at all), gives the least
max |d − l| with which a fixed-d path passes, bracketed from both sides:

- **lower bound** (optimistic): the lattice rounding counted in the pair's favour. A state is free when every part
  might be: each UAV centre's clearance ≥ r − ρ and every sample of the object's axis ≥ w/2 − ρ, with
  ρ = XY/√2 + (d/2)·Δθ/2 the farthest a part of any continuous configuration lies from its nearest lattice
  state's, and 26-neighbour connectivity (a continuous path's nearest lattice states are 26-neighbours). Where
  this lattice does not connect start and goal, no continuous pair at that d does: the bound is the largest
  deformation at which it still fails.
- **feasible bound**: every clearance inflated by the rounding of the sample points (XY/(2√2)), by half the
  largest move of any point of the pair between neighbouring states (a diagonal step in a slice, or a heading
  step in place) and, for the object, by the covering radius of its axis samples; 4 neighbours in a slice and
  the heading steps join them (the path's A* in a slice also steps diagonally where both cells beside the step
  are free). The path it returns (2-D A* inside each slice's component, the core's grid search) is verified
  edge by edge as straight motions by the world's exact motion check and by the independent checker, from the
  start at l (closing up in place) to the goal at l (a half turn at the goal where the lattice arrives turned
  by π); the figure reported is that path's exact max |d − l| over its motions. A path that fails a check is
  reported, never counted.

Bisection assumes that a pair that passes at some deformation passes at any larger one (true of the corridors
of the forced kinds, where only corners limit the pair's length). The bounds are for paths that hold one d; a
path may vary d, and where a shorter pair is not freer than a longer one (its discs are wider than its object)
such a path could need less. The search runs on a coarse lattice (twice the resolution) first and refines its
bracket on the fine one. Also reported: the integrated cost (eq. 6.1 over arc length, the core's
path_statistics) of the verified path, an upper bound on the least cost integrated along any path (it holds
the squeeze from start to goal). Results are cached by benches/deformation_bench.py, keyed by the map's sha256.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import deque
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference_geometry import Geometry  # noqa: E402

import dualcarry as dc  # noqa: E402
from dualcarry import _core  # noqa: E402
from dualcarry import grid as dgrid  # noqa: E402
from dualcarry.maps.generate import KINDS, generated_map  # noqa: E402

#: The default lattice: centres every 2 cm, headings every 1°.
DEFAULT_XY = 0.02
DEFAULT_THETA_DEG = 1.0
#: Spacing of the object axis samples (m) on the fine lattice and on the coarse one.
AXIS_SPACING = 0.08
#: Bisection stops when the bracket on the deformation is this narrow (m), on the coarse and the fine lattice.
COARSE_TOLERANCE = 0.02
FINE_TOLERANCE = 0.01
#: The closest the search goes to the band's limits (m): straight motions between turned states dip below d.
BAND_MARGIN = 0.002
#: Print each lattice search on stderr (--verbose).
VERBOSE = False
#: Steps of the half turn at the goal (the straight 4-D motion between two headings is a chord).
HALF_TURN_STEPS = 72


def load(spec: str) -> dc.Map:
    """A map file, a shipped map's name, or KIND:SEED of the generator."""
    if ":" in spec and not Path(spec).exists():
        kind, seed = spec.rsplit(":", 1)
        if kind in KINDS:
            return generated_map(kind, int(seed))
    return dc.load_map(spec)


class Field:
    """The signed exact clearance of the free region on a grid every half lattice spacing over the map's box,
    padded by ``pad`` cells on each side (outside the border it is negative); exact wherever it lies between 0
    and ``high`` (above every threshold that reads it)."""

    def __init__(
        self,
        geometry: Geometry,
        bounds: tuple[float, float, float, float],
        lattice_xy: float,
        reach: float,
        high: float,
    ):
        self.spacing = lattice_xy / 2
        x0, y0, x1, y1 = bounds
        self.cells = (int(math.floor((x1 - x0) / lattice_xy)) + 1, int(math.floor((y1 - y0) / lattice_xy)) + 1)
        self.pad = int(math.ceil(reach / self.spacing)) + 2
        nx = 2 * (self.cells[0] - 1) + 2 * self.pad + 1
        ny = 2 * (self.cells[1] - 1) + 2 * self.pad + 1
        self.origin = (x0 - self.pad * self.spacing, y0 - self.pad * self.spacing)
        self.lattice_origin = (x0, y0)
        xs = self.origin[0] + self.spacing * np.arange(nx)
        ys = self.origin[1] + self.spacing * np.arange(ny)
        # Exact on every 4th point first; a point whose nearest such sample (≤ 2√2 spacings away: the clearance
        # is 1-Lipschitz) is farther than `high` inside, or than 0 outside, is decided by it: it is set beyond
        # every threshold (`high` + 1 m, or −1 m) and only the band between is computed exactly.
        sub = geometry.point_clearance(
            np.column_stack([g.ravel() for g in np.meshgrid(xs[::4], ys[::4], indexing="ij")])
        )
        sub = sub.reshape(len(xs[::4]), len(ys[::4]))
        near = sub[np.minimum((np.arange(nx) + 2) // 4, sub.shape[0] - 1)][
            :, np.minimum((np.arange(ny) + 2) // 4, sub.shape[1] - 1)
        ]
        slack = 2 * math.sqrt(2) * self.spacing
        self.clearance = np.where(near > high + slack, high + 1.0, -1.0)
        band = np.flatnonzero((near <= high + slack) & (near >= -slack))
        bi, bj = np.divmod(band, ny)
        self.clearance[bi, bj] = geometry.point_clearance(np.column_stack([xs[bi], ys[bj]]))
        self.clearance = np.ascontiguousarray(self.clearance)  # slice_free reads it as one flat array
        self.shape = (nx, ny)


@dataclass
class Side:
    """One side of the bracket at one resolution and distance: thresholds on the clearance grid."""

    feasible: bool  # True: the inflated (feasible) lattice; False: the optimistic one
    disc: float
    axis: float
    axis_t: np.ndarray  # positions of the axis samples along the pair, from its centre (m)


def side_for(f: dc.maps.model.Formation, d: float, xy: float, dtheta: float, fld: Field, feasible: bool) -> Side:
    r, h = f.uav_radius, f.object_width / 2
    residual = fld.spacing / math.sqrt(2)
    k = max(1, int(math.ceil(d / AXIS_SPACING)))
    s = d / k
    t = -d / 2 + (np.arange(k) + 0.5) * s
    if feasible:
        # The largest move of any point of the pair between neighbouring states, halved: a diagonal step in a
        # slice, or a heading step in place (the UAVs on chords of (d/2)·Δθ, the object's sides turning).
        margin = max(math.sqrt(2) * xy / 2, (d / 2) * dtheta / 2 + h * dtheta)
        cover = math.sqrt((s / 2) ** 2 + h * h)
        # Axis samples whose covering disc lies in a UAV disc are certified by the disc's own test.
        t = t[np.minimum(np.abs(t + d / 2), np.abs(t - d / 2)) + cover > r]
        return Side(True, r + margin + residual, cover + margin + residual, t)
    rounding = xy / math.sqrt(2) + (d / 2) * dtheta / 2
    return Side(False, r - rounding - residual, h - rounding - residual, t)


@dataclass
class Search:
    """Connectivity of the start's and the goal's lattice states at one d."""

    passes: bool
    seconds: float
    states: int = 0
    # For path extraction (feasible side): the cross-slice edges between global labels, with a witness cell.
    graph: dict[int, list[tuple[int, int, int]]] = field(default_factory=dict)
    start: tuple[int, int, int] | None = None  # (slice, flat cell, global label)
    goal: tuple[int, int, int] | None = None
    label_offsets: list[int] = field(default_factory=list)


class Lattice:
    def __init__(self, m: dc.Map, geometry: Geometry, xy: float, theta_deg: float):
        self.m = m
        self.xy = xy
        self.slices = int(round(180.0 / theta_deg))
        self.dtheta = math.pi / self.slices
        f = m.formation
        reach = f.max_distance / 2 + f.uav_radius
        self.field = Field(geometry, m.bounds, xy, reach, high=f.uav_radius + 0.5)
        self.na, self.nb = self.field.cells
        self.cache: dict[tuple[bool, float], Search] = {}

    # ---- states ---------------------------------------------------------------------------------------------

    def centre(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        x0, y0 = self.field.lattice_origin
        return np.column_stack([x0 + self.xy * a, y0 + self.xy * b])

    def nearest_state(self, x: float, y: float, yaw: float) -> tuple[int, int, int, float]:
        """The lattice state nearest to a pose: (slice, a, b, the heading of that state nearest the yaw)."""
        x0, y0 = self.field.lattice_origin
        a, b = int(round((x - x0) / self.xy)), int(round((y - y0) / self.xy))
        k = int(round((yaw % math.pi) / self.dtheta))
        heading = yaw + k * self.dtheta - (yaw % math.pi)
        return k % self.slices, a, b, heading

    def _offsets(self, d: float, theta: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Integer field offsets of the UAV centres and of the axis samples at heading theta."""
        u = np.array([math.cos(theta), math.sin(theta)])
        sp = self.field.spacing
        discs = np.rint(np.array([-d / 2 * u, d / 2 * u]) / sp).astype(np.int64)
        axis = np.rint(t[:, None] * u[None] / sp).astype(np.int64)
        return discs, axis

    def slice_free(self, side: Side, d: float, k: int, disc_ok: np.ndarray, axis_ok: np.ndarray) -> np.ndarray:
        """(na, nb) bool: the free states of slice k."""
        fld = self.field
        p = fld.pad
        discs, axis = self._offsets(d, k * self.dtheta, side.axis_t)
        na, nb = self.na, self.nb

        def view(arr: np.ndarray, n: np.ndarray) -> np.ndarray:
            i0, j0 = p + int(n[0]), p + int(n[1])
            return arr[i0 : i0 + 2 * (na - 1) + 1 : 2, j0 : j0 + 2 * (nb - 1) + 1 : 2]

        free = view(disc_ok, discs[0]) & view(disc_ok, discs[1])
        idx = np.flatnonzero(free)
        a, b = np.divmod(idx, nb)
        ny = fld.shape[1]
        base = (p + 2 * a) * ny + (p + 2 * b)
        flat = axis_ok.ravel()
        # Samples from the middle out: an inner corner meets the middle of the pair first.
        order = np.argsort(np.abs(side.axis_t))
        for j in order:
            if idx.size == 0:
                break
            keep = flat[base + axis[j, 0] * ny + axis[j, 1]]
            idx, base = idx[keep], base[keep]
        out = np.zeros(na * nb, dtype=bool)
        out[idx] = True
        return out.reshape(na, nb)

    def search(self, d: float, feasible: bool, keep_graph: bool = False) -> Search:
        key = (feasible, round(d, 9))
        if key in self.cache and (not keep_graph or self.cache[key].graph):
            return self.cache[key]
        t0 = time.perf_counter()
        f = self.m.formation
        side = side_for(f, d, self.xy, self.dtheta, self.field, feasible)
        c = self.field.clearance
        disc_ok = c > side.disc if feasible else c >= side.disc
        axis_ok = c > side.axis if feasible else c >= side.axis
        # In a slice: 8 neighbours on the optimistic side; 4 on the feasible side, whose path is then found by
        # the grid's A* (8 neighbours, no corner cutting), which any 4-connected component satisfies.
        structure = np.ones((3, 3), dtype=bool) if not feasible else ndimage.generate_binary_structure(2, 1)
        starts = self.nearest_state(self.m.start.x, self.m.start.y, math.radians(self.m.start.yaw_deg))
        goals = self.nearest_state(self.m.goal.x, self.m.goal.y, math.radians(self.m.goal.yaw_deg))
        parent: list[int] = [0]

        def find(x: int) -> int:
            root = x
            while parent[root] != root:
                root = parent[root]
            while parent[x] != root:
                parent[x], x = root, parent[x]
            return root

        def union(x: int, y: int) -> None:
            rx, ry = find(x), find(y)
            if rx != ry:
                parent[max(rx, ry)] = min(rx, ry)

        offsets = [(0, 0)] if feasible else [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)]
        nb = self.nb
        first_labels = prev_labels = None
        prev_idx = first_idx = None
        graph: dict[int, list[tuple[int, int, int]]] = {}
        result = Search(False, 0.0)
        total = 0
        for k in range(self.slices + 1):
            if k < self.slices:
                free = self.slice_free(side, d, k, disc_ok, axis_ok)
                labels, n = ndimage.label(free, structure=structure)
                labels = labels.ravel().astype(np.int64)
                offset = len(parent) - 1
                result.label_offsets.append(offset)
                parent.extend(range(offset + 1, offset + n + 1))
                labels[labels > 0] += offset
                idx = np.flatnonzero(labels)
                total += idx.size
                for which, (ks, a, b, _) in (("start", starts), ("goal", goals)):
                    if ks == k:
                        cells = [(a + i, b + j) for i, j in [(0, 0)] + [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)]]
                        found = [
                            (ks, ca * nb + cb, int(labels[ca * nb + cb]))
                            for ca, cb in cells
                            if 0 <= ca < self.na and 0 <= cb < nb and labels[ca * nb + cb] > 0
                        ]
                        setattr(result, which, found[0] if found else None)
            else:
                labels, idx = first_labels, first_idx  # slice 0 again, the pair turned by π
            if prev_labels is not None:
                assert prev_idx is not None and labels is not None
                for di, dj in offsets:
                    nbr = prev_idx + di * nb + dj
                    there = labels[nbr]
                    hit = there > 0
                    if not hit.any():
                        continue
                    base = len(parent) + 1
                    # One witness cell per pair of components: the first shared cell.
                    keys, first = np.unique(prev_labels[prev_idx[hit]] * base + there[hit], return_index=True)
                    for key2, cell in zip(keys.tolist(), prev_idx[hit][first].tolist()):
                        x, y = divmod(key2, base)
                        union(x, y)
                        if keep_graph:
                            graph.setdefault(x, []).append((y, cell, 1))
                            graph.setdefault(y, []).append((x, cell, -1))
            if k == 0:
                first_labels, first_idx = labels, idx
            prev_labels, prev_idx = labels, idx
        result.states = total
        if result.start is not None and result.goal is not None:
            result.passes = find(result.start[2]) == find(result.goal[2])
        result.seconds = time.perf_counter() - t0
        result.graph = graph
        self.cache[key] = result
        if VERBOSE:
            kind = "feasible" if feasible else "optimistic"
            print(
                f"  {self.m.name} {self.xy:g} m/{180 / self.slices:g}° {kind} d={d:.4f}: "
                f"{'passes' if result.passes else 'fails'} ({result.seconds:.1f} s)",
                file=sys.stderr,
            )
        return result

    # ---- the feasible path ----------------------------------------------------------------------------------

    def path(self, d: float) -> np.ndarray:
        """The configurations (K, 4) of a path at d through the feasible lattice, from the start's state to the
        goal's (headings unwrapped: each slice step turns by ±Δθ)."""
        s = self.search(d, True, keep_graph=True)
        assert s.passes and s.start is not None and s.goal is not None
        # BFS over components.
        start_label, goal_label = s.start[2], s.goal[2]
        prev: dict[int, tuple[int, int, int] | None] = {start_label: None}
        queue = deque([start_label])
        while queue:
            x = queue.popleft()
            if x == goal_label:
                break
            for y, cell, step in s.graph.get(x, []):
                if y not in prev:
                    prev[y] = (x, cell, step)
                    queue.append(y)
        chain: list[tuple[int, int, int]] = []  # (label, entry cell, step into it)
        x = goal_label
        while prev[x] is not None:
            px, cell, step = prev[x]  # type: ignore[misc]
            chain.append((x, cell, step))
            x = px
        chain.reverse()
        slice_of = self._slice_of_label(s)
        f = self.m.formation
        side = side_for(f, d, self.xy, self.dtheta, self.field, True)
        c = self.field.clearance
        disc_ok, axis_ok = c > side.disc, c > side.axis
        k0, a0, b0, heading = self.nearest_state(self.m.start.x, self.m.start.y, math.radians(self.m.start.yaw_deg))
        cells_out: list[tuple[int, int, float]] = []
        current_label, current_cell = start_label, s.start[1]
        legs = [*chain, (None, s.goal[1], 0)]
        for label, cell, step in legs:
            k = slice_of(current_label)
            free = self.slice_free(side, d, k, disc_ok, axis_ok)
            comp, _ = ndimage.label(free, structure=ndimage.generate_binary_structure(2, 1))
            local = comp.ravel()[current_cell]
            inside = comp == local
            a1, b1 = divmod(current_cell, self.nb)
            a2, b2 = divmod(cell, self.nb)
            found = dgrid.astar(inside, (a1, b1), (a2, b2))
            assert found is not None, "a component's cells are connected"
            for ca, cb in found[0]:
                cells_out.append((int(ca), int(cb), heading))
            if label is not None:
                heading += step * self.dtheta
                current_label, current_cell = label, cell
        a = np.array([c_[0] for c_ in cells_out])
        b = np.array([c_[1] for c_ in cells_out])
        th = np.array([c_[2] for c_ in cells_out])
        centres = self.centre(a, b)
        half = d / 2 * np.stack([np.cos(th), np.sin(th)], axis=1)
        configs = np.hstack([centres - half, centres + half])
        keep = np.ones(len(configs), dtype=bool)
        keep[1:] = np.any(configs[1:] != configs[:-1], axis=1)
        return configs[keep]

    def _slice_of_label(self, s: Search) -> Any:
        offsets = np.array(s.label_offsets)

        def slice_of(label: int) -> int:
            return int(np.searchsorted(offsets, label, side="left") - 1)

        return slice_of


def _pose_config(x: float, y: float, heading: float, d: float) -> np.ndarray:
    half = d / 2 * np.array([math.cos(heading), math.sin(heading)])
    return np.concatenate([[x, y] - half, [x, y] + half])


def full_path(m: dc.Map, lattice: Lattice, d: float) -> np.ndarray:
    """Start (at l) → closed up in place → the lattice path → the goal's pose (a half turn if the lattice
    arrives turned by π) → opened up to l."""
    f = m.formation
    core = lattice.path(d)
    ys = math.radians(m.start.yaw_deg)
    yg = math.radians(m.goal.yaw_deg)
    _, _, _, h0 = lattice.nearest_state(m.start.x, m.start.y, ys)
    head = [m.start_config, _pose_config(m.start.x, m.start.y, ys, d), _pose_config(m.start.x, m.start.y, h0, d)]
    last = core[-1]
    arrive = math.atan2(last[3] - last[1], last[2] - last[0])
    # The goal's heading nearest the arrival's modulo π, then a half turn if it is the goal turned by π.
    turned = yg + round((arrive - yg) / math.pi) * math.pi
    tail = [_pose_config(m.goal.x, m.goal.y, turned, d)]
    if round((turned - yg) / math.pi) % 2:
        direction = 1.0
        for i in range(1, HALF_TURN_STEPS + 1):
            tail.append(_pose_config(m.goal.x, m.goal.y, turned + direction * math.pi * i / HALF_TURN_STEPS, d))
    tail.append(m.goal_config)
    del f
    return np.vstack([np.array(head), core, np.array(tail)])


@dataclass
class Reference:
    map: str
    sha256: str
    lower_bound: float | None  # m: no fixed-d path passes with a smaller max |d − l|
    feasible_bound: float | None  # m: the verified path's max |d − l| over its motions; None: none verified
    feasible_distance: float | None  # the d the feasible path holds
    stretch_passes: bool  # whether a stretched pair passes at all (optimistic lattice at max_distance)
    resolution: dict[str, float]
    verified: dict[str, bool]
    path_nodes: int
    integrated_cost: float | None
    path_length: float | None
    seconds: float
    evaluations: dict[str, int]
    note: str = ""


def bisect(passes: Any, lo: float, hi: float, tol: float) -> tuple[float, float]:
    """passes(lo) False, passes(hi) True: the bracket [fails, passes] narrowed to tol."""
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if passes(mid):
            hi = mid
        else:
            lo = mid
    return lo, hi


def reference(
    m: dc.Map, xy: float = DEFAULT_XY, theta_deg: float = DEFAULT_THETA_DEG
) -> tuple[Reference, np.ndarray | None]:
    t0 = time.perf_counter()
    f = m.formation
    ideal = f.ideal_distance
    geometry = Geometry.from_map(m)
    coarse = Lattice(m, geometry, 2 * xy, 2 * theta_deg)
    fine = Lattice(m, geometry, xy, theta_deg)
    close_max = ideal - f.min_distance - BAND_MARGIN
    stretch_max = f.max_distance - ideal - BAND_MARGIN
    note = []

    def closing(lat: Lattice, feasible: bool) -> Any:
        return lambda dev: lat.search(ideal - dev, feasible).passes

    def stretching(lat: Lattice, feasible: bool) -> Any:
        return lambda dev: lat.search(ideal + dev, feasible).passes

    # Lower bound: the optimistic lattice, coarse then fine. A deformation 0 that passes needs no bisection.
    lower: float | None
    best_dir = None
    stretch_passes = stretch_max > 0 and coarse.search(ideal + stretch_max, False).passes
    if coarse.search(ideal, False).passes and fine.search(ideal, False).passes:
        lower = 0.0
    else:
        candidates = []
        for name, fn, top in (("close", closing, close_max), ("stretch", stretching, stretch_max)):
            if top <= 0 or (name == "stretch" and not stretch_passes):
                continue
            if not fn(coarse, False)(top):
                continue
            lo, hi = bisect(fn(coarse, False), 0.0, top, COARSE_TOLERANCE)
            # The fine optimistic lattice is at least as strict as the coarse one: its bound lies above lo.
            if fn(fine, False)(hi):
                lo_f, _ = bisect(fn(fine, False), lo, hi, FINE_TOLERANCE)
            else:
                top_f = top if fn(fine, False)(top) else None
                lo_f = lo if top_f is None else bisect(fn(fine, False), hi, top, FINE_TOLERANCE)[0]
            candidates.append((lo_f, name))
        lower = min(c[0] for c in candidates) if candidates else None
        if lower is None:
            note.append("no deformation in the band passes even on the optimistic lattice")
    # Feasible bound: the inflated lattice, coarse bracket then fine, closing (or stretching) from the lower bound.
    feasible_dev = None
    if lower is not None:
        options = []
        for name, fn, top in (("close", closing, close_max), ("stretch", stretching, stretch_max)):
            if top <= 0 or (name == "stretch" and not stretch_passes):
                continue
            if lower == 0.0 and fine.search(ideal, True).passes:
                options.append((0.0, name))
                break
            if not fn(fine, True)(top):
                continue
            start = min(lower, top)
            if fn(coarse, True)(top):
                _, hi_c = bisect(fn(coarse, True), start, top, COARSE_TOLERANCE)
            else:
                hi_c = top
            if fn(fine, True)(hi_c):
                _, hi_f = bisect(fn(fine, True), start, hi_c, FINE_TOLERANCE)
            else:
                _, hi_f = bisect(fn(fine, True), hi_c, top, FINE_TOLERANCE)
            options.append((hi_f, name))
        if options:
            best = min(options)
            feasible_dev, best_dir = best
        else:
            note.append("no deformation in the band passes on the feasible lattice")
    path = None
    verified = {"core": False, "independent": False}
    bound = stats = dist = None
    if feasible_dev is not None:
        dist = ideal - feasible_dev if best_dir == "close" else ideal + feasible_dev
        if feasible_dev == 0.0:
            dist = ideal
        path = full_path(m, fine, dist)
        a, b = np.ascontiguousarray(path[:-1]), np.ascontiguousarray(path[1:])
        verified["core"] = bool(np.all(m.feasible(path)) and np.all(m.motion_feasible(a, b)))
        ok, why = geometry.path_feasible(path)
        verified["independent"] = ok
        if not ok:
            note.append(f"independent check: {why}")
        lo_d, hi_d = _core.segment_distance_range(a, b)
        if all(verified.values()):
            bound = float(max(np.max(hi_d) - ideal, ideal - np.min(lo_d), 0.0))
            stats = _core.path_statistics(np.ascontiguousarray(path), ideal, None)
        else:
            note.append("the feasible lattice path failed a check: no feasible bound")
    evaluations = {
        "coarse": len(coarse.cache),
        "fine": len(fine.cache),
    }
    result = Reference(
        map=m.name,
        sha256=m.sha256,
        lower_bound=lower,
        feasible_bound=bound,
        feasible_distance=dist,
        stretch_passes=bool(stretch_passes),
        resolution={
            "xy_m": xy,
            "theta_deg": 180.0 / fine.slices,
            "coarse_xy_m": 2 * xy,
            "coarse_theta_deg": 180.0 / coarse.slices,
            "clearance_grid_m": fine.field.spacing,
            "bisection_tolerance_m": FINE_TOLERANCE,
        },
        verified=verified,
        path_nodes=0 if path is None else len(path),
        integrated_cost=None if stats is None else float(stats["integrated_cost"]),
        path_length=None if stats is None else float(stats["length"]),
        seconds=time.perf_counter() - t0,
        evaluations=evaluations,
        note="; ".join(note),
    )
    return result, path


def plot(m: dc.Map, path: np.ndarray | None, ref: Reference, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from dualcarry.maps.plot import draw_map, draw_pair, map_figure, save_figure

    fig, ax = map_figure(m, f"{m.name}: lower bound {_m(ref.lower_bound)}, feasible {_m(ref.feasible_bound)}")
    draw_map(ax, m)
    if path is not None:
        centres = (path[:, :2] + path[:, 2:]) / 2
        ax.plot(centres[:, 0], centres[:, 1], "-", color="tab:blue", lw=0.8)
        for q in path[:: max(1, len(path) // 40)]:
            draw_pair(ax, m, q, "tab:green", alpha=0.35)
    save_figure(fig, out)


def _m(v: float | None) -> str:
    return "none" if v is None else f"{v:.3f} m"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("maps", nargs="+", metavar="MAP_OR_KIND:SEED")
    ap.add_argument(
        "--resolution", nargs=2, type=float, metavar=("XY_M", "THETA_DEG"), default=[DEFAULT_XY, DEFAULT_THETA_DEG]
    )
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--plot", type=Path, help="PNG of the (last) map's feasible path")
    ap.add_argument("--verbose", action="store_true", help="print each lattice search on stderr")
    args = ap.parse_args(argv)
    global VERBOSE
    VERBOSE = args.verbose
    out = []
    for spec in args.maps:
        try:
            m = load(spec)
        except (dc.InputError, ValueError) as err:
            print(f"deformation_reference.py: {spec}: {err}", file=sys.stderr)
            return 2
        ref, path = reference(m, *args.resolution)
        out.append(asdict(ref))
        if not args.json:
            print(
                f"{ref.map}: lower bound {_m(ref.lower_bound)}, feasible bound {_m(ref.feasible_bound)}"
                f" (d = {ref.feasible_distance}), resolution {ref.resolution['xy_m']:g} m / "
                f"{ref.resolution['theta_deg']:g}°, verified {ref.verified}, integrated cost "
                f"{ref.integrated_cost}, {ref.seconds:.1f} s {ref.note}"
            )
        if args.plot:
            plot(m, path, ref, args.plot)
    if args.json:
        print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
