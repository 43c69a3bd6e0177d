"""Runs a list of jobs on Dask distributed and keeps their rows in Parquet as they arrive (docs/sweep.md).

- The cluster: an embedded `LocalCluster` of worker processes that listens on 127.0.0.1 only (no dashboard), or
  a running scheduler given by address (``tcp://``, or ``tls://`` with a `distributed.Security` built from the
  user's certificates). Jobs go out in batches (`client.submit` with retries, so a batch whose worker died or
  raised runs again) and come back through `as_completed`, with a progress bar on stderr.
- The rows: each finished batch is one Parquet part file in ``.RESULTS.parts/`` beside the results, written to a
  temporary name and renamed. A sweep started again with the same fingerprint skips the runs those parts hold
  (a resume). At the end the parts are compacted in run order into the results file (atomically), so the file
  does not depend on the worker count or the order batches finished in.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import shutil
import sys
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from ..errors import InputError, JobFailed
from ..fileio import atomic_write, check_output

#: Format marker of the results' Parquet metadata.
RESULTS_FORMAT = "dualcarry-sweep"
INSTALL_HINT = "pip install 'dualcarry[sweep]'"


def require_extra(*modules: str) -> None:
    """One line naming the extra when its libraries are missing (exit 2), instead of an ImportError."""
    import importlib.util

    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        raise InputError(f"sweeps need {', '.join(missing)} (the sweep extra): {INSTALL_HINT}")


class Job(Protocol):
    @property
    def index(self) -> int: ...


@dataclass
class EngineOptions:
    """Where and how the jobs run. ``scheduler``: None for the embedded LocalCluster, else an address
    (``tcp://host:8786``, ``tls://host:8786``); ``security``: a `distributed.Security` for ``tls://`` (None reads
    Dask's configuration); ``workers``: the LocalCluster's worker processes (default: the CPU count);
    ``batch_size``: jobs per task (None: the caller's choice); ``retries``: how often a failed task runs again."""

    scheduler: str | None = None
    workers: int | None = None
    security: Any = None
    batch_size: int | None = None
    retries: int = 3
    progress: bool = True


@dataclass
class Outcome:
    """What a run of the engine did. ``skipped``: rows already finished before (a resume); ``computed``: rows
        computed now; ``wall_time``: the whole call; ``run_time``: from the first task submitted to the last row kept
    (the cluster's start and the compaction left out); ``compute_time`` / ``compute_cpu``: the seconds the tasks
    themselves took (wall, CPU), summed."""

    output: Path
    total: int
    skipped: int
    computed: int
    workers: int
    batches: int
    wall_time: float
    run_time: float = 0.0
    compute_time: float = 0.0
    compute_cpu: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "output": str(self.output),
            "runs": self.total,
            "skipped": self.skipped,
            "computed": self.computed,
            "workers": self.workers,
            "batches": self.batches,
            "wall_time": self.wall_time,
        }


def arrow_schema(columns: Sequence[tuple[str, str]], metadata: dict[str, str] | None = None) -> Any:
    import pyarrow as pa

    types = {"int64": pa.int64(), "float64": pa.float64(), "string": pa.string(), "bool": pa.bool_()}
    return pa.schema([pa.field(name, types[kind]) for name, kind in columns], metadata=metadata)


class PartStore:
    """The part files of an unfinished sweep, beside its results file."""

    def __init__(self, output: Path, fingerprint: str, schema: Any) -> None:
        self.output = output
        self.folder = output.with_name(f".{output.name}.parts")
        self.fingerprint = fingerprint
        self.schema = schema

    @property
    def meta_file(self) -> Path:
        return self.folder / "sweep.json"

    def open(self) -> None:
        if self.folder.exists():
            try:
                meta = json.loads(self.meta_file.read_text())
            except (OSError, ValueError):
                meta = {}
            if meta.get("fingerprint") != self.fingerprint:
                raise InputError(
                    f"{self.output}: {self.folder} holds the unfinished results of another sweep (or another version "
                    "of this one): remove that folder, or choose another output file"
                )
            for stale in self.folder.glob(".*.tmp"):  # a part cut off while being written
                stale.unlink()
            return
        self.folder.mkdir(parents=True)
        with atomic_write(self.meta_file) as handle:
            json.dump({"format": RESULTS_FORMAT, "fingerprint": self.fingerprint}, handle)

    def parts(self) -> list[Path]:
        return sorted(self.folder.glob("part-*.parquet"))

    def done(self) -> set[int]:
        import pyarrow.parquet as pq

        out: set[int] = set()
        for part in self.parts():
            out.update(pq.read_table(part, columns=["run"]).column("run").to_pylist())
        return out

    def write(self, rows: list[dict[str, Any]]) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist(rows, schema=self.schema)
        first = min(r["run"] for r in rows)
        name = f"part-{first:010d}-{uuid.uuid4().hex[:8]}.parquet"
        tmp = self.folder / f".{name}.tmp"
        with open(tmp, "wb") as handle:
            pq.write_table(table, handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, self.folder / name)

    def compact(self, expected: list[int], metadata: dict[str, str]) -> None:
        """All rows in run order into the results file, then the parts go."""
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

        tables = [pq.read_table(p).cast(self.schema) for p in self.parts()]
        table = pa.concat_tables(tables) if tables else self.schema.empty_table()
        table = table.take(pc.sort_indices(table, sort_keys=[("run", "ascending")]))
        runs = table.column("run").to_pylist()
        if runs != expected:
            missing = sorted(set(expected) - set(runs))
            twice = len(runs) - len(set(runs))
            raise JobFailed(f"{self.output}: the sweep's rows are incomplete ({len(missing)} missing, {twice} twice)")
        table = table.replace_schema_metadata({**(self.schema.metadata or {}), **_encode(metadata)})
        with atomic_write(self.output, "wb") as handle:
            pq.write_table(table, handle)
        shutil.rmtree(self.folder)


def _encode(metadata: dict[str, str]) -> dict[bytes, bytes]:
    return {k.encode(): v.encode() for k, v in metadata.items()}


def results_metadata(path: Path) -> dict[str, str]:
    """The dualcarry keys of a results file's Parquet metadata (empty when it has none)."""
    import pyarrow.parquet as pq

    raw = pq.read_schema(path).metadata or {}
    return {k.decode(): v.decode() for k, v in raw.items() if k.startswith(b"dualcarry")}


def previous_complete(output: Path, fingerprint: str, total: int) -> Path | None:
    """``output`` when it holds the finished results of this very sweep."""
    if not output.is_file():
        return None
    try:
        meta = results_metadata(output)
    except Exception:  # noqa: BLE001  # not Parquet, or broken: it will be replaced
        return None
    if meta.get("dualcarry.fingerprint") == fingerprint and meta.get("dualcarry.runs") == str(total):
        return output
    return None


@contextlib.contextmanager
def connect(options: EngineOptions) -> Iterator[tuple[Any, int]]:
    """A Dask client and the number of workers behind it: the embedded LocalCluster (loopback only) or the
    given scheduler."""
    from distributed import Client, LocalCluster

    if options.scheduler:
        try:
            # the connection timeout is Dask's (distributed.comm.timeouts.connect, 30 s unless configured)
            client = Client(options.scheduler, security=options.security)
        except (OSError, TimeoutError, ValueError) as err:
            raise InputError(f"--scheduler {options.scheduler}: cannot connect: {err}") from None
        try:
            workers = len(client.scheduler_info(n_workers=-1)["workers"])
            yield client, max(workers, 1)
        finally:
            client.close()
        return
    workers = options.workers or os.cpu_count() or 1
    import multiprocessing

    import dask

    method = "spawn"
    if "forkserver" in multiprocessing.get_all_start_methods():
        # Workers forked from a server that has imported dualcarry and distributed once start in a fraction of a
        # spawned interpreter's time (which imports everything again, per worker), and fork no threads of ours.
        multiprocessing.set_forkserver_preload(["dualcarry.sweep.runs", "distributed"])
        method = "forkserver"
    # host binds the scheduler, the nannies and the workers to loopback; no dashboard for the scheduler nor the
    # workers: nothing of the embedded cluster can be reached from another machine. The start method holds for the
    # cluster's whole life: a nanny restarting a dead worker reads it then. Dask's housekeeping is made rarer: the
    # workers' statistical profiler (a thread sampling every stack 100 times a second) is off and the system
    # monitor samples every 2 s, as nobody looks at them without a dashboard; the memory monitor checks every second
    # and the event loop's tick 5 times a second. An idle cluster of 2 workers then takes 0.19 CPU seconds per 10 s
    # instead of 1.28 with Dask's defaults (0.65 with only the profiler off), time taken from runs of milliseconds.
    settings = {
        "distributed.worker.multiprocessing-method": method,
        "distributed.worker.profile.enabled": False,
        "distributed.admin.system-monitor.interval": "2s",
        "distributed.worker.memory.monitor-interval": "1s",
        "distributed.admin.tick.interval": "200ms",
    }
    with dask.config.set(settings):
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            scheduler_port=0,
            dashboard_address=None,
            worker_dashboard_address=None,
            silence_logs=logging.ERROR,
            # the sweep is parallel across runs: a run's own parallel parts (the guide grid's distance transform
            # on rayon) would only add threads competing for the same cores
            env={"RAYON_NUM_THREADS": "1"},
        )
        try:
            client = Client(cluster)
            try:
                yield client, workers
            finally:
                client.close()
        finally:
            cluster.close()


def _timed_batch(execute: Callable[[list[Any]], list[dict[str, Any]]], batch: list[Any]) -> tuple[Any, float, float]:
    wall, cpu = time.perf_counter(), time.process_time()
    rows = execute(batch)
    return rows, time.perf_counter() - wall, time.process_time() - cpu


def _batches(jobs: Sequence[Any], size: int) -> list[list[Any]]:
    return [list(jobs[i : i + size]) for i in range(0, len(jobs), size)]


def run_jobs(
    jobs: Sequence[Job],
    execute: Callable[[list[Any]], list[dict[str, Any]]],
    columns: Sequence[tuple[str, str]],
    output: str | os.PathLike[str],
    fingerprint: str,
    options: EngineOptions | None = None,
    *,
    batch_size: Callable[[int, int], int] | None = None,
    metadata: dict[str, str] | None = None,
    label: str = "runs",
) -> Outcome:
    """Runs every job not yet finished (``execute`` takes a batch, returns one row per job, each with ``run`` =
    the job's index), keeps the rows as they arrive and writes ``output`` in run order. ``batch_size(todo,
    workers)`` picks the jobs per task unless ``options.batch_size`` is given."""
    require_extra("distributed", "pyarrow", "tqdm")
    options = options or EngineOptions()
    target = check_output(output, "results")
    started = time.perf_counter()
    total = len(jobs)
    meta = {
        "dualcarry.format": RESULTS_FORMAT,
        "dualcarry.fingerprint": fingerprint,
        "dualcarry.runs": str(total),
        **(metadata or {}),
    }
    schema = arrow_schema(columns)
    if (
        previous_complete(target, fingerprint, total) is not None
        and not target.with_name(f".{target.name}.parts").exists()
    ):
        return Outcome(target, total, total, 0, 0, 0, time.perf_counter() - started)
    store = PartStore(target, fingerprint, schema)
    store.open()
    done = store.done()
    todo = [j for j in jobs if j.index not in done]
    outcome = Outcome(target, total, total - len(todo), 0, 0, 0, 0.0)
    if todo:
        _run(todo, execute, store, options, outcome, batch_size, label)
    store.compact(sorted(j.index for j in jobs), meta)
    outcome.wall_time = time.perf_counter() - started
    return outcome


def _run(
    todo: list[Any],
    execute: Callable[[list[Any]], list[dict[str, Any]]],
    store: PartStore,
    options: EngineOptions,
    outcome: Outcome,
    batch_size: Callable[[int, int], int] | None,
    label: str,
) -> None:
    from distributed import as_completed
    from tqdm import tqdm

    with connect(options) as (client, workers):
        outcome.workers = workers
        size = options.batch_size or (batch_size(len(todo), workers) if batch_size else 1)
        batches = _batches(todo, size)
        outcome.batches = len(batches)
        token = uuid.uuid4().hex[:8]
        started = time.perf_counter()
        futures = [
            client.submit(_timed_batch, execute, batch, retries=options.retries, pure=False, key=f"{label}-{token}-{i}")
            for i, batch in enumerate(batches)
        ]
        bar = tqdm(
            total=outcome.total,
            initial=outcome.skipped,
            unit=label[:-1] if label.endswith("s") else label,
            file=sys.stderr,
            disable=not options.progress or None,
            dynamic_ncols=True,
        )
        try:
            for future in as_completed(futures):
                try:
                    rows, wall, cpu = future.result()
                except Exception as err:  # noqa: BLE001  # the task failed every retry (its workers kept dying)
                    raise JobFailed(
                        f"a batch of {label} failed {options.retries + 1} times ({type(err).__name__}: {err}); the "
                        f"finished ones are kept in {store.folder}: run the same command again to resume"
                    ) from None
                store.write(rows)
                outcome.computed += len(rows)
                outcome.compute_time += wall
                outcome.compute_cpu += cpu
                bar.update(len(rows))
                future.release()
            outcome.run_time = time.perf_counter() - started
        finally:
            bar.close()
