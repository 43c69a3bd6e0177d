"""The setpoint handshake (thesis §5.2.2) on its own: dualcarry.simulation.handshake with the in-process link."""

from __future__ import annotations

import math
import random

import pytest

from dualcarry.simulation.handshake import (
    NOT_STARTED,
    Announcement,
    InProcessLink,
    SetpointSync,
    SyncSettings,
)

DT = 0.2
PERIOD = 0.05


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def pair(latency: float = 0.0, enabled: bool = True, timeout: float = 1.0, ramp: float = 0.0):
    clock = Clock()
    link = InProcessLink(clock, latency)
    settings = SyncSettings(enabled=enabled, timeout=timeout, ramp=ramp)
    return clock, SetpointSync(link.ends[0], DT, settings), SetpointSync(link.ends[1], DT, settings)


def fly(clock, syncs, steps, *, active=lambda k, u: True, start=None, length=50):
    """Steps both syncs every control period; ``active(k, u)`` False means UAV u's computer is stalled at step k
    (no step, no announcement); ``start[u]`` is the step at which UAV u starts trajectory 1."""
    start = start or (0, 0)
    log = []
    for k in range(steps):
        row = []
        for u, sync in enumerate(syncs):
            if k == start[u]:
                sync.start(1, length)
            if active(k, u):
                row.append(sync.step(PERIOD))
            else:
                row.append(None)
        log.append(row)
        clock.t += PERIOD
    return log


def test_late_peer_holds_the_early_one_at_its_first_setpoint():
    clock, a, b = pair()
    log = fly(clock, (a, b), 60, start=(0, 12))  # b starts 0.6 s late
    for k in range(12):
        assert log[k][0].tau == 0.0 and log[k][0].index == 0
        assert (log[k][0].waiting and log[k][0].hold) or k == 0  # held at its first setpoint, not creeping on
    # once b has started they advance together, never more than one setpoint apart
    for k in range(12, 60):
        assert abs(log[k][0].index - log[k][1].index) <= 1
    assert log[-1][0].tau == pytest.approx(log[-1][1].tau, abs=PERIOD + 1e-9)


def test_with_a_ramp_the_pair_starts_together_from_rest():
    ramp = 1.5
    clock, a, b = pair(latency=0.005, ramp=ramp)
    log = fly(clock, (a, b), 120, start=(0, 12))  # b starts 0.6 s late: a waits at its first setpoint
    assert all(log[k][0].tau == 0.0 for k in range(13))
    for u in (0, 1):
        taus = [row[u].tau for row in log[12:]]
        for k in range(1, len(taus)):
            # the rate grows by PERIOD / ramp a step up to 1: never faster than that, at most a setpoint slower
            ideal = sum(min(1.0, (j - 0.5) * PERIOD / ramp) * PERIOD for j in range(1, k + 1))
            assert taus[k] - taus[k - 1] <= min(1.0, k * PERIOD / ramp) * PERIOD + 1e-9, (u, k)
            assert ideal - DT <= taus[k] <= ideal + 1e-9, (u, k)
    # both ramp together, never a setpoint apart, and neither is held once both have started
    assert all(abs(row[0].tau - row[1].tau) <= PERIOD + 1e-9 for row in log[13:])
    assert not any(row[u].hold for row in log[14:] for u in (0, 1))
    # the ramp costs half its length of trajectory time
    assert log[-1][1].tau == pytest.approx((120 - 13) * PERIOD - ramp / 2, abs=DT)


def test_with_a_ramp_each_step_tells_the_tracker_how_its_time_runs_on():
    # The tracker samples its horizon at the trajectory times the step's (rate, ramp) predict (the core's
    # TimeScaling): over the start, each step's prediction for one control period on is the next step's tau
    # wherever the rate grew freely; with a plain start (no ramp, no handshake) the trajectory runs as planned.
    from dualcarry import _core

    ramp = 1.5
    clock, a, b = pair(latency=0.005, ramp=ramp)
    log = fly(clock, (a, b), 80)
    free = 0
    for k in range(len(log) - 1):
        for u in (0, 1):
            now, then = log[k][u], log[k + 1][u]
            assert now.ramp == ramp and 0.0 <= now.rate <= 1.0
            grown = then.rate == pytest.approx(min(1.0, now.rate + PERIOD / ramp), abs=1e-12)
            if grown and not (then.waiting or now.hold):
                free += 1
                predicted = now.tau + _core.time_scaling_advance(now.rate, now.ramp, PERIOD)
                # exact on the linear part; where the rate reaches 1 inside the step the handshake's
                # trapezoid and the integral differ by less than PERIOD² / (8 ramp)
                assert then.tau == pytest.approx(predicted, abs=PERIOD**2 / (8 * ramp) + 1e-12), (k, u)
    assert free > 100
    assert log[-1][0].rate == 1.0 and _core.time_scaling_advance(1.0, ramp, 2.0) == 2.0
    for enabled, r in ((True, 0.0), (False, ramp)):
        clock, a, b = pair(enabled=enabled, ramp=r)
        assert all((row[u].rate, row[u].ramp) == (1.0, 0.0) for row in fly(clock, (a, b), 10) for u in (0, 1))


def test_with_a_ramp_both_run_together_again_after_a_stall():
    ramp = 1.5
    clock, a, b = pair(latency=0.005, ramp=ramp)
    frozen = range(60, 80)  # a's computer stalls 1 s, b stops on the setpoint after a's last one

    log = fly(clock, (a, b), 200, active=lambda k, u: not (u == 0 and k in frozen), length=80)
    after = log[frozen.stop + int(2 * ramp / PERIOD) :]
    # b held while a was frozen; a little later both run at the full rate, level, and neither waits any more
    assert any(log[k][1].hold for k in frozen)
    assert not any(row[u].waiting for row in after for u in (0, 1))
    assert all(abs(row[0].tau - row[1].tau) <= PERIOD + 1e-9 for row in after)
    assert a.rate == b.rate == 1.0
    assert all(
        step.index <= log[k - 1][1 - u].index + 1
        for k, row in enumerate(log)
        for u, step in enumerate(row)
        if step is not None and k > 0 and log[k - 1][1 - u] is not None
    )


def test_without_sync_there_is_no_ramp():
    clock, a, b = pair(enabled=False, ramp=1.5)
    log = fly(clock, (a, b), 20)
    assert log[10][0].tau == pytest.approx(10 * PERIOD)


def test_a_step_only_shortened_by_the_peer_is_no_hold():
    clock, a, b = pair()
    a.start(1, 50)
    b.start(1, 50)
    a.step(PERIOD), b.step(PERIOD)  # both at setpoint 0
    a.tau = 0.17  # a little ahead within setpoint 0, b announced 0: a may go to the start of setpoint 1
    step = a.step(PERIOD)
    assert step.waiting and step.tau == pytest.approx(DT) and not step.hold
    assert a.step(PERIOD).hold  # now held for the whole step: hold the setpoint over the horizon


@pytest.mark.parametrize("ramp", [0.0, 1.5])
def test_setpoint_i_plus_1_only_after_the_peer_reached_i(ramp):
    rng = random.Random(7)
    for latency in (0.0, 0.03, 0.12):
        clock, a, b = pair(latency=latency, timeout=10.0, ramp=ramp)
        stalls = {u: {k for k in range(1000) if rng.random() < 0.15} for u in (0, 1)}
        heard = {0: NOT_STARTED, 1: NOT_STARTED}  # what each has announced so far (the peer cannot know more)
        for k in range(1000):
            if k == 0:
                a.start(1, 120)
                b.start(1, 120)
            for u, sync in enumerate((a, b)):
                if k in stalls[u]:
                    continue
                step = sync.step(PERIOD)
                assert step.index <= heard[1 - u] + 1, (latency, k, u, step, heard)
                heard[u] = max(heard[u], step.index)
            clock.t += PERIOD
        assert a.finished and b.finished


def test_without_sync_each_flies_its_own_clock():
    clock, a, b = pair(enabled=False)
    log = fly(clock, (a, b), 40, start=(0, 12))
    assert log[20][0].tau == pytest.approx(20 * PERIOD)
    assert log[20][1].tau == pytest.approx(8 * PERIOD)
    assert not any(row[0].waiting for row in log)


def test_a_silent_peer_makes_it_hold_then_it_resumes():
    clock, a, b = pair(timeout=1.0)
    silent = range(100, 140)  # b's computer stalls for 2 s
    log = fly(clock, (a, b), 200, active=lambda k, u: not (u == 1 and k in silent))
    lost = [k for k, row in enumerate(log) if row[0].peer_lost]
    assert lost and 119 <= min(lost) <= 121  # reported once b was last heard (step 99) more than 1 s ago
    assert max(lost) < 140 + 2  # and no longer once b speaks again
    held = [row[0].tau for k, row in enumerate(log) if row[0].peer_lost]
    assert max(held) == min(held)  # holding: the trajectory time stands still
    assert all(row[0].hold == (row[0].peer_lost or row[0].waiting) for row in log)
    assert log[-1][0].tau > held[0]


def test_waiting_is_not_peer_lost():
    clock, a, b = pair(timeout=1.0)
    log = fly(clock, (a, b), 30, active=lambda k, u: not (u == 1 and 10 <= k < 25))  # 0.75 s < timeout
    assert any(row[0].waiting for row in log)
    assert not any(row[0].peer_lost for row in log)
    assert log[24][0].index <= log[9][1].index + 1


def test_announcements_of_another_trajectory_do_not_release_setpoints():
    clock, a, b = pair()
    fly(clock, (a, b), 80, length=20)  # both finish trajectory 1
    assert a.finished and b.finished
    a.start(2, 20)
    steps = [a.step(PERIOD) for _ in range(10)]
    # b still announces the end of trajectory 1: a may take setpoint 0 of trajectory 2, no further
    b.step(PERIOD)
    assert all(s.index == 0 for s in steps) and all(s.peer_index == NOT_STARTED for s in steps)


def test_a_peer_on_a_later_trajectory_has_passed_this_one():
    clock, a, b = pair()
    a.start(1, 10)
    b.start(1, 10)
    b.start(2, 10)
    b.step(PERIOD)
    clock.t += PERIOD
    step = a.step(PERIOD)
    assert step.peer_index == 9


def test_trajectory_end_is_held():
    clock, a, b = pair()
    log = fly(clock, (a, b), 100, length=5)
    assert log[-1][0].index == 4 and log[-1][0].tau == pytest.approx(4 * DT)


def test_latency_delays_what_the_peer_knows():
    clock = Clock()
    link = InProcessLink(clock, latency=0.1)
    first, second = link.ends
    first.announce(Announcement(1, 3))
    assert second.peer() is None
    clock.t = 0.1
    assert second.peer() == Announcement(1, 3)
    assert second.silence() == 0.0
    clock.t = 0.35
    assert second.silence() == pytest.approx(0.25)


def test_silence_counts_from_when_the_link_came_up():
    clock = Clock()
    clock.t = 5.0
    link = InProcessLink(clock)
    clock.t = 5.5
    assert link.ends[0].silence() == pytest.approx(0.5)
    assert math.isfinite(link.ends[1].silence())


@pytest.mark.parametrize(
    "make",
    [
        lambda: SyncSettings(timeout=0),
        lambda: SyncSettings(ramp=-1.0),
        lambda: SyncSettings(ramp=math.inf),
        lambda: SetpointSync(InProcessLink(Clock()).ends[0], 0.0),
        lambda: InProcessLink(Clock(), latency=-1),
    ],
)
def test_bad_settings_are_refused(make):
    with pytest.raises(ValueError):
        make()


def test_trajectory_numbers_must_increase():
    sync = SetpointSync(InProcessLink(Clock()).ends[0], DT)
    sync.start(3, 10)
    with pytest.raises(ValueError):
        sync.start(3, 10)
    with pytest.raises(ValueError):
        sync.start(4, 0)
