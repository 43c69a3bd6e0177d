"""Sweeps: many plans and simulated flights on Dask distributed (docs/sweep.md).

    from dualcarry.sweep import EngineOptions, run_sweep
    outcome = run_sweep("sweep.yaml", "results.parquet", EngineOptions(workers=2))
    # one row per run: map, config, algorithm, seed, success, path_cost, total_time, max_distance_error, ...

Needs the ``sweep`` extra (``pip install 'dualcarry[sweep]'``: dask, distributed, pyarrow, tqdm).
"""

from __future__ import annotations

import os
from pathlib import Path

from .._core import __version__
from .engine import EngineOptions, Outcome, run_jobs
from .runs import PlanRun, auto_batch_size, columns, execute_batch, expand
from .spec import SweepSpec, load_spec, parse_spec

__all__ = [
    "EngineOptions",
    "Outcome",
    "PlanRun",
    "SweepSpec",
    "expand",
    "load_spec",
    "parse_spec",
    "run_sweep",
]


def run_sweep(
    spec: SweepSpec | str | os.PathLike[str],
    output: str | os.PathLike[str] = "results.parquet",
    options: EngineOptions | None = None,
) -> Outcome:
    """Runs the sweep (a file or a checked `SweepSpec`) and writes one Parquet row per run to ``output``, in run
    order; finished runs of an interrupted run of the same sweep into the same ``output`` are not run again."""
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    runs = expand(spec)
    options = options or EngineOptions()
    if options.batch_size is None and spec.batch_size is not None:
        options.batch_size = spec.batch_size
    simulate = spec.simulate is not None
    return run_jobs(
        runs,
        execute_batch,
        columns(spec),
        Path(output),
        spec.fingerprint,
        options,
        batch_size=lambda todo, workers: auto_batch_size(todo, workers, simulate),
        metadata={"dualcarry.version": __version__, "dualcarry.sweep": spec.name, "dualcarry.kind": "sweep"},
    )
