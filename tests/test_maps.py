"""Map files (SPEC §1): every validation error is one line naming file, line and key; exit 2."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import MAPS, assert_one_line_error, run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dualcarry as dc

VALID = """\
name: test-map
description: a wall with a gap
border: [[0, 0], [40, 0], [40, 20], [0, 20]]
obstacles:
  - polygon: [[18, 0], [22, 0], [22, 8.5], [18, 8.5]]
  - circle: {center: [10, 5], radius: 0.4}
formation:
  ideal_distance: 3.0
  min_distance: 2.2
  max_distance: 3.4
  uav_radius: 0.5
  object_width: 0.4
start: {x: 5, y: 10, yaw_deg: 0}
goal: {x: 35, y: 10, yaw_deg: 90}
flight:
  altitude: 2.5
  dt: 0.2
"""


def broken(old, new):
    assert old in VALID, old
    return VALID.replace(old, new, 1)


CASES = [
    # (id, text, line, fragments in the message)
    ("unknown key", broken("flight:\n", "flight:\n  max_sped: 3\n"), 16, ["flight.max_sped", "unknown key"]),
    ("unknown top key", VALID + "colour: red\n", 18, ["colour", "unknown key"]),
    ("missing key", broken("  uav_radius: 0.5\n", ""), 8, ["formation.uav_radius", "missing required key"]),
    ("missing name", broken("name: test-map\n", ""), 1, ["name", "missing required key"]),
    (
        "wrong type",
        broken("min_distance: 2.2", "min_distance: near"),
        9,
        ["formation.min_distance", "expected a number"],
    ),
    ("bool is not a number", broken("yaw_deg: 0}", "yaw_deg: true}"), 13, ["start.yaw_deg", "expected a number"]),
    (
        "point not a pair",
        broken("[22, 8.5], [18, 8.5]]", "[22, 8.5, 1], [18, 8.5]]"),
        5,
        ["obstacles[0].polygon[2]", "expected a point"],
    ),
    (
        "two-point polygon",
        broken("[[18, 0], [22, 0], [22, 8.5], [18, 8.5]]", "[[18, 0], [22, 0]]"),
        5,
        ["obstacles[0].polygon", "at least 3 points"],
    ),
    (
        "self-intersecting",
        broken("[[18, 0], [22, 0], [22, 8.5], [18, 8.5]]", "[[18, 0], [22, 8.5], [22, 0], [18, 8.5]]"),
        5,
        ["obstacles[0].polygon", "self-intersecting"],
    ),
    (
        "self-intersecting border",
        broken("[[0, 0], [40, 0], [40, 20], [0, 20]]", "[[0, 0], [40, 20], [40, 0], [0, 20]]"),
        3,
        ["border", "self-intersecting"],
    ),
    ("zero radius", broken("radius: 0.4", "radius: 0"), 6, ["obstacles[1].circle.radius", "must be positive"]),
    ("negative uav radius", broken("uav_radius: 0.5", "uav_radius: -0.5"), 11, ["formation.uav_radius", "positive"]),
    (
        "min above ideal",
        broken("min_distance: 2.2", "min_distance: 3.2"),
        9,
        ["formation.min_distance", "ideal_distance"],
    ),
    (
        "ideal above max",
        broken("ideal_distance: 3.0", "ideal_distance: 3.6"),
        8,
        ["formation.ideal_distance", "max_distance"],
    ),
    (
        "obstacle outside",
        broken("  - circle: {center: [10, 5], radius: 0.4}", "  - circle: {center: [60, 5], radius: 0.4}"),
        6,
        ["obstacles[1]", "wholly outside the border"],
    ),
    (
        "start on the pole",
        broken("start: {x: 5, y: 10, yaw_deg: 0}", "start: {x: 10, y: 5, yaw_deg: 0}"),
        13,
        ["start", "the object touches obstacles[1]"],
    ),
    (
        "start uav2 in the wall",
        broken("start: {x: 5, y: 10, yaw_deg: 0}", "start: {x: 17, y: 4, yaw_deg: 0}"),
        13,
        ["start", "UAV2 touches obstacles[0]"],
    ),
    (
        "goal outside",
        broken("goal:  {x: 35, y: 10, yaw_deg: 90}".replace("  ", " "), "goal: {x: 39.5, y: 10, yaw_deg: 0}"),
        14,
        ["goal", "is not inside the border"],
    ),
    ("yaml syntax", broken("border: [[0, 0],", "border: [[0, 0],,"), 3, ["YAML syntax error"]),
    ("duplicate key", VALID + "name: again\n", 18, ["name", "duplicate key"]),
    ("obstacle kind", broken("  - circle: {center", "  - disc: {center"), 6, ["obstacles[1].disc", "unknown key"]),
    ("flight dt", broken("dt: 0.2", "dt: 0"), 17, ["flight.dt", "must be positive"]),
]


@pytest.mark.parametrize("text, line, fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_each_error_names_file_line_and_key(tmp_path, text, line, fragments):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(dc.MapError) as info:
        dc.load_map(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}:{line}:"), message
    for fragment in fragments:
        assert fragment in message, (fragment, message)


def test_the_cli_reports_a_broken_map_in_one_line_with_exit_2(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(broken("min_distance: 2.2", "min_distance: 3.2"))
    result = run_cli("map", "check", path)
    assert_one_line_error(result, 2, f"{path}:9:", "formation.min_distance")
    result = run_cli("map", "show", path, "-o", tmp_path / "out.png")
    assert_one_line_error(result, 2, "formation.min_distance")
    assert not (tmp_path / "out.png").exists()


def test_missing_and_empty_files(tmp_path):
    assert_one_line_error(run_cli("map", "check", tmp_path / "nope.yaml"), 2, "nope.yaml", "cannot read map")
    (tmp_path / "empty.yaml").write_text("")
    assert_one_line_error(run_cli("map", "check", tmp_path / "empty.yaml"), 2, "empty map file")
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    assert_one_line_error(run_cli("map", "check", tmp_path / "list.yaml"), 2, "list.yaml:1:", "expected a mapping")


def test_valid_map_loads_with_defaults_filled_in(tmp_path):
    path = tmp_path / "ok.yaml"
    path.write_text(VALID)
    m = dc.load_map(path)
    assert m.name == "test-map" and len(m.obstacles) == 2
    assert m.flight == dc.maps.Flight(altitude=2.5, max_speed=1.0, max_acceleration=1.0, dt=0.2)
    np.testing.assert_allclose(m.start_config, [3.5, 10, 6.5, 10])
    np.testing.assert_allclose(m.goal_config, [35, 8.5, 35, 11.5], atol=1e-12)
    assert len(m.sha256) == 64


#: The thesis's four Table 6.1 maps and four chapter 7 maps; the forced-deformation maps ship beside them.
THESIS_MAPS = {
    "without-obstacles",
    "narrow-passage-1",
    "narrow-passage-2",
    "two-corners",
    "complex",
    "forest",
    "narrow-wall",
    "passage-two-corners",
}


def test_every_shipped_map_validates(map_paths):
    assert {p.stem for p in map_paths} >= THESIS_MAPS
    result = run_cli("map", "check", *map_paths)
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("start feasible, goal feasible") == len(map_paths)


def test_map_show_writes_a_png(tmp_path):
    out = tmp_path / "np1.png"
    result = run_cli("map", "show", MAPS / "narrow-passage-1.yaml", "-o", out)
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 10_000


# Random and mutated documents: the loader must answer with one line and MapError, nothing else.
_yaml_values = st.recursive(
    st.none() | st.booleans() | st.integers(-5, 50) | st.floats(-5, 50) | st.just(float("nan")) | st.text(max_size=5),
    lambda children: st.lists(children, max_size=5) | st.dictionaries(st.text(max_size=8), children, max_size=5),
    max_leaves=20,
)
_KEYS = [
    "name",
    "border",
    "obstacles",
    "formation",
    "start",
    "goal",
    "flight",
    "polygon",
    "circle",
    "radius",
    "center",
    "x",
    "y",
    "yaw_deg",
    "ideal_distance",
    "min_distance",
    "max_distance",
    "uav_radius",
    "object_width",
]


def _mutate(doc, rng_choices):
    """Replaces the value at a random key path of the valid document."""
    data = yaml.safe_load(VALID)
    target = data
    path, value = rng_choices
    for key in path[:-1]:
        if isinstance(target, dict) and key in target:
            target = target[key]
        elif isinstance(target, list) and target:
            target = target[0]
    if isinstance(target, dict):
        target[path[-1]] = value
    return yaml.safe_dump(data)


_NUMBER = (int, float)
_REQUIRED = {"name", "border", "formation", "start", "goal"}
_TOP = _REQUIRED | {"description", "obstacles", "flight"}
_FORMATION = ("ideal_distance", "min_distance", "max_distance", "uav_radius", "object_width")
_POSE = ("x", "y", "yaw_deg")
_FLIGHT = ("altitude", "max_speed", "max_acceleration", "dt")


def _violations(data):
    """What SPEC §1 plainly forbids in a parsed document, judged without the loader: missing or unknown keys,
    values that are not finite numbers (a bool is not one), polygons without 3 points, non-positive radii or
    flight figures, min_distance > ideal_distance > max_distance. Geometry (feasibility, crossings) is not judged.
    """

    def number(v):
        return isinstance(v, _NUMBER) and not isinstance(v, bool) and math.isfinite(v)

    def points(v, least):
        return (
            isinstance(v, list)
            and len(v) >= least
            and all(isinstance(p, list) and len(p) == 2 and all(number(c) for c in p) for p in v)
        )

    def fields(v, names, required):
        if not isinstance(v, dict) or set(v) - set(names) or (required and set(names) - set(v)):
            return False
        return all(number(x) for x in v.values())

    if not isinstance(data, dict):
        return ["not a mapping"]
    bad = [f"missing {k}" for k in _REQUIRED - set(data)] + [f"unknown {k}" for k in set(data) - _TOP]
    if "name" in data and not isinstance(data["name"], str):
        bad.append("name")
    if "border" in data and not points(data["border"], 3):
        bad.append("border")
    for i, ob in enumerate(data.get("obstacles") or []):
        if not isinstance(ob, dict) or len(ob) != 1:
            bad.append(f"obstacles[{i}]")
        elif "polygon" in ob:
            bad += [] if points(ob["polygon"], 3) else [f"obstacles[{i}].polygon"]
        elif "circle" in ob:
            c = ob["circle"]
            ok = isinstance(c, dict) and set(c) == {"center", "radius"} and points([c["center"]], 1)
            bad += [] if ok and number(c["radius"]) and c["radius"] > 0 else [f"obstacles[{i}].circle"]
        else:
            bad.append(f"obstacles[{i}]")
    f = data.get("formation")
    if "formation" in data and not fields(f, _FORMATION, True):
        bad.append("formation")
    elif isinstance(f, dict):
        if not (f["min_distance"] <= f["ideal_distance"] <= f["max_distance"]) or f["uav_radius"] <= 0:
            bad.append("formation values")
    bad += [k for k in ("start", "goal") if k in data and not fields(data[k], _POSE, True)]
    if data.get("flight") is not None:
        fl = data["flight"]
        if not fields(fl, _FLIGHT, False) or any(v <= 0 for v in fl.values()):
            bad.append("flight")
    return bad


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.one_of(
        _yaml_values.map(lambda v: yaml.safe_dump(v)),
        st.tuples(st.lists(st.sampled_from(_KEYS), min_size=1, max_size=4), _yaml_values).map(
            lambda c: _mutate(VALID, c)
        ),
        st.binary(max_size=200).map(lambda b: b.decode("latin-1")),
        st.integers(0, len(VALID)).map(lambda n: VALID[:n]),
    )
)
def test_random_and_mutated_documents_fail_cleanly(text):
    """Refused: one line naming the file. Accepted: only a document with nothing SPEC §1 plainly forbids, whose
    map says what the document says."""
    try:
        m = dc.maps.parse_map(text, source="fuzz.yaml")
    except dc.MapError as err:
        message = str(err)
        assert message.startswith("fuzz.yaml") and len(message.splitlines()) == 1
        return
    data = yaml.safe_load(text)
    assert _violations(data) == [], (text, _violations(data))
    assert m.name == str(data["name"]) and len(m.obstacles) == len(data.get("obstacles") or [])
    assert m.start.x == data["start"]["x"] and m.goal.yaw_deg == data["goal"]["yaw_deg"]
    assert m.formation.uav_radius == data["formation"]["uav_radius"]


def test_cli_on_random_garbage_exits_2_without_traceback(tmp_path):
    path = tmp_path / "garbage.yaml"
    path.write_bytes(bytes(range(256)) * 3)
    assert_one_line_error(run_cli("map", "check", path), 2, "garbage.yaml")


def test_map_show_with_distance_map_and_guide(tmp_path):
    out = tmp_path / "guide.png"
    result = run_cli("map", "show", MAPS / "complex.yaml", "--distance", "--guide", "dijkstra", "-o", out)
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plain = tmp_path / "plain.png"
    assert run_cli("map", "show", MAPS / "complex.yaml", "-o", plain).returncode == 0
    assert out.stat().st_size > plain.stat().st_size  # the distance image adds detail


def test_map_show_without_a_guiding_path_exits_1_and_writes_nothing(tmp_path):
    walled = broken(
        "  - circle: {center: [10, 5], radius: 0.4}",
        "  - circle: {center: [10, 5], radius: 0.4}\n  - polygon: [[18, 8], [22, 8], [22, 20], [18, 20]]",
    )
    path = tmp_path / "walled.yaml"
    path.write_text(walled)
    out = tmp_path / "walled.png"
    assert_one_line_error(
        run_cli("map", "show", path, "--guide", "astar", "-o", out),
        1,
        "no guiding path: nothing connects start and goal",
    )
    assert not out.exists()


def test_free_area_counts_the_fine_grid_coarse_to_fine():
    """`Map.free_area` (blocks far from every edge counted whole) gives the count of the plain 5 cm grid of cell
    centres with a positive clearance, on shipped, generated and occupancy-grid maps."""
    from dualcarry.maps.generate import generated_map

    maps = [dc.load_map(n) for n in ("complex", "two-corners", "narrow-passage-2")]
    maps += [generated_map(kind, 7) for kind in ("forest", "star")]
    maps.append(dc.load_map(Path(__file__).resolve().parents[1] / "benches" / "depot.map.yaml"))
    for m in maps:
        xmin, ymin, xmax, ymax = m.bounds
        gx, gy = np.meshgrid(np.arange(xmin + 0.025, xmax, 0.05), np.arange(ymin + 0.025, ymax, 0.05))
        plain = np.count_nonzero(m.clearance(np.column_stack([gx.ravel(), gy.ravel()])) > 0.0) * 0.05 * 0.05
        assert m.free_area() == plain, m.name
