"""Issue #21: T-RRT (unguided) closes up through the corners of generated forced-deformation maps.

Seed 0 of every forced kind (`dualcarry.maps.generate.FORCED_KINDS`: the tuning range, never the held-out seeds
≥ 1000), planner seeds 1..2 (a fixed range), default parameters but for the tightening rounds and the squeeze
relaxation after the first path (off, for time: they lower the deformation of a path found, they never decide
success); every path judged by the independent checker (tests/reference_geometry.py). Before T-RRT's narrow-place
samples and local transition test it failed on the hairpin and the elbow of these maps (docs/planning.md,
"Forced deformation: the T-RRT planners").
"""

import numpy as np
import pytest
from reference_geometry import Geometry

import dualcarry as dc
from dualcarry import _core
from dualcarry.maps.generate import FORCED_KINDS, generated_map

PLANNER_SEEDS = range(1, 3)


@pytest.mark.parametrize("kind", FORCED_KINDS)
def test_trrt_passes_every_forced_kind(kind: str) -> None:
    m = generated_map(kind, 0)
    geometry = Geometry.from_map(m)
    ideal = m.formation.ideal_distance
    for seed in PLANNER_SEEDS:
        r = dc.plan(m, algorithm="trrt", seed=seed, tighten_rounds=0, relax_sweeps=0)
        assert r.success, (kind, seed, r.stats["stop"])
        path = np.ascontiguousarray(r.path, dtype=np.float64)
        np.testing.assert_allclose(path[0], m.start_config, atol=1e-9)
        np.testing.assert_allclose(path[-1], m.goal_config, atol=1e-9)
        feasible, why = geometry.path_feasible(path)
        assert feasible, (kind, seed, why)
        # The map forces a deformation: the path closes up somewhere along its motions.
        lo, _ = _core.segment_distance_range(np.ascontiguousarray(path[:-1]), np.ascontiguousarray(path[1:]))
        assert ideal - float(np.min(lo)) > 0.05, (kind, seed)
