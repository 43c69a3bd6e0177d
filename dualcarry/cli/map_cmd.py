"""`dualcarry map`: list the shipped maps, check and draw map files."""

from __future__ import annotations

from pathlib import Path

import click

from ..maps import load_map
from ..maps.summary import check_report, describe, summarize
from .options import MAP, check_file, choice, emit_json, json_option, output_option, say, say_wrote


@click.group("map")
def map_group() -> None:
    """List, validate and draw maps. A map is a YAML file (its keys: docs/reference.md, "Map file") or the name
    of a map shipped with dualcarry (dualcarry map list).

    \b
    Example:
      dualcarry map list
      dualcarry map check narrow-passage-1 my-hall.yaml
    """


@map_group.command("list")
@json_option()
def list_cmd(as_json: bool) -> None:
    """List the maps shipped with dualcarry: name, size, formation (ideal UAV distance in its limits, UAV
    radius) and description. Every command takes these names where it takes a map file.

    \b
    Example:
      dualcarry map list
      dualcarry plan narrow-passage-1
    """
    from ..maps.shipped import shipped_names

    rows = [describe(load_map(name)) for name in shipped_names()]
    if as_json:
        emit_json(rows)
        return
    table = [("name", "size (m)", "UAV distance (m)", "UAV radius", "description")]
    for r in rows:
        f = r["formation"]
        table.append(
            (
                r["name"],
                f"{r['width']:.1f} x {r['height']:.1f}",
                f"{f['ideal_distance']:g} in {f['min_distance']:g}-{f['max_distance']:g}",
                f"{f['uav_radius']:g}",
                r["description"],
            )
        )
    widths = [max(len(row[i]) for row in table) for i in range(4)]
    for row in table:
        say("  ".join([row[0].ljust(widths[0]), *(c.rjust(w) for c, w in zip(row[1:4], widths[1:])), row[4]]))


@map_group.command("check")
@click.argument("maps", metavar="MAP...", nargs=-1, required=True, type=MAP)
@json_option()
def check(maps: tuple[Path, ...], as_json: bool) -> None:
    """Validate each MAP; print one summary line per map (obstacles, free area, start and goal).

    Stops at the first broken map with its file, line and key (exit 2). Warns (on stderr, exit 0) when the
    pair cannot pass from start to goal at all: even the widest way narrows below the pair's width turned in
    line (the larger of 2 × uav_radius and object_width).

    \b
    Example:
      dualcarry map check narrow-passage-1 forest
      dualcarry map check my-hall.yaml --json
    """
    from ..grid import passage_warning

    reports = []
    for path in maps:
        m = load_map(path)
        report = check_report(m)
        warning = passage_warning(m)
        report["warning"] = warning
        reports.append(report)
        if not as_json:
            say(summarize(m))
        if warning:
            click.echo(f"warning: {warning}", err=True)
    if as_json:
        emit_json(reports)


@map_group.command("show")
@click.argument("map_file", metavar="MAP", type=MAP)
@output_option("file", help="PNG to write [default: MAP's file name + .png, here].")
@click.option("--distance", is_flag=True, help="Draw the distance map (metres to the nearest obstacle) underneath.")
@click.option("--guide", type=choice(["astar", "dijkstra"]), help="Draw the guiding path of the object's centre.")
@click.option(
    "--resolution",
    type=click.FloatRange(min=0.01, max=5.0),
    default=None,
    help="Grid cell size in metres for --distance and --guide  [default: the planner's guide_resolution, 0.35].",
)
@json_option()
def show(
    map_file: Path, output: Path | None, distance: bool, guide: str | None, resolution: float | None, as_json: bool
) -> None:
    """Draw MAP as a PNG: border, obstacles, the start (green) and goal (purple) pairs with the object (UAV1
    hollow, UAV2 filled); with --distance over its distance map, with --guide and the A* (shortest) or Dijkstra
    (safest) guiding path.

    \b
    Examples:
      dualcarry map show narrow-passage-1 -o narrow-passage-1.png
      dualcarry map show complex --distance --guide dijkstra -o complex-guide.png
    """
    from ..grid import render_map  # matplotlib loads only for commands that draw

    m = load_map(map_file)
    target = check_file(output or Path(Path(map_file).stem + ".png"), "plot")
    assert target is not None
    written = render_map(m, target, distance=distance, guide=guide, resolution=resolution)
    if as_json:
        emit_json({"map": m.name, "output": written})
    say_wrote([written], as_json)


@map_group.command("import")
@click.argument("grid_yaml", metavar="GRID_YAML", type=click.Path(path_type=Path))
@click.option(
    "--formation",
    nargs=5,
    type=float,
    required=True,
    metavar="IDEAL MIN MAX UAV_RADIUS OBJECT_WIDTH",
    help="The pair: ideal, min and max UAV distance, UAV radius, object width (metres).",
)
@click.option("--start", nargs=3, type=float, required=True, metavar="X Y YAW_DEG", help="The object's start pose.")
@click.option("--goal", nargs=3, type=float, required=True, metavar="X Y YAW_DEG", help="The object's goal pose.")
@click.option("--name", help="The map's name (default: GRID_YAML's stem).")
@click.option(
    "--unknown",
    type=choice(["obstacle", "free"]),
    default="obstacle",
    show_default=True,
    help="Whether the grid's unknown cells are obstacles or free.",
)
@json_option()
@output_option("file", help="Map file to write (default: GRID_YAML's stem + .map.yaml, here).")
def import_command(
    grid_yaml: Path,
    formation: tuple[float, float, float, float, float],
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    name: str | None,
    unknown: str,
    as_json: bool,
    output: Path | None,
) -> None:
    """Write a map file around GRID_YAML, an occupancy grid saved by map_server / nav2's map_saver (YAML beside
    a PGM or PNG): the grid gives the border and the obstacles, the options the pair, start and goal. The map is
    checked as `map check` would before it is written; the grid is referenced, not copied.

    \b
    Example:
      dualcarry map import depot.yaml --formation 2 1.6 2.4 0.3 0.2 \\
          --start 3 8 0 --goal 24.95 4.3 90 -o depot.map.yaml
    """
    from ..maps import Formation, Pose
    from ..maps.grid_import import import_grid

    target = check_file(output or Path(grid_yaml.stem + ".map.yaml"), "map")
    assert target is not None
    m = import_grid(
        grid_yaml,
        target,
        formation=Formation(*formation),
        start=Pose(*start),
        goal=Pose(*goal),
        name=name,
        unknown=unknown,
    )
    if as_json:
        emit_json({"output": target, **check_report(m)})
    say(summarize(m), as_json)
    say_wrote([target], as_json)
