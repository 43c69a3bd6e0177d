"""The carried object in `simulate` (issue #24): its parameters refused like every other input (one line, exit 2),
a held-out mission (a generated map, a heavier object on shorter strings than the defaults) with and without the
handshake, and a simulated log's object figures read back by `analyze`."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import assert_one_line_error, run_cli
from sim_helpers import np1_plan_file

import dualcarry as dc
from dualcarry.analysis import analyze
from dualcarry.errors import InputError
from dualcarry.maps.generate import random_map
from dualcarry.pipeline import finish
from dualcarry.planfile import save_plan
from dualcarry.simulation import ObjectParams, SimOptions
from dualcarry.simulation.log import write_log
from dualcarry.simulation.params import parse_joints, parse_object

MAP = """\
name: object-map
border: [[0, 0], [20, 0], [20, 10], [0, 10]]
formation: {ideal_distance: 3.0, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4}
start: {x: 4, y: 5, yaw_deg: 0}
goal: {x: 16, y: 5, yaw_deg: 0}
"""


@pytest.mark.parametrize(
    "block, line, fragments",
    [
        ("object:\n  mass: -1\n", 7, ["object.mass", "must be positive"]),
        ("object:\n  colour: red\n", 7, ["object.colour", "unknown key"]),
        ("object:\n  string_length: 0.3\n", 7, ["object", "cannot hang at the ideal distance"]),
        ("object:\n  length: 3.5\n", 7, ["object", "give its string_length"]),
        ("object: 2\n", 6, ["object", "expected a mapping"]),
    ],
)
def test_a_bad_object_block_names_file_line_and_key(tmp_path, block, line, fragments):
    path = tmp_path / "bad.yaml"
    path.write_text(MAP + block)
    with pytest.raises(dc.MapError) as info:
        dc.load_map(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{path}:{line}:"), message
    for fragment in fragments:
        assert fragment in message, (fragment, message)


def test_a_good_object_block_is_the_simulation_default(tmp_path):
    path = tmp_path / "good.yaml"
    path.write_text(MAP + "object:\n  mass: 2.5\n  string_length: 0.6\n")
    m = dc.load_map(path)
    o = ObjectParams.of_map(m)
    assert (o.mass, o.string_length, o.length) == (2.5, 0.6, None)
    assert ObjectParams.of_map(m, mass=1.0).mass == 1.0


@pytest.mark.parametrize(
    "parse, spec, fragment",
    [
        (parse_object, ["mass"], "expected KEY=VALUE"),
        (parse_object, ["colour=red"], "unknown key 'colour'"),
        (parse_object, ["mass=heavy"], "'heavy' is not a number"),
        (parse_joints, ["uav1=welded"], "unknown joint 'welded'"),
        (parse_joints, ["uav3=locked"], "unknown UAV 'uav3'"),
    ],
)
def test_bad_object_options_are_refused(parse, spec, fragment):
    with pytest.raises(InputError, match=fragment):
        parse(spec)


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    return np1_plan_file(tmp_path_factory.mktemp("simobject"))


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["--object", "mass=0"], ["object", "mass", "out of range"]),
        (["--object", "string_length=0.3"], ["object", "cannot hang at the ideal distance"]),
        (["--object", "holding_force=-5"], ["object", "holding_force"]),
        (["--object", "colour=red"], ["--object", "unknown key"]),
        (["--joint", "uav1=locked"], ["joints must be free"]),
    ],
)
def test_bad_object_options_are_one_line_usage_errors(plan_file, args, fragments):
    assert_one_line_error(run_cli("simulate", plan_file, "--no-progress", *args), 2, *fragments)


# -------------------------------------------------------------------------------------------------------------
# The held-out mission: the first generated map, a heavier object on shorter strings than the defaults.

HEAVY = ObjectParams(mass=3.0, string_length=0.5)  # defaults: 1.5 kg, 0.69 m (derived)


@functools.cache
def held_out() -> tuple[object, object]:
    m = random_map(1)
    result = dc.plan(m, algorithm="trrt-path", seed=1)
    assert result.success, result.reason
    return m, finish(result)


@functools.cache
def flown(sync: bool):
    m, doc = held_out()
    return dc.simulate(doc, SimOptions(sync=sync, start_offset=(0.0, 0.6), object=HEAVY), map=m)


def test_the_held_out_mission_reports_the_object_consistently():
    for sync in (True, False):
        r = flown(sync)
        s = r.summary
        o = s["object"]
        assert s["mission_state"] == "done", s["failure"]
        assert o["dynamics"] and o["mass"] == 3.0 and o["string_length"] == 0.5
        assert set(o["tension"]) == {"uav1", "uav2"} and o["swing"]["max_deg"] > 0
        assert all(0.0 <= v < 1.0 for v in s["thrust_margin"].values())
        # The strings' vertical forces on the UAVs carry the hanging weight (object and both grippers) at the end.
        check = o["static_check"]
        assert check["weight"] == pytest.approx((3.0 + 2 * HEAVY.gripper_mass) * 9.81)
        assert check["relative_error"] < 0.005, check
        # At least the hanging share of the weight on each string, never more than the magnets hold.
        for u in ("uav1", "uav2"):
            assert 0.5 * check["weight"] <= o["tension"][u]["max"] < HEAVY.holding_force
        assert o["dropped"] is None


def test_the_handshake_keeps_the_strings_near_their_planned_tension_with_the_heavy_object():
    synced, unsynced = flown(True).summary, flown(False).summary

    def spread(s):
        """The strings' tension over the plan flight against the hang at the ideal distance: (least, largest)."""
        nominal = s["object"]["nominal_tension"]
        t = s["object"]["tension"].values()
        return min(x["min"] for x in t) / nominal, max(x["max"] for x in t) / nominal

    # UAV 2 0.6 s late without the handshake: the pair closes in along the bar, its strings hang steeper and
    # carry 40 % less (stretched instead, 50 % more: benches/object_mission.py); with it within 20 %.
    lo, hi = spread(synced)
    assert 0.8 < lo and hi < 1.2, (lo, hi)
    lo, hi = spread(unsynced)
    assert lo < 0.7 or hi > 1.3, (lo, hi)
    assert synced["max_deviation"] < 0.5 * unsynced["max_deviation"]


def test_the_handshake_starts_the_pair_on_a_ramp_that_swings_the_object_less():
    # Without the time scaling the pair meets the plan's first acceleration as a step (docs/simulation.md, "Why
    # the swing was larger with the handshake"); with it the swing stays within the stated 9°.
    m, doc = held_out()
    step = dc.simulate(doc, SimOptions(start_offset=(0.0, 0.6), object=HEAVY, sync_ramp=0.0), map=m).summary
    ramped = flown(True).summary
    assert ramped["object"]["swing"]["max_deg"] <= 9.0
    assert ramped["object"]["swing"]["max_deg"] < 0.8 * step["object"]["swing"]["max_deg"]
    assert ramped["sync"]["waiting_time"]["uav1"] >= 0.6 - 1e-9  # UAV 1 still waited for its late partner


def test_with_the_handshake_the_heavy_object_swings_less_than_without():
    # The held-out bench's map 4 (benches/object_mission.py's seed 4: the largest swing of its offset case, with
    # the handshake and without), UAV 2 0.6 s late. Before the trackers sampled their horizons at the handshake's
    # ramped trajectory times they saw the plan's full 1 m/s² ahead of the slow start and took it as a step:
    # 6.4° against 5.9° without the handshake (docs/simulation.md, "Why the swing was larger with the handshake").
    m = random_map(4)
    result = dc.plan(m, algorithm="trrt-path", seed=1)
    assert result.success, result.reason
    doc = finish(result)
    swing = {
        sync: dc.simulate(doc, SimOptions(sync=sync, start_offset=(0.0, 0.6), object=HEAVY, seed=4), map=m).summary[
            "object"
        ]["swing"]["max_deg"]
        for sync in (True, False)
    }
    assert swing[True] < 0.85 * swing[False], swing


def test_analyze_reads_the_object_back_from_a_simulated_log(tmp_path):
    m, doc = held_out()
    r = flown(True)
    plan_file = save_plan(doc, tmp_path / "held.plan.json")
    a = analyze(write_log(r, tmp_path / "held.mcap"), plan=plan_file).to_dict()
    assert a["damage"]["warnings"] == [], a["damage"]
    got, want = a["object"], r.summary["object"]
    assert got["over"] == "carrying"
    for u in ("uav1", "uav2"):
        # over what the grippers report (from the start for the carry mission), the same samples as the summary's
        assert got["tension"][u]["max"] == pytest.approx(want["tension"][u]["max"], rel=1e-6)
        assert got["tension"][u]["mean"] == pytest.approx(want["tension"][u]["mean"], rel=0.01)
    assert got["swing"]["max_deg"] == pytest.approx(want["swing"]["max_deg"], rel=1e-6)
    assert got["thrust_margin"] == pytest.approx(r.summary["thrust_margin"], abs=1e-9)
    assert got["slack_time"] == pytest.approx(want["slack_time"], abs=1e-9)


def test_the_reported_string_forces_are_what_moves_the_object():
    """Newton's second law on the hanging body (object and both grippers, their centre of mass the grip points'
    midpoint) over every control period it is carried: the strings' mean forces on it (minus their reported pull
    on the UAVs) and gravity against its change of momentum, in all three axes."""
    for sync in (True, False):
        r = flown(sync)
        o = r.object
        h = r.tracker.control_period
        m = r.geometry["hanging_mass"]
        both = o.carried[1:] & o.carried[:-1]
        assert both.sum() > 500
        accel = (o.velocity[1:] - o.velocity[:-1]) / h
        on_object = -o.string_force[1:].sum(axis=1)
        residual = on_object - m * (accel + np.array([0.0, 0.0, 9.81]))
        assert np.abs(residual[both]).max() < 1e-6 * m * 9.81, np.abs(residual[both]).max()


def test_a_gripper_pulled_past_its_holding_force_drops_the_object_and_stops_the_mission():
    from sim_helpers import np1_plan

    m, doc = np1_plan()
    # UAV 2 1 s late without the handshake stretches the strings to 46 N (docs/simulation.md); these magnets hold 30.
    r = dc.simulate(
        doc, SimOptions(sync=False, start_offset=(0.0, 1.0), object=ObjectParams(holding_force=30.0)), map=m
    )
    assert not r.ok and r.mission_state == "object_dropped"
    assert "30 N holding force" in r.failure and "came off" in r.failure
    dropped = r.summary["object"]["dropped"]
    assert dropped is not None and 0 < dropped["t"] == pytest.approx(r.t[-1])
    assert not r.object.holding[-1].all()  # it came off a gripper: the pair no longer carries it
    assert r.object.tension[:-1].max() <= 30.0 + 5.0  # the pull that broke it, not more


def test_a_locked_joint_is_set_through_the_protocol_and_flown_as_a_rigid_link():
    from sim_helpers import np1_plan

    m, doc = np1_plan()
    r = dc.simulate(doc, SimOptions(mission="full", joints=("locked", "free")), map=m)
    assert r.ok, r.failure
    assert r.summary["object"]["joints"] == ["locked", "free"]
    # UAV 1's grip point stays 0.15 m straight below it while carried; UAV 2's hangs on its string.
    carried = r.object.carried
    below = r.uav1[carried, :3] - r.object.ends[carried, 0]
    assert np.abs(below[:, :2]).max() < 1e-6 and np.abs(below[:, 2] - r.geometry["locked_length"]).max() < 1e-6
    chord = np.linalg.norm(r.uav2[carried, :3] - r.object.ends[carried, 1], axis=1)
    assert chord.max() <= r.geometry["string_length"] + 1e-6
