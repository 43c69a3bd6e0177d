"""`dualcarry analyze`: flight-log analysis (docs/reference.md, "Flight logs"). Thin: parse, call
`dualcarry.analysis`, print."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from .options import MAP, check_file, choice, dumps, emit_json, json_option, output_option, say, say_wrote

if TYPE_CHECKING:
    from .sweep_cmd import EngineArgs


def _engine_options(command: Any) -> Any:
    from .sweep_cmd import engine_options

    return engine_options(command, progress=False)


@click.command("analyze")
@click.argument("logs", nargs=-1, required=True, type=click.Path())
@click.option("--plan", "plan", type=click.Path(dir_okay=False), help="Plan JSON to compare with (tracking, sync lag).")
@click.option("--map", "map_file", type=MAP, help="Map file or shipped map name: distance limits and the XY plot.")
@click.option(
    "--limits", nargs=2, type=float, metavar="MIN MAX", help="Distance limits in metres (override the map's)."
)
@click.option("--ideal", type=float, help="Ideal distance in metres (default: the map's, else the middle of --limits).")
@click.option("--uav1-topic", help="Pose topic of UAV 1 (default: found by type and name).")
@click.option("--uav2-topic", help="Pose topic of UAV 2.")
@click.option("--gripper-topic", "gripper_topics", multiple=True, help="Gripper status topic (repeatable).")
@click.option(
    "--time",
    "time_source",
    type=choice(["header", "log"]),
    default="header",
    show_default=True,
    help="Message time: header stamp where non-zero, or always the record's log time.",
)
@click.option(
    "--plan-offset",
    type=float,
    help="Log time (s since the first pose) at which the plan starts (default: fitted to the tracks).",
)
@click.option("--max-gap", type=float, help="Seconds between poses counted as a gap (default: 5x the median interval).")
@click.option(
    "--force", is_flag=True, help="Compare with a --plan even when it was made on another map than the log's."
)
@click.option(
    "--compare",
    "compare_log",
    type=click.Path(dir_okay=False),
    help="A simulation of the flight (dualcarry simulate -o): set against it on the plan's time axis (needs --plan).",
)
@json_option("Print the JSON report on stdout (the summary goes to stderr).")
@output_option("file", help="Write the JSON report to this file.")
@click.option("--csv", "csv_out", type=click.Path(dir_okay=False), help="Write the aligned series as CSV.")
@click.option("--plot", "plot_out", type=click.Path(dir_okay=False), help="Write a PNG plot.")
@click.option("--no-progress", is_flag=True, help="No progress bar on large logs.")
@click.option("-q", "--quiet", is_flag=True, help="No terminal summary.")
@click.option(
    "--table",
    "table",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Analyse every LOG on the sweep engine (Dask) and write one row per log to this Parquet file.",
)
@_engine_options
def analyze_cmd(
    logs: tuple[str, ...],
    plan: str | None,
    map_file: str | None,
    limits: tuple[float, float] | None,
    ideal: float | None,
    uav1_topic: str | None,
    uav2_topic: str | None,
    gripper_topics: tuple[str, ...],
    time_source: str,
    plan_offset: float | None,
    max_gap: float | None,
    force: bool,
    compare_log: str | None,
    as_json: bool,
    output: Path | None,
    csv_out: str | None,
    plot_out: str | None,
    no_progress: bool,
    quiet: bool,
    table: Path | None,
    engine: EngineArgs,
) -> None:
    """Analyse a flight log (MCAP, a ROS 1 .bag, a rosbag2 folder or .db3 file): distance between the UAVs
    against the ideal, planned and limit values, tracking and synchronization against a plan, gripper
    attach/detach events. The topics it reads, the report's keys and the CSV columns: `dualcarry docs
    flight logs` (docs/reference.md).

    Limits: --limits, else the --map's formation, else the plan's map, else those stored in the log's
    metadata (an exported plan's MCAP holds them).

    \b
    Example:
      dualcarry analyze flight.mcap --plan forest.plan.json --map forest \\
          -o report.json --csv series.csv --plot distance.png
      dualcarry analyze flight.mcap --json
      dualcarry analyze logs/*.mcap --map forest --table fleet.parquet
    """
    from ..analysis import Analysis, analyze, analyze_log, report
    from ..errors import InputError

    # how every log is read, alone or as a row of the --table
    reading: dict[str, Any] = dict(
        plan=plan,
        map=map_file,
        limits=limits or None,
        ideal=ideal,
        max_gap=max_gap,
        uav1_topic=uav1_topic,
        uav2_topic=uav2_topic,
        gripper_topics=list(gripper_topics) or None,
        time=time_source,
        force=force,
    )
    if table is None:
        if len(logs) > 1:
            raise InputError(f"{len(logs)} logs: analysing several needs --table FILE (one row per log)")
        if engine.given():
            raise InputError("--scheduler, --workers, --batch-size and the TLS files go with --table")
    else:
        for value, option in (
            (output, "-o"),
            (csv_out, "--csv"),
            (plot_out, "--plot"),
            (compare_log, "--compare"),
            (plan_offset, "--plan-offset"),
        ):
            if value is not None:
                raise InputError(f"{option} is for one log; with --table every log gets one row")
        _fleet(logs, table, as_json, quiet, engine.build(progress=not no_progress), **reading)
        return
    log = logs[0]

    if compare_log and not plan:
        raise InputError("--compare needs --plan: the flight and the simulation meet on the plan's time axis")
    for path, what in ((output, "report"), (csv_out, "CSV"), (plot_out, "plot")):
        check_file(path, what)
    bar: Any = None
    progress: Callable[[int, int], None] | None = None
    if not no_progress and sys.stderr.isatty():

        def show(done: int, total: int) -> None:
            nonlocal bar
            if bar is None:
                bar = click.progressbar(length=total, label="reading log", file=sys.stderr)
                bar.__enter__()
            bar.update(done - bar.pos)

        progress = show

    try:
        found = analyze_log(log, plan_offset=plan_offset, progress=progress, **reading)
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
    if not isinstance(found, Analysis):  # gripper status and no UAV poses: events and Hall statistics
        if compare_log:
            raise InputError(f"{log} holds no UAV poses: there is no flight to --compare")
        _gripper_report(found, as_json, output, csv_out, plot_out, quiet)
        return
    result = found
    comparison = None
    if compare_log:
        from ..analysis.compare import compare_logs

        simulated = analyze(
            compare_log, plan=plan, map=map_file, limits=limits or None, ideal=ideal, time=time_source, force=force
        )
        comparison = compare_logs(result, simulated)
    extra = {"compare": comparison.to_dict()} if comparison is not None else {}
    written: list[str | Path] = []
    if output:
        report.write_json(result, output, extra=extra)
        written.append(output)
    if csv_out:
        report.write_csv(result, csv_out)
        written.append(csv_out)
    if plot_out:
        if comparison is not None:
            from ..analysis.compare import write_compare_plot

            write_compare_plot(comparison, plot_out)
        else:
            report.write_plot(result, plot_out)
        written.append(plot_out)
    if as_json:
        click.echo(dumps({**result.to_dict(), **extra}, indent=2))
    if not quiet:
        text = report.summary(result)
        if comparison is not None:
            dev = comparison.deviation["distance_deviation"]
            text += (
                f"\ncompare   {compare_log}: distance flight - simulation rms {report.fmt(dev['rms'], ' m')}, "
                f"max {report.fmt(dev['max'], ' m')}"
            )
        say(text, as_json)
    say_wrote(written, as_json)


def _gripper_report(
    found: Any, as_json: bool, output: Path | None, csv_out: str | None, plot_out: str | None, quiet: bool
) -> None:
    """`analyze` on a gripper-only log (`dualcarry.analysis.gripperlog`): the same outputs, the gripper's."""
    from ..analysis import gripperlog

    written: list[str | Path] = []
    if output:
        gripperlog.write_json(found, output)
        written.append(output)
    if csv_out:
        gripperlog.write_csv(found, csv_out)
        written.append(csv_out)
    if plot_out:
        gripperlog.write_plot(found, plot_out)
        written.append(plot_out)
    if as_json:
        click.echo(dumps(found.to_dict(), indent=2))
    if not quiet:
        say(found.summary(), as_json)
    say_wrote(written, as_json)


def _fleet(
    logs: tuple[str, ...],
    table: Path,
    as_json: bool,
    quiet: bool,
    engine: Any,
    **options: Any,
) -> None:
    from ..sweep.fleet import analyze_fleet

    check_file(table, "table")
    outcome = analyze_fleet(list(logs), table, engine, **options)
    if as_json:
        emit_json(outcome.to_dict())
    if not quiet:
        say(f"{outcome.total} logs: {outcome.computed} analysed now, {outcome.skipped} already done", as_json)
    say_wrote([table], as_json)


@click.command("convert")
@click.argument("log", type=click.Path())
@json_option()
@output_option("file", help="MCAP file to write (default: LOG's name + .mcap, here).")
def convert_cmd(log: str, as_json: bool, output: Path | None) -> None:
    """Convert an old flight log (a ROS 1 .bag, a rosbag2 folder or .db3 file) to a rosbag2-layout MCAP file
    that Foxglove opens: ROS 2 CDR messages with ros2msg schemas, ROS 1 types in their ROS 2 forms.
    `dualcarry analyze` reads the original as well; the conversion is for viewers.

    \b
    Example:
      dualcarry convert old.bag -o flight.mcap
    """
    from pathlib import Path

    from ..analysis.convert import convert_log

    source = Path(log)
    target = check_file(output or Path(source.name.split(".")[0] + ".mcap"), "MCAP file")
    assert target is not None
    bar = None
    progress = None
    if sys.stderr.isatty():

        def progress(done: int, total: int) -> None:
            nonlocal bar
            if bar is None:
                bar = click.progressbar(length=max(total, 1), label="converting", file=sys.stderr)
                bar.__enter__()
            bar.update(done - bar.pos)

    try:
        result = convert_log(source, target, progress=progress)
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
    if as_json:
        emit_json(
            {
                "source": source,
                "source_kind": result.source_kind,
                "output": target,
                "messages": result.messages,
                "topics": result.topics,
                "migrated": result.migrated,
            }
        )
    say(result.summary(), as_json)


@click.command("recover")
@click.argument("log", type=click.Path())
@json_option()
@output_option("file", help="MCAP file to write (default: LOG without .partial, else LOG's name + .recovered.mcap).")
def recover_cmd(log: str, as_json: bool, output: Path | None) -> None:
    """Write a complete MCAP file from LOG, a recording that did not close (the NAME.partial a killed `ros
    record`, `gripper monitor --record` or `simulate -o` leaves) or an MCAP file cut or damaged otherwise:
    every record still readable, with the summary and footer a reader needs. A recovered NAME.partial becomes
    NAME and the .partial is removed; with -o, or for another file, LOG is kept.

    \b
    Example:
      dualcarry recover flight.mcap.partial          # writes flight.mcap
      dualcarry recover cut.mcap -o whole.mcap
    """
    from ..analysis.recover import recover_log

    if output is not None:
        check_file(output, "MCAP file")
    result = recover_log(Path(log), output)
    if as_json:
        emit_json(result.to_dict())
    say(result.summary(), as_json)
    say_wrote([result.output], as_json)
