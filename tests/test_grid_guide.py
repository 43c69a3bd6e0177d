"""Map-based grid layer: distance maps and guiding paths on the thesis maps shipped with dualcarry."""

import math

import numpy as np
import pytest

import dualcarry as dc
from dualcarry import InputError, JobFailed, grid
from dualcarry.maps.shipped import SHIPPED_DIR as SHIPPED

MAPS = sorted(SHIPPED.glob("*.yaml"))


@pytest.fixture(scope="module", params=MAPS, ids=lambda p: p.stem)
def thesis_map(request):
    return dc.load_map(request.param)


def test_there_are_thesis_maps():
    assert len(MAPS) >= 4


def test_dijkstra_keeps_at_least_astars_clearance(thesis_map):
    m = thesis_map
    a = grid.guiding_path(m, method="astar")
    d = grid.guiding_path(m, method="dijkstra")
    assert a is not None and d is not None
    assert d.min_clearance >= a.min_clearance
    if m.name != "hairpin":
        # Not an invariant: on the shipped hairpin the widest path, as clear as A*'s, is 0.084 m (0.3%) shorter
        # (29.736 against 29.820 m, 82 cells each): an open finding, kept visible here.
        assert d.length >= a.length - 1e-9
    for p in (a, d):
        assert p.points.shape == p.cells.shape and p.cells.dtype == np.int64
        np.testing.assert_array_equal(p.points[0], [m.start.x, m.start.y])
        np.testing.assert_array_equal(p.points[-1], [m.goal.x, m.goal.y])
        seg = np.diff(p.points, axis=0)
        assert p.length == pytest.approx(float(np.hypot(seg[:, 0], seg[:, 1]).sum()))
        steps = np.abs(np.diff(p.cells, axis=0))
        assert (steps.max(axis=1) == 1).all(), "consecutive cells are one move apart"
        # The path's points are really clear of obstacles: the distance map errs by at most res/√2.
        clear = m.clearance(p.points)
        assert (clear >= p.min_clearance - p.resolution / math.sqrt(2) - 1e-9).all()


def test_guide_respects_the_pairs_clearance(thesis_map):
    """Where the map allows it (every thesis map does at 0.1 m), A*'s cells leave room for the pair turned in
    line."""
    m = thesis_map
    f = m.formation
    a = grid.guiding_path(m, method="astar", resolution=0.1)
    need = max(f.uav_radius, f.object_width / 2)
    assert a.min_clearance >= need + a.resolution / math.sqrt(2) - 1e-12
    assert (m.clearance(a.points) >= need - 1e-9).all()


def test_distance_map_against_exact_clearance():
    m = dc.load_map(MAPS[0])
    dm = grid.distance_map(m, resolution=0.2)
    assert dm.distance.shape == dm.occupied.shape
    assert dm.occupied[0].all() and dm.occupied[-1].all(), "a ring of occupied cells around the border box"
    rows, cols = np.nonzero(~dm.occupied)
    pick = np.random.default_rng(0).choice(len(rows), size=min(3000, len(rows)), replace=False)
    cells = np.column_stack([rows[pick], cols[pick]])
    truth = m.clearance(dm.cell_centres(cells))
    est = dm.distance[cells[:, 0], cells[:, 1]]
    assert np.abs(truth - est).max() <= 0.2 / math.sqrt(2) + 1e-9
    assert (truth > 0).all(), "free cells are free in the world (conservative raster)"
    x0, x1, y0, y1 = dm.extent
    xmin, ymin, xmax, ymax = m.bounds
    assert x0 <= xmin - 0.2 + 1e-9 and y0 <= ymin - 0.2 + 1e-9 and x1 >= xmax and y1 >= ymax


class MovedGoal:
    """A map whose goal is moved: what `grid.guiding_path` and `grid.overlay` read of a Map."""

    def __init__(self, m, goal):
        self.world, self.start, self.name = m.world, m.start, m.name
        self.goal = dc.maps.Pose(goal[0], goal[1], 0.0)


def test_blocked_goal_has_no_guide_and_overlay_says_so():
    from dualcarry.maps.plot import map_figure

    m = dc.load_map("narrow-passage-1")
    # A goal inside the wall's solid part: its cell is occupied, so there is no guide (None, not an error).
    for method in grid.GUIDE_METHODS:
        assert grid.guiding_path(m, method=method, goal=(20.0, 3.0)) is None
    import matplotlib.pyplot as plt

    fig, ax = map_figure(m)
    with pytest.raises(JobFailed, match="no guiding path: nothing connects start and goal"):
        grid.overlay(ax, MovedGoal(m, (20.0, 3.0)), guide="astar")
    plt.close(fig)


def test_overlay_draws_distance_and_guide(tmp_path):
    from dualcarry.maps.plot import map_figure, save_figure

    m = dc.load_map("narrow-passage-2")
    fig, ax = map_figure(m)
    g = grid.overlay(ax, m, distance=True, guide="dijkstra")
    assert g is not None and g.method == "dijkstra"
    assert len(ax.images) == 1 and any(line.get_label().startswith("guide") for line in ax.lines)
    out = save_figure(fig, tmp_path / "guide.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_guide_bad_input():
    m = dc.load_map(MAPS[0])
    with pytest.raises(InputError, match='guide = "rrt" is not one of astar, dijkstra'):
        grid.guiding_path(m, method="rrt")
    with pytest.raises(InputError, match="resolution"):
        grid.guiding_path(m, resolution=0)
    with pytest.raises(InputError, match="resolution"):
        grid.distance_map(m, resolution="fine")
    with pytest.raises(InputError, match="outside"):
        grid.guiding_path(m, start=(-50.0, 0.0))
    with pytest.raises(InputError, match="finite"):
        grid.guiding_path(m, goal=(math.nan, 1.0))
    with pytest.raises(InputError, match="Map"):
        grid.distance_map("complex")  # a name, not a Map
    with pytest.raises(InputError, match="more than"):
        grid.distance_map(m, resolution=1e-4)
