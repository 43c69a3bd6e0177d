"""Shared by the simulation tests: one real T-RRT-Path plan through narrow-passage-1 (two orientation changes),
made once per test session."""

from __future__ import annotations

import functools
from pathlib import Path

from conftest import MAPS

import dualcarry as dc
from dualcarry.pipeline import finish
from dualcarry.planfile import PlanDocument, save_plan

NP1 = MAPS / "narrow-passage-1.yaml"


@functools.cache
def np1_plan() -> tuple[object, PlanDocument]:
    m = dc.load_map(NP1)
    result = dc.plan(m, algorithm="trrt-path", seed=1)
    assert result.success, result.reason
    return m, finish(result)


def np1_plan_file(folder: Path) -> Path:
    m, doc = np1_plan()
    return save_plan(doc, folder / "np1.plan.json")
