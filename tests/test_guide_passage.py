"""The guide and the pair's width (issue #13 item 7): no guide through a gap the pair cannot pass, a failed plan
and `map check` say where the way is too narrow, and `plan` flies the guide `map show --guide` draws."""

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import MAPS, assert_one_line_error, run_cli
from reference_geometry import polygon_gap

import dualcarry as dc
from dualcarry import grid

DOOR = Path(__file__).resolve().parent / "data" / "door-0.5.yaml"

GAP_MAP = """\
name: gap-{width}
border: [[0, 0], [20, 0], [20, 10], [0, 10]]
obstacles:
  - polygon: [[9.5, 0], [10.5, 0], [10.5, {low}], [9.5, {low}]]
  - polygon: [[9.5, {high}], [10.5, {high}], [10.5, 10], [9.5, 10]]
formation: {{ideal_distance: 2.0, min_distance: 1.8, max_distance: 2.4, uav_radius: 0.4, object_width: 0.2}}
start: {{x: 4, y: 5, yaw_deg: 0}}
goal: {{x: 16, y: 5, yaw_deg: 0}}
"""


def gap_map(tmp_path, width, centre=5.0):
    path = tmp_path / f"gap-{width:.3f}.yaml"
    path.write_text(GAP_MAP.format(width=f"{width:.3f}", low=centre - width / 2, high=centre + width / 2))
    return dc.load_map(path)


def test_no_guide_through_a_doorway_narrower_than_the_pair():
    m = dc.load_map(DOOR)
    for method in grid.GUIDE_METHODS:
        found = grid.guide_search(m, method=method)
        assert found.path is None and grid.guiding_path(m, method=method) is None
        n = found.narrowest
        assert n is not None and not n.passable and n.needed_width == pytest.approx(0.8)
        assert n.width == pytest.approx(0.5, abs=1e-3) and 9.5 <= n.point[0] <= 10.5 and abs(n.point[1] - 5) < 1e-3
        assert "0.50 m wide" in found.why_none(m) and "needs 0.80 m (2 × uav_radius 0.4)" in found.why_none(m)


def test_seeded_gaps_a_guide_exactly_where_the_pair_may_pass(tmp_path):
    """Gaps of seeded random widths and positions around the 0.8 m the pair needs: a gap certainly too narrow
    gets no guide, one certainly wide enough gets a guide through it (0.15 m is well beyond the check's error)."""
    rng = np.random.default_rng(13)
    widths = rng.uniform(0.45, 1.2, size=8)
    assert (widths < 0.65).sum() >= 2 and (widths > 0.95).sum() >= 2
    for width, centre in zip(widths, rng.uniform(3.0, 7.0, size=8)):
        m = gap_map(tmp_path, width, centre)
        g = grid.guiding_path(m)
        if width < 0.8 - 0.15:
            assert g is None, width
        elif width > 0.8 + 0.15:
            assert g is not None, width
            inside = g.points[(g.points[:, 0] > 9.5) & (g.points[:, 0] < 10.5)]
            assert len(inside) and (np.abs(inside[:, 1] - centre) < width / 2).all()
        if g is not None:
            assert grid.narrowest_place(m, g.narrowest_point).width >= 0.8 - 0.15


def test_failed_plans_and_map_check_say_where_the_way_is_too_narrow(tmp_path):
    from dualcarry.cli import main

    assert_one_line_error(run_cli("plan", DOOR), 1, "no guiding path", "0.50 m wide at (", "needs 0.80 m")
    r = run_cli("map", "check", DOOR)
    assert_one_line_error(r, 2, "door-0.5.yaml: the pair cannot pass from start to goal", "0.50 m wide at (")
    assert r.stdout.startswith(f"{DOOR}: error: ") and "narrowest way 0.50 m" in r.stdout and "too narrow" in r.stdout
    r = dc.plan(dc.load_map(DOOR), algorithm="rrt", max_nodes=300)  # RRT fails at once too, for the same reason
    assert not r.success and r.stats["stop"] == "no passage" and r.stats["iterations"] == 0
    assert r.reason.startswith("the pair cannot pass from start to goal: the widest way is 0.50 m wide at (")
    out = tmp_path / "never-written.png"
    r = CliRunner().invoke(main, ["map", "show", str(DOOR), "--guide", "dijkstra", "-o", str(out)])
    assert r.exit_code == 1 and "no guiding path" in r.output and "0.50 m wide" in r.output and not out.exists()
    # A guided run that fails where the way is wide enough names the guide's narrowest place.
    r = dc.plan(dc.load_map(MAPS / "narrow-passage-2.yaml"), max_nodes=20)
    assert not r.success and r.diagnosis is not None
    assert r.diagnosis.startswith("the guiding path's narrowest place is 2.00 m wide") and "needs 1.00 m" in r.diagnosis


def test_plan_flies_the_guide_map_show_draws(tmp_path, monkeypatch):
    """`map show --guide` (through the CLI and its defaults) draws the very guide `plan` follows."""
    from dualcarry.cli import main

    drawn = []
    real = grid.overlay
    monkeypatch.setattr(grid, "overlay", lambda *a, **k: drawn.append(real(*a, **k)) or drawn[-1])
    cases = [(MAPS / "narrow-passage-2.yaml", "dijkstra"), (MAPS / "forest.yaml", "astar")]
    cases.append((gap_map(tmp_path, 1.0).file, "dijkstra"))  # a gap the grid cannot certify: the fallback guide
    for path, method in cases:
        result = CliRunner().invoke(main, ["map", "show", str(path), "--guide", method, "-o", str(tmp_path / "g.png")])
        assert result.exit_code == 0, result.output
        flown = dc.plan(dc.load_map(path), algorithm="rrt-path", guide=method, max_nodes=2).guide_path
        np.testing.assert_array_equal(flown, drawn[-1].points)


def wall_gap(m) -> float:
    """The door's width on a `doorway_map`, recomputed from the map's own polygons (the two wall pieces): the
    smallest distance between their edges, by the independent checker's numpy, not by the core."""
    first, second = (np.asarray(o.points, dtype=float) for o in m.obstacles[:2])
    return polygon_gap(first, second)


def test_doors_around_the_pairs_width_on_generated_maps(tmp_path):
    """Issue #25: doors of 0.45-0.65 m on seeded generated maps (a tilted wall of any thickness, the door the only
    way, clutter), the pair needing 0.60 m. `map check` flags exactly the doors no wider than the pair needs (the
    width recomputed from the map's polygons, to 10 µm), with the same width and place a failed plan
    reports; such a plan fails before its first iteration, with RRT and with the guided default."""
    from dualcarry.cli import main
    from dualcarry.maps.generate import doorway_text

    flagged = passed = 0
    count = 20  # widths stratified over 0.45-0.65 m (one uniform draw in each 1 cm), the maps' other draws by seed
    strata = np.random.default_rng(25).uniform(size=count)
    for seed in range(count):
        path = tmp_path / f"doorway-{seed}.yaml"
        path.write_text(doorway_text(seed, width=0.45 + 0.2 * (seed + strata[seed]) / count))
        m = dc.load_map(path)
        width = wall_gap(m)
        check = CliRunner().invoke(main, ["map", "check", str(path), "--json"])
        (report,) = json.loads(check.stdout)
        n = grid.Narrowest(**{**report["passage"], "point": tuple(report["passage"]["point"])})
        assert abs(n.width - width) < 1e-5, (seed, n, width)  # corners to 1 µm
        assert abs(width - n.needed_width) > 1e-5, (seed, width)  # none as wide as the pair, to 10 µm
        too_narrow = width <= n.needed_width
        assert n.passable is not too_narrow and report["ok"] is not too_narrow, (seed, width, n)
        words = f"the widest way is {n.describe(m)}"
        if too_narrow:
            flagged += 1
            assert check.exit_code == 2 and words in check.stderr and "Traceback" not in check.stderr, check.stderr
            for algorithm in ("rrt", "trrt-path"):
                r = dc.plan(m, algorithm=algorithm, seed=seed)
                assert not r.success and r.stats["iterations"] == 0, (seed, algorithm, r.reason)
                assert words in r.reason, (seed, algorithm, r.reason)
        else:
            passed += 1
            assert check.exit_code == 0 and check.stderr == "" and report["error"] is None, (seed, check.stderr)
    assert (flagged, passed) == (15, 5), (flagged, passed)  # 0.60 m is the 16th stratum's lower end
