"""`dualcarry.simulate`: the trackers, the handshake in the loop, the mission with emulated grippers (issue #11's
"Checked by" list, on the real narrow-passage-1 plan; the long runs are in benches/simulate_bench.py)."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import np1_plan

import dualcarry as dc
from dualcarry.simulation import MissionParams, SimOptions, Stall, Wind, line_trajectories


@pytest.fixture(scope="module")
def plan():
    return np1_plan()


def fly(plan, **options):
    m, doc = plan
    return dc.simulate(doc, SimOptions(**options), map=m)


@pytest.fixture(scope="module")
def late(plan):
    """UAV 2 starts the plan 0.6 s late: with and without the handshake, and later starts without it."""
    runs = {("sync", 0.6): fly(plan, start_offset=(0.0, 0.6), grippers=False)}
    for offset in (0.2, 0.4, 0.6, 1.0):
        runs[("independent", offset)] = fly(plan, sync=False, start_offset=(0.0, offset), grippers=False)
    return runs


def test_figure_5_3_the_handshake_keeps_the_pair_together(late):
    synced = late[("sync", 0.6)].summary
    alone = late[("independent", 0.6)].summary
    print(f"max |d - l|: with sync {synced['max_deviation']:.3f} m, without {alone['max_deviation']:.3f} m")
    assert synced["mission_state"] == "done" and alone["mission_state"] == "done"
    assert synced["max_deviation"] <= alone["max_deviation"] / 3
    assert synced["within_limits"]
    assert synced["sync"]["waiting_time"]["uav1"] >= 0.6 - 1e-9  # UAV 1 waited for its late partner
    assert alone["sync"]["lag_max"] == pytest.approx(0.6, abs=1e-6)


def test_without_the_handshake_the_deviation_grows_with_the_offset(late):
    deviations = [late[("independent", o)].summary["max_deviation"] for o in (0.2, 0.4, 0.6, 1.0)]
    print("max |d - l| at offsets 0.2, 0.4, 0.6, 1.0 s:", [round(d, 3) for d in deviations])
    assert all(b > a for a, b in zip(deviations, deviations[1:]))


def test_a_computer_stall_makes_the_partner_wait(plan):
    stall = Stall(0, 12.0, 1.0)  # UAV 1's computer stops for 1 s mid-flight
    synced = fly(plan, stalls=(stall,), grippers=False)
    alone = fly(plan, sync=False, stalls=(stall,), grippers=False)
    during = (synced.t > stall.start + 0.3) & (synced.t < stall.start + stall.duration)
    uav1, uav2 = synced.setpoint[during, 0], synced.setpoint[during, 1]
    assert len(set(uav1)) == 1  # stalled
    assert len(set(uav2)) == 1 and uav2[0] <= uav1[0] + 1  # UAV 2 waits one setpoint ahead at most
    assert synced.summary["within_limits"], synced.summary["max_deviation"]
    assert alone.summary["sync"]["lag_max"] == pytest.approx(1.0, abs=1e-6)
    assert alone.summary["max_deviation"] > 2 * synced.summary["max_deviation"]


def test_full_mission_lifts_only_after_both_attach_and_drops_at_the_drop_height(plan):
    r = fly(plan, mission="full")
    s = r.summary
    mp = MissionParams()
    assert r.ok and s["mission_state"] == "done", s["failure"]
    names = [p["state"] for p in s["phases"]]
    assert names == [
        "approach", "align", "grip_on", "landing", "attached", "takeoff", "carry",
        "descend", "release", "confirm_drop", "depart", "done",
    ]  # fmt: skip
    z = np.column_stack([r.uav1[:, 2], r.uav2[:, 2]])
    landing = r.geometry["height"] + r.geometry["string_length"]  # the magnets touch the object within 5 mm of it
    touchdown = np.flatnonzero((z <= landing + 0.005).all(axis=1))[0]
    lifted = touchdown + np.flatnonzero((z[touchdown:] > landing + 0.01).any(axis=1))[0]
    first_holding = [g[np.flatnonzero(g[:, 2] == 1)[0], 0] for g in r.grippers]
    assert max(first_holding) <= r.t[lifted]  # both reported attached before either rose
    off = [g[np.flatnonzero((g[1:, 1] == 0) & (g[:-1, 1] == 1))[0] + 1, 0] for g in r.grippers]
    at_release = np.searchsorted(r.t, max(off))
    released = np.flatnonzero(r.in_state("descend"))[-1]  # the magnets are switched off after this step
    bottom = r.object.height[released] - r.geometry["height"]  # the object hangs with its bottom ...
    assert abs(bottom - mp.drop_clearance) < 0.02, bottom  # ... the drop clearance over the ground
    assert not r.carrying[at_release:].any()
    assert r.object.grounded[-1].all() and not r.object.holding[-1].any()  # it fell and lies on the ground
    assert s["within_limits"] and s["carrying_time"] > 30


def test_a_gripper_that_never_attaches_stops_the_mission_on_the_object(plan):
    r = fly(plan, mission="full", gripper_faults=(None, "never-attach"))
    contact = r.geometry["height"] + r.geometry["string_length"]
    assert not r.ok and r.mission_state == "attach_failed"
    assert "uav2" in r.failure and "uav1" not in r.failure
    assert r.summary["final_positions"]["uav1"][2] <= contact + 0.01
    assert r.summary["final_positions"]["uav2"][2] <= contact + 0.01
    assert not r.in_state("takeoff").any()
    assert not r.carrying.any()


def test_the_trackers_stay_within_their_limits_in_wind(plan):
    r = fly(plan, wind=Wind(mean_x=2.0, mean_y=-1.0, gust=0.8), start_offset=(0.4, 0.0), grippers=False, seed=3)
    qp = r.summary["qp"]
    assert qp["failures"] == 0 and qp["within_limits"], qp
    limit = r.tracker.horizontal_speed
    assert np.abs(np.concatenate([r.command1[:, 3:5], r.command2[:, 3:5]])).max() <= limit
    assert r.summary["tracking"]["uav1"]["max"] > 0.05  # the wind is felt: tracking is not perfect
    assert r.summary["within_limits"]


def test_same_seed_same_flight_and_the_seed_matters(plan):
    options = {"wind": Wind(1.0, 0.0, 1.0), "mission": "carry", "max_time": 8.0}
    a, b, c = fly(plan, seed=5, **options), fly(plan, seed=5, **options), fly(plan, seed=6, **options)
    assert np.array_equal(a.uav1, b.uav1) and np.array_equal(a.uav2, b.uav2)
    assert all(np.array_equal(x, y) for x, y in zip(a.grippers, b.grippers))
    assert not np.array_equal(a.uav1, c.uav1)


def test_line_trajectories_share_one_time_law():
    starts = np.array([[0.0, 0.0, 2.5], [3.0, 0.0, 2.5]])
    ends = np.array([[0.0, 0.0, 0.35], [4.0, 0.0, 1.0]])
    first, second = line_trajectories(starts, ends, 0.3, 0.5, 0.2)
    assert len(first) == len(second)
    assert np.array_equal(first[0], starts[0]) and np.array_equal(second[-1], ends[1])
    for path in (first, second):
        v = np.linalg.norm(np.diff(path, axis=0), axis=1) / 0.2
        assert v.max() <= 0.3 + 1e-9
    # the same fraction of each move at every sample
    frac = [np.linalg.norm(p - p[0], axis=1) / np.linalg.norm(p[-1] - p[0]) for p in (first, second)]
    assert np.allclose(frac[0], frac[1])


def test_the_parameter_groups_are_the_cores():
    from dataclasses import fields

    from dualcarry import _core
    from dualcarry.simulation import ObjectParams, PlantParams, TrackerParams

    defaults = _core.simulation_defaults()
    for group, cls in (("tracker", TrackerParams), ("plant", PlantParams), ("wind", Wind), ("object", ObjectParams)):
        assert {f.name: getattr(cls(), f.name) for f in fields(cls)} == defaults[group]
    with pytest.raises(ValueError, match="tracker parameter horizon_steps = 1 is out of range"):
        _core.MpcTracker(TrackerParams(horizon_steps=1).to_core(), (0.0, 0.0, 0.0))
    with pytest.raises(TypeError, match="unknown tracker parameter"):  # as Python refuses an unknown keyword
        _core.MpcTracker({"horizon": 3}, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="wind parameter gust"):
        _core.PairPlant({}, Wind(gust=-1.0).to_core(), (0, 1), ((0.0, 0.0, 0.0), (3.0, 0.0, 0.0)))
    with pytest.raises(ValueError, match="object parameter mass"):
        _core.PairPlant(
            {}, {}, (0, 1), ((0.0, 0.0, 0.0), (3.0, 0.0, 0.0)), object={"mass": 0.0}, formation=(3.0, 2.2, 3.4)
        )
