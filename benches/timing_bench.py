#!/usr/bin/env python3
"""Blended, time-optimal trajectories beside the toppra peer, per map.

    python3 benches/timing_bench.py [--repeat 5] [--generated 10] [MAP ...]

Input: the T-RRT-Path plan (seed 1) of each map, smoothed (seed 1), as `dualcarry plan` makes it. Then, in the
same run:

- ours: `blend_corners` (the corners blended on the map, every blend checked exactly) and `time_optimal` (the
  core's profile, sampling every dt, check-and-stretch); `plan_trajectory` also checks every sample and every
  interval between samples on the curve, and this bench verifies the dt samples once more;
- toppra 0.6 (TOPP-RA, seidel solver) on the very same blended path, evaluated exactly (a
  `toppra.interpolator.AbstractGeometricPath` over the pieces in body coordinates, the UAV positions and their
  derivatives from `_core.BodyCurve.derivatives`, as our timing takes them), on the same grid points, with the same
  limits: each UAV's speed and acceleration norms as a 32-gon circumscribing the disc (16 projection axes per
  UAV as joints, box limits on them), so toppra's limits are at most 0.5 % looser than ours. Its time is the
  continuous duration of its profile, ours the sampled flight (goal on a sample, after the margin and the
  stretch).

Columns: flight time, its lower bound (longer UAV path / v_max + v_max / a_max) and the ratio, toppra's
duration and our time over it, slow-downs of the faster UAV below 0.3 v_max between start and goal, max |d − l|
of the planner's path (its straight 4-D edges, exact), of the smoothed path as flown (straight body motions)
and flown (the samples and the lines between them), the flown smallest clearance of the pair, the
stop-at-every-corner flight without blends (same profile code) for reference, and the median compute times of
blending, of our timing (grid, core profile, sampling, check-and-stretch), of the whole `plan_trajectory` (the
path's segments checked, blending, timing, every sample and every interval between samples checked on the
curve) and of toppra's `compute_trajectory`.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

import dualcarry as dc
from dualcarry.maps.generate import random_map
from dualcarry.maps.shipped import SHIPPED_DIR as MAPS  # noqa: E402
from dualcarry.trajectories import (
    blend_corners,
    max_deviation,
    polyline,
    smooth_path,
    time_optimal,
    trajectory_figures,
)
from dualcarry.trajectories.timing import GRID_STEP, _grid, plan_trajectory

AXES = 16  # projection axes per UAV for toppra's polygonal norm limits


def _median(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def toppra_duration(blended, max_speed: float, max_acceleration: float) -> float:
    """toppra's time-optimal duration on ``blended`` with polygonal norm limits (see the module docstring)."""
    import toppra
    import toppra.algorithm
    import toppra.constraint

    theta = np.pi * np.arange(AXES) / AXES
    axes = np.column_stack([np.cos(theta), np.sin(theta)])  # (AXES, 2)
    length = blended.spans
    offset = np.concatenate([[0.0], np.cumsum(length)])

    class BlendedGeometricPath(toppra.interpolator.AbstractGeometricPath):
        def __call__(self, path_positions, order=0):
            ss = np.atleast_1d(np.asarray(path_positions, dtype=np.float64))
            k = np.clip(np.searchsorted(offset, ss, side="right") - 1, 0, len(length) - 1)
            lam = np.clip((ss - offset[k]) / length[k], 0.0, 1.0)
            q = blended.derivatives(k, lam)[:, min(order, 2)]  # the exact curve (body coordinates mapped by the core)
            joints = np.hstack([q[:, 0:2] @ axes.T, q[:, 2:4] @ axes.T])
            return joints[0] if np.ndim(path_positions) == 0 else joints

        @property
        def dof(self):
            return 2 * AXES

        @property
        def path_interval(self):
            return np.array([0.0, offset[-1]])

    path = BlendedGeometricPath()
    vlim = np.tile([-max_speed, max_speed], (2 * AXES, 1))
    alim = np.tile([-max_acceleration, max_acceleration], (2 * AXES, 1))
    constraints = [
        toppra.constraint.JointVelocityConstraint(vlim),
        toppra.constraint.JointAccelerationConstraint(alim),
    ]
    _, _, sigma, _ = _grid(blended, GRID_STEP)
    instance = toppra.algorithm.TOPPRA(constraints, path, gridpoints=sigma, parametrizer="ParametrizeConstAccel")
    traj = instance.compute_trajectory(0, 0)
    if traj is None:
        raise RuntimeError("toppra found no parameterization")
    return float(traj.duration)


def cases(names, generated):
    for name in names:
        yield name, dc.load_map(MAPS / f"{name}.yaml")
    for seed in range(generated):
        yield f"generated-{seed}", random_map(seed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maps", nargs="*", default=sorted(p.stem for p in MAPS.glob("*.yaml")))
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--generated", type=int, default=0, help="also this many seeded random maps (0, 1, ...)")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f}; medians of {args.repeat} runs; times in s, compute in ms")
    print(
        f"{'map':22} {'flight':>6} {'bound':>6} {'ratio':>5} {'toppra':>6} {'/tp':>5} {'slow':>4} "
        f"{'dev pl':>7} {'dev raw':>7} {'dev out':>7} {'clear':>6} {'stops':>6} {'blend':>6} {'ours':>6} "
        f"{'total':>6} {'toppra':>7}"
    )
    for name, m in cases(args.maps, args.generated):
        plan = dc.plan(m, algorithm="trrt-path", seed=1)
        if not plan.success:
            print(f"{name:22} no plan: {plan.reason}")
            continue
        path = smooth_path(m, plan.path, seed=1).path
        fl = m.flight
        limits = {"max_speed": fl.max_speed, "max_acceleration": fl.max_acceleration}
        t_blend, blended = _median(lambda: blend_corners(m, path), args.repeat)
        t_ours, sampled = _median(lambda: time_optimal(blended, fl), args.repeat)
        t_peer, peer = _median(lambda: toppra_duration(blended, **limits), args.repeat)
        # everything `dualcarry plan` does after smoothing: segments, blends, timing, every sample and interval
        t_total, checked = _median(lambda: plan_trajectory(m, path), args.repeat)
        assert np.array_equal(checked.trajectory.uav1, sampled.trajectory.uav1)
        stops = time_optimal(polyline(path), fl).trajectory.t[-1]
        fig = trajectory_figures(m, sampled.trajectory, raw_path=path, blended=blended, **limits)
        dev = fig["max_deviation"]
        dev_plan = max_deviation(plan.path, m.formation.ideal_distance)  # as planned: straight 4-D edges
        print(
            f"{name:22} {fig['flight_time']:>6.1f} {fig['lower_bound']:>6.1f} {fig['lower_bound_ratio']:>5.3f} "
            f"{peer:>6.1f} {fig['flight_time'] / peer:>5.3f} {fig['slowdowns']:>4} {dev_plan:>7.4f} "
            f"{dev['raw_path']:>7.4f} "
            f"{dev['samples']:>7.4f} {fig['min_clearance']:>6.3f} {stops:>6.1f} {t_blend * 1e3:>6.1f} "
            f"{t_ours * 1e3:>6.1f} {t_total * 1e3:>6.1f} {t_peer * 1e3:>7.1f}"
        )


if __name__ == "__main__":
    main()
