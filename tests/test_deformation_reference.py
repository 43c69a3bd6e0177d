"""Every forced map forces a deformation and can be passed (issue #21), on the lattice of
benches/deformation_reference.py: on seed 0 of each forced kind, the optimistic lattice (rounding
in the pair's favour) cannot connect start and goal at the ideal distance (so the lower bound is > 0), and the
inflated lattice connects them closed up to 5 cm above the minimum distance with a path that the world's exact
motion check and the independent checker both pass."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from reference_geometry import Geometry

import dualcarry as dc
from dualcarry.maps.generate import FORCED_KINDS, generated_map

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benches"))
import deformation_reference as dref  # noqa: E402

SEEDS = range(1)  # the fixed range: seed 0 of every forced kind (a minute of CPU each; the bench covers more)


def _forces_and_passes(m: dc.Map) -> None:
    geometry = Geometry.from_map(m)
    lattice = dref.Lattice(m, geometry, dref.DEFAULT_XY, dref.DEFAULT_THETA_DEG)
    f = m.formation
    assert not lattice.search(f.ideal_distance, False).passes, f"{m.name}: the ideal distance passes"
    closed = f.min_distance + 0.05
    assert lattice.search(closed, True).passes, f"{m.name}: no feasible lattice path at d = {closed}"
    path = dref.full_path(m, lattice, closed)
    assert np.allclose(path[0], m.start_config) and np.allclose(path[-1], m.goal_config)
    assert np.all(m.feasible(path)) and np.all(m.motion_feasible(path[:-1], path[1:])), m.name
    ok, why = geometry.path_feasible(path)
    assert ok, f"{m.name}: {why}"


@pytest.mark.parametrize("kind", FORCED_KINDS)
@pytest.mark.parametrize("seed", SEEDS)
def test_generated_forced_maps_force_and_pass(kind: str, seed: int) -> None:
    _forces_and_passes(generated_map(kind, seed))
