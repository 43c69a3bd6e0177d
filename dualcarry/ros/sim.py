"""`dualcarry ros sim`: the simulator's two UAVs (MPC tracker and plant each, `dualcarry.simulation`) as nodes,
in real time, so sync nodes, gripper nodes and a recorder fly them as they would fly real UAVs.

Per UAV (namespace `/uavN`, node `sim`; docs/ros.md):

- publishes `/uavN/odometry` (nav_msgs/msg/Odometry) at `odometry_rate` (100 Hz): the plant's position and
  velocity in `frame` (orientation level: heading is not simulated);
- takes `/uavN/sync/reference` (trajectory_msgs/msg/MultiDOFJointTrajectory), the setpoints a sync node
  publishes: each control step the tracker samples the newest reference at its age (point k due at
  ``stamp + k·dt``), holds it when it is a single point, and holds its setpoint once it is older than
  `sync.REFERENCE_TIMEOUT` (a sync node that died never leaves its UAV flying on). References with another
  frame, non-finite or far-off points, or uneven timing are refused with a logged reason.
- plays the operator: once both sync nodes offer `/uavN/sync/start` it calls them, UAV u ``start_offset[u]``
  seconds after the first (`--start-offset uav2=0.6`: UAV 2 starts tracking 0.6 s late).

`open_loop`: no sync nodes; each tracker flies the plan on its own from its start time (figure 5.2's case).
`grippers`: the two emulated gripper boards on pseudo-terminals, linked as ``DIR/uav1`` and ``DIR/uav2`` for
`dualcarry ros gripper --port DIR/uav1`, with the object under both magnets (the carry mission's state).

The trackers, plants, their parameters (the map's flight limits) and start positions are made by
`dualcarry.simulation.runner.Simulation`, as for `dualcarry simulate`; only the loop differs: it runs on the
wall clock, one control step per control period, and the setpoint handshake is the sync nodes'.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..gripper.emulator import Emulator
from ..planfile import load_plan
from ..simulation.params import UAVS, MissionParams, SimOptions, Wind
from . import runtime
from .flight import Flight
from .sync import REFERENCE_TIMEOUT

PROGRESS_PERIOD = 5.0  # s between progress lines
START_RETRY = 0.2  # s between start calls a sync node refused (no odometry yet)
BEHIND_WARNING = 0.5  # s behind the wall clock after which the loop says it cannot keep up


@dataclass(frozen=True)
class SimNodeOptions:
    """``start_offset[u]``: UAV u starts tracking that many seconds after the first. ``warmup``: seconds of
    odometry before the first start. ``duration``: end after that many seconds (None: at SIGINT/SIGTERM)."""

    plan: Path
    start_offset: tuple[float, float] = (0.0, 0.0)
    open_loop: bool = False
    start_sync: bool = True
    odometry_rate: float = 100.0
    frame: str = "world"
    wind: Wind = field(default_factory=Wind)
    seed: int = 0
    map: Path | None = None
    grippers: Path | None = None
    duration: float | None = None
    warmup: float = 1.0
    range_margin: float = 10.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.odometry_rate) and 1 <= self.odometry_rate <= 1000):
            raise InputError(f"odometry rate {self.odometry_rate} Hz: between 1 and 1000")
        if self.grippers is not None and not Path(self.grippers).is_dir():
            raise InputError(f"{self.grippers}: no such folder for the gripper boards' links")
        runtime.check_duration(self.duration)


@dataclass
class Reference:
    """The newest accepted reference of one UAV: due from ``stamp`` (s, ROS clock)."""

    stamp: float
    single: bool


class Uav:
    """One simulated UAV on the graph: its tracker, plant, odometry publisher and reference subscription."""

    def __init__(self, node: Any, name: str, tracker: Any, plant: Any, flight: Flight, options: SimNodeOptions):
        from nav_msgs.msg import Odometry
        from trajectory_msgs.msg import MultiDOFJointTrajectory

        self.node = node
        self.name = name
        self.tracker = tracker
        self.plant = plant
        self.flight = flight
        self.options = options
        self.refusals = runtime.Refusals(node)
        self.reference: Reference | None = None
        self.references = 0
        self.odometry = node.create_publisher(Odometry, "odometry", 10)
        if options.open_loop:
            tracker.set_trajectory(np.ascontiguousarray(flight.points[:, :3]), flight.dt)
        else:
            node.create_subscription(MultiDOFJointTrajectory, "sync/reference", self._reference, 10)
        self.start: float | None = None  # wall time its trajectory started (open loop), or its start call did
        self.at_end = False

    # references -------------------------------------------------------------------------------------------------
    def _reference(self, msg: Any) -> None:
        try:
            points, dt = self._check(msg)
            self.tracker.set_trajectory(points, dt)
        except ValueError as err:  # ours, or the core's CoreInputError (a ValueError)
            self.refusals.log(f"refused a reference on /{self.name}/sync/reference: {err}")
            return
        self.reference = Reference(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, len(points) == 1)
        self.references += 1

    def _check(self, msg: Any) -> tuple[np.ndarray, float]:
        if msg.header.frame_id != self.options.frame:
            raise ValueError(f"frame {msg.header.frame_id!r}, expected {self.options.frame!r}")
        if not msg.points or any(not p.transforms for p in msg.points):
            raise ValueError("no points, or a point without a transform")
        points = np.array(
            [
                [p.transforms[0].translation.x, p.transforms[0].translation.y, p.transforms[0].translation.z]
                for p in msg.points
            ]
        )
        if not np.isfinite(points).all():
            raise ValueError("non-finite setpoints")
        far = [p for p in points if self.flight.outside(p, self.options.range_margin)]
        if far:
            raise ValueError(
                f"setpoint {np.round(far[0], 2).tolist()} is more than {self.options.range_margin:g} m outside "
                "the plan's area"
            )
        due = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
        dt = float(due[1] - due[0]) if len(due) > 1 else self.flight.dt
        if len(due) > 1 and not (dt > 0 and np.allclose(np.diff(due), dt, atol=1e-6) and abs(due[0]) < 1e-9):
            raise ValueError("points are not evenly spaced in time from 0")
        return points, dt

    # the loop -----------------------------------------------------------------------------------------------------
    def step(self, now: float, h: float) -> None:
        """One control period ending at wall time ``now``."""
        if self.options.open_loop:
            started = self.start is not None and now >= self.start
            self.tracker.step(now - self.start if started and self.start is not None else 0.0, not started)
        elif self.reference is None:
            self.tracker.step(0.0, True)  # hover where it is until a sync node speaks
        else:
            age = now - self.reference.stamp
            stale = age > REFERENCE_TIMEOUT
            self.tracker.step(min(max(age, 0.0), REFERENCE_TIMEOUT), stale or self.reference.single)
        self.plant.step(self.tracker, h)

    def publish(self, stamp: Any) -> None:
        from nav_msgs.msg import Odometry

        msg = Odometry()
        msg.header.stamp = stamp
        msg.header.frame_id = self.options.frame
        msg.child_frame_id = f"{self.name}/fcu"
        p, v = self.plant.position(), self.plant.velocity()
        msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = p
        msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = v
        self.odometry.publish(msg)

    def settled(self, mp: MissionParams) -> bool:
        end = self.flight.points[-1, :3]
        return bool(
            np.linalg.norm(np.array(self.plant.position()) - end) <= mp.settle_distance
            and np.linalg.norm(self.plant.velocity()) <= mp.settle_speed
        )


class Starter:
    """The operator's part: calls each sync node's start service, UAV u ``offset[u]`` s after the first call."""

    def __init__(self, node: Any, uavs: list[Uav], offsets: tuple[float, float]):
        from std_srvs.srv import Trigger

        self.node = node
        self.uavs = uavs
        self.offsets = offsets
        self.clients = [node.create_client(Trigger, f"/{u.name}/sync/start") for u in uavs]
        self.t0: float | None = None
        self.pending: list[Any] = [None, None]
        self.retry_at = [0.0, 0.0]

    def poll(self, now: float, ready: bool) -> None:
        from std_srvs.srv import Trigger

        if self.t0 is None:
            if ready and all(c.service_is_ready() for c in self.clients):
                self.t0 = now
            return
        for u, uav in enumerate(self.uavs):
            future = self.pending[u]
            if future is not None and future.done():
                self.pending[u] = None
                answer = future.result()
                if answer is not None and answer.success:
                    uav.start = now
                    self.node.get_logger().info(f"{uav.name} started at +{now - self.t0:.2f} s: {answer.message}")
                elif answer is not None and "already flying" in answer.message:
                    uav.start = now  # it started itself (--autostart)
                else:
                    why = answer.message if answer is not None else "no answer"
                    self.node.get_logger().warning(f"{uav.name} refused to start ({why}); trying again")
                    self.retry_at[u] = now + START_RETRY
            if (
                uav.start is None
                and self.pending[u] is None
                and now >= max(self.t0 + self.offsets[u], self.retry_at[u])
            ):
                self.pending[u] = self.clients[u].call_async(Trigger.Request())


def run(options: SimNodeOptions) -> None:
    """Fly until SIGINT/SIGTERM (KeyboardInterrupt or Terminated: exit 130 / 143) or ``duration``."""
    from ..maps import resolve_map
    from ..simulation.runner import Simulation

    doc = load_plan(options.plan)
    flights = [Flight.of(doc, side, str(options.plan)) for side in (1, 2)]
    world = resolve_map(doc, options.plan, options.map)
    sim = Simulation(
        doc, world, SimOptions(grippers=False, start_offset=options.start_offset, wind=options.wind, seed=options.seed)
    )
    formation = world.formation
    boards: list[Emulator] = []
    try:
        if options.grippers is not None:
            for u, name in enumerate(UAVS):
                board = Emulator(seed=options.seed + u, link=Path(options.grippers) / name).start()
                board.set_object(True, True)  # the carry mission: the object hangs from both magnets
                boards.append(board)
        _fly(options, sim, flights, formation, boards)
    finally:
        for board in boards:
            board.stop()


def _fly(options: SimNodeOptions, sim: Any, flights: list[Flight], formation: Any, boards: list[Emulator]) -> None:
    from rclpy.time import Time

    with runtime.session() as sess:
        uavs = []
        for u, name in enumerate(UAVS):
            node = sess.node("sim", namespace=runtime.namespace(name))
            uavs.append(Uav(node, name, sim.trackers[u], sim.plants[u], flights[u], options))
        log = uavs[0].node.get_logger()
        for board, uav in zip(boards, uavs):
            log.info(f"gripper board of {uav.name} on {board.port} (link {board.link})")
        starter = (
            None if options.open_loop or not options.start_sync else Starter(uavs[0].node, uavs, options.start_offset)
        )
        h = float(sim.h)
        odometry_period = 1.0 / options.odometry_rate
        t0 = time.time()
        if options.open_loop:
            for u, uav in enumerate(uavs):
                uav.start = t0 + options.warmup + options.start_offset[u]
        mode = "open loop" if options.open_loop else "references from the sync nodes"
        log.info(f"simulating {len(flights[0].points)} setpoints per UAV, control every {h:g} s, {mode}")
        steps = 0
        next_odometry = t0
        next_progress = t0 + PROGRESS_PERIOD
        behind_warned = False
        excursion = False
        done = False
        end = None if options.duration is None else t0 + options.duration

        def tick() -> bool:
            nonlocal steps, next_odometry, next_progress, behind_warned, excursion, done
            now = time.time()
            if end is not None and now >= end:
                return True
            while t0 + (steps + 1) * h <= now:
                steps += 1
                for uav in uavs:
                    uav.step(t0 + steps * h, h)
            lag = now - (t0 + steps * h)
            if lag > BEHIND_WARNING and not behind_warned:
                behind_warned = True
                log.warning(f"the simulation runs {lag:.2f} s behind the wall clock (machine too busy?)")
            if now >= next_odometry:
                next_odometry += odometry_period * max(1, math.floor((now - next_odometry) / odometry_period) + 1)
                stamp = Time(nanoseconds=int(now * 1e9)).to_msg()
                for uav in uavs:
                    uav.publish(stamp)
            if starter is not None:
                starter.poll(now, now - t0 >= options.warmup)
            p = [np.array(uav.plant.position()) for uav in uavs]
            d = float(math.hypot(*(p[1][:2] - p[0][:2])))
            outside = not formation.min_distance <= d <= formation.max_distance
            if outside != excursion:
                excursion = outside
                if outside:
                    log.warning(
                        f"the UAVs are {d:.2f} m apart, outside "
                        f"[{formation.min_distance:g}, {formation.max_distance:g}] m"
                    )
            if (
                not done
                and all(uav.start is not None or uav.references for uav in uavs)
                and all(uav.settled(sim.mp) for uav in uavs)
            ):
                done = True
                log.info("both UAVs are at their last setpoint")
            if now >= next_progress:
                next_progress += PROGRESS_PERIOD
                log.info(f"{now - t0:.0f} s: distance {d:.2f} m (ideal {formation.ideal_distance:g} m)")
            return False

        while sess.signal is None:
            if tick():
                return
            wait = max(0.0, min(t0 + (steps + 1) * h, next_odometry) - time.time())
            sess.executor.spin_once(timeout_sec=wait)
