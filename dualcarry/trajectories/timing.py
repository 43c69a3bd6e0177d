"""Time parameterization: both UAVs of a 4-D path (x1, y1, x2, y2) on ONE time axis, time-optimal within each
UAV's speed and acceleration limits.

Both UAVs follow the same path parameter s, so sample i of UAV1 and sample i of UAV2 are the same
configuration of the path, which the trackers' synchronization (thesis §5.2.2) relies on. The path is a
`_core.BodyCurve` (straight pieces and the corner blends of `blending`, in body coordinates) or, for the map-less
`time_parameterize`, a `blending.Polyline` of straight 4-D pieces; ``s`` grows on each piece by its span (the
longer UAV path on a straight piece), and the derivatives ``dp_i/ds``, ``d²p_i/ds²`` of both UAVs
(``derivatives``, the core's formulas for body pieces) are continuous across every blended junction.

**Path-velocity decomposition.** The time law ``s(t)`` is the time-optimal one of the discretized problem
(TOPP-RA's discretization: grid points every ``GRID_STEP`` of s, at least 16 per blend, ``s̈`` constant
between grid points), computed in the Rust core (``_core.time_optimal``, see ``rust/trajectory``): maximal
velocity curve, backward pass of controllable sets, greedy forward pass. Each UAV's speed ``|p_i'|·ṡ`` and
acceleration ``|p_i''·ṡ² + p_i'·s̈|`` are bounded as norms in the plane, the way the finite-difference checks
of the samples measure them. Where the path turns without a blend (a raw corner the world refused every
blend of), the point has ``ṡ = 0``: the pair stops there.

**What the trackers see.** The samples, every ``dt`` with the UAVs held at rest before the first and after
the last: speed ``|p[i+1] − p[i]|/dt``, acceleration ``|p[i+1] − 2p[i] + p[i−1]|/dt²``. A first difference
is a mean of the velocity over the interval and a second difference a weighted mean of the acceleration
over two intervals, so a continuous trajectory within the limits gives samples within the limits. The
profile meets the limits at its grid points; in between (curvature changes along a blend) it may exceed them
by a fraction of a percent, so the profile is computed with limits ``MARGIN`` lower, and then the samples
are **checked and stretched**: the time axis is scaled by the worst ratio (stretching by k divides speeds by
k and accelerations by k²) until every finite difference is within the limits. The time axis is also
stretched so that the goal falls exactly on sample N = ceil(T/dt); the first sample is the start and the
last the goal, bit for bit.

**Jerk (optional).** ``max_jerk`` bounds the third finite difference ``|p[i+2] − 3p[i+1] + 3p[i] − p[i−1]|
/dt³`` of the samples (at rest outside). The profile is bang-bang in ``s̈``, so the jerk is met by lowering the
acceleration limit of the profile until its steps fit (a step of at most 2·a in one sample is a jerk of
2a/dt, so ``a <= j·dt/2`` is met where the step happens within one sample), then the same check and stretch.
This is conservative, not jerk-optimal.

**Heading and altitude.** Heading is constant for both UAVs (the object hangs on a free joint, thesis §3.2,
γ = 0): the start yaw of the object, i.e. ``atan2(y2 − y1, x2 − x1)`` of the first configuration, in radians.
Altitude is the map's ``flight.altitude`` for every sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from ..errors import InputError, JobFailed
from ..maps.model import Flight
from ..planfile import Trajectory
from ..planning.paths import as_path, drop_repeats, start_heading
from . import body as bd
from .blending import Polyline, TimedPath, blend_corners, polyline

if TYPE_CHECKING:
    from ..maps import Map

__all__ = [
    "GRID_STEP",
    "MARGIN",
    "Sampled",
    "as_path",
    "configs",
    "drop_repeats",
    "interval_pieces",
    "limit_violations",
    "plan_trajectory",
    "sample_path",
    "start_heading",
    "time_optimal",
    "time_parameterize",
]

GRID_STEP = 0.02  # m of path parameter between the profile's grid points
BLEND_POINTS = 16  # at least this many grid intervals on a blend
MARGIN = 0.005  # the profile's limits are this much below the user's
_TOL = 1e-9  # relative tolerance of the finite-difference checks (floating point only)
_STRETCH_ROUNDS = 30


@dataclass
class Sampled:
    """A sampled trajectory and where each sample lies on the path: piece index and parameter in [0, 1]."""

    trajectory: Trajectory
    path: TimedPath
    piece: np.ndarray
    lam: np.ndarray
    profile_time: float  # s: the time-optimal profile's own duration, before any stretching


def limit_violations(
    p: np.ndarray, dt: float, max_speed: float, max_acceleration: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Finite-difference speed (N-1,) and acceleration (N,) of positions ``p`` (N, 2) sampled every ``dt``,
    held at rest before the first and after the last sample; returns (speed, accel, bad_speed, bad_accel)."""
    speed = np.hypot(*np.diff(p, axis=0).T) / dt if len(p) > 1 else np.zeros(0)
    padded = np.concatenate([p[:1], p, p[-1:]])
    accel = np.hypot(*(padded[2:] - 2 * padded[1:-1] + padded[:-2]).T) / dt**2
    bad_v = speed > max_speed * (1 + _TOL) + 1e-12
    bad_a = accel > max_acceleration * (1 + _TOL) + 1e-12
    return speed, accel, bad_v, bad_a


def finite_jerk(p: np.ndarray, dt: float) -> np.ndarray:
    """Third finite difference |p[i+2] − 3p[i+1] + 3p[i] − p[i−1]| / dt³ of (N, 2) samples, at rest outside."""
    padded = np.concatenate([p[:1], p[:1], p, p[-1:], p[-1:]])
    third = padded[3:] - 3 * padded[2:-1] + 3 * padded[1:-2] - padded[:-3]
    return np.asarray(np.hypot(*third.T) / dt**3)


def _check_positive(**values: float | None) -> None:
    for name, value in values.items():
        if value is None:
            continue
        if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a positive number, got {value!r}")


def _grid(path: TimedPath, step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Grid points of the profile: (piece, lam, sigma) and the (N, 10) rows `_core.time_optimal` takes."""
    c = path.control
    spans = path.spans
    curved = np.any(np.abs(c[:, 0] - 2 * c[:, 1] + c[:, 2]) > 1e-12, axis=1)
    if not isinstance(path, Polyline):  # a straight body motion that turns is a curve of both UAVs
        curved |= np.abs(c[:, 2, 2] - c[:, 0, 2]) > 1e-12
    n = np.maximum(np.where(curved, BLEND_POINTS, 2), np.ceil(spans / step)).astype(np.int64)
    first = np.concatenate([[0], np.cumsum(n)[:-1]])
    piece = np.concatenate([np.repeat(np.arange(len(n)), n), [len(n) - 1]])
    lam = np.concatenate([(np.arange(n.sum()) - np.repeat(first, n)) / np.repeat(n, n), [1.0]])
    offset = np.concatenate([[0.0], np.cumsum(spans)[:-1]])
    sigma = offset[piece] + lam * spans[piece]
    sigma[-1] = offset[-1] + spans[-1]
    frames = path.derivatives(piece, lam)
    tangent, curvature = frames[:, 1], frames[:, 2]
    cap = np.full(len(piece), np.inf)
    cap[first[1:][path.stop[:-1]]] = 0.0  # the first grid point of the piece after a raw corner
    steps = np.concatenate([np.diff(sigma), [0.0]])
    rows = np.column_stack([steps, cap, tangent, curvature])
    return piece, lam, sigma, rows


def time_optimal(
    path: TimedPath, flight: Flight, *, heading: float | None = None, max_jerk: float | None = None
) -> Sampled:
    """Sample ``path`` every ``flight.dt`` s along its time-optimal profile (module docstring), starting and
    ending at rest, with neither UAV exceeding ``flight.max_speed`` (m/s), ``flight.max_acceleration`` (m/s²)
    and, when given, ``max_jerk`` (m/s³) in the samples' finite differences; at ``flight.altitude``."""
    dt, altitude = flight.dt, flight.altitude
    _check_positive(max_speed=flight.max_speed, max_acceleration=flight.max_acceleration, dt=dt, max_jerk=max_jerk)
    if not math.isfinite(altitude):
        raise InputError(f"altitude must be a finite number, got {altitude!r}")
    start, goal = np.asarray(path.ends[0]), np.asarray(path.ends[1])
    spans = path.spans
    heading = start_heading(start[None]) if heading is None else float(heading)
    vmax, amax = float(flight.max_speed), float(flight.max_acceleration)
    if spans.sum() <= 0:
        traj = _trajectory(dt, np.zeros(1), start[None], altitude, heading)
        return Sampled(traj, path, np.zeros(1, dtype=np.int64), np.zeros(1), 0.0)
    piece, lam, sigma, rows = _grid(path, GRID_STEP)
    profile_amax = amax * (1 - MARGIN)
    if max_jerk is not None:
        profile_amax = min(profile_amax, float(max_jerk) * dt / 2 * (1 - MARGIN))
    x = np.asarray(_core.time_optimal(rows, vmax * (1 - MARGIN), profile_amax))
    rate = np.sqrt(x)
    h = np.diff(sigma)
    with np.errstate(divide="ignore"):
        duration = 2 * h / (rate[:-1] + rate[1:])
    if not np.all(np.isfinite(duration)):
        raise JobFailed("time parameterization: the pair would rest between two grid points (degenerate path)")
    u = (x[1:] - x[:-1]) / (2 * h)
    t_grid = np.concatenate([[0.0], np.cumsum(duration)])
    total = float(t_grid[-1])

    def sample(scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        n = max(1, math.ceil(total * scale / dt - 1e-9))
        tau = np.arange(n + 1) * (total / n)  # profile time of each sample: the goal on sample n
        j = np.clip(np.searchsorted(t_grid, tau, side="right") - 1, 0, len(h) - 1)
        w = tau - t_grid[j]
        ds = np.clip(rate[j] * w + 0.5 * u[j] * w**2, 0.0, h[j])
        k = piece[j]
        lam_s = np.clip(lam[j] + ds / spans[k], 0.0, 1.0)
        lam_s = np.minimum(lam_s, np.where(piece[j + 1] == k, lam[j + 1], 1.0))  # within the grid interval
        k[-1], lam_s[-1] = len(spans) - 1, 1.0
        lam_s[0], k[0] = 0.0, 0
        q = np.asarray(path.at(k, lam_s))
        q[0], q[-1] = start, goal  # the exact start and goal (a body curve's ends agree to rounding)
        return np.arange(n + 1) * dt, q, k, lam_s

    scale = 1.0
    for _ in range(_STRETCH_ROUNDS):
        t, q, k, lam_s = sample(scale)
        ratio = 1.0
        for cols in (slice(0, 2), slice(2, 4)):
            speed, accel, _, _ = limit_violations(q[:, cols], dt, vmax, amax)
            ratio = max(ratio, speed.max(initial=0.0) / vmax, math.sqrt(accel.max() / amax))
            if max_jerk is not None:
                ratio = max(ratio, (finite_jerk(q[:, cols], dt).max() / max_jerk) ** (1 / 3))
        if ratio <= 1 + _TOL:
            return Sampled(_trajectory(dt, t, q, altitude, heading), path, k, lam_s, total)
        # The samples depend on the scale only through their count: a stretch too small to add a sample would
        # give the same samples again, so at least one is added (what growing the scale round by round reached).
        scale = max(scale * ratio * (1 + 1e-6), len(t) * dt / total)  # len(t) = samples + 1
    raise JobFailed("time parameterization could not meet the speed/acceleration limits (numerical)")


def time_parameterize(
    path: ArrayLike,
    *,
    max_speed: float,
    max_acceleration: float,
    dt: float,
    altitude: float,
    heading: float | None = None,
    max_jerk: float | None = None,
) -> Trajectory:
    """Sample the piecewise-linear 4-D ``path`` every ``dt`` s without a map: no blends, so the pair stops at
    every node where it turns (``sample_path`` blends the corners on the map). Limits as in `time_optimal`;
    ``heading`` defaults to `start_heading` and stays constant."""
    path = as_path(path)
    flight = Flight(altitude=altitude, max_speed=max_speed, max_acceleration=max_acceleration, dt=dt)
    heading = start_heading(path) if heading is None else heading
    return time_optimal(polyline(path), flight, heading=heading, max_jerk=max_jerk).trajectory


def _trajectory(dt: float, t: np.ndarray, q: np.ndarray, altitude: float, heading: float) -> Trajectory:
    n = len(q)
    z = np.full(n, float(altitude))
    h = np.full(n, float(heading))
    return Trajectory(
        dt=float(dt),
        t=t.astype(np.float64),
        uav1=np.column_stack([q[:, 0], q[:, 1], z, h]),
        uav2=np.column_stack([q[:, 2], q[:, 3], z, h]),
    )


def configs(traj: Trajectory) -> np.ndarray:
    """The (N, 4) configurations x1, y1, x2, y2 of a trajectory's samples."""
    return np.column_stack([traj.uav1[:, 0], traj.uav1[:, 1], traj.uav2[:, 0], traj.uav2[:, 1]])


def interval_pieces(sampled: Sampled) -> tuple[np.ndarray, np.ndarray]:
    """The body curve between consecutive samples as quadratic Bézier pieces (M, 3, 4) in body coordinates, and
    the interval each belongs to (M,): an interval that crosses junctions is one piece per path piece it touches
    (`_core.BodyCurve.intervals`)."""
    assert isinstance(sampled.path, _core.BodyCurve), "intervals of a body curve"
    pieces, owner = sampled.path.intervals(sampled.piece, sampled.lam)
    return np.asarray(pieces), np.asarray(owner)


def plan_trajectory(
    m: Map,
    path: ArrayLike,
    *,
    flight: Flight | None = None,
    heading: float | None = None,
    max_jerk: float | None = None,
    blend: bool = True,
) -> Sampled:
    """Blend ``path``'s corners on map ``m`` in body coordinates (`blend_corners`; ``blend=False`` keeps the raw
    corners, the pair at rest there) and time it with ``flight`` (a `dualcarry.maps.Flight`: dt, limits and
    altitude; the map's by default). Every segment of ``path`` is flown as its straight body motion, checked
    first (`body.curve_of_path`); at the end every sample is checked as a feasible configuration and every piece of
    the path between two samples as a feasible motion (the curve itself, checked continuously). Raises
    `JobFailed` when one is not."""
    path = drop_repeats(as_path(path))
    fl = m.flight if flight is None else flight
    curve = bd.curve_of_path(m, path)
    blended = blend_corners(m, curve) if blend else curve
    sampled = time_optimal(blended, fl, heading=start_heading(path) if heading is None else heading, max_jerk=max_jerk)
    traj = sampled.trajectory
    ok = np.asarray(m.world.feasible(configs(traj)), dtype=bool)
    if not ok.all():
        j = int(np.flatnonzero(~ok)[0])
        raise JobFailed(f"trajectory sample {j} (t = {traj.t[j]:.3f} s) is not a feasible configuration")
    bad = blended.first_infeasible_interval(m.world, sampled.piece, sampled.lam)
    if bad is not None:
        raise JobFailed(
            f"trajectory between samples {bad} and {bad + 1} (t = {traj.t[bad]:.3f} s) is not a feasible motion"
        )
    check_chords(m, traj)
    return sampled


def check_chords(m: Map, traj: Trajectory) -> None:
    """Raise `JobFailed` unless every sample of ``traj`` and every straight line between two consecutive samples
    (what a tracker interpolates: each UAV on its chord, the object between them) keeps the map's clearance margin,
    narrowed where the map demands (`Map.chord_world`; the core's continuous check of a straight motion). Nothing
    is checked where the map asks for nothing (`Map.keeps_chords`: margin 0, or a plan that gave the allowance up)."""
    if not m.keeps_chords:
        return
    q = np.ascontiguousarray(configs(traj))
    world = m.chord_world
    ok = np.asarray(world.feasible(q), dtype=bool)
    if len(q) > 1:
        ok[1:] &= np.asarray(world.motion_feasible(q[:-1], q[1:]), dtype=bool)
    if not ok.all():
        j = int(np.flatnonzero(~ok)[0])
        where = f"sample {j}" if j == 0 else f"the line from sample {j - 1} to {j}"
        raise JobFailed(
            f"trajectory {where} (t = {traj.t[j]:.3f} s) comes within the clearance margin "
            f"({m.flight.clearance_margin:g} m) of an obstacle: a smaller dt or a lower max speed keeps the lines "
            f"between samples (now {traj.dt:g} s apart) closer to the curve"
        )


def sample_path(m: Map, path: ArrayLike, *, dt: float | None = None, heading: float | None = None) -> Trajectory:
    """`plan_trajectory`'s trajectory with the map's flight limits (``dt`` defaults to the map's)."""
    flight = m.flight if dt is None else replace(m.flight, dt=dt)
    return plan_trajectory(m, path, flight=flight, heading=heading).trajectory
