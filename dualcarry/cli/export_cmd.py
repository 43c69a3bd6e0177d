"""`dualcarry export`: write a plan's trajectories as MRS, CSV, JSON or MCAP files (docs/reference.md, "Exports")."""

from __future__ import annotations

from pathlib import Path

import click

from ..trajectories import FORMATS, export_plan, format_figures
from ..trajectories.exports import DEFAULT_FORMATS
from .options import MAP, check_dir, check_file, emit_json, json_option, list_option, output_option, say, say_wrote


@click.command("export")
@click.argument("plan", type=click.Path(dir_okay=False, path_type=Path))
@list_option(
    "-f",
    "--format",
    "formats",
    choices=(*FORMATS, "all"),
    what="export format",
    default=DEFAULT_FORMATS,
    help="Formats to write: mrs (the two tracker files), csv, json (the plan), mcap (Foxglove, analyze), all.",
)
@output_option(
    "dir",
    default=None,
    help="Folder for the files, created when missing [default: the plan's folder].",
)
@click.option(
    "--dt",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    help="Re-sample every DT seconds (needs the plan's map) [default: the plan's trajectory dt].",
)
@click.option(
    "--max-speed",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    help="Re-sample with this speed limit per UAV, m/s (needs the plan's map) [default: the map's].",
)
@click.option(
    "--max-acceleration",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    help="Re-sample with this acceleration limit per UAV, m/s² (needs the plan's map) [default: the map's].",
)
@click.option(
    "--map",
    "map_file",
    type=MAP,
    default=None,
    help="The plan's map file, when it moved (its sha256 must match the plan's).",
)
@click.option("--stem", default=None, help="File name stem [default: the plan's name without .plan.json].")
@click.option(
    "--plot",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Also write a PNG: planned distance over time and XY trajectories over the map.",
)
@click.option(
    "--report",
    is_flag=True,
    help="Also print the trajectory's figures: flight time against its lower bound, speeds, accelerations, "
    "max |d - l|, clearance.",
)
@json_option("Print the files written and the trajectory's figures as JSON on stdout.")
def export_cmd(
    plan: Path,
    formats: tuple[str, ...],
    output: Path | None,
    dt: float | None,
    max_speed: float | None,
    max_acceleration: float | None,
    map_file: Path | None,
    stem: str | None,
    plot: Path | None,
    report: bool,
    as_json: bool,
) -> None:
    """Export the sampled trajectories of PLAN (a plan JSON from `dualcarry plan`); mrs by default.

    mrs writes STEM.uav1.txt and STEM.uav2.txt (x y z heading per line, one line per dt), csv STEM.csv,
    json STEM.json (the plan document), mcap STEM.mcap (ROS 2 messages Foxglove shows as is). The formats in
    detail: `dualcarry docs exports`; a Foxglove layout for the MCAP: `dualcarry docs --layout plan`.

    With --dt, --max-speed or --max-acceleration the trajectory is made again on the plan's map: corners
    blended, time-optimal within the limits, every sample and every interval between samples checked.

    \b
    Example:
      dualcarry export np1.plan.json -o out/
      dualcarry export np1.plan.json -f mrs -f csv -o out/ --dt 0.1 --plot np1.png
      dualcarry export np1.plan.json --max-speed 2 --max-acceleration 1.5 --report
    """
    check_dir(output, "exports")
    check_file(plot, "plot")
    result = export_plan(
        plan,
        formats,
        output,
        dt=dt,
        max_speed=max_speed,
        max_acceleration=max_acceleration,
        map_file=map_file,
        stem=stem,
        plot=plot,
    )
    if as_json:
        emit_json({"plan": plan, "formats": list(formats), "files": result.files, "trajectory": result.figures})
    elif report:
        say(format_figures(result.figures))
    say_wrote(result.files, as_json)
