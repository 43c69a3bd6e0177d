"""The four planners (issue #4): determinism across processes, the independent check of every returned path,
success over 50 seeds on every shipped map, the thesis's cost result, and the planning API's bad input."""

import hashlib
import subprocess
import sys

import numpy as np
import pytest
from conftest import MAPS, ROOT

import dualcarry as dc

ALGORITHMS = ("rrt", "rrt-path", "trrt", "trrt-path")
THESIS_MAPS = ("without-obstacles", "narrow-passage-1", "narrow-passage-2", "two-corners")
SEEDS = range(1, 51)


def check_path(m, result):
    """Independent of the planner: ends, every node and every edge through the collision world, distances."""
    assert result.success, result.reason
    path = result.path
    assert path.ndim == 2 and path.shape[1] == 4 and len(path) >= 2
    np.testing.assert_array_equal(path[0], m.start_config)
    np.testing.assert_array_equal(path[-1], m.goal_config)
    assert m.feasible(path).all()
    assert m.motion_feasible(path[:-1], path[1:]).all()
    d = np.hypot(path[:, 2] - path[:, 0], path[:, 3] - path[:, 1])
    f = m.formation
    assert (d >= f.min_distance).all() and (d <= f.max_distance).all()
    steps = np.maximum(np.hypot(*(path[1:, :2] - path[:-1, :2]).T), np.hypot(*(path[1:, 2:] - path[:-1, 2:]).T))
    p = result.parameters
    assert steps.max() <= max(p.step, p.goal_tolerance) + 1e-9
    cost = float(np.sum(((d - f.ideal_distance) * 10.0) ** 4))
    assert result.stats["path_cost"] == pytest.approx(cost, rel=1e-9)
    assert result.stats["path_nodes"] == len(path)


@pytest.fixture(scope="module")
def maps():
    return {p.stem: dc.load_map(p) for p in sorted(MAPS.glob("*.yaml"))}


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_each_planner_returns_a_checked_path(maps, algorithm):
    for name in ("without-obstacles", "two-corners"):
        m = maps[name]
        r = dc.plan(m, algorithm=algorithm, seed=3)
        check_path(m, r)
        nodes, parents = r.tree
        assert len(nodes) == r.stats["tree_nodes"] and parents[0] == -1
        # Every tree edge, too.
        assert m.motion_feasible(nodes[parents[1:]], nodes[1:]).all()
        assert (r.guide_path is not None) == algorithm.endswith("-path")
        for key in (
            "prepare_time",
            "total_time",
            "tree_nodes",
            "path_nodes",
            "path_cost",
            "iterations",
            "rejected_samples",
            "seed",
        ):
            assert key in r.stats


def test_guided_planners_succeed_on_every_map_and_trrt_path_is_cheaper(maps):
    """Issue #4: RRT-Path and T-RRT-Path reach the goal for >= 95% of 50 seeds on every shipped map within
    10 000 nodes, with T-RRT-Path's median tree at most 2x RRT-Path's. Every returned path passes the
    independent check. Issue #10: on the thesis maps T-RRT-Path's median path cost is at most half the thesis's
    and no more than RRT-Path's (the body expansion keeps both at the ideal distance wherever the map allows, so
    the old ">= 10x below RRT-Path's" compares two costs at rounding level, 1e-53)."""
    from dualcarry.planning.bench import THESIS_TABLE

    report = []
    for name, m in maps.items():
        med = {}
        for algorithm in ("rrt-path", "trrt-path"):
            results = [dc.plan(m, algorithm=algorithm, seed=s) for s in SEEDS]
            ok = [r for r in results if r.success]
            for r in ok:
                check_path(m, r)
            rate = len(ok) / len(results)
            assert rate >= 0.95, (name, algorithm, rate, {r.reason for r in results if not r.success})
            med[algorithm] = (
                np.median([r.stats["path_cost"] for r in ok]),
                np.median([r.stats["tree_nodes"] for r in results]),
            )
        report.append((name, med))
        if name in THESIS_MAPS:
            (c_rrt, n_rrt), (c_trrt, n_trrt) = med["rrt-path"], med["trrt-path"]
            assert c_trrt <= 0.5 * THESIS_TABLE["trrt-path"][name][4], (name, c_trrt)
            assert c_trrt <= max(c_rrt, 1e-12), (name, c_rrt, c_trrt)
            assert n_trrt <= 2 * n_rrt, (name, n_rrt, n_trrt)


SNIPPET = """
import hashlib, sys
import dualcarry as dc
m = dc.load_map(sys.argv[1])
r = dc.plan(m, algorithm=sys.argv[2], seed=int(sys.argv[3]))
print(hashlib.sha256(r.path.tobytes()).hexdigest(), len(r.path), r.stats["iterations"])
"""


@pytest.mark.parametrize("algorithm", ["rrt", "trrt-path"])
def test_same_seed_same_path_bytes_in_separate_processes(algorithm):
    path = MAPS / "narrow-passage-2.yaml"
    runs = [
        subprocess.run(
            [sys.executable, "-c", SNIPPET, str(path), algorithm, "7"], capture_output=True, text=True, check=True
        ).stdout
        for _ in range(2)
    ]
    assert runs[0] == runs[1] and runs[0].strip()
    m = dc.load_map(path)
    here = dc.plan(m, algorithm=algorithm, seed=7)
    assert hashlib.sha256(here.path.tobytes()).hexdigest() == runs[0].split()[0]
    other = dc.plan(m, algorithm=algorithm, seed=8)
    assert not np.array_equal(other.path, here.path)


def test_jaillet_transition_test_and_explicit_guide(maps):
    m = maps["narrow-passage-1"]
    r = dc.plan(m, algorithm="trrt-path", seed=2, transition="jaillet")
    check_path(m, r)
    assert r.parameters.transition == "jaillet" and r.parameters.transition == dc.TransitionKind.JAILLET
    guide = np.array([[6.0, 10.0], [15.0, 10.0], [25.0, 10.0], [34.0, 10.0]])
    r = dc.plan(m, algorithm="rrt-path", seed=2, guide_path=guide)
    check_path(m, r)
    np.testing.assert_array_equal(r.guide_path, guide)
    # no guide search, only the passage check every run without one makes (on the guide's grid: wide at once)
    assert 0.0 < r.stats["prepare_time"] < r.stats["total_time"] and "guide_length" not in r.stats


def test_limits_stop_a_run_and_say_which(maps):
    m = maps["narrow-passage-2"]
    r = dc.plan(m, algorithm="rrt", seed=1, max_nodes=20)
    assert not r.success and r.reason == "node limit (20 nodes)"
    assert r.path.shape == (0, 4) and r.stats["tree_nodes"] == 20 and r.stats["path_cost"] is None
    r = dc.plan(m, algorithm="trrt-path", seed=1, max_iterations=30)
    assert not r.success and r.reason == "iteration limit (30 iterations)"
    assert r.stats["iterations"] == 30


def test_trrt_path_turns_the_pair_before_a_one_metre_gap():
    """benches/peer/gap-1m-turn.yaml: the pair starts and ends across a 1 m gap it can only pass in line.
    The guiding index waits until the pair is turned along the guide (guide_yaw_tolerance); without that, with
    the expansion before issue #10, it ran into the gap while the tree was still crosswise and T-RRT-Path solved
    16 of 50 seeds. The body expansion turns the pair toward the samples' heading as it goes, and solves it
    without the yaw condition too (10 of 10), so the map no longer tells the two apart; the ends, the success
    rate and the independent path check remain."""
    m = dc.load_map(ROOT / "benches" / "peer" / "gap-1m-turn.yaml")
    results = [dc.plan(m, algorithm="trrt-path", guide="dijkstra", seed=s) for s in range(1, 31)]
    ok = [r for r in results if r.success]
    for r in ok:
        check_path(m, r)
    assert len(ok) >= 29, {r.reason for r in results if not r.success}


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"algorithm": "prm"}, 'algorithm = "prm" is not one of rrt, rrt-path, trrt, trrt-path'),
        ({"guide": "bfs"}, 'guide = "bfs" is not one of astar, dijkstra'),
        ({"step": -1.0}, "step = -1 is out of range: allowed (0, inf)"),
        ({"step": True}, "step must be float, not bool"),
        ({"max_nodes": 2.5}, "max_nodes must be int, not float"),
        ({"goal_bias": 1.5}, "goal_bias = 1.5 is out of range: allowed [0, 1)"),
        ({"guide_yaw_tolerance": float("nan")}, "guide_yaw_tolerance = NaN is out of range"),
        ({"transition": "metropolis"}, 'transition = "metropolis" is not one of thesis, jaillet'),
        ({"colour": "red"}, 'unknown planner parameter "colour"'),
        ({"seed": -3}, "seed = -3 is out of range"),
        ({"guide_path": np.zeros((3, 3))}, "guide_path must have shape"),
        ({"max_nodes": 1}, "max_nodes = 1 is out of range: allowed [2, 2147483647]"),
        ({"params": {"step": 0.2}}, "params must be a dualcarry.PlanParams, not dict"),
    ],
)
def test_bad_planner_input_is_an_input_error(maps, kwargs, fragment):
    with pytest.raises(dc.InputError, match=None) as info:
        dc.plan(maps["without-obstacles"], **kwargs)
    assert fragment in str(info.value)


def test_document_round_trip(maps, tmp_path):
    from dualcarry.planfile import load_plan, save_plan
    from dualcarry.planning import to_document

    m = maps["forest"]
    r = dc.plan(m, seed=4)
    doc = load_plan(save_plan(to_document(r), tmp_path / "p.json"))
    np.testing.assert_array_equal(doc.path, r.path)
    np.testing.assert_array_equal(doc.guide_path, r.guide_path)
    assert doc.map_sha256 == m.sha256 and doc.algorithm == "trrt-path" and doc.seed == 4 and doc.guide == "dijkstra"
    assert doc.stats == r.stats and doc.parameters == r.parameters and doc.dualcarry_version == dc.__version__
