"""The independent checker (tests/reference_geometry.py) against the core's world: the same verdict on thousands
of random configurations, straight motions and body motions (fixed seeds), and touching cases found by both."""

from __future__ import annotations

import numpy as np
import pytest
from reference_geometry import Geometry, body_to_config

import dualcarry as dc
from dualcarry.maps.generate import generated_map
from dualcarry.maps.loader import parse_map


def _random_configs(m: dc.Map, rng: np.random.Generator, n: int) -> np.ndarray:
    x0, y0, x1, y1 = m.bounds
    f = m.formation
    # Centres inside the free region (a corridor map's box is mostly outside it), and a tenth anywhere.
    c = rng.uniform([x0, y0], [x1, y1], (20 * n, 2))
    inside = c[m.clearance(c) > 0]
    c = np.vstack([inside[: n - n // 10], c[: n // 10]])[:n]
    th = rng.uniform(0, 2 * np.pi, n)
    d = rng.uniform(f.min_distance - 0.1, f.max_distance + 0.1, n)
    half = np.stack([np.cos(th), np.sin(th)], axis=1) * d[:, None] / 2
    return np.hstack([c - half, c + half])


MAPS = [("forest", None), ("two-corners", None), ("narrow-passage-2", None), ("acute", 3), ("zigzag", 4)]


@pytest.mark.parametrize(("name", "seed"), MAPS)
def test_configurations_motions_and_body_motions_agree_with_the_core(name: str, seed: int | None) -> None:
    m = dc.load_map(name) if seed is None else generated_map(name, seed)
    g = Geometry.from_map(m)
    rng = np.random.default_rng(2112)
    q = _random_configs(m, rng, 4000)
    core = m.feasible(q)
    mine = g.feasible(q)
    assert 0.05 * len(q) < core.sum() < 0.95 * len(q), "the sample exercises both verdicts"
    assert np.array_equal(mine, core), f"{name}: configurations {np.flatnonzero(mine != core)[:5]}"

    a = q[core][:1500]
    b = a + rng.normal(0.0, 0.3, a.shape)
    core_m = m.motion_feasible(a, b)
    assert 0.05 * len(a) < core_m.sum() < 0.95 * len(a)
    assert np.array_equal(g.motion_feasible(a, b), core_m), f"{name}: straight motions"

    body_a = np.column_stack(
        [
            (a[:, :2] + a[:, 2:]) / 2,
            np.arctan2(a[:, 3] - a[:, 1], a[:, 2] - a[:, 0]),
            np.hypot(*(a[:, 2:] - a[:, :2]).T),
        ]
    )
    body_b = body_a + rng.normal(0.0, [0.3, 0.3, 0.2, 0.1], body_a.shape)
    core_b = m.body_motion_feasible(body_a, (body_a + body_b) / 2, body_b)
    assert 0.05 * len(a) < core_b.sum() < 0.95 * len(a)
    assert np.array_equal(g.body_motion_feasible(body_a, body_b), core_b), f"{name}: body motions"


def test_pair_clearance_and_distance_range_are_exact() -> None:
    m = dc.load_map("narrow-passage-1")
    g = Geometry.from_map(m)
    rng = np.random.default_rng(7)
    q = _random_configs(m, rng, 3000)
    ok = m.feasible(q)
    np.testing.assert_allclose(g.pair_clearance(q[ok]), m.pair_distance(q[ok]), atol=1e-9)
    a, b = q[:500], q[500:1000]
    lo, hi = g.segment_distance_range(a, b)
    core_lo, core_hi = dc._core.segment_distance_range(np.ascontiguousarray(a), np.ascontiguousarray(b))
    np.testing.assert_allclose(lo, core_lo, atol=1e-12)
    np.testing.assert_allclose(hi, core_hi, atol=1e-12)
    t = np.linspace(0, 1, 2001)
    path = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]
    sampled = np.hypot(path[..., 2] - path[..., 0], path[..., 3] - path[..., 1])
    assert np.all(lo <= sampled.min(axis=1) + 1e-12) and np.all(hi >= sampled.max(axis=1) - 1e-12)


TOUCH_MAP = """name: touch
border: [[0, 0], [20, 0], [20, 8], [0, 8]]
obstacles:
  - circle: {{center: [10, {cy}], radius: 0.5}}
  - circle: {{center: [4, 6.75], radius: 0.5}}
formation: {{ideal_distance: 4, min_distance: 3, max_distance: 5, uav_radius: 0.5, object_width: 0.5}}
start: {{x: 4, y: 2, yaw_deg: 0}}
goal: {{x: 15, y: 2, yaw_deg: 0}}
"""


GRAZE_STEPS = 20_000


@pytest.mark.parametrize("gap", [0.0, 1e-6])
def test_touching_is_a_collision_for_both_and_a_hair_more_is_not(gap: float) -> None:
    """Dyadic coordinates, so "touching" is exact: a disc tangent to the border, the object's edge tangent to a
    pole (configurations), and a pair whose discs graze a pole in the middle of a straight and of a body motion.
    Both checkers refuse them all when they touch and accept them all 1e-6 m apart. The reference's conservative
    advancement creeps toward a grazing contact in ever smaller steps and refuses a motion it cannot clear within
    its step budget: 1e-6 m apart its 10 m motions clear in 8 893 steps, so a budget of 20 000 (instead of the
    default 100 000, minutes of numpy calls) still tells the two cases apart."""
    m = parse_map(TOUCH_MAP.format(cy=3.0 + gap), source="touch")
    g = Geometry.from_map(m)
    configs = np.array(
        [
            [2.0, 0.5 + gap, 6.0, 0.5 + gap],  # disc tangent to the bottom wall
            [2.0, 6.0 - gap, 6.0, 6.0 - gap],  # object's top edge at 6.25 under the pole's bottom at 6.25
        ]
    )
    expected = gap > 0
    assert list(m.feasible(configs)) == [expected] * 2
    assert list(g.feasible(configs)) == [expected] * 2
    # Discs at y = 2 pass under the pole at (10, 3 + gap): each touches it at x = 10, halfway.
    a, b = np.array([[3.0, 2.0, 7.0, 2.0]]), np.array([[13.0, 2.0, 17.0, 2.0]])
    assert bool(m.motion_feasible(a, b)[0]) is expected
    assert bool(g.motion_feasible(a, b, max_steps=GRAZE_STEPS)[0]) is expected
    body_a, body_b = np.array([[5.0, 2.0, 0.0, 4.0]]), np.array([[15.0, 2.0, 0.0, 4.0]])
    assert bool(m.body_motion_feasible(body_a, (body_a + body_b) / 2, body_b)[0]) is expected
    assert bool(g.body_motion_feasible(body_a, body_b, max_steps=GRAZE_STEPS)[0]) is expected
    np.testing.assert_allclose(body_to_config(body_a), a)


def test_a_motion_through_an_obstacle_between_feasible_ends_is_refused() -> None:
    """Both ends clear, the middle inside a pole: the continuous check must see it (a node check would not)."""
    m = parse_map(TOUCH_MAP.format(cy=2.0), source="touch")
    g = Geometry.from_map(m)
    a, b = np.array([[1.0, 5.0, 5.0, 5.0]]), np.array([[1.0, 0.6, 5.0, 0.6]])
    assert g.feasible(np.vstack([a, b])).all() and m.feasible(np.vstack([a, b])).all()
    a2, b2 = np.array([[3.0, 2.0, 7.0, 2.0]]), np.array([[13.0, 2.0, 17.0, 2.0]])
    assert not g.motion_feasible(a2, b2)[0] and not m.motion_feasible(a2, b2)[0]
