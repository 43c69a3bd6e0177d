"""Setpoint synchronization of the two UAVs' trackers (thesis §5.2.2), independent of how they talk.

The thesis: "When MPC put setpoint to prediction horizon, a message to another MPC is sent. Next setpoint is added
to prediction horizon only when another MPC reached the set point with the same index." The faster tracker's
sampling is slowed down; its trajectory is not re-timed.

Here each tracker owns a `SetpointSync`. Every control step the tracker calls ``step(elapsed)``: its trajectory
time ``tau`` would advance by ``elapsed``; the sync lets it advance only while the setpoint it would then put into
its horizon, ``floor(tau / dt)``, is at most one past the setpoint the peer announced (setpoint ``i + 1`` only once
the peer has reached ``i``), and announces the setpoint it is at, on every step, so the announcement doubles as a
heartbeat. While held back, the tracker holds its current setpoint over its whole horizon (`SyncStep.hold`):
sampling the trajectory ahead of a frozen ``tau`` would let the MPC creep on along it. If the peer has been
silent longer than ``timeout``, the tracker holds its current setpoint (hover), reports ``peer_lost``, and goes
on when the peer is heard again. With ``enabled=False`` it never waits (the
trajectories are flown independently) but still announces.

The transport is anything with the three methods of `SetpointTransport`: `InProcessLink` for the simulator, ROS 2
topics in a node. Each trajectory (a mission phase) has its own number, so an announcement about an earlier
trajectory never releases a setpoint of the current one; a peer already on a later trajectory has passed the whole
current one.

This module knows nothing of the simulator: standard library only, fully typed.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

#: The index announced before a trajectory is started.
NOT_STARTED = -1
#: Tolerance of the trajectory-time arithmetic (setpoint boundaries are multiples of ``dt``).
_EPS = 1e-9


@dataclass(frozen=True)
class Announcement:
    """One tracker to the other: "on trajectory ``trajectory`` I have put setpoint ``index`` into my horizon"
    (``index`` is `NOT_STARTED` before that trajectory starts)."""

    trajectory: int
    index: int


class SetpointTransport(Protocol):
    """How one tracker's sync reaches the other's."""

    def announce(self, announcement: Announcement) -> None:
        """Send ``announcement`` to the peer (it may arrive late, or not at all)."""
        ...

    def peer(self) -> Announcement | None:
        """The newest announcement received from the peer so far; None before the first."""
        ...

    def silence(self) -> float:
        """Seconds since anything was last received from the peer (before the first message: since the
        transport was opened)."""
        ...


@dataclass(frozen=True)
class SyncSettings:
    """``enabled``: wait for the peer (False: fly independently, still announcing). ``timeout``: seconds of peer
    silence after which the tracker holds its current setpoint. ``ramp``: seconds over which the trajectory
    time's rate grows linearly from 0 to 1 when the pair starts a trajectory together (both start from rest, so
    the plan's first acceleration comes in smoothly instead of as a step that swings a hanging load), and falls
    as fast while the tracker is held, so that it starts again on the ramp after a long wait; 0: the rate is 1
    from the first step (the thesis's handshake). Only with ``enabled``."""

    enabled: bool = True
    timeout: float = 1.0
    ramp: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.timeout) and self.timeout > 0):
            raise ValueError(f"sync timeout must be a positive number of seconds, got {self.timeout}")
        if not (math.isfinite(self.ramp) and self.ramp >= 0):
            raise ValueError(f"sync ramp must be a non-negative number of seconds, got {self.ramp}")


@dataclass(frozen=True)
class SyncStep:
    """What the tracker does this control step: sample its trajectory from ``tau`` (with `hold`, while waiting or
    with the peer lost: hold the setpoint at ``tau`` over the whole horizon). ``index`` is the setpoint now in its
    horizon (announced); ``waiting``: the peer held it back (sampling slowed); ``peer_lost``: the peer is silent
    beyond the timeout; ``peer_index``: the peer's setpoint on this trajectory as last heard (`NOT_STARTED` when
    none); ``hold``: see below."""

    tau: float
    index: int
    waiting: bool
    peer_lost: bool
    peer_index: int
    #: Hold the setpoint at ``tau`` over the whole horizon: held back for the whole step (``tau`` did not move)
    #: or without word from the peer. (Sampling the trajectory ahead of a frozen ``tau`` would let the MPC creep
    #: on along it; a step only shortened by the peer goes on sampling ahead.)
    hold: bool = False
    #: How ``tau`` runs on from here, for the tracker to sample its horizon at the times it will have reached:
    #: ``rate`` trajectory seconds per second now, growing by 1 / ``ramp`` per second up to 1 (``ramp`` 0: it
    #: stays; the core's ``TimeScaling``). Without a ramp (or the handshake) 1 and 0: the trajectory as planned.
    rate: float = 1.0
    ramp: float = 0.0


class SetpointSync:
    """One tracker's side of the handshake. ``dt``: seconds between the trajectory's setpoints."""

    def __init__(self, transport: SetpointTransport, dt: float, settings: SyncSettings | None = None) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"setpoint spacing dt must be positive, got {dt}")
        self.transport = transport
        self.dt = dt
        self.settings = settings if settings is not None else SyncSettings()
        self.trajectory = NOT_STARTED
        self.length = 0
        self.tau = 0.0
        self.index = NOT_STARTED
        self._fresh = False
        #: The trajectory time's rate (trajectory seconds per second) as the ramp has it.
        self.rate = 0.0

    def start(self, trajectory: int, length: int) -> None:
        """Start tracking trajectory number ``trajectory`` (numbers increase) of ``length`` setpoints: the next
        `step` puts setpoint 0 into the horizon."""
        if length < 1:
            raise ValueError(f"a trajectory has at least one setpoint, got {length}")
        if trajectory <= self.trajectory:
            raise ValueError(f"trajectory numbers must increase: {trajectory} after {self.trajectory}")
        self.trajectory = trajectory
        self.length = length
        self.tau = 0.0
        self.index = NOT_STARTED
        self._fresh = True

    @property
    def started(self) -> bool:
        return self.index != NOT_STARTED

    @property
    def finished(self) -> bool:
        """The last setpoint is in the horizon."""
        return self.length > 0 and self.index == self.length - 1

    def _peer_index(self) -> int:
        heard = self.transport.peer()
        if heard is None or heard.trajectory < self.trajectory:
            return NOT_STARTED
        if heard.trajectory > self.trajectory:
            return self.length - 1  # the peer is on a later trajectory: it has passed all of this one
        return heard.index

    def step(self, elapsed: float) -> SyncStep:
        """One control step, ``elapsed`` seconds after the previous one; announces the resulting setpoint."""
        peer_index = self._peer_index()
        lost = self.settings.enabled and self.transport.silence() > self.settings.timeout
        waiting = False
        if self.length == 0:  # nothing to track yet: only the heartbeat
            self.transport.announce(Announcement(self.trajectory, self.index))
            return SyncStep(self.tau, self.index, False, lost, peer_index, lost)
        end = (self.length - 1) * self.dt
        ramp = self.settings.ramp if self.settings.enabled else 0.0
        e = max(elapsed, 0.0)
        rate, behind = 1.0, False
        if self._fresh:
            proposed = 0.0
            self._fresh = False
            rate = self.rate = 0.0
        elif ramp > 0:
            # the rate grows only while the peer is not a setpoint behind: the two ramp together
            behind = peer_index < self.index
            rate = self.rate if behind else min(1.0, self.rate + e / ramp)
            proposed = min(self.tau + 0.5 * (self.rate + rate) * e, end)
        else:
            proposed = min(self.tau + e, end)
        if lost:
            proposed = self.tau if self.started else 0.0
        elif self.settings.enabled:
            # Setpoint i + 1 enters the horizon only once the peer has reached i. With a ramp the two are not on
            # the same grid of control steps: what is heard of the peer is a step old, so the limit lies that step
            # into setpoint i + 1 (never further: the index stays at most one past the peer's), or the one ahead
            # by a step would wait at every setpoint.
            limit = (peer_index + 1) * self.dt
            if ramp > 0 and peer_index != NOT_STARTED:
                limit += min(e, 0.5 * self.dt)
            if proposed > limit + _EPS:
                waiting = True
                proposed = max(min(proposed, limit), self.tau if self.started else 0.0)
            elif behind and self.started and proposed <= self.tau + _EPS < end:
                waiting = True  # at rest, and the peer a setpoint behind: it holds this one back
        held = lost or (waiting and proposed <= self.tau + _EPS)
        # Held, the reference stands still: the rate falls as it would rise (a short wait costs little of it, a
        # long one brings it to rest); else it is the ramp's.
        self.rate = max(0.0, self.rate - e / ramp) if held and ramp > 0 else rate
        self.tau = proposed
        self.index = min(int(math.floor(self.tau / self.dt + _EPS)), self.length - 1)
        self.transport.announce(Announcement(self.trajectory, self.index))
        if ramp > 0:
            return SyncStep(self.tau, self.index, waiting, lost, peer_index, held, self.rate, ramp)
        return SyncStep(self.tau, self.index, waiting, lost, peer_index, held)


class InProcessLink:
    """Both ends of a link between two syncs in one process, on a shared ``clock`` (seconds): every announcement
    reaches the other end ``latency`` seconds after it was sent. ``ends`` are the two transports."""

    def __init__(self, clock: Callable[[], float], latency: float = 0.0) -> None:
        if not (math.isfinite(latency) and latency >= 0):
            raise ValueError(f"latency must be a non-negative number of seconds, got {latency}")
        self.clock = clock
        self.latency = latency
        first, second = InProcessEnd(self), InProcessEnd(self)
        first.other, second.other = second, first
        self.ends: tuple[InProcessEnd, InProcessEnd] = (first, second)


class InProcessEnd:
    """One end of an `InProcessLink` (a `SetpointTransport`)."""

    def __init__(self, link: InProcessLink) -> None:
        self.link = link
        self.other: InProcessEnd | None = None
        self._inbox: deque[tuple[float, Announcement]] = deque()
        self._latest: Announcement | None = None
        self._heard_at = link.clock()  # silence counts from when the link came up

    def _deliver(self) -> None:
        now = self.link.clock()
        while self._inbox and self._inbox[0][0] <= now:
            self._heard_at, self._latest = self._inbox.popleft()

    def announce(self, announcement: Announcement) -> None:
        assert self.other is not None
        self.other._inbox.append((self.link.clock() + self.link.latency, announcement))

    def peer(self) -> Announcement | None:
        self._deliver()
        return self._latest

    def silence(self) -> float:
        self._deliver()
        return self.link.clock() - self._heard_at
