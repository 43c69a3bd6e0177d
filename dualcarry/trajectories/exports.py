"""Trajectory exports, SPEC §3: ``mrs``, ``csv``, ``json`` and ``mcap``. Every file goes through `atomic_write`.

The MRS files (what the trackers fly) hold the sampled values bit for bit, in Python's shortest round-trip
representation, so a sample that grazes an obstacle stays feasible once read back. The CSV is for people and
spreadsheets: times to the precision of dt, lengths to 1 µm, headings to 1 µrad (`dualcarry.numfmt`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import rosmsgs
from ..errors import InputError
from ..fileio import atomic_write, check_output_dir
from ..maps import Circle, Map
from ..numfmt import ANGLE_DECIMALS, LENGTH_DECIMALS, fixed, step_decimals
from ..planfile import PlanDocument, Trajectory, save_plan

FORMATS = ("mrs", "csv", "json", "mcap")
#: What `dualcarry export` writes when no format is named: the files the MRS trackers fly.
DEFAULT_FORMATS = ("mrs",)
CSV_HEADER = "t,uav1_x,uav1_y,uav1_z,uav1_heading,uav2_x,uav2_y,uav2_z,uav2_heading,distance"
FRAME_ID = "map"
MCAP_TOPICS = {
    "path1": "/uav1/planned_path",
    "path2": "/uav2/planned_path",
    "pose1": "/uav1/planned_pose",
    "pose2": "/uav2/planned_pose",
    "distance": "/planned_distance",
    "map": "/map",
    "limit_min": "/distance_limits/min",
    "limit_max": "/distance_limits/max",
    "limit_ideal": "/distance_limits/ideal",
}


def _num(x: float) -> str:
    return repr(float(x))


def parse_formats(spec: str | Iterable[str]) -> list[str]:
    """``"mrs,csv"`` or a list of names (each may be a comma list; ``all`` is every format) -> validated,
    de-duplicated list in the given order, case-insensitive."""
    items = [spec] if isinstance(spec, str) else list(spec)
    out: list[str] = []
    for item in (i.strip().lower() for text in items for i in text.split(",")):
        if not item:
            continue
        if item not in (*FORMATS, "all"):
            raise InputError(f"unknown export format {item!r} (choose from {', '.join(FORMATS)}, or all)")
        for fmt in FORMATS if item == "all" else (item,):
            if fmt not in out:
                out.append(fmt)
    if not out:
        raise InputError(f"no export format given (choose from {', '.join(FORMATS)})")
    return out


def write_mrs(traj: Trajectory, out_dir: str | Path, stem: str) -> list[Path]:
    """``<stem>.uav1.txt`` and ``<stem>.uav2.txt``: ``x y z heading`` per line, no header, same line count."""
    out_dir = Path(out_dir)
    paths = []
    for name, rows in (("uav1", traj.uav1), ("uav2", traj.uav2)):
        path = out_dir / f"{stem}.{name}.txt"
        with atomic_write(path, "w", encoding="ascii", newline="\n") as handle:
            handle.writelines(" ".join(_num(v) for v in row) + "\n" for row in rows)
        paths.append(path)
    return paths


def write_csv(traj: Trajectory, path: str | Path) -> Path:
    """One row per sample: time, both UAVs' ``x, y, z, heading`` and their planned distance. Times are written
    to the precision of ``dt``, lengths to 1 µm and headings to 1 µrad (`dualcarry.numfmt`)."""
    path = Path(path)
    dist = traj.distance()
    t_dec, m_dec, a_dec = step_decimals(traj.dt), LENGTH_DECIMALS, ANGLE_DECIMALS
    per_uav = (m_dec, m_dec, m_dec, a_dec)
    with atomic_write(path, "w", encoding="ascii", newline="\n") as handle:
        handle.write(CSV_HEADER + "\n")
        for t, a, b, d in zip(traj.t, traj.uav1, traj.uav2, dist):
            fields = [fixed(t, t_dec)]
            fields += [fixed(v, k) for v, k in zip(a, per_uav)] + [fixed(v, k) for v, k in zip(b, per_uav)]
            fields.append(fixed(d, m_dec))
            handle.write(",".join(fields) + "\n")
    return path


def read_mrs(path: str | Path) -> np.ndarray:
    """Read one MRS trajectory file back as an (N, 4) array (used by tests and by ``analyze``-side tools)."""
    path = Path(path)
    rows = []
    for lineno, line in enumerate(path.read_text(encoding="ascii").splitlines(), 1):
        parts = line.split(" ")
        if len(parts) != 4:
            raise InputError(f"{path}: line {lineno}: expected 4 space-separated numbers, got {len(parts)}")
        try:
            rows.append([float(p) for p in parts])
        except ValueError:
            raise InputError(f"{path}: line {lineno}: not a number") from None
    return np.asarray(rows, dtype=np.float64).reshape(-1, 4)


POSE_STAMPED_DEF = rosmsgs.definition("geometry_msgs/PoseStamped")
PATH_DEF = rosmsgs.definition("nav_msgs/Path")
FLOAT64_DEF = rosmsgs.definition("std_msgs/Float64")
MARKER_ARRAY_DEF = rosmsgs.definition("visualization_msgs/MarkerArray")


def _stamp(t: float) -> dict[str, int]:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _pose(t: float, row: np.ndarray) -> dict[str, Any]:
    half = row[3] / 2
    return {
        "header": {"stamp": _stamp(t), "frame_id": FRAME_ID},
        "pose": {
            "position": {"x": float(row[0]), "y": float(row[1]), "z": float(row[2])},
            "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)},
        },
    }


def _marker(
    i: int,
    kind: int,
    *,
    points: Iterable[tuple[float, float, float]] = (),
    position: tuple[float, float, float] = (0.0, 0.0, 0.0),
    scale: tuple[float, float, float] = (0.05, 0.0, 0.0),
    color: tuple[float, float, float, float] = (0.1, 0.1, 0.1, 1.0),
) -> dict[str, Any]:
    return {
        "header": {"stamp": _stamp(0.0), "frame_id": FRAME_ID},
        "ns": "map",
        "id": i,
        "type": kind,
        "action": 0,
        "pose": {
            "position": dict(zip("xyz", map(float, position))),
            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
        },
        "scale": dict(zip("xyz", map(float, scale))),
        "color": dict(zip("rgba", map(float, color))),
        "lifetime": {"sec": 0, "nanosec": 0},
        "frame_locked": False,
        "points": [dict(zip("xyz", map(float, p))) for p in points],
        "colors": [],
        "text": "",
        "mesh_resource": "",
        "mesh_use_embedded_materials": False,
    }


def map_markers(m: Map, z: float) -> dict[str, Any]:
    """visualization_msgs/MarkerArray of the map: the border and polygon outlines as line strips at height
    ``z``, circles as cylinders from the ground to ``z``."""

    def ring(points: ArrayLike) -> list[tuple[float, float, float]]:
        pts = np.asarray(points, dtype=np.float64)
        return [(float(x), float(y), z) for x, y in np.vstack([pts, pts[:1]])]

    markers = [_marker(0, 4, points=ring(m.border))]
    for i, obs in enumerate(m.obstacles, 1):
        if isinstance(obs, Circle):
            c = np.asarray(obs.center, dtype=np.float64)
            d = 2 * float(obs.radius)
            markers.append(
                _marker(i, 3, position=(c[0], c[1], z / 2), scale=(d, d, max(z, 0.1)), color=(0.45, 0.45, 0.45, 1.0))
            )
        else:
            markers.append(
                _marker(i, 4, points=ring(obs.points), scale=(0.08, 0.0, 0.0), color=(0.45, 0.45, 0.45, 1.0))
            )
    return {"markers": markers}


def write_mcap(
    traj: Trajectory, path: str | Path, *, metadata: dict[str, str] | None = None, m: Map | None = None
) -> Path:
    """ROS 2 MCAP (CDR) that Foxglove shows without plugins, and ``dualcarry analyze`` can read:

    - ``/uav1/planned_path``, ``/uav2/planned_path``: nav_msgs/msg/Path, one message at t = 0 with every sample;
    - ``/uav1/planned_pose``, ``/uav2/planned_pose``: geometry_msgs/msg/PoseStamped, one per sample at its time;
    - ``/planned_distance``: std_msgs/msg/Float64, the planned UAV distance per sample (Plot panel: ``.data``);
    - ``/map`` (only with the map ``m``): visualization_msgs/msg/MarkerArray, one message at t = 0;
    - ``/distance_limits/min``, ``/max``, ``/ideal`` (only with the map ``m``): std_msgs/msg/Float64, the
      formation's distances at the first and the last instant (lines beside ``/planned_distance`` in a plot);
    - a metadata record ``dualcarry`` (dt, map, ideal and limit distances when known).
    Message log times are the sample times in nanoseconds from 0.
    """
    from mcap_ros2.writer import Writer

    path = Path(path)
    dist = traj.distance()
    with atomic_write(path, "wb") as handle:
        writer = Writer(handle)
        path_schema = writer.register_msgdef("nav_msgs/msg/Path", PATH_DEF)
        pose_schema = writer.register_msgdef("geometry_msgs/msg/PoseStamped", POSE_STAMPED_DEF)
        float_schema = writer.register_msgdef("std_msgs/msg/Float64", FLOAT64_DEF)
        if m is not None:
            markers = writer.register_msgdef("visualization_msgs/msg/MarkerArray", MARKER_ARRAY_DEF)
            z = float(traj.uav1[0, 2]) if len(traj.t) else 0.0
            writer.write_message(MCAP_TOPICS["map"], markers, map_markers(m, z), log_time=0, publish_time=0)
            f = m.formation
            end = int(round(float(traj.t[-1]) * 1e9)) if len(traj.t) else 0
            for key, value in (("min", f.min_distance), ("max", f.max_distance), ("ideal", f.ideal_distance)):
                for ns in (0, end):  # a line from the first instant to the last, beside /planned_distance
                    limit = {"data": float(value)}
                    writer.write_message(MCAP_TOPICS[f"limit_{key}"], float_schema, limit, log_time=ns, publish_time=ns)
        for key, rows in (("1", traj.uav1), ("2", traj.uav2)):
            msg = {
                "header": {"stamp": _stamp(0.0), "frame_id": FRAME_ID},
                "poses": [_pose(t, row) for t, row in zip(traj.t, rows)],
            }
            writer.write_message(MCAP_TOPICS["path" + key], path_schema, msg, log_time=0, publish_time=0)
        for i, t in enumerate(traj.t):
            ns = int(round(t * 1e9))
            writer.write_message(
                MCAP_TOPICS["pose1"], pose_schema, _pose(t, traj.uav1[i]), log_time=ns, publish_time=ns, sequence=i
            )
            writer.write_message(
                MCAP_TOPICS["pose2"], pose_schema, _pose(t, traj.uav2[i]), log_time=ns, publish_time=ns, sequence=i
            )
            writer.write_message(
                MCAP_TOPICS["distance"],
                float_schema,
                {"data": float(dist[i])},
                log_time=ns,
                publish_time=ns,
                sequence=i,
            )
        writer.add_metadata("dualcarry", {"dt": _num(traj.dt), "samples": str(len(traj.t)), **(metadata or {})})
        writer.finish()
    return path


def mcap_metadata(doc: PlanDocument | None, m: Map | None = None) -> dict[str, str]:
    """The string metadata written into the MCAP: the map and, when known, the distances that bound the plan."""
    meta: dict[str, str] = {}
    if doc is not None:
        meta.update(map_name=doc.map_name, map_sha256=doc.map_sha256, algorithm=doc.algorithm, seed=str(doc.seed))
    if m is not None:
        formation = m.formation
        meta.update(
            ideal_distance=_num(formation.ideal_distance),
            min_distance=_num(formation.min_distance),
            max_distance=_num(formation.max_distance),
        )
    return meta


def export(
    doc: PlanDocument, formats: str | Iterable[str], out_dir: str | Path, stem: str, *, m: Map | None = None
) -> list[Path]:
    """Write ``doc``'s sampled trajectory in each of ``formats`` into ``out_dir`` as ``<stem>.*``; returns the
    files written. The map ``m``, when given, adds its obstacles and the formation's ideal and limit distances
    to the MCAP."""
    formats = parse_formats(formats)
    if doc.trajectory is None:
        raise InputError("the plan holds no sampled trajectory to export")
    out_dir = Path(out_dir)
    check_output_dir(out_dir, "exports")  # a missing folder is made by the first file written into it
    written: list[Path] = []
    traj = doc.trajectory
    for fmt in formats:
        if fmt == "mrs":
            written += write_mrs(traj, out_dir, stem)
        elif fmt == "csv":
            written.append(write_csv(traj, out_dir / f"{stem}.csv"))
        elif fmt == "json":
            written.append(save_plan(doc, out_dir / f"{stem}.json"))
        else:
            written.append(write_mcap(traj, out_dir / f"{stem}.mcap", metadata=mcap_metadata(doc, m), m=m))
    return written
