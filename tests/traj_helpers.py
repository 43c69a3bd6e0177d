"""Shared helpers of the trajectory tests: hand-made feasible paths on the shipped maps, and independent checks."""

from __future__ import annotations

import numpy as np
from conftest import MAPS

import dualcarry as dc
from dualcarry.planfile import PlanDocument

__all__ = [
    "MAPS",
    "POSES",
    "assert_flyable",
    "dense_body_cost",
    "dense_cost",
    "formation_path",
    "finite_differences",
    "jittered_path",
    "plan_doc",
]

# object-centre poses (x, y, yaw_deg) that lead from start to goal on every shipped map
POSES = {
    "narrow-passage-1": [(6, 10, 90), (10, 10, 0), (30, 10, 0), (34, 10, 90)],
    "without-obstacles": [(5, 10, 90), (25, 10, 0)],
    "narrow-passage-2": [(5, 10, 90), (8, 4, 0), (19, 4, 0), (20, 16, 0), (32, 16, 0), (35, 10, 90)],
    "two-corners": [(4, 4, 0), (23.5, 4, 0), (24, 5, -90), (24, 18, -90), (25, 20.27, -60), (30, 11.6077, -60)],
    "passage-two-corners": [
        (4, 4, 0),
        (19.5, 4, 0),
        (20, 4.5, -90),
        (20, 17, -90),
        (20.5, 19.5, -60),
        (21.29, 20.47, -50),
        (26.4279, 14.3396, -50),
    ],
    "forest": [(3.5, 10, 90), (6, 12, 0), (28, 12, 0), (31, 14, 0)],
    "narrow-wall": [(6, 8, 90), (9, 8, 0), (21, 8, 0), (24, 8, 90)],
    "complex": [
        (4, 11, 90),
        (4, 15, 90),
        (4, 19, 0),
        (16, 19, 0),
        (19, 13, 0),
        (28, 13, 0),
        (32, 9, 0),
        (38, 9, 0),
        (42, 11, 90),
    ],
}


def _config(x, y, yaw_deg, d):
    a = np.radians(yaw_deg)
    return np.array([x - d / 2 * np.cos(a), y - d / 2 * np.sin(a), x + d / 2 * np.cos(a), y + d / 2 * np.sin(a)])


def jittered_path(
    m, poses, *, steps=40, jitter=0.25, seed=0, yaw_jitter=15.0, distance_jitter=0.5, max_turn=None
) -> np.ndarray:
    """A wobbly but feasible path through ``poses`` (like a raw tree path): every node is moved at random
    (centre by ``jitter``, yaw by ``jitter · yaw_jitter`` degrees, UAV distance by up to ``jitter ·
    distance_jitter``) where the motion from the node before stays feasible on the map's margin world (``m.world``,
    what the planners search: the trajectory layer flies only such paths). With ``max_turn`` (rad) each leg gets
    enough nodes that the heading turns by at most that between them."""
    rng = np.random.default_rng(seed)
    l = m.formation.ideal_distance  # noqa: E741 (the thesis's symbol)
    pts = []
    for (x0, y0, a0), (x1, y1, a1) in zip(poses[:-1], poses[1:]):
        n = steps if max_turn is None else max(steps, int(np.ceil(abs(np.radians(a1 - a0)) / max_turn)))
        for s in np.linspace(0, 1, n, endpoint=False):
            pts.append((x0 + (x1 - x0) * s, y0 + (y1 - y0) * s, a0 + (a1 - a0) * s))
    out = [_config(*poses[0], l)]
    for x, y, a in pts[1:]:
        for _ in range(5):
            cx, cy, ca = x + rng.normal() * jitter, y + rng.normal() * jitter, a + rng.normal() * jitter * yaw_jitter
            d = l + rng.uniform(-1, 1) * jitter * distance_jitter if distance_jitter else l
            q = _config(cx, cy, ca, d)
            if m.world.motion_feasible(out[-1][None], q[None])[0]:
                break
        else:
            q = _config(x, y, a, l)
        out.append(q)
    out.append(_config(*poses[-1], l))
    path = np.array(out)
    assert np.asarray(m.world.motion_feasible(path[:-1], path[1:])).all()
    return path


def plan_doc(m, path: np.ndarray, *, seed: int = 1) -> PlanDocument:
    return PlanDocument(
        map_name=m.name,
        map_sha256=m.sha256,
        map_file=str(m.file),
        algorithm="hand-made",
        guide=None,
        seed=seed,
        parameters=dc.PlanParams(),
        success=True,
        reason="goal reached",
        stats={},
        path=path,
        dualcarry_version=dc.__version__,
    )


def dense_cost(path, ideal, per_metre=200):
    """Independent evaluation: eq. 6.1 integrated by the trapezoid rule on a dense resampling, with the mean
    UAV travel as the measure, and the largest |d - l| on the same samples."""
    total, dev = 0.0, 0.0
    for a, b in zip(path[:-1], path[1:]):
        w = (np.hypot(*(b[0:2] - a[0:2])) + np.hypot(*(b[2:4] - a[2:4]))) / 2
        n = max(8, int(np.ceil(per_metre * max(w, np.hypot(*((b[2:4] - b[0:2]) - (a[2:4] - a[0:2])))))))
        lam = np.linspace(0, 1, n + 1)[:, None]
        q = a + lam * (b - a)
        d = np.hypot(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
        c = ((d - ideal) * 10) ** 4
        total += np.trapezoid(c, dx=1.0 / n) * w
        dev = max(dev, np.abs(d - ideal).max())
    return total, dev


def dense_body_cost(path, ideal, per_metre=200):
    """`dense_cost` of the path flown as straight motions in body coordinates (centre, unwrapped heading and UAV
    distance interpolated linearly; written here independently of the core): (integrated cost, max |d - l|,
    summed UAV length)."""
    c = (path[:, 0:2] + path[:, 2:4]) / 2
    theta = np.unwrap(np.arctan2(path[:, 3] - path[:, 1], path[:, 2] - path[:, 0]))
    dist = np.hypot(path[:, 2] - path[:, 0], path[:, 3] - path[:, 1])
    total, dev, length = 0.0, 0.0, 0.0
    for k in range(len(path) - 1):
        n = max(8, int(np.ceil(per_metre * (np.hypot(*(c[k + 1] - c[k])) + 2 * abs(theta[k + 1] - theta[k])))))
        lam = np.linspace(0, 1, n + 1)
        cc = c[k] + lam[:, None] * (c[k + 1] - c[k])
        th = theta[k] + lam * (theta[k + 1] - theta[k])
        d = dist[k] + lam * (dist[k + 1] - dist[k])
        u = np.column_stack([np.cos(th), np.sin(th)]) * (d / 2)[:, None]
        step = (np.hypot(*np.diff(cc - u, axis=0).T) + np.hypot(*np.diff(cc + u, axis=0).T)) / 2
        cost = ((d - ideal) * 10) ** 4
        total += float(((cost[1:] + cost[:-1]) / 2 * step).sum())
        length += 2 * float(step.sum())
        dev = max(dev, float(np.abs(d - ideal).max()))
    return total, dev, length


def formation_path(m, poses, *, steps=40, jitter=0.15, seed=0) -> np.ndarray:
    """A wobbly feasible path through ``poses`` with every node at the ideal distance (what a formation-keeping
    planner makes): centre and heading moved at random where the straight motion from the node before stays
    feasible, the heading turning by at most about 0.1 rad per node."""
    return jittered_path(
        m, poses, steps=steps, jitter=jitter, seed=seed, yaw_jitter=10.0, distance_jitter=0.0, max_turn=0.08
    )


def finite_differences(p: np.ndarray, dt: float):
    """Speed (first difference) and acceleration (second difference, held at rest outside) of (N, 2) samples."""
    speed = np.hypot(*np.diff(p, axis=0).T) / dt
    rest = np.vstack([p[:1], p, p[-1:]])
    accel = np.hypot(*(rest[2:] - 2 * rest[1:-1] + rest[:-2]).T) / dt**2
    return speed, accel


def assert_flyable(m, traj) -> None:
    """Independent check of a sampled trajectory on map m: every sample feasible through ``m.feasible``, both
    UAVs within the map's speed and acceleration limits by finite differences, at the map's altitude."""
    q = np.column_stack([traj.uav1[:, :2], traj.uav2[:, :2]])
    assert np.asarray(m.feasible(q)).all()
    fl = m.flight
    for uav in (traj.uav1, traj.uav2):
        speed, accel = finite_differences(uav[:, :2], traj.dt)
        assert speed.max(initial=0.0) <= fl.max_speed * (1 + 1e-9)
        assert accel.max() <= fl.max_acceleration * (1 + 1e-9)
        assert np.all(uav[:, 2] == fl.altitude)
