"""The mission of thesis figure 5.1 for the pair, as a state machine written as generators: each ``yield`` lets
one control step pass. The runner (`runner.Simulation`) flies the trajectories, moves the object and runs the
grippers; the mission only decides, from what a real pair would know (positions, setpoint indices, the
grippers' reported states), which state comes next.

``full``: approach the object's endpoints (its grip points, where it lies under the plan's start) at flight
altitude, align over them, grippers on, land on both UAVs at once along landing trajectories until both grippers
report attached, take off together to the plan's start (the strings pull taut and lift the object), fly the plan,
descend to the drop height (the object a few centimetres over the ground), grippers off, confirm through the
grippers' feedback that the object is gone, take off. ``carry``: the object is held from the start; check the grippers
report it, fly the plan.

A state that cannot be completed raises `MissionFailed` with the state's failure name: the pair stays where it
is (on the object, if it was landing), and no take-off ever follows an attach that was not reported by both.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Protocol

import numpy as np

from ..errors import JobFailed
from .params import MissionParams, SimOptions

Steps = Generator[None, None, None]


class Simulation(Protocol):
    """What the mission reads and commands of the run (`runner.Simulation`, which drives the mission)."""

    t: float
    dt: float
    speed: float
    acceleration: float
    altitude: float
    mp: MissionParams
    options: SimOptions

    def enter(self, state: str, detail: str = "") -> None: ...
    def plan_points(self) -> tuple[np.ndarray, np.ndarray]: ...
    def object_endpoints(self) -> np.ndarray: ...
    def positions(self) -> np.ndarray: ...
    def start_trajectories(self, points: tuple[np.ndarray, np.ndarray]) -> None: ...
    def hover(self) -> None: ...
    def trajectories_done(self) -> bool: ...
    def aligned(self, endpoints: np.ndarray) -> bool: ...
    def on_object(self) -> list[bool]: ...
    def switch_grippers(self, on: bool) -> None: ...
    def reported_holding(self) -> list[bool]: ...
    def not_holding(self) -> str: ...
    def holding_names(self) -> str: ...
    def contact_height(self, u: int) -> float: ...
    def drop_height(self) -> float: ...


class MissionFailed(JobFailed):
    """The mission stopped in ``state`` (e.g. "attach_failed"); ``detail`` says why."""

    def __init__(self, state: str, detail: str) -> None:
        super().__init__(f"mission stopped: {state}: {detail}")
        self.state = state
        self.detail = detail


def line_trajectories(
    starts: np.ndarray, ends: np.ndarray, speed: float, acceleration: float, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """Straight moves of both UAVs from ``starts`` to ``ends`` ((2, 3) each) on one time law, sampled every
    ``dt``: a trapezoidal speed profile over the longer of the two moves (the shorter one is scaled along), the
    goal exactly on the last sample. Both arrays have the same length: sample i of each is the same instant."""
    starts = np.asarray(starts, dtype=np.float64)
    ends = np.asarray(ends, dtype=np.float64)
    length = float(np.max(np.linalg.norm(ends - starts, axis=1)))
    if length < 1e-9:
        return starts[0][None].copy(), starts[1][None].copy()
    cruise_from = speed * speed / acceleration  # distance of speeding up and slowing down at full speed
    if length >= cruise_from:
        t_ramp = speed / acceleration
        total = 2 * t_ramp + (length - cruise_from) / speed
    else:
        t_ramp = math.sqrt(length / acceleration)
        total = 2 * t_ramp
    n = max(int(math.ceil(total / dt - 1e-9)), 1)
    # Stretch time so the goal falls on sample n (slower, never faster than the limits).
    t = np.arange(n + 1) * dt * total / (n * dt)
    peak = acceleration * t_ramp
    s = np.where(
        t < t_ramp,
        0.5 * acceleration * t**2,
        np.where(
            t <= total - t_ramp,
            0.5 * acceleration * t_ramp**2 + peak * (t - t_ramp),
            length - 0.5 * acceleration * (total - t) ** 2,
        ),
    )
    s = np.clip(s / length, 0.0, 1.0)
    s[-1] = 1.0
    return starts[0] + s[:, None] * (ends[0] - starts[0]), starts[1] + s[:, None] * (ends[1] - starts[1])


def fly(sim: Simulation, state: str, points: tuple[np.ndarray, np.ndarray]) -> Steps:
    """Both UAVs fly their trajectories (each started at once, or after its start offset) until both have the
    last setpoint in their horizon and have settled on it."""
    sim.enter(state)
    sim.start_trajectories(points)
    deadline = sim.t + (len(points[0]) - 1) * sim.dt + max(sim.options.start_offset) + sim.mp.phase_margin
    while not sim.trajectories_done():
        if sim.t > deadline:
            raise MissionFailed(f"{state}_timeout", f"the trajectories did not end within {deadline:.1f} s")
        yield


def vertical(
    sim: Simulation, altitude: float | tuple[float, float], xy: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Trajectories from where the UAVs are now straight to ``altitude`` (one for both, or one each; over ``xy``
    (2, 2) when given)."""
    here = sim.positions()
    ends = here.copy()
    if xy is not None:
        ends[:, :2] = xy
    ends[:, 2] = altitude
    mp = sim.mp
    return line_trajectories(here, ends, mp.landing_speed, mp.landing_acceleration, sim.dt)


def grip_on(sim: Simulation) -> None:
    sim.enter("grip_on")
    sim.switch_grippers(True)


def carry_mission(sim: Simulation) -> Steps:
    """The object hangs from both grippers from the start: confirm both report it, then fly the plan."""
    grip_on(sim)
    sim.enter("grip_check")
    deadline = sim.t + sim.mp.attach_timeout
    while not all(sim.reported_holding()):
        if sim.t > deadline:
            raise MissionFailed("attach_failed", f"{sim.not_holding()} never reported the object attached")
        yield
    yield from fly(sim, "carry", sim.plan_points())
    sim.enter("done")


def full_mission(sim: Simulation) -> Steps:
    mp = sim.mp
    altitude = sim.altitude
    endpoints = sim.object_endpoints()
    approach = np.column_stack([endpoints, [altitude, altitude]])
    yield from fly(sim, "approach", line_trajectories(sim.positions(), approach, sim.speed, sim.acceleration, sim.dt))

    sim.enter("align")
    deadline = sim.t + mp.align_timeout
    while not sim.aligned(endpoints):
        if sim.t > deadline:
            raise MissionFailed("align_failed", f"not within {mp.align_tolerance} m of the endpoints")
        yield

    grip_on(sim)

    # Land on both at once; stop as soon as both grippers report the object.
    land_to = (sim.contact_height(0) - mp.landing_press, sim.contact_height(1) - mp.landing_press)
    yield from _land(sim, land_to)

    # Both attached: take off together, over the plan's start.
    plan = sim.plan_points()
    yield from fly(sim, "takeoff", vertical(sim, altitude, np.array([plan[0][0, :2], plan[1][0, :2]])))
    yield from fly(sim, "carry", plan)
    yield from fly(sim, "descend", vertical(sim, sim.drop_height()))

    sim.enter("release")
    sim.switch_grippers(False)
    sim.enter("confirm_drop")
    deadline = sim.t + mp.drop_timeout
    while any(sim.reported_holding()):
        if sim.t > deadline:
            raise MissionFailed("drop_failed", f"{sim.holding_names()} still reports the object")
        yield

    yield from fly(sim, "depart", vertical(sim, altitude))
    sim.enter("done")


def _land(sim: Simulation, land_to: tuple[float, float]) -> Steps:
    mp = sim.mp
    sim.enter("landing")
    points = vertical(sim, land_to)
    sim.start_trajectories(points)
    deadline = sim.t + (len(points[0]) - 1) * sim.dt + max(sim.options.start_offset) + mp.phase_margin
    touchdown: float | None = None
    while not all(sim.reported_holding()):
        if all(sim.on_object()):
            touchdown = sim.t if touchdown is None else touchdown
            if sim.t - touchdown > mp.attach_timeout:
                raise MissionFailed(
                    "attach_failed",
                    f"landed on the object, {sim.not_holding()} never reported it attached within "
                    f"{mp.attach_timeout:g} s",
                )
        elif sim.t > deadline:
            raise MissionFailed("landing_timeout", "did not reach the object")
        yield
    sim.hover()  # both attached: the landing stops here
    sim.enter("attached")
    yield
