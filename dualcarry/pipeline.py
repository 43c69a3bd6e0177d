"""Plan → smooth → time → export: the steps that turn a map into the files the trackers fly. This module sits above
both the planners (`dualcarry.planning`, which know nothing of trajectories; their `PlanResult` is data) and the
trajectories (`dualcarry.trajectories`: smoothing, timing and exports, which know nothing of planners).

As OMPL's SimpleSetup owns a planner and the path simplifier, `PlanSetup` owns one planning run and what is made
from it: the plan document (the path smoothed and sampled, as `dualcarry plan` writes it), its trajectory, the plan
file and the exports. `finish` is the one step from a planner's result to what is flown; `dualcarry plan`, the
sweep and the API all take it.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from ._core import PlanParams
from .errors import JobFailed
from .maps import Map
from .planfile import PlanDocument, Trajectory, save_plan
from .planning import PlanResult, plan, to_document
from .planparams import make_params
from .trajectories import export, finish_plan


def finish(result: PlanResult, *, smooth: bool = True, dt: float | None = None) -> PlanDocument:
    """The plan document `dualcarry plan` writes for ``result``: its path smoothed by shortcutting (seeded with the
    run's seed; ``smooth=False`` keeps the raw tree path), blended and sampled every ``dt`` (default the map's
    ``flight.dt``) on the run's map. A failed run gives its document without a trajectory."""
    return finish_plan(result.map, to_document(result), smooth=smooth, dt=dt)


class PlanSetup:
    """One planning problem on map ``m`` and everything made from its run.

    ``params`` (a `PlanParams`; default the documented defaults of ``fields["algorithm"]``) with ``fields`` changed
    (any `PlanParams` field: ``algorithm``, ``seed``, ``max_nodes``, ``guide``, ``step``, ...), and ``guide_path``
    ((K, 2) object-centre points replacing the grid search), as `dualcarry.plan` takes them. `solve` runs the
    planner once; `document`, `trajectory`, `save` and `export` smooth and time its path (once per ``smooth`` and
    ``dt``) and write it.
    """

    def __init__(self, m: Map, params: PlanParams | None = None, *, guide_path: Any = None, **fields: Any) -> None:
        self.map = m
        self.params = make_params(params, **fields)
        self.guide_path = guide_path
        self._result: PlanResult | None = None
        self._documents: dict[tuple[bool, float | None], PlanDocument] = {}

    @classmethod
    def of(cls, result: PlanResult) -> PlanSetup:
        """The setup of a run already made (`dualcarry.plan`'s result)."""
        setup = cls(result.map, result.parameters)
        setup._result = result
        return setup

    def solve(self) -> PlanResult:
        """Run the planner (once: later calls return the same run). A run that finds no path has
        ``success=False`` and ``reason`` naming the limit that stopped it."""
        if self._result is None:
            self._result = plan(self.map, self.params, guide_path=self.guide_path)
        return self._result

    @property
    def result(self) -> PlanResult:
        """The planner's run (`solve`)."""
        return self.solve()

    def document(self, *, smooth: bool = True, dt: float | None = None) -> PlanDocument:
        """The plan document exactly as `dualcarry plan` writes it (`finish`), computed once per (smooth, dt)."""
        key = (bool(smooth), None if dt is None else float(dt))
        if key not in self._documents:
            self._documents[key] = finish(self.solve(), smooth=smooth, dt=dt)
        return self._documents[key]

    @property
    def smoothed_path(self) -> np.ndarray:
        """The (K, 4) path after shortcutting, the one the UAVs fly; ``result.path`` is the raw tree path."""
        self._require_path()
        smoothed = self.document().smoothed_path
        return self.result.path if smoothed is None else smoothed

    def trajectory(self, *, smooth: bool = True, dt: float | None = None) -> Trajectory:
        """Both UAVs' sampled trajectories (`dualcarry.planfile.Trajectory`: ``t``, ``uav1``, ``uav2`` as
        ``x, y, z, heading``), within the map's speed and acceleration limits; see `document`."""
        self._require_path()
        traj = self.document(smooth=smooth, dt=dt).trajectory
        assert traj is not None  # a successful run is always sampled
        return traj

    def save(self, path: str | os.PathLike[str], *, smooth: bool = True, dt: float | None = None) -> Path:
        """Write the plan JSON that `dualcarry plan -o` writes (and `dualcarry export` reads); returns its path."""
        return save_plan(self.document(smooth=smooth, dt=dt), Path(path))

    def export(
        self,
        out_dir: str | os.PathLike[str] = ".",
        formats: str | Iterable[str] = "mrs",
        *,
        stem: str | None = None,
        smooth: bool = True,
        dt: float | None = None,
    ) -> list[Path]:
        """Write the trajectories as `dualcarry export` does (``formats``: mrs, csv, json, mcap, a comma list or
        ``all``) into ``out_dir`` (created when missing) as ``<stem>.*`` (default: the map's name); returns the
        files written."""
        self._require_path()
        doc = self.document(smooth=smooth, dt=dt)
        return export(doc, formats, Path(out_dir), stem or self.map.name, m=self.map)

    def _require_path(self) -> None:
        r = self.solve()
        if not r.success:
            raise JobFailed(f"no path found ({r.reason}): there is no trajectory")
