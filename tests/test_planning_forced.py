"""Issue #21: T-RRT-Path against RRT-Path where the map forces the pair off its ideal distance.

Generated forced maps (`dualcarry.maps.generate.FORCED_KINDS`, seed 0 of every kind: the tuning range, never the
held-out seeds ≥ 1000), planner seeds 1..5 (a fixed range). Every path is judged by the independent checker
(tests/reference_geometry.py), the deformation over the motions by the exact distance range of each straight
edge. On these maps the transition test has something to do: T-RRT-Path's median cost integrated along the path
must be below RRT-Path's and its median max |d − l| no larger, on every map.
"""

import statistics

import numpy as np
import pytest
from reference_geometry import Geometry

import dualcarry as dc
from dualcarry import _core
from dualcarry.maps.generate import FORCED_KINDS, generated_map

PLANNER_SEEDS = range(1, 6)


def _figures(m: dc.Map, geometry: Geometry, algorithm: str) -> tuple[int, list[float], list[float]]:
    ok, deviations, costs = 0, [], []
    ideal = m.formation.ideal_distance
    for seed in PLANNER_SEEDS:
        r = dc.plan(m, algorithm=algorithm, seed=seed)
        if not r.success:
            continue
        path = np.ascontiguousarray(r.path, dtype=np.float64)
        np.testing.assert_allclose(path[0], m.start_config, atol=1e-9)
        np.testing.assert_allclose(path[-1], m.goal_config, atol=1e-9)
        feasible, why = geometry.path_feasible(path)
        assert feasible, (m.name, algorithm, seed, why)
        ok += 1
        lo, hi = _core.segment_distance_range(np.ascontiguousarray(path[:-1]), np.ascontiguousarray(path[1:]))
        deviation = max(float(np.max(hi)) - ideal, ideal - float(np.min(lo)), 0.0)
        assert r.stats["max_deviation"] <= deviation + 1e-9  # the nodes' figure never exceeds the motions'
        deviations.append(deviation)
        costs.append(float(r.stats["integrated_cost"]))
    return ok, deviations, costs


@pytest.mark.parametrize("kind", FORCED_KINDS)
def test_trrt_path_deforms_and_costs_less_than_rrt_path_where_the_map_forces_it(kind: str) -> None:
    m = generated_map(kind, 0)
    geometry = Geometry.from_map(m)
    ok_t, dev_t, cost_t = _figures(m, geometry, "trrt-path")
    ok_r, dev_r, cost_r = _figures(m, geometry, "rrt-path")
    runs = len(PLANNER_SEEDS)
    assert ok_t >= runs - 1 and ok_r >= runs - 1, (kind, ok_t, ok_r)
    # The map forces a deformation: no path keeps the ideal distance.
    assert min(dev_t + dev_r) > 0.05, (kind, dev_t, dev_r)
    assert statistics.median(cost_t) < statistics.median(cost_r), (kind, cost_t, cost_r)
    assert statistics.median(dev_t) <= statistics.median(dev_r), (kind, dev_t, dev_r)
