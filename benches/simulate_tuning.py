"""How the tracker's OSQP settings were chosen: on plans through seeded random maps (`dualcarry.maps.generate`), not
the shipped ones, every combination of ADMM step ``rho``, relative tolerance ``eps_rel`` and termination-check
interval is flown by both trackers; reported per combination: CPU per axis QP, mean and largest iteration count,
failed solves, and the worst distance between the tracker's model and its reference (quality).

    python benches/simulate_tuning.py [--seeds 8]
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import dualcarry as dc  # noqa: E402
from dualcarry import _core  # noqa: E402
from dualcarry.maps.generate import random_map  # noqa: E402
from dualcarry.pipeline import finish  # noqa: E402
from dualcarry.simulation import TrackerParams  # noqa: E402


def trajectories(seeds: int) -> list[np.ndarray]:
    out = []
    for seed in range(1, seeds + 1):
        m = random_map(seed)
        result = dc.plan(m, algorithm="trrt-path", seed=1)
        if not result.success:
            continue
        traj = finish(result).trajectory
        out += [np.ascontiguousarray(traj.uav1[:, :3]), np.ascontiguousarray(traj.uav2[:, :3])]
    return out


def fly(params: TrackerParams, paths: list[np.ndarray], dt: float) -> dict[str, float]:
    solves = iterations = failures = 0
    worst_iterations = 0
    worst_error = 0.0
    cpu = 0.0
    for path in paths:
        tracker = _core.MpcTracker(params.to_core(), tuple(path[0]))
        tracker.set_trajectory(path, dt)
        times = np.arange(len(path)) * dt
        steps = int((times[-1] + 4.0) / params.control_period)
        start = time.process_time()
        for k in range(steps):
            tracker.step(k * params.control_period)
            if k % 10 == 0:
                tau = (k + 1) * params.control_period
                ref = [np.interp(tau, times, path[:, i]) for i in range(2)]
                p = tracker.position()
                worst_error = max(worst_error, float(np.hypot(p[0] - ref[0], p[1] - ref[1])))
        cpu += time.process_time() - start
        s = tracker.stats()
        solves += s["solves"]
        iterations += s["iterations"]
        failures += s["failures"]
        worst_iterations = max(worst_iterations, s["max_iterations"])
    return {
        "us_per_qp": cpu / solves * 1e6,
        "iterations": iterations / solves,
        "max_iterations": worst_iterations,
        "failures": failures,
        "model_error": worst_error,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    args = ap.parse_args()
    paths = trajectories(args.seeds)
    print(f"{len(paths) // 2} plans on generated maps (seeds 1..{args.seeds}), {len(paths)} UAV trajectories")
    print(f"{'rho':>5} {'eps_rel':>7} {'check':>5} {'us/QP':>7} {'iter':>6} {'max':>5} {'fail':>5} {'model err':>9}")
    default = TrackerParams()
    for rho, eps_rel, check in itertools.product((0.1, 0.3, 1.0), (3e-3, 1e-2), (5, 10)):
        params = TrackerParams(rho=rho, eps_rel=eps_rel, check_every=check)
        r = fly(params, paths, 0.2)
        mark = " <- default" if (rho, eps_rel, check) == (default.rho, default.eps_rel, default.check_every) else ""
        print(
            f"{rho:5.2f} {eps_rel:7.0e} {check:5d} {r['us_per_qp']:7.1f} {r['iterations']:6.1f} "
            f"{r['max_iterations']:5d} {r['failures']:5d} {r['model_error']:9.3f}{mark}"
        )


if __name__ == "__main__":
    main()
