"""The simulation loop: per control step, the mission decides, each UAV's handshake lets its tracker sample its
trajectory (or holds it), the trackers solve their QPs (Rust), the UAVs and the object hanging from their grippers
fly one control period together (Rust, `_core.PairPlant`), the grippers' magnets take hold where they touch the
object, and the gripper boards send their status through their pseudo-terminals at 10 Hz of simulated time.
Everything runs on one simulated clock, so the result depends only on the inputs and the seed."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Generator
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from ..planfile import PlanDocument
from .grippers import SimulatedGripper
from .handshake import InProcessLink, SetpointSync, SyncSettings
from .mission import MissionFailed, carry_mission, full_mission
from .params import CAPTURE_RADIUS, CONTACT_TOLERANCE, UAVS, ObjectParams, SimOptions, TrackerParams
from .result import ObjectTrack, SimResult, summarize

Progress = Callable[[float, float], None]


class _Pending:
    """A trajectory a UAV starts at ``at`` (its start offset after the mission started it)."""

    def __init__(self, at: float, number: int, points: np.ndarray) -> None:
        self.at = at
        self.number = number
        self.points = np.ascontiguousarray(points, dtype=np.float64)


class UavView:
    """One UAV of the pair as the mission and `dualcarry ros sim` see it. The two UAVs move together (the object
    couples them): `step` of each view records its tracker, and the pair flies once both have stepped."""

    def __init__(self, sim: Simulation, u: int) -> None:
        self.sim = sim
        self.u = u

    def position(self) -> tuple[float, float, float]:
        return self.sim.pair.position(self.u)

    def velocity(self) -> tuple[float, float, float]:
        return self.sim.pair.velocity(self.u)

    def on_floor(self) -> bool:
        return bool(self.sim.pair.on_floor(self.u))

    def step(self, tracker: Any, duration: float) -> None:
        self.sim.view_step(self.u, tracker, duration)


class Simulation:
    """One run. Build it with the plan document, the map and the options, then `run()`."""

    def __init__(self, doc: PlanDocument, m: Any, options: SimOptions) -> None:
        if doc.trajectory is None or len(doc.trajectory.t) < 2:
            from ..errors import InputError

            raise InputError("the plan holds no sampled trajectory to fly (make it with `dualcarry plan`)")
        self.doc = doc
        self.map = m
        self.options = options
        self.mp = options.mission_params
        traj = doc.trajectory
        self.dt = float(traj.dt)
        flight = m.flight
        self.speed = float(flight.max_speed)
        self.acceleration = float(flight.max_acceleration)
        self.altitude = float(traj.uav1[0, 2])
        tracker = options.tracker or TrackerParams(
            horizontal_speed=self.speed, horizontal_acceleration=self.acceleration, horizon_step=self.dt
        )
        self.tracker_params = tracker
        self.h = tracker.control_period
        self.t = 0.0
        self.step_count = 0
        link = InProcessLink(self.clock, options.link_latency)
        settings = SyncSettings(enabled=options.sync, timeout=options.sync_timeout, ramp=options.sync_ramp)
        self.syncs = [SetpointSync(end, self.dt, settings) for end in link.ends]
        f = m.formation
        self.formation = (float(f.ideal_distance), float(f.min_distance), float(f.max_distance))
        self.object_params = options.object or ObjectParams.of_map(m)
        self.dynamics = options.object_dynamics
        try:
            self.geometry: dict[str, float] = _core.object_geometry(self.object_params.to_core(), self.formation)
        except ValueError as err:
            from ..errors import InputError

            raise InputError(f"object: {str(err).removeprefix('invalid input: ')}") from None
        starts = self._start_positions()
        core_tracker = tracker.to_core()
        self.trackers = [_core.MpcTracker(core_tracker, tuple(p)) for p in starts]
        wind = options.wind.to_core()
        plant = options.plant.to_core()
        seeds = (_seed(options.seed, 0), _seed(options.seed, 1))
        positions = (tuple(starts[0]), tuple(starts[1]))
        if self.dynamics:
            self.pair = _core.PairPlant(
                plant, wind, seeds, positions, object=self.object_params.to_core(), formation=self.formation
            )
        else:
            self.pair = _core.PairPlant(plant, wind, seeds, positions)
        self.plants = [UavView(self, 0), UavView(self, 1)]
        self._view_trackers: list[Any] = [None, None]
        self.max_thrust = float(self.pair.max_thrust())
        self.pending: list[_Pending | None] = [None, None]
        self.trajectory_number = 0
        self.tau = [0.0, 0.0]
        self.state = "start"
        self.states: list[str] = []
        self.events: list[dict[str, Any]] = []
        self.object_carried = options.mission == "carry"
        self.grippers: list[SimulatedGripper] = []
        self.drop: MissionFailed | None = None
        self._touching = [False, False]
        if options.grippers:
            try:
                for u, name in enumerate(UAVS):
                    g = SimulatedGripper(name, self.clock, _seed(options.seed, 10 + u), options.gripper_faults[u])
                    self.grippers.append(g)
                    if options.joints[u] == "locked":  # a board starts free
                        g.set_joint(True)
            except BaseException:
                self.close()
                raise
        for u in range(2):
            # The physical joint is the board's (what it did with the protocol's 0x04), or the option alone.
            locked = self.grippers[u].joint_locked if self.grippers else options.joints[u] == "locked"
            self.pair.set_joint(u, locked)
        if self.dynamics:
            if options.mission == "full":
                start = traj.uav1[0, :2], traj.uav2[0, :2]
                centre = 0.5 * (start[0] + start[1])
                yaw = math.atan2(start[1][1] - start[0][1], start[1][0] - start[0][0])
                self.pair.place_object((float(centre[0]), float(centre[1])), yaw)
            else:
                self.pair.hang_object()
            grips = self.pair.grip_points()
            assert grips is not None
            self._endpoints = np.array([grips[0][:2], grips[1][:2]])
        else:
            self._endpoints = np.array([traj.uav1[0, :2], traj.uav2[0, :2]])
        self.reports: list[tuple[bool, bool]] = [(False, False), (False, False)]
        self._gripper_log: list[list[tuple[float, int, int, int, int]]] = [[], []]
        self._rows: list[tuple[Any, ...]] = []
        self._peer_lost = [False, False]
        self._update_contact()

    # ------------------------------------------------------------------------------------------------ setup
    def clock(self) -> float:
        return self.t

    def _start_positions(self) -> np.ndarray:
        traj = self.doc.trajectory
        assert traj is not None
        starts = np.array([traj.uav1[0, :3], traj.uav2[0, :3]], dtype=np.float64)
        if self.options.mission == "full":
            # Arriving from elsewhere: each UAV hovers up to start_spread from its endpoint (seeded).
            rng = np.random.default_rng(self.options.seed)
            angle = rng.uniform(0, 2 * math.pi, 2)
            radius = self.mp.start_spread * np.sqrt(rng.uniform(0, 1, 2))
            starts[:, 0] += radius * np.cos(angle)
            starts[:, 1] += radius * np.sin(angle)
        return starts

    def close(self) -> None:
        for g in self.grippers:
            g.close()
        self.grippers = []

    # ---------------------------------------------------------------------------------------- what the mission uses
    def enter(self, state: str, detail: str = "") -> None:
        self.state = state
        self.events.append({"t": self.t, "kind": "state", "state": state, "detail": detail})

    def plan_points(self) -> tuple[np.ndarray, np.ndarray]:
        traj = self.doc.trajectory
        assert traj is not None
        return traj.uav1[:, :3].copy(), traj.uav2[:, :3].copy()

    def object_endpoints(self) -> np.ndarray:
        return self._endpoints.copy()

    def positions(self) -> np.ndarray:
        return np.array([p.position() for p in self.plants])

    def start_trajectories(self, points: tuple[np.ndarray, np.ndarray]) -> None:
        """Both trackers get a new trajectory, started now (each after its start offset)."""
        self.trajectory_number += 1
        for u in range(2):
            self.pending[u] = _Pending(self.t + self.options.start_offset[u], self.trajectory_number, points[u])

    def hover(self) -> None:
        """Both hold where their trackers are now (a one-point trajectory each)."""
        here = [np.array([tr.position()]) for tr in self.trackers]
        self.start_trajectories((here[0], here[1]))

    def trajectories_done(self) -> bool:
        if any(p is not None for p in self.pending):
            return False
        if not all(s.finished and s.trajectory == self.trajectory_number for s in self.syncs):
            return False
        for u, plant in enumerate(self.plants):
            goal = np.array(self.trackers[u].setpoint(self.syncs[u].length - 1))
            if np.linalg.norm(np.array(plant.position()) - goal) > self.mp.settle_distance:
                return False
            if np.linalg.norm(plant.velocity()) > self.mp.settle_speed:
                return False
        return True

    def aligned(self, endpoints: np.ndarray) -> bool:
        mp = self.mp
        for u, plant in enumerate(self.plants):
            p = plant.position()
            if math.hypot(p[0] - endpoints[u, 0], p[1] - endpoints[u, 1]) > mp.align_tolerance:
                return False
            if np.linalg.norm(plant.velocity()) > mp.align_speed:
                return False
        return True

    def on_object(self) -> list[bool]:
        """Whether each gripper's magnets rest on the object."""
        if self.dynamics:
            return [bool(self.pair.touches(u)) for u in range(2)]
        return [plant.on_floor() for plant in self.plants]

    def hang_depth(self, u: int) -> float:
        """How far below UAV u's centre its magnets hang (its string, or its locked link)."""
        return float(self.geometry["locked_length" if self.pair_joint_locked(u) else "string_length"])

    def pair_joint_locked(self, u: int) -> bool:
        if self.grippers:
            return bool(self.grippers[u].joint_locked)
        return self.options.joints[u] == "locked"

    def contact_height(self, u: int) -> float:
        """UAV u's altitude when its magnets touch the object lying on the ground."""
        return float(self.geometry["height"]) + self.hang_depth(u)

    def drop_height(self) -> float:
        """The UAVs' altitude at which the object, hanging between them as they are now, clears the ground by the
        mission's drop clearance (its bottom; its grip points are on its top)."""
        p = self.positions()
        d = float(np.hypot(*(p[1, :2] - p[0, :2])))
        depth = max(self.hang_depth(0), self.hang_depth(1))
        if self.dynamics and not any(self.pair_joint_locked(u) for u in range(2)):
            hang = _core.object_hang(self.object_params.to_core(), self.formation, d)
            if hang is not None:
                depth = float(hang["depth"])
        return float(self.geometry["height"]) + depth + self.mp.drop_clearance

    def switch_grippers(self, on: bool) -> None:
        for g in self.grippers:
            g.switch(on)
        if not on:
            if self.dynamics:
                for u in range(2):
                    self.pair.let_go(u)
            elif self.object_carried:
                self._drop()
        self._update_contact()

    def reported_holding(self) -> list[bool]:
        if not self.grippers:
            if self.dynamics:
                return [bool(self.pair.holding(u)) for u in range(2)]
            return [self.object_carried, self.object_carried]
        return [holding for _, holding in self.reports]

    def not_holding(self) -> str:
        names = [UAVS[u] for u, h in enumerate(self.reported_holding()) if not h]
        return " and ".join(names) + (" gripper" if len(names) == 1 else " grippers")

    def holding_names(self) -> str:
        names = [UAVS[u] for u, h in enumerate(self.reported_holding()) if h]
        return " and ".join(names) + (" gripper" if len(names) == 1 else " grippers")

    # ---------------------------------------------------------------------------------------- physics of the object
    def _drop(self) -> None:
        """The magnets let go: the object falls under the UAVs and rests there."""
        self.object_carried = False
        self._endpoints = self.positions()[:, :2]

    def _update_contact(self) -> None:
        if self.dynamics:
            self._update_magnets()
            return
        # No object dynamics: the object follows the grippers once both hold it (the model before issue #24).
        pos = self.positions()
        for u in range(2):
            near = math.hypot(pos[u, 0] - self._endpoints[u, 0], pos[u, 1] - self._endpoints[u, 1]) <= CAPTURE_RADIUS
            over_object = self.object_carried or near
            contact = self.contact_height(u)
            self.pair.set_floor(u, contact if over_object else self.hang_depth(u))
            touching = self.object_carried or (near and pos[u, 2] <= contact + CONTACT_TOLERANCE)
            if self.grippers:
                self.grippers[u].set_contact(touching)
        if self.grippers and not self.object_carried and all(g.attached_physically for g in self.grippers):
            self.object_carried = True  # both magnets hold it: it goes where they go

    def _update_magnets(self) -> None:
        """Each board learns whether the object touches its magnets; a magnet that is on takes hold when it comes
        into contact (or is switched on in contact): one pulled off the object does not grab it again as it
        falls away."""
        for u in range(2):
            touching = bool(self.pair.touches(u))
            started = touching and not self._touching[u]
            self._touching[u] = touching
            if not self.grippers:
                continue
            g = self.grippers[u]
            was_on = g.attached_physically
            g.set_contact(touching)
            if g.attached_physically and (started or not was_on) and not self.pair.holding(u):
                self.pair.attach(u)

    def view_step(self, u: int, tracker: Any, duration: float) -> None:
        """UAV u's part of a control period (`UavView.step`): the pair flies when both UAVs have stepped."""
        self._view_trackers[u] = tracker
        if all(t is not None for t in self._view_trackers):
            self._fly_pair(self._view_trackers[0], self._view_trackers[1], duration)
            self._view_trackers = [None, None]

    def _fly_pair(self, tracker1: Any, tracker2: Any, duration: float) -> None:
        for u, force in self.pair.step(tracker1, tracker2, duration):
            if self.grippers:
                self.grippers[u].set_contact(False)
            if self.drop is None:
                limit = self.geometry["holding_force"]
                self.drop = MissionFailed(
                    "object_dropped",
                    f"the pull on {UAVS[u]}'s gripper reached {force:.1f} N, over its {limit:g} N holding force: "
                    "the object came off",
                )

    # ------------------------------------------------------------------------------------------------ the loop
    def stalled(self, u: int) -> bool:
        return any(s.uav == u and s.start <= self.t < s.start + s.duration for s in self.options.stalls)

    def _step_trackers(self) -> list[tuple[int, bool, bool, bool]]:
        out = []
        for u in range(2):
            sync = self.syncs[u]
            if self.stalled(u):  # its computer is frozen: no handshake, no solve, no new command
                out.append((sync.index, False, False, True))
                continue
            pending = self.pending[u]
            if pending is not None and self.t >= pending.at - 1e-9:
                self.trackers[u].set_trajectory(pending.points, self.dt)
                sync.start(pending.number, len(pending.points))
                self.pending[u] = None
            step = sync.step(self.h)
            if step.peer_lost != self._peer_lost[u]:
                self._peer_lost[u] = step.peer_lost
                what = f"peer lost: holding setpoint {step.index}" if step.peer_lost else "peer heard again"
                self.events.append({"t": self.t, "kind": "sync", "uav": UAVS[u], "detail": what})
            self.tau[u] = step.tau
            self.trackers[u].step(step.tau, step.hold, step.rate, step.ramp)
            out.append((step.index, step.waiting, step.peer_lost, False))
        # A stalled tracker's model state is frozen: its UAV's controller keeps following that last command.
        self._fly_pair(self.trackers[0], self.trackers[1], self.h)
        return out

    def _tick_grippers(self) -> None:
        # Both boards send first, then both are read: the two ptys carry their bytes at the same time.
        sent = [g.send() for g in self.grippers]
        for u, g in enumerate(self.grippers):
            if sent[u]:
                report = g.receive()
                self.reports[u] = (report.gripper_on, report.holding)
                self._gripper_log[u].append(
                    (self.t, int(report.gripper_on), int(report.holding), report.hall1, report.hall2)
                )

    def steps(self, start: int, gripper_start: tuple[int, int], event_start: int) -> Any:
        """The steps from ``start`` on, with the gripper samples and mission states since the given counts: the
        next batch of the flight log written while running (`log.Steps`)."""
        from .log import Steps

        rows = self._rows[start:]
        n = len(rows)
        cols = list(zip(*rows)) if rows else [()] * 13

        def pair(i: int, dtype: Any) -> np.ndarray:
            return np.column_stack([np.asarray(cols[i], dtype=dtype), np.asarray(cols[i + 1], dtype=dtype)]).reshape(
                n, 2
            )

        hist = self.pair.history(start)
        grippers = tuple(
            np.asarray(log[gripper_start[u] :], dtype=np.float64).reshape(-1, 5)
            for u, log in enumerate(self._gripper_log)
        )
        events = [e for e in self.events[event_start:] if e["kind"] == "state"]
        return Steps(
            np.asarray(cols[0], dtype=np.float64).reshape(n),
            (hist["uav1"], hist["uav2"]),
            (hist["command1"], hist["command2"]),
            pair(4, np.float64),
            pair(2, np.int64),
            pair(6, bool),
            pair(8, bool),
            pair(10, bool),
            (grippers[0], grippers[1]),
            events,
            hist["thrust"],
            ObjectTrack.of(hist) if self.dynamics else None,
        )

    def run(self, progress: Progress | None = None, log_path: str | Path | None = None) -> SimResult:
        """Fly the mission. With ``log_path`` the flight log is written there while it runs (`log.SimLog`: one chunk
        each half second of simulated time); it is removed when the run ends by an exception (Ctrl-C), and left as
        ``NAME.partial`` only when the process is killed outright."""
        from .log import BATCH_PERIOD, SimLog

        log = SimLog.for_simulation(log_path, self) if log_path is not None else None
        batch_steps = max(1, int(round(BATCH_PERIOD / self.h)))
        written = [0, 0, 0, 0]  # steps, gripper samples of each UAV, events: already in the log

        def write_batch() -> None:
            assert log is not None
            log.write(self.steps(written[0], (written[1], written[2]), written[3]))
            written[:] = [len(self._rows), len(self._gripper_log[0]), len(self._gripper_log[1]), len(self.events)]

        opts = self.options
        traj = self.doc.trajectory
        assert traj is not None
        max_time = opts.max_time or 3.0 * float(traj.t[-1]) + 180.0
        mission: Generator[None, None, None] = (full_mission if opts.mission == "full" else carry_mission)(self)
        failure: MissionFailed | None = None
        wall = time.perf_counter()
        last_progress = -1.0
        try:
            self._tick_grippers()
            while True:
                try:
                    next(mission)
                except StopIteration:
                    break
                except MissionFailed as err:
                    failure = err
                    self.enter(err.state, err.detail)
                    break
                if self.t > max_time:
                    failure = MissionFailed("timeout", f"the mission did not end within {max_time:.0f} s")
                    self.enter(failure.state, failure.detail)
                    break
                sync_rows = self._step_trackers()
                self.step_count += 1
                self.t = self.step_count * self.h
                self._update_contact()
                self._tick_grippers()
                if self.drop is not None and failure is None:
                    failure = self.drop
                    self.enter(failure.state, failure.detail)
                if self.state not in self.states:
                    self.states.append(self.state)
                self._rows.append(
                    (
                        self.t,
                        self.states.index(self.state),
                        sync_rows[0][0],
                        sync_rows[1][0],
                        self.tau[0],
                        self.tau[1],
                        sync_rows[0][1],
                        sync_rows[1][1],
                        sync_rows[0][2],
                        sync_rows[1][2],
                        sync_rows[0][3],
                        sync_rows[1][3],
                        all(self.reported_holding()),
                    )
                )
                if log is not None and self.step_count % batch_steps == 0:
                    write_batch()
                if progress is not None and self.t - last_progress >= 1.0:
                    last_progress = self.t
                    progress(self.t, max_time)
                if failure is not None:
                    break
            wall = time.perf_counter() - wall
            result = self._result(failure, wall)
            if log is not None:
                write_batch()
                log.finish(result)
        except BaseException:
            if log is not None:
                log.discard()
            raise
        finally:
            self.close()
        return result

    def _result(self, failure: MissionFailed | None, wall: float) -> SimResult:
        if self.state not in self.states:
            self.states.append(self.state)
        rows = self._rows
        n = len(rows)
        cols = list(zip(*rows)) if rows else [()] * 13
        hist = self.pair.history()

        def column(i: int, dtype: Any) -> np.ndarray:
            return np.asarray(cols[i], dtype=dtype).reshape(n)

        qp = [tr.stats() for tr in self.trackers]
        grippers = [np.asarray(log, dtype=np.float64).reshape(-1, 5) for log in self._gripper_log]
        result = SimResult(
            t=column(0, np.float64),
            uav1=hist["uav1"],
            uav2=hist["uav2"],
            command1=hist["command1"],
            command2=hist["command2"],
            thrust=hist["thrust"],
            setpoint=np.column_stack([column(2, np.int64), column(3, np.int64)]).reshape(n, 2),
            tau=np.column_stack([column(4, np.float64), column(5, np.float64)]).reshape(n, 2),
            waiting=np.column_stack([column(6, bool), column(7, bool)]).reshape(n, 2),
            peer_lost=np.column_stack([column(8, bool), column(9, bool)]).reshape(n, 2),
            stalled=np.column_stack([column(10, bool), column(11, bool)]).reshape(n, 2),
            carrying=column(12, bool),
            state=column(1, np.int64),
            states=tuple(self.states),
            grippers=grippers,
            events=list(self.events),
            options=self.options,
            plan=self.doc,
            map=self.map,
            tracker=self.tracker_params,
            mission_state=self.state,
            failure=None if failure is None else failure.detail,
            qp=qp,
            wall_time=wall,
            object=ObjectTrack.of(hist) if self.dynamics else None,
            geometry=dict(self.geometry),
            max_thrust=self.max_thrust,
        )
        result.summary = summarize(result)
        return result


def _seed(seed: int, stream: int) -> int:
    """Independent seeds per random stream (UAV gusts, grippers' noise) from the run's seed."""
    return int(np.random.SeedSequence([seed, stream]).generate_state(1, dtype=np.uint64)[0])


def simulate(
    plan: PlanDocument,
    m: Any,
    options: SimOptions | None = None,
    progress: Progress | None = None,
    log: str | Path | None = None,
) -> SimResult:
    """Flies ``plan`` on map ``m`` with ``options``; see `dualcarry.simulate` for the public entry point."""
    options = options or SimOptions()
    sim = Simulation(plan, m, options)
    return sim.run(progress, log)
