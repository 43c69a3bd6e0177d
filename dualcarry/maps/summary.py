"""The map summaries of `dualcarry map check` and `dualcarry map list`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .model import Map


def check_report(m: Map) -> dict[str, Any]:
    """What `map check` finds: obstacles, size, free area, and whether start and goal are feasible (they are,
    or loading had failed)."""
    feasible = m.feasible([m.start_config, m.goal_config])
    xmin, ymin, xmax, ymax = m.bounds
    return {
        "file": str(m.file) if m.file is not None else None,
        "name": m.name,
        "ok": bool(feasible[0] and feasible[1]),
        "obstacles": len(m.obstacles),
        "width": xmax - xmin,
        "height": ymax - ymin,
        "free_area": m.free_area(),
        "start_feasible": bool(feasible[0]),
        "goal_feasible": bool(feasible[1]),
        "occupancy": occupancy_report(m),
    }


def occupancy_report(m: Map) -> dict[str, Any] | None:
    """An occupancy-grid map's grid: image, size, resolution, map_server's cell counts, the rectangles the world
    merged the blocked cells into, whether unknown cells are obstacles; None for polygon maps."""
    grid = getattr(m, "occupancy", None)
    if grid is None:
        return None
    return {
        "image": str(grid.params.image),
        "cols": grid.cols,
        "rows": grid.rows,
        "resolution": grid.resolution,
        "origin": list(grid.origin),
        "mode": grid.params.mode,
        "cells": grid.counts(),
        "unknown": grid.unknown,
        "rectangles": int(len(m.exact_world.cell_rectangles())),
    }


def summarize(
    m: Map, passage: dict[str, Any] | None = None, crossable: bool = True, report: dict[str, Any] | None = None
) -> str:
    """The one-line form of `check_report` (``report``, when it is at hand already), with ``passage``
    (`passage_error`'s place) the narrowest way's width; ``crossable`` False (`passage_error` found one) says
    "error" where a usable map says "ok"."""
    r = check_report(m) if report is None else report
    verdict_word = "ok" if crossable else "error"
    way = ""
    if passage is not None:
        x, y = passage["point"]
        verdict = "" if passage["passable"] else ", too narrow"
        way = (
            f", narrowest way {passage['width']:.2f} m at ({x:.2f}, {y:.2f}) "
            f"(the pair needs {passage['needed_width']:.2f} m{verdict})"
        )

    def state(ok: bool) -> str:
        return "feasible" if ok else "INFEASIBLE"

    grid = r["occupancy"]
    if grid is not None:  # an occupancy-grid map: what the grid holds, then the shapes added to it
        cells = grid["cells"]
        unknown = f", {cells['unknown']} unknown ({'free' if grid['unknown'] == 'free' else 'obstacles'})"
        graded = f", {cells['graded']} graded (obstacles)" if cells["graded"] else ""
        return (
            f"{r['file'] or r['name']}: {verdict_word}: '{r['name']}', occupancy {Path(grid['image']).name} "
            f"{grid['cols']} × {grid['rows']} cells at {grid['resolution']:g} m ({cells['occupied']} occupied"
            f"{unknown}{graded}; {grid['rectangles']} rectangles), {r['obstacles']} extra obstacles, "
            f"free area {r['free_area']:.1f} m², start {state(r['start_feasible'])}, "
            f"goal {state(r['goal_feasible'])}{way}"
        )
    return (
        f"{r['file'] or r['name']}: {verdict_word}: '{r['name']}', {r['obstacles']} obstacles, "
        f"free area {r['free_area']:.1f} m² in {r['width']:g} × {r['height']:g} m, "
        f"start {state(r['start_feasible'])}, goal {state(r['goal_feasible'])}{way}"
    )


def describe(m: Map) -> dict[str, Any]:
    """One row of `map list`: name, description, size and formation."""
    xmin, ymin, xmax, ymax = m.bounds
    f = m.formation
    return {
        "name": m.name,
        "description": m.description,
        "width": xmax - xmin,
        "height": ymax - ymin,
        "obstacles": len(m.obstacles),
        "formation": {
            "ideal_distance": f.ideal_distance,
            "min_distance": f.min_distance,
            "max_distance": f.max_distance,
            "uav_radius": f.uav_radius,
            "object_width": f.object_width,
        },
        "file": str(m.file) if m.file is not None else None,
    }
