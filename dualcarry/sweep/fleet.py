"""`dualcarry analyze LOG... --table fleet.parquet`: many flight logs analysed on the sweep engine, one row each."""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._core import __version__
from .engine import EngineOptions, Outcome, run_jobs

FLEET_COLUMNS = (
    ("run", "int64"),
    ("file", "string"),
    ("success", "bool"),
    ("error", "string"),
    ("duration", "float64"),
    ("uav1_topic", "string"),
    ("uav2_topic", "string"),
    ("samples", "int64"),
    ("distance_mean", "float64"),
    ("distance_min", "float64"),
    ("distance_max", "float64"),
    ("rms_deviation", "float64"),
    ("within_limits", "float64"),
    ("left_limits", "bool"),
    ("sync_lag_mean", "float64"),
    ("sync_lag_max", "float64"),
    ("tracking_uav1_max", "float64"),
    ("tracking_uav2_max", "float64"),
    ("gripper_events", "int64"),
    ("truncated", "bool"),
    ("messages_read", "int64"),
    ("messages_lost", "int64"),
)


@dataclass(frozen=True)
class LogRun:
    index: int
    file: str
    options: tuple[tuple[str, Any], ...]


def analyze_one(run: LogRun) -> dict[str, Any]:
    """One log's row; a log that cannot be read is a row with ``error`` (the rest of the fleet goes on)."""
    from ..analysis import analyze

    row: dict[str, Any] = {"run": run.index, "file": run.file, "success": False, "error": None}
    try:
        report = analyze(run.file, **dict(run.options)).to_dict()
    except Exception as err:  # noqa: BLE001  # recorded in the row
        row["error"] = f"{type(err).__name__}: {' '.join(str(err).split())}"
        return row
    d = report["distance"]
    within = d.get("within_limits")
    sync = report.get("sync_lag") or {}
    tracking = report.get("tracking") or {}
    row.update(
        {
            "success": True,
            "duration": report["duration"],
            "uav1_topic": report["topics"]["uav1"],
            "uav2_topic": report["topics"]["uav2"],
            "samples": report["samples"]["aligned_valid"],
            "distance_mean": d.get("mean"),
            "distance_min": d.get("min"),
            "distance_max": d.get("max"),
            "rms_deviation": d.get("rms_deviation"),
            "within_limits": within,
            "left_limits": None if within is None else within < 1.0,
            "sync_lag_mean": sync.get("mean"),
            "sync_lag_max": sync.get("max"),
            "tracking_uav1_max": (tracking.get("uav1") or {}).get("max"),
            "tracking_uav2_max": (tracking.get("uav2") or {}).get("max"),
            "gripper_events": len(report["gripper_events"]),
            "truncated": report["damage"]["truncated"],
            "messages_read": report["damage"]["messages_read"],
            "messages_lost": report["damage"].get("messages_lost", 0),
        }
    )
    return row


def analyze_batch(runs: list[LogRun]) -> list[dict[str, Any]]:
    return [analyze_one(r) for r in runs]


def analyze_fleet(
    logs: list[str | os.PathLike[str]],
    table: str | os.PathLike[str],
    engine: EngineOptions | None = None,
    **options: Any,
) -> Outcome:
    """Analyses every log with the same ``options`` (those of `dualcarry.analysis.analyze`: plan, map, limits,
    ...; paths, not loaded objects) on the sweep engine and writes one row per log to ``table`` (Parquet)."""
    files = [str(Path(p).resolve()) for p in logs]
    opts = tuple(sorted((k, str(v) if isinstance(v, os.PathLike) else v) for k, v in options.items() if v is not None))
    runs = [LogRun(i, f, opts) for i, f in enumerate(files)]
    digest = hashlib.sha256(json.dumps([files, opts], default=str).encode())
    for f in files:
        try:
            st = os.stat(f)
            digest.update(f"{st.st_size}:{st.st_mtime_ns}".encode())
        except OSError:
            digest.update(b"missing")
    return run_jobs(
        runs,
        analyze_batch,
        FLEET_COLUMNS,
        Path(table),
        digest.hexdigest(),
        engine,
        batch_size=lambda todo, workers: 1,
        metadata={"dualcarry.version": __version__, "dualcarry.kind": "fleet"},
        label="logs",
    )
