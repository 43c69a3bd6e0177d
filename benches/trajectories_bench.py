#!/usr/bin/env python3
"""Smoothing and time parameterization on the shipped maps.

    python3 benches/trajectories_bench.py [--repeat 3] [MAP ...]

The input is the T-RRT-Path plan (seed 1) of each map. Prints the median time of `smooth_path` (motion checks
batched, one call per round), of the same smoothing with the motion checks made one candidate at a time (the
baseline, measured in the same run), of `sample_path` on the smoothed path, and the flight duration of the
raw and the smoothed path.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import dualcarry as dc
from dualcarry.maps.shipped import SHIPPED_DIR as MAPS
from dualcarry.trajectories import sample_path, smooth_path


class OneAtATime:
    """The map, with motion checks issued one motion per call (the unbatched baseline)."""

    def __init__(self, m):
        self._m = m
        self.formation = m.formation
        self.name = m.name

    def motion_feasible(self, a, b):
        return np.array([bool(self._m.motion_feasible(a[i : i + 1], b[i : i + 1])[0]) for i in range(len(a))])

    def body_motion_feasible(self, s, c, e):
        one = self._m.body_motion_feasible
        return np.array([bool(one(s[i : i + 1], c[i : i + 1], e[i : i + 1])[0]) for i in range(len(s))])


def _median(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maps", nargs="*", default=sorted(p.stem for p in MAPS.glob("*.yaml")))
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(
        f"{'map':22} {'nodes':>9} {'length m':>15} {'smooth ms':>9} {'1-by-1 ms':>9} {'ratio':>6} "
        f"{'sample ms':>9} {'samples':>7} {'flight s raw->smooth':>20}"
    )
    for name in args.maps:
        m = dc.load_map(MAPS / f"{name}.yaml")
        plan = dc.plan(m, algorithm="trrt-path", seed=1)
        if not plan.success:
            print(f"{name:22} no plan: {plan.reason}")
            continue
        raw = plan.path
        t_batch, res = _median(lambda: smooth_path(m, raw, seed=1), args.repeat)
        t_single, res1 = _median(lambda: smooth_path(OneAtATime(m), raw, seed=1), args.repeat)
        assert np.array_equal(res.path, res1.path)
        t_sample, traj = _median(lambda: sample_path(m, res.path), args.repeat)
        s = res.stats
        print(
            f"{name:22} {s['nodes_before']:>4}->{s['nodes_after']:<4} {s['length_before']:>7.1f}->"
            f"{s['length_after']:<6.1f} {t_batch * 1e3:>9.1f} {t_single * 1e3:>9.1f} {t_single / t_batch:>6.2f} "
            f"{t_sample * 1e3:>9.2f} {len(traj.t):>7} {sample_path(m, raw).t[-1]:>11.1f}->{traj.t[-1]:<8.1f}"
        )


if __name__ == "__main__":
    main()
