"""Speed of `dualcarry simulate` (issue #11): a two-UAV mission of more than 60 simulated seconds at the trackers'
20 Hz must run at least 100x faster than real time on one core, MPC included.

    python benches/simulate_bench.py [--repeat 5] [--json]

Runs, each `--repeat` times (medians reported; CPU time is the process's, all threads):
- the full figure 5.1 mission on narrow-passage-1's T-RRT-Path plan (seed 1): approach, landing with two emulated
  grippers on their ptys, take-off, the plan, the drop: about 66 s simulated, 2 UAVs x 3 axes x 20 Hz QPs;
- the carry mission on complex's plan (about 52 s), and writing its flight log;
- the peers, same run, same reference: the two trackers alone (the QPs' share), and one axis QP of the same form
  solved by OSQP and by Clarabel from Python (when the `osqp` and `clarabel` packages are installed: the `bench`
  extra), the options weighed before the Rust core was chosen.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import dualcarry as dc  # noqa: E402
from dualcarry import _core  # noqa: E402
from dualcarry.pipeline import finish  # noqa: E402
from dualcarry.simulation import SimOptions, TrackerParams, Wind  # noqa: E402
from dualcarry.simulation.log import write_log  # noqa: E402


def plan_of(name: str):
    m = dc.load_map(name)
    result = dc.plan(m, algorithm="trrt-path", seed=1)
    assert result.success, (name, result.reason)
    return m, finish(result)


def timed(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - wall, time.process_time() - cpu


def trackers_alone(doc, steps: int) -> tuple[float, int]:
    """CPU seconds of two trackers following the plan for ``steps`` control steps, and the QPs solved."""
    traj = doc.trajectory
    params = TrackerParams().to_core()
    trackers = []
    for path in (traj.uav1, traj.uav2):
        t = _core.MpcTracker(params, tuple(path[0, :3]))
        t.set_trajectory(np.ascontiguousarray(path[:, :3]), traj.dt)
        trackers.append(t)
    h = TrackerParams().control_period
    cpu = time.process_time()
    for k in range(steps):
        for t in trackers:
            t.step(k * h)
    return time.process_time() - cpu, sum(t.stats()["solves"] for t in trackers)


def axis_qp(params: TrackerParams, dt: float):
    """The tracker's axis QP (rust/simulation/mpc.rs) in scipy sparse form: P, A, bounds and the first step."""
    import scipy.sparse as sp

    n, scale_p, su = params.horizon_steps, 10.0, params.horizontal_jerk
    sx = np.array([scale_p, 1.0, 1.0])
    w = np.array([params.position_weight, params.velocity_weight, params.acceleration_weight])
    c = 1.0 / (params.position_weight * scale_p**2)

    def ab(h):
        return np.array([[1, h, h * h / 2], [0, 1, h], [0, 0, 1.0]]), np.array([h**3 / 6, h * h / 2, h])

    diag = np.concatenate([np.tile(2 * w * sx**2 * c, n), np.full(n, 2 * params.jerk_weight * su**2 * c)])
    p_matrix = sp.diags(diag, format="csc")
    rows, cols, vals = [], [], []
    for k in range(n):
        a, b = ab(params.control_period if k == 0 else dt)
        for i in range(3):
            rows.append(3 * k + i), cols.append(3 * k + i), vals.append(1.0)
            if k:
                for j in range(3):
                    rows.append(3 * k + i), cols.append(3 * (k - 1) + j), vals.append(-a[i, j] * sx[j] / sx[i])
            rows.append(3 * k + i), cols.append(3 * n + k), vals.append(-b[i] * su / sx[i])
        for i, col in enumerate((3 * k + 1, 3 * k + 2, 3 * n + k)):
            rows.append(3 * n + 3 * k + i), cols.append(col), vals.append(1.0)
    a_matrix = sp.csc_matrix((vals, (rows, cols)), shape=(6 * n, 4 * n))
    inner = 1 - params.limit_margin
    box = np.tile([params.horizontal_speed * inner, params.horizontal_acceleration * inner, inner], n)
    lower = np.concatenate([np.zeros(3 * n), -box])
    upper = np.concatenate([np.zeros(3 * n), box])
    return p_matrix, a_matrix, lower, upper, ab(params.control_period)


def python_solver_peer(doc, solves: int) -> dict[str, float]:
    """Microseconds per axis QP (CPU, Python included) of the same QP from Python, for the solvers installed."""
    out: dict[str, float] = {}
    params = TrackerParams()
    traj = doc.trajectory
    p_matrix, a_matrix, lower, upper, (a0, b0) = axis_qp(params, traj.dt)
    n = params.horizon_steps
    offsets = params.control_period + traj.dt * np.arange(n)

    def problem(k, x):
        """The linear cost and the first state's rows of step k from model state x (as the tracker builds them)."""
        q = np.zeros(4 * n)
        q[0 : 3 * n : 3] = -2.0 * (np.interp(k * params.control_period + offsets, traj.t, traj.uav1[:, 0]) - x[0]) / 10
        b = a0 @ np.array([0.0, x[1], x[2]])
        b[0] /= 10.0
        return q, b

    def advance(x, z):
        rel = a0 @ np.array([0.0, x[1], x[2]]) + b0 * z[3 * n] * params.horizontal_jerk
        return np.array([x[0] + rel[0], rel[1], rel[2]])

    try:
        import osqp

        solver = osqp.OSQP()
        solver.setup(
            p_matrix, np.zeros(4 * n), a_matrix, lower, upper, verbose=False, warm_starting=True,
            polishing=False, adaptive_rho=False, rho=params.rho, eps_abs=params.eps_abs, eps_rel=params.eps_rel,
            check_termination=params.check_every,
        )  # fmt: skip
        x = np.array([traj.uav1[0, 0], 0.0, 0.0])
        cpu = time.process_time()
        for k in range(solves):
            q, b = problem(k, x)
            lower[:3], upper[:3] = b, b
            solver.update(q=q, l=lower, u=upper)
            x = advance(x, solver.solve().x)
        out["osqp (Python, per axis QP)"] = (time.process_time() - cpu) / solves * 1e6
    except ImportError:
        pass
    try:
        import clarabel
        import scipy.sparse as sp

        neq = 3 * n
        a_box = a_matrix[neq:]
        a_cl = sp.vstack([a_matrix[:neq], a_box, -a_box]).tocsc()
        cones = [clarabel.ZeroConeT(neq), clarabel.NonnegativeConeT(2 * a_box.shape[0])]
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        count = max(solves // 10, 20)  # an interior-point solve is slow: fewer of them
        x = np.array([traj.uav1[0, 0], 0.0, 0.0])
        cpu = time.process_time()
        for k in range(count):
            q, b = problem(k, x)
            rhs = np.concatenate([np.zeros(neq), upper[neq:], -lower[neq:]])
            rhs[:3] = b
            solution = clarabel.DefaultSolver(sp.triu(p_matrix).tocsc(), q, a_cl, rhs, cones, settings).solve()
            x = advance(x, np.asarray(solution.x))
        out["clarabel (Python, per axis QP, no warm start)"] = (time.process_time() - cpu) / count * 1e6
    except ImportError:
        pass
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    load = os.getloadavg()
    np1 = plan_of("narrow-passage-1")
    cpx = plan_of("complex")
    full, carry, logs = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            r, wall, cpu = timed(
                lambda: dc.simulate(np1[1], SimOptions(mission="full", wind=Wind(1, 0, 0.3)), map=np1[0])
            )
            assert r.ok, r.failure
            full.append((r.summary["duration"], wall, cpu, r.summary["qp"]["solves"]))
            r, wall, cpu = timed(lambda: dc.simulate(cpx[1], SimOptions(start_offset=(0.0, 0.6)), map=cpx[0]))
            assert r.ok, r.failure
            carry.append((r.summary["duration"], wall, cpu, r.summary["qp"]["solves"]))
            _, wall, cpu = timed(lambda: write_log(r, Path(tmp) / "carry.mcap"))
            logs.append((wall, cpu))
    steps = int(round(full[0][0] / TrackerParams().control_period))
    tracker_cpu, tracker_solves = min(trackers_alone(np1[1], steps) for _ in range(args.repeat))
    peers = python_solver_peer(np1[1], 2000)

    def med(rows, i):
        return statistics.median(row[i] for row in rows)

    report = {
        "load_average": load,
        "full_mission": {
            "simulated_s": med(full, 0),
            "wall_s": med(full, 1),
            "cpu_s": med(full, 2),
            "qp_solves": full[0][3],
            "realtime_factor_wall": med(full, 0) / med(full, 1),
            "realtime_factor_cpu": med(full, 0) / med(full, 2),
        },
        "carry_mission": {
            "simulated_s": med(carry, 0),
            "wall_s": med(carry, 1),
            "cpu_s": med(carry, 2),
            "realtime_factor_wall": med(carry, 0) / med(carry, 1),
            "realtime_factor_cpu": med(carry, 0) / med(carry, 2),
            "log_write_cpu_s": statistics.median(c for _, c in logs),
        },
        "trackers_alone": {
            "steps": steps,
            "cpu_s": tracker_cpu,
            "us_per_axis_qp": tracker_cpu / tracker_solves * 1e6,
        },
        "python_solvers_us_per_axis_qp": peers,
    }
    if args.json:
        print(json.dumps(report, indent=1))
        return
    f, c, t = report["full_mission"], report["carry_mission"], report["trackers_alone"]
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (2 cores); medians of {args.repeat} runs")
    print(
        f"full mission (narrow-passage-1): {f['simulated_s']:.1f} s simulated in {f['wall_s']:.3f} s wall, "
        f"{f['cpu_s']:.3f} s CPU: {f['realtime_factor_wall']:.0f}x (wall), {f['realtime_factor_cpu']:.0f}x (CPU), "
        f"{f['qp_solves']} QPs (goal 100x)"
    )
    print(
        f"carry mission (complex): {c['simulated_s']:.1f} s simulated in {c['wall_s']:.3f} s wall, "
        f"{c['cpu_s']:.3f} s CPU: {c['realtime_factor_wall']:.0f}x (wall), {c['realtime_factor_cpu']:.0f}x (CPU); "
        f"its log written in {c['log_write_cpu_s']:.3f} s CPU"
    )
    print(
        f"the two trackers alone over the full mission's {t['steps']} steps: {t['cpu_s']:.3f} s CPU, "
        f"{t['us_per_axis_qp']:.1f} us per axis QP (Rust, OSQP 0.6 C)"
    )
    for name, us in peers.items():
        print(f"same axis QP from Python: {name}: {us:.1f} us")


if __name__ == "__main__":
    main()
