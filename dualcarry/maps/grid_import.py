"""`dualcarry map import`: a map file (SPEC §1) around a map_server occupancy grid."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import InputError
from ..fileio import atomic_write, check_output
from .loader import parse_map
from .model import Formation, Map, Pose
from .occupancy import UNKNOWN_POLICIES
from .yamlnodes import MapError


def _number(value: float) -> str:
    return repr(float(value))


def map_text(
    grid_yaml: Path,
    output: Path,
    *,
    name: str,
    formation: Formation,
    start: Pose,
    goal: Pose,
    unknown: str = "obstacle",
) -> str:
    """The YAML of a map whose obstacles come from ``grid_yaml`` (written relative to ``output``'s folder)."""
    if unknown not in UNKNOWN_POLICIES:
        raise InputError(f"--unknown must be one of {', '.join(UNKNOWN_POLICIES)}, not {unknown!r}")
    # Relative to the map file when the grid lies in its folder (the pair moves together), else absolute.
    grid, folder = grid_yaml.resolve(), output.resolve().parent
    reference = Path(os.path.relpath(grid, folder)).as_posix() if grid.is_relative_to(folder) else grid.as_posix()
    occupancy = f"{{file: '{reference}', unknown: free}}" if unknown == "free" else f"'{reference}'"
    f = formation

    def pose(p: Pose) -> str:
        return f"{{x: {_number(p.x)}, y: {_number(p.y)}, yaw_deg: {_number(p.yaw_deg)}}}"

    return (
        f"# Written by `dualcarry map import` from {grid_yaml.name} (a nav2 map_server occupancy grid).\n"
        f"name: {name}\n"
        f"occupancy: {occupancy}\n"
        "formation:\n"
        f"  ideal_distance: {_number(f.ideal_distance)}\n"
        f"  min_distance: {_number(f.min_distance)}\n"
        f"  max_distance: {_number(f.max_distance)}\n"
        f"  uav_radius: {_number(f.uav_radius)}\n"
        f"  object_width: {_number(f.object_width)}\n"
        f"start: {pose(start)}\n"
        f"goal: {pose(goal)}\n"
    )


def import_grid(
    grid_yaml: str | Path,
    output: str | Path,
    *,
    formation: Formation,
    start: Pose,
    goal: Pose,
    name: str | None = None,
    unknown: str = "obstacle",
) -> Map:
    """Write a map file at ``output`` that takes its obstacles from the map_server YAML ``grid_yaml``, after
    checking it as `load_map` would (the grid, the formation, start and goal feasible); returns the map.
    Nothing is written when a check fails (`MapError`, exit status 2)."""
    grid_yaml, output = Path(grid_yaml), Path(output)
    check_output(output, "map")
    if not grid_yaml.is_file():
        raise MapError(f"{grid_yaml}: occupancy grid YAML does not exist")
    chosen = name if name is not None else grid_yaml.stem
    if not chosen.strip() or any(c in chosen for c in ":#{}[],&*!|>'\"%@`\n"):
        raise InputError(f"--name {chosen!r}: use a plain name (letters, digits, '-', '_', '.', spaces)")
    text = map_text(grid_yaml, output, name=chosen, formation=formation, start=start, goal=goal, unknown=unknown)
    m = parse_map(text, source=f"{output} (not written)", file=output)
    with atomic_write(output, "w", encoding="utf-8") as handle:
        handle.write(text)
    return m
