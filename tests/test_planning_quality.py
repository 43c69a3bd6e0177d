"""Issue #10: the body expansion keeps the pair in formation, and T-RRT-Path plans maps nobody tuned on.

The generated-map test plans a fixed range of seeds (the label names the map, so a failure replays with
`generated_map(kind, seed)`); benches/quality_bench.py gives the success rate over hundreds of such maps.
"""

from __future__ import annotations

import numpy as np
import pytest

import dualcarry as dc
from dualcarry import _core
from dualcarry.maps.generate import FORCED_KINDS, KINDS, generated_map

STEP = dc.PlanParams().step


def check_path(m: dc.Map, r: dc.PlanResult, label: str) -> None:
    """Independently of the planner: ends, nodes, every edge (exact continuous check), steps and the cost."""
    path = np.asarray(r.path)
    assert r.success, f"{label}: {r.reason}"
    np.testing.assert_allclose(path[0], m.start_config, err_msg=label)
    np.testing.assert_allclose(path[-1], m.goal_config, err_msg=label)
    assert np.all(m.feasible(path)), label
    assert np.all(m.motion_feasible(path[:-1], path[1:])), f"{label}: an edge fails the continuous check"
    moves = np.maximum(np.hypot(*(path[1:, :2] - path[:-1, :2]).T), np.hypot(*(path[1:, 2:] - path[:-1, 2:]).T))
    assert moves.max() <= STEP + 1e-9, f"{label}: a UAV moved {moves.max()} m between consecutive nodes"
    d = np.hypot(path[:, 2] - path[:, 0], path[:, 3] - path[:, 1])
    cost = float(np.sum(_core.distance_cost(d, m.formation.ideal_distance)))
    assert r.stats["path_cost"] == pytest.approx(cost, rel=1e-12, abs=1e-12), label


def test_generated_maps_are_seeded_and_feasible() -> None:
    for kind in KINDS:
        a, b = generated_map(kind, 3), generated_map(kind, 3)
        assert a.name == f"{kind}-3" and a.sha256 == b.sha256
        assert generated_map(kind, 4).sha256 != a.sha256
        assert m_feasible_ends(a)
    with pytest.raises(dc.InputError, match="unknown map kind"):
        generated_map("maze", 1)


def m_feasible_ends(m: dc.Map) -> bool:
    return bool(np.all(m.feasible(np.array([m.start_config, m.goal_config]))))


#: A fixed seed range, the same at every run (the suite run twice draws the same maps and plans).
SEEDS = range(7000, 7003)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("kind", ["door", "slalom", "star", "other"])
def test_trrt_path_plans_generated_maps_feasibly(kind: str, seed: int) -> None:
    # "bend" is the stress kind (bends that force the pair to close up: 97.5-100% over 40 seeds), and the forced
    # kinds have their own tests; every other kind planned 360 of 360 maps in benches/quality_bench.py. "other"
    # takes the rest of those kinds in turn.
    others = [k for k in KINDS if k != "bend" and k not in ("door", "slalom", "star") and k not in FORCED_KINDS]
    chosen = others[seed % len(others)] if kind == "other" else kind
    m = generated_map(chosen, seed)
    r = dc.plan(m, algorithm="trrt-path", seed=seed % 1000, max_nodes=10_000)
    check_path(m, r, f"generated_map({chosen!r}, {seed}), plan seed {seed % 1000}")


@pytest.mark.parametrize("algorithm", ["rrt", "rrt-path", "trrt", "trrt-path"])
def test_free_space_is_crossed_at_the_ideal_distance(algorithm: str) -> None:
    """Without obstacles nothing forces a deviation: every node of the path is at d = l (to rounding)."""
    m = dc.load_map("without-obstacles")
    r = dc.plan(m, algorithm=algorithm, seed=3)
    check_path(m, r, algorithm)
    path = np.asarray(r.path)
    d = np.hypot(path[:, 2] - path[:, 0], path[:, 3] - path[:, 1])
    assert np.abs(d - m.formation.ideal_distance).max() < 1e-9
    assert r.stats["path_cost"] < 1e-20


def test_shipped_paths_keep_one_step_per_uav_and_their_cost() -> None:
    for name in ("narrow-passage-2", "two-corners"):
        m = dc.load_map(name)
        for algorithm in ("rrt-path", "trrt-path"):
            check_path(m, dc.plan(m, algorithm=algorithm, seed=5), f"{name} {algorithm}")


def test_where_the_map_forces_a_squeeze_trrt_path_deviates_less_than_rrt_path() -> None:
    """Bends too tight for the pair at its ideal distance: both planners must close up somewhere; the transition
    test keeps T-RRT-Path's deviations smaller (median over seeds, fixed maps)."""
    costs: dict[str, list[float]] = {"rrt-path": [], "trrt-path": []}
    for seed in range(6):
        m = generated_map("bend", 500 + seed)
        for algorithm in costs:
            r = dc.plan(m, algorithm=algorithm, seed=seed)
            check_path(m, r, f"bend-{500 + seed} {algorithm}")
            costs[algorithm].append(r.stats["path_cost"])
    assert max(costs["rrt-path"]) > 1, "no map forced a deviation: the test shows nothing"
    assert np.median(costs["trrt-path"]) * 10 < np.median(costs["rrt-path"]), costs
