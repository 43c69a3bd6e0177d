"""The clearance margin (issue #23 item 1): `flight.clearance_margin` validated like every map value, kept by the
flown trajectory at its samples and along the straight lines between them where the map has room, narrowed and
reported where a passage has none. Judged by the independent checker (tests/reference_geometry.py)."""

import numpy as np
import pytest
from conftest import assert_one_line_error, run_cli
from reference_geometry import Geometry

import dualcarry as dc
from dualcarry.errors import JobFailed
from dualcarry.maps import parse_map
from dualcarry.maps.clearance import CHORD_ALLOWANCE
from dualcarry.planfile import Trajectory
from dualcarry.trajectories import check_chords
from dualcarry.trajectories.timing import configs

#: A 20 x 10 m room with one pole in the way; `{margin}` is the flight block's last line.
OPEN = """\
name: open
border: [[0, 0], [20, 0], [20, 10], [0, 10]]
obstacles:
  - circle: {{center: [10, 5.3], radius: 0.6}}
formation: {{ideal_distance: 2.6, min_distance: 2.2, max_distance: 3.0, uav_radius: 0.5, object_width: 0.4}}
start: {{x: 3, y: 5, yaw_deg: 0}}
goal: {{x: 17, y: 5, yaw_deg: 0}}
flight:
  dt: 0.2
{margin}"""

#: A thin wall across the room with a door 1.14 m wide: 0.07 m each side for the UAVs' 1 m, less than 0.1 + the
#: chord allowance.
DOOR = """\
name: door
border: [[0, 0], [20, 0], [20, 10], [0, 10]]
obstacles:
  - polygon: [[9.9, 0], [10.1, 0], [10.1, 4.43], [9.9, 4.43]]
  - polygon: [[9.9, 5.57], [10.1, 5.57], [10.1, 10], [9.9, 10]]
formation: {ideal_distance: 2.6, min_distance: 2.2, max_distance: 3.0, uav_radius: 0.5, object_width: 0.4}
start: {x: 4, y: 5, yaw_deg: 0}
goal: {x: 16, y: 5, yaw_deg: 0}
"""


def _flown(m: dc.maps.Map, smooth: bool = True) -> tuple[dc.planfile.PlanDocument, np.ndarray]:
    """The plan `dualcarry plan` makes (seed 1) and its trajectory's sample configurations."""
    doc = dc.PlanSetup(m, seed=1).document(smooth=smooth)
    assert doc.success, doc.stats.get("stop")
    assert doc.trajectory is not None
    return doc, np.ascontiguousarray(configs(doc.trajectory))


@pytest.mark.parametrize(
    "value, fragment",
    [("-0.05", "must be 0 or more, got -0.05"), ("wide", "expected a number"), (".nan", "finite number")],
)
def test_the_margin_is_validated_in_one_line_with_exit_2(tmp_path, value, fragment):
    path = tmp_path / "bad.yaml"
    path.write_text(OPEN.format(margin=f"  clearance_margin: {value}\n"))
    with pytest.raises(dc.MapError) as info:
        dc.load_map(path)
    assert str(info.value).startswith(f"{path}:10:") and "flight.clearance_margin" in str(info.value)
    assert_one_line_error(run_cli("map", "check", path), 2, f"{path}:10:", "flight.clearance_margin", fragment)


def test_the_margin_defaults_to_a_tenth_and_zero_is_allowed():
    assert parse_map(OPEN.format(margin="")).flight.clearance_margin == 0.1
    m = parse_map(OPEN.format(margin="  clearance_margin: 0\n"))
    assert m.flight.clearance_margin == 0.0
    assert m.world.margin == (0.0, []) and m.narrowed == []  # SPEC §1's checks: the planner's world
    doc, q = _flown(m, smooth=False)
    g = Geometry.from_map(m)
    assert g.feasible(q).all() and g.motion_feasible(q[:-1], q[1:]).all()
    # the curve kept the chord allowance along the raw path (the open map leaves room for it everywhere)
    assert doc.stats["clearance"] == {
        "clearance_margin": 0.0,
        "relaxed": False,
        "narrowed": [],
        "allowance_along": True,
    }
    assert doc.stats["figures"]["flown"]["min_clearance"] >= CHORD_ALLOWANCE - 1e-6


@pytest.mark.parametrize("name", ["acute-corner", "hairpin"])
def test_maps_without_a_margin_export_lines_between_samples_that_touch_nothing(name):
    """The shipped maps at the pair's limit carry margin 0: the planner searches SPEC §1's exact world, and the
    curve made from its path keeps the chord allowance wherever the raw path does (less where the raw path
    passes closer), so that the straight lines between the exported samples touch nothing (before: 3 and 6 lines
    touched a wall, benches/clearance_bench.py)."""
    m = dc.load_map(name)
    assert m.flight.clearance_margin == 0.0
    doc, q = _flown(m)
    assert doc.stats["clearance"].get("allowance_along") is True
    g = Geometry.from_map(m)
    assert g.feasible(q).all()
    assert g.motion_feasible(q[:-1], q[1:]).all()


def test_the_margin_is_kept_at_the_samples_and_between_them_on_an_open_map():
    m = parse_map(OPEN.format(margin="  clearance_margin: 0.25\n"))
    doc, q = _flown(m)
    g = Geometry.from_map(m)
    assert g.pair_clearance(q).min() >= 0.25
    assert g.motion_feasible(q[:-1], q[1:], margin=0.25).all()
    assert doc.stats["clearance"] == {"clearance_margin": 0.25, "relaxed": False, "narrowed": []}
    flown = doc.stats["figures"]["flown"]["min_clearance"]
    assert 0.25 <= flown < 0.25 + CHORD_ALLOWANCE + 0.05, flown  # the pole is passed close: it is in the way


def test_a_door_too_narrow_for_the_margin_narrows_it_there_and_says_where_and_by_how_much():
    m = parse_map(DOOR)
    doc, q = _flown(m)
    report = doc.stats["clearance"]
    assert report["clearance_margin"] == 0.1 and not report["relaxed"]
    places = report["narrowed"]
    assert places, report
    for p in places:
        assert abs(p["place"][0] - 10.0) <= 0.11 and abs(p["place"][1] - 5.0) <= 0.01, p  # in the door
        assert 0 < p["margin"] < 0.1
    g = Geometry.from_map(m)
    kept = min(p["margin"] for p in places)
    # The door's half width less a UAV's radius: the most the map allows there.
    assert kept <= g.point_clearance(np.array([[10.0, 5.0]]))[0] - 0.5
    assert g.motion_feasible(q[:-1], q[1:], margin=kept).all()
    # Away from the door (the pair's UAV-to-UAV segment 2 m or more from it) the whole margin is kept.
    centre = (q[:, :2] + q[:, 2:]) / 2
    far = np.hypot(centre[:, 0] - 10.0, centre[:, 1] - 5.0) > 2.0 + 1.3
    lines = far[:-1] & far[1:]
    assert lines.sum() > 10
    assert g.motion_feasible(q[:-1][lines], q[1:][lines], margin=0.1).all()


def test_the_lines_between_samples_are_checked_not_only_the_samples():
    """Two samples either side of the pole, both clear of it by far more than the margin: the straight line
    between them (what a tracker flies) runs through the pole, so the trajectory is refused."""
    m = parse_map(OPEN.format(margin=""))
    a, b = [4.0, 8.5, 6.6, 8.5], [13.4, 2.0, 16.0, 2.0]
    g = Geometry.from_map(m)
    assert g.pair_clearance(np.array([a, b])).min() > 0.1 and not g.motion_feasible([a], [b]).all()

    def traj(points: list[list[float]]) -> Trajectory:
        p = np.array(points)
        z = np.zeros((len(p), 1))
        return Trajectory(0.2, np.arange(len(p)) * 0.2, np.hstack([p[:, :2], z, z]), np.hstack([p[:, 2:], z, z]))

    with pytest.raises(JobFailed, match="the line from sample 0 to 1"):
        check_chords(m, traj([a, b]))
    check_chords(m, traj([a, [5.0, 8.5, 7.6, 8.5]]))  # a short line in the open passes


def test_along_a_raw_path_the_curve_keeps_the_allowance_except_where_the_raw_path_passes_closer():
    """`Map.along`: the exact world keeping the chord allowance, with zones at the raw path's own tight places,
    so that the raw path is a way on it; the lines between samples are then checked on the exact world. Only
    for a map without a margin (a margin's worlds keep the allowance already)."""
    from dualcarry import _core

    m = dc.load_map("hairpin")
    raw = np.ascontiguousarray(dc.PlanSetup(m, seed=1).solve().path)
    kept = m.along(raw)
    assert kept is not None and kept.keeps_chords and not m.keeps_chords
    base, zones = kept.world.margin
    assert base == CHORD_ALLOWANCE and zones, "the hairpin's raw path passes closer than the allowance somewhere"
    assert all(zone_margin < CHORD_ALLOWANCE for *_, zone_margin in zones)
    _core.BodyCurve.of_path(kept.world, raw)  # the raw path is a way there (raises CoreJobFailed otherwise)
    assert kept.chord_world is m.exact_world and m.world is m.exact_world  # the planner's world unchanged
    assert kept.shortcut_world is kept.world
    assert m.along(raw, strict=True).shortcut_world.margin == (CHORD_ALLOWANCE, [])
    assert m.with_clearance_margin(0.1).along(raw) is None
