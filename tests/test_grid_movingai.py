"""A* through the Python API on the Moving AI benchmark maps, against their stored optimal lengths."""

import os
from pathlib import Path

import numpy as np
import pytest

from dualcarry import grid


def movingai_dir() -> Path:
    env = os.environ.get("DUALCARRY_MOVINGAI")
    if env:
        return Path(env)
    for anc in Path(__file__).resolve().parents:
        cand = anc / "shared" / "movingai"
        if cand.is_dir():
            return cand
    raise RuntimeError("no shared/movingai folder above the checkout; set DUALCARRY_MOVINGAI")


def load(name):
    base = movingai_dir()
    lines = (base / f"{name}.map").read_text().splitlines()
    rows = [ln for ln in lines[lines.index("map") + 1:] if ln]
    free = np.array([[ch in ".GS" for ch in row] for row in rows], dtype=bool)
    scen = []
    for ln in (base / f"{name}.map.scen").read_text().splitlines()[1:]:
        f = ln.split()
        scen.append(((int(f[5]), int(f[4])), (int(f[7]), int(f[6])), float(f[8])))
    return free, scen


# Every scenario of the small maps; every 25th of the maze (the Rust suite runs all 8000 of them).
@pytest.mark.parametrize("name,step", [("arena", 1), ("lak507d", 1), ("rmtst01", 1), ("maze512-32-9", 25)])
def test_astar_lengths_match_scen(name, step):
    free, scen = load(name)
    unreachable = 0
    for s, g, opt in scen[::step]:
        r = grid.astar(free, s, g)
        if opt == 0 and s != g:
            assert r is None, (s, g)
            unreachable += 1
            continue
        cells, length = r
        assert tuple(cells[0]) == s and tuple(cells[-1]) == g
        assert length == pytest.approx(opt, rel=1e-4)
    if name == "rmtst01":
        assert unreachable == 2


def test_dijkstra_agrees_with_astar_on_arena():
    free, scen = load("arena")
    for s, g, opt in scen[::8]:
        assert grid.dijkstra(free, s, g)[1] == pytest.approx(grid.astar(free, s, g)[1], abs=1e-9)
