"""Issue #21's forced-deformation kinds in the map generator: appended without changing the older kinds' maps,
seeded, feasible at both ends, and the corner rule they are drawn by. That every such map forces a deformation
and can be passed is checked on the lattice of benches/deformation_reference.py
(tests/test_deformation_reference.py)."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

from dualcarry.maps.generate import (
    FORCE_MARGIN,
    FORCED_FORMATIONS,
    FORCED_KINDS,
    KINDS,
    PASS_MARGIN,
    corner_pass_length,
    corner_width,
    generated_map,
)

# sha256 over the sha256 of generated_map(kind, seed) for the ten older kinds and seeds 0..7, as main at
# 3b1705c made them (before the forced kinds): the rng is seeded with KINDS.index(kind), so appending must
# leave them byte-identical.
OLDER_KINDS_DIGEST = "09ee66283aea4e36891cb4229865ebb4766e9be68a6115fa8ebd9008e1ad8434"
OLDER_KINDS = ("corridor", "bend", "narrow", "gaps", "forest", "rooms", "door", "slalom", "star", "clutter")


def test_older_kinds_are_byte_identical() -> None:
    assert KINDS[: len(OLDER_KINDS)] == OLDER_KINDS
    digest = hashlib.sha256()
    for kind in OLDER_KINDS:
        for seed in range(8):
            digest.update(generated_map(kind, seed).sha256.encode())
    assert digest.hexdigest() == OLDER_KINDS_DIGEST


# The same over the forced kinds' seeds 0..9: planners are tuned on these maps, so a change of the generator
# that changes them must say so (update the digest in the same commit). Issue #23: each map's text gained
# `flight: {clearance_margin: 0}` (sized at the pair's limit, no room for a margin); the geometry is unchanged.
FORCED_KINDS_DIGEST = "9a0d52def113ad03da8943f854a3b0e196ddd2197b4e6c8a6cd8ed397159607f"


def test_forced_maps_are_the_documented_ones() -> None:
    digest = hashlib.sha256()
    for kind in FORCED_KINDS:
        for seed in range(10):
            digest.update(generated_map(kind, seed).sha256.encode())
    assert digest.hexdigest() == FORCED_KINDS_DIGEST


def test_forced_kinds_are_the_last_kinds() -> None:
    assert FORCED_KINDS == ("acute", "hairpin", "zigzag", "elbow")
    assert KINDS[-len(FORCED_KINDS) :] == FORCED_KINDS


@pytest.mark.parametrize("kind", FORCED_KINDS)
def test_forced_maps_are_seeded_with_feasible_ends_at_the_ideal_distance(kind: str) -> None:
    formations = set()
    for seed in range(30):
        m = generated_map(kind, seed)
        assert m.sha256 == generated_map(kind, seed).sha256, f"{kind}-{seed}"
        ends = np.array([m.start_config, m.goal_config])
        assert np.all(m.feasible(ends)), f"{kind}-{seed}"
        f = m.formation
        formations.add((f.ideal_distance, f.min_distance, f.max_distance, f.uav_radius, f.object_width))
        assert not m.obstacles, f"{kind}-{seed}: the border is the free region's outline"
    assert formations == set(FORCED_FORMATIONS), f"{kind}: every formation is drawn in 30 seeds"
    assert generated_map(kind, 1).sha256 != generated_map(kind, 2).sha256


@pytest.mark.parametrize("turn", [90.0, 100.0, 120.0, 140.0, 160.0])
@pytest.mark.parametrize("formation", FORCED_FORMATIONS)
def test_corner_rule_is_the_shortest_chord_and_inverts(turn: float, formation: tuple[float, ...]) -> None:
    """The closed form takes the chord at ψ = φ/2; a dense scan over ψ finds no shorter chord."""
    ideal, dmin, _, r, w = formation
    for length in (dmin + PASS_MARGIN, ideal - FORCE_MARGIN):
        width = corner_width(length, turn, r, w)
        assert corner_pass_length(width, turn, r, w) == pytest.approx(length, abs=1e-12)
        phi = math.radians(turn)
        psi = np.linspace(1e-4, phi - 1e-4, 200_001)
        h = w / 2
        chords = (width - r - h * np.cos(psi)) / np.sin(psi) + (width - r - h * np.cos(phi - psi)) / np.sin(phi - psi)
        assert chords.min() >= length - 1e-9
        assert width > 2 * r  # the straight legs are passable at any distance
