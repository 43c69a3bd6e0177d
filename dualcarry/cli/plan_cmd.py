"""`dualcarry plan` and `dualcarry bench`: the planners of thesis chapter 6 and their Table 6.1."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from ..errors import JobFailed
from ..planparams import ALGORITHMS, COSTS, GUIDES
from ..trajectories.exports import FORMATS
from .options import (
    MAP,
    check_file,
    choice,
    emit_json,
    json_option,
    list_option,
    output_option,
    say,
    say_wrote,
)
from .params_opt import build_params, describe_params, param_options

_STAT_ORDER = (
    "prepare_time",
    "total_time",
    "tree_nodes",
    "path_nodes",
    "path_cost",
    "iterations",
    "rejected_samples",
    "seed",
)


#: ``--cost`` on plan and bench: the `PlanParams.cost` field, applied after --params and --param.
_cost_option = click.option(
    "--cost",
    type=choice(COSTS),
    default=None,
    help="Configuration cost: thesis (eq. 6.1) or asymmetric (closing in 16x cheaper than stretching)  "
    "[default: thesis].",
)

#: ``--time-limit`` on plan and bench: the `PlanParams.time_limit` field (checked by the core, which names it).
_time_limit_option = click.option(
    "--time-limit",
    type=float,
    default=None,
    metavar="SECONDS",
    help="Keep refining the first path until this many seconds after the search began (the objective "
    'length + integrated_cost_weight * integrated cost; docs/planning.md, "Anytime refinement")  '
    "[default: the first path].",
)


def _written(write: Callable[[], Path], path: Path, what: str) -> Path:
    from ..errors import InputError

    try:
        return write()
    except OSError as err:
        raise InputError(f"{path}: cannot write the {what}: {err.strerror or err}") from None


def _stats_lines(stats: dict[str, Any]) -> list[str]:
    """The run's counters and times, Table 6.1's path cost, then the figures of each path (raw, smoothed, flown)."""
    from ..numfmt import figure
    from ..planning.figures import figures_table

    out = []
    for k in _STAT_ORDER:
        v = stats.get(k)
        if k.endswith("_time") and isinstance(v, float):
            v = f"{v * 1e3:.3f} ms"
        elif k == "path_cost":
            v = figure(v)
        label = "path cost (Table 6.1: sum over the nodes)" if k == "path_cost" else k.replace("_", " ")
        out.append(f"  {label}: {'-' if v is None else v}")
    return out + figures_table(stats.get("figures"))


def _refined_line(stats: dict[str, Any]) -> str | None:
    """What the anytime refinement did, first solution -> final (None: the run did not refine)."""
    progress = stats.get("best_cost_progress") or []
    if not stats.get("refine_rounds") or not progress:
        return None
    a, b = progress[0], progress[-1]
    return (
        f"  refined: {stats['refine_rounds']} rounds, {len(progress) - 1} improvements; objective "
        f"{a['objective']:.4g} -> {b['objective']:.4g}, max |d - l| {a['max_deviation']:.4f} -> "
        f"{b['max_deviation']:.4f} m, integrated cost {a['integrated_cost']:.4g} -> {b['integrated_cost']:.4g}, "
        f"length {a['length']:.2f} -> {b['length']:.2f} m (first path after {a['time'] * 1e3:.1f} ms)"
    )


def _list_params(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
    if value and not ctx.resilient_parsing:
        click.echo(describe_params())
        ctx.exit()


@click.command("plan")
@click.argument("map_file", metavar="MAP", type=MAP)
@click.option("-a", "--algorithm", type=choice(ALGORITHMS), default=None, help="The planner  [default: trrt-path].")
@click.option(
    "--guide",
    type=choice(GUIDES),
    default=None,
    help="Grid search behind the guiding path of rrt-path and trrt-path  [default: dijkstra].",
)
@click.option("--seed", type=click.IntRange(min=0), default=None, help="Seed of the run  [default: 1].")
@click.option("--max-nodes", type=click.IntRange(min=2), default=None, help="Tree size limit  [default: 10000].")
@_cost_option
@_time_limit_option
@param_options
@click.option(
    "--list-params",
    is_flag=True,
    expose_value=False,
    is_eager=True,
    callback=_list_params,
    help="List every planner parameter (type, default, allowed values) and exit.",
)
@output_option("file", help="Plan JSON to write [default: MAP's file name + .plan.json, here].")
@click.option("--plot", "plot_file", type=click.Path(path_type=Path), help="Also draw the plan as a PNG.")
@json_option("Print the result (statistics, files written) as JSON on stdout.")
@click.option("--no-smooth", is_flag=True, help="Keep the raw tree path: no shortcutting before sampling.")
@list_option(
    "--export",
    "export_formats",
    choices=(*FORMATS, "all"),
    what="export format",
    help="Also export the trajectories beside the plan file (as `dualcarry export` does).",
)
def plan_command(
    map_file: Path,
    algorithm: str | None,
    guide: str | None,
    seed: int | None,
    max_nodes: int | None,
    cost: str | None,
    time_limit: float | None,
    param_words: tuple[str, ...],
    params_file: Path | None,
    output: Path | None,
    plot_file: Path | None,
    as_json: bool,
    no_smooth: bool,
    export_formats: tuple[str, ...],
) -> None:
    """Plan the pair's motion on MAP (a map file or a shipped map's name) from its start to its goal and
    write the plan JSON.

    The path is smoothed by shortcutting (unless --no-smooth) and sampled every flight.dt into the plan's
    trajectory; --export writes it in the formats of `dualcarry docs exports` named after the plan file
    (np1.plan.json -> np1.uav1.txt ...).

    No path within the limits: the statistics, and on stderr the limit that stopped the search and where the
    way is narrowest, exit status 1; no plan file is written (the --plot shows the tree where it got stuck).

    Planner parameters: the algorithm's documented defaults, then --params FILE, then each --param NAME=VALUE,
    then --guide, --seed, --max-nodes, --cost and --time-limit; --list-params lists them (docs/planning.md).

    --time-limit SECONDS keeps improving the first path until that many seconds after the search began (its
    deformation, the cost integrated along it and its length, under one objective); the statistics give the
    best objective over time (best_cost_progress) and the rounds run (refine_rounds, which as a parameter
    repeats the run exactly).

    \b
    Example:
      dualcarry plan narrow-passage-1 --plot plan.png
      dualcarry plan my-hall.yaml -o runs/hall.plan.json --export mrs,csv
      dualcarry plan forest -a rrt-path --param step=0.2 --param guide_resolution=0.25
      dualcarry plan two-corners --cost asymmetric --json
      dualcarry plan narrow-passage-2 --time-limit 1
    """
    from ..maps import load_map
    from ..pipeline import finish
    from ..planfile import save_plan
    from ..planning import plan
    from ..trajectories import export, parse_formats, plan_stem

    formats = parse_formats(export_formats) if export_formats else []
    params = build_params(
        algorithm,
        param_words,
        params_file,
        guide=guide,
        seed=seed,
        max_nodes=max_nodes,
        cost=cost,
        time_limit=time_limit,
    )
    algorithm = params.algorithm.value
    m = load_map(map_file)
    output = check_file(output or Path(Path(map_file).stem + ".plan.json"), "plan")
    assert output is not None
    check_file(plot_file, "plot")
    result = plan(m, params)
    if not result.success:
        if plot_file is not None:  # the tree shows where the search got stuck
            from ..planning.plot import plot_plan  # matplotlib only when a plot is asked for

            _written(lambda: plot_plan(result, plot_file), plot_file, "plot")
        if as_json:
            emit_json(
                {
                    "success": False,
                    "reason": result.reason,
                    "diagnosis": result.diagnosis,
                    **result.stats,
                    "plot": plot_file,
                }
            )
        else:
            say("\n".join([f"{m.name}: {algorithm}: no path"] + _stats_lines(result.stats)))
        say_wrote([plot_file] if plot_file is not None else [], as_json)
        limit = result.stats["stop"] in ("node limit", "iteration limit")
        message = f"no path found: {'stopped by the ' if limit else ''}{result.reason}"
        raise JobFailed(message + (f"; {result.diagnosis}" if result.diagnosis else ""))
    doc = finish(result, smooth=not no_smooth)
    traj = doc.trajectory
    assert traj is not None  # a plan that found a path is always sampled
    duration = float(traj.t[-1])
    if plot_file is not None:
        from ..planning.plot import plot_plan

        _written(lambda: plot_plan(result, plot_file, document=doc), plot_file, "plot")
    written = _written(lambda: save_plan(doc, output), output, "plan")
    exported = export(doc, formats, written.parent, plan_stem(written), m=m) if formats else []
    smoothing = doc.extra.get("smoothing")
    if as_json:
        emit_json(
            {
                "success": True,
                "reason": result.reason,
                "plan": written,
                **doc.stats,
                "smoothing": smoothing,
                "duration": duration,
                "trajectory": doc.extra.get("trajectory"),
                "exported": exported,
                "plot": plot_file,
            }
        )
    else:
        refined = _refined_line(result.stats)
        say(
            "\n".join([f"{m.name}: {algorithm}: path found"] + _stats_lines(doc.stats) + ([refined] if refined else []))
        )
        if smoothing:
            say(
                f"  smoothed: {smoothing['nodes_before']} -> {smoothing['nodes_after']} nodes, summed UAV "
                f"length {smoothing['length_before']:.2f} -> {smoothing['length_after']:.2f} m"
            )
        say(f"  trajectory: {len(traj.t)} samples every {traj.dt:g} s, {duration:.1f} s")
    say_wrote([written, *exported, *([plot_file] if plot_file is not None else [])], as_json)


@click.command("bench")
@click.argument("maps", metavar="[MAP]...", nargs=-1, type=MAP)
@list_option(
    "-a",
    "--algorithm",
    "--algorithms",
    "algorithms",
    choices=ALGORITHMS,
    what="algorithm",
    default=ALGORITHMS,
    help="Planners to run.",
)
@click.option("--runs", type=click.IntRange(min=1), default=50, show_default=True, help="Seeds per map and planner.")
@click.option("--seed", "first_seed", type=click.IntRange(min=0), default=1, show_default=True, help="The first seed.")
@click.option("--max-nodes", type=click.IntRange(min=2), default=None, help="Tree size limit  [default: 10000].")
@click.option("--guide", type=choice(GUIDES), default=None, help="Guiding path search  [default: dijkstra].")
@_cost_option
@_time_limit_option
@param_options
@click.option("--jobs", type=click.IntRange(min=1), default=None, help="Worker processes (default: cores, max 2).")
@click.option(
    "--flown",
    is_flag=True,
    help="Also smooth and time every path as `dualcarry plan` does, for the smoothed and flown figures "
    "(seconds per run; the planner's times are unchanged).",
)
@click.option(
    "--ompl-log",
    "ompl_log",
    type=click.Path(path_type=Path),
    help="Also write the runs in OMPL's benchmark log format (for ompl_benchmark_statistics.py and Planner "
    "Arena): this file for one map, FILE's stem + .MAP + its suffix for each of several.",
)
@click.option(
    "--clearance-margin",
    "clearance_margin",
    default="0",
    show_default=True,
    metavar="M|map",
    help="The clearance margin every map asks for (m): 0, the thesis's problem (Table 6.1 like for like), or "
    "'map' for each map's own flight.clearance_margin.",
)
@json_option("Print the summary as JSON on stdout.")
def bench_command(
    maps: tuple[Path, ...],
    algorithms: tuple[str, ...],
    runs: int,
    first_seed: int,
    max_nodes: int | None,
    guide: str | None,
    cost: str | None,
    time_limit: float | None,
    param_words: tuple[str, ...],
    params_file: Path | None,
    jobs: int | None,
    flown: bool,
    ompl_log: Path | None,
    clearance_margin: str,
    as_json: bool,
) -> None:
    """Table 6.1 for each MAP (files or shipped map names; default: the four thesis benchmark maps): medians and
    success rates over RUNS seeds, the thesis's figures beside ours, the speed-ups and their geometric mean;
    then the quality table: our median path cost against the thesis's with the ratio and the success rate; then
    the medians of the path figures (max |d - l|, integrated cost, path length, min clearance) of the raw path
    and, with --flown, of the smoothed path and the flown trajectory.

    Seeds --seed .. --seed + RUNS - 1; each planner with its documented defaults changed by --params, --param,
    --guide, --max-nodes, --cost and --time-limit (which cannot set the algorithm or the seed). With --cost
    asymmetric the costs are not the thesis's eq. 6.1 and no ratio against Table 6.1 is given. With
    --time-limit (or --param refine_rounds=N) every run refines its first path, and a third table sets the
    first path's figures beside the refined ones. --ompl-log FILE also writes every run in OMPL's benchmark
    log format, one experiment per map (OMPL's ompl_benchmark_statistics.py reads it into Planner Arena's
    database).

    \b
    Example:
      dualcarry bench --runs 20
      dualcarry bench narrow-passage-2 -a rrt-path -a trrt-path --json
      dualcarry bench narrow-passage-1 -a trrt-path --seed 51 --runs 50 --param step=0.2
      dualcarry bench two-corners -a trrt-path --runs 10 --time-limit 0.5
      dualcarry bench acute-corner -a rrt-path,trrt-path --runs 5 --time-limit 1 --ompl-log acute.log
    """
    import sys

    from ..errors import InputError
    from ..pipeline import finish
    from ..planning.bench import (
        THESIS_MAPS,
        format_figures_table,
        format_quality_table,
        format_refinement_table,
        format_table,
        run_bench,
    )

    if any(word.partition("=")[0].strip() in ("algorithm", "seed") for word in param_words):
        raise InputError("bench sets the algorithm and the seed itself: use -a/--algorithm and --seed")
    params = [
        build_params(a, param_words, params_file, guide=guide, max_nodes=max_nodes, cost=cost, time_limit=time_limit)
        for a in algorithms
    ]
    chosen = maps or THESIS_MAPS
    margin = _margin_choice(clearance_margin)
    total = len(chosen) * len(params) * runs
    if sys.stderr.isatty():  # a bar for a person; nothing for a pipe or a log file
        with click.progressbar(length=total, label="planning", file=sys.stderr) as bar:
            summary = run_bench(
                chosen,
                params,
                runs=runs,
                jobs=jobs,
                progress=bar.update,
                first_seed=first_seed,
                flown=finish if flown else None,
                ompl_log=ompl_log,
                clearance_margin=margin,
            )
    else:
        summary = run_bench(
            chosen,
            params,
            runs=runs,
            jobs=jobs,
            first_seed=first_seed,
            flown=finish if flown else None,
            ompl_log=ompl_log,
            clearance_margin=margin,
        )
    if as_json:
        emit_json(summary, indent=1)
    else:
        tables = [format_table(summary), format_quality_table(summary), format_figures_table(summary)]
        say("\n\n".join([*tables, *filter(None, [format_refinement_table(summary)])]))
    say_wrote(summary.get("ompl_log", []), as_json)


def _margin_choice(word: str) -> float | None:
    """`bench --clearance-margin`: a margin in metres, or None for 'map' (each map's own)."""
    from ..errors import InputError

    if word.strip().lower() == "map":
        return None
    try:
        margin = float(word)
    except ValueError:
        margin = float("nan")
    if not margin >= 0:
        raise InputError(f"--clearance-margin: {word!r} is neither a distance of 0 m or more nor 'map'")
    return margin
