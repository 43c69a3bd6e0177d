"""`dualcarry simulate`: fly a plan with two MPC trackers and the setpoint handshake (thesis chapter 5). Thin:
parse, call `dualcarry.simulation`, report."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from ..simulation.params import MISSIONS, SimOptions
from .options import MAP, check_file, choice, dumps, json_option, output_option, say, say_wrote


def _progress(enabled: bool, expected: float) -> tuple[Callable[[float, float], None] | None, Any]:
    """A bar on a terminal; elsewhere a line at most every 2 s of wall time (short runs print nothing)."""
    if not enabled:
        return None, None
    if sys.stderr.isatty():
        length = max(int(expected * 10), 1)
        bar: Any = click.progressbar(length=length, label="simulating", file=sys.stderr)
        bar.__enter__()

        def update(done: float, _limit: float) -> None:
            bar.update(max(0, min(int(done * 10), length) - bar.pos))

        return update, bar
    last = [time.monotonic()]

    def line(done: float, _limit: float) -> None:
        if time.monotonic() - last[0] >= 2.0:
            last[0] = time.monotonic()
            click.echo(f"simulating: {done:.0f} s simulated", err=True)

    return line, None


@click.command("simulate")
@click.argument("plan", type=click.Path(dir_okay=False, path_type=Path))
@output_option("file", help="Write the flight log here (ROS 2 MCAP; missing folders are made).")
@click.option("--sync/--no-sync", default=True, show_default=True, help="The setpoint handshake between the trackers.")
@click.option(
    "--sync-ramp",
    type=float,
    default=SimOptions.sync_ramp,
    show_default=True,
    metavar="S",
    help="The handshake's time scaling: seconds for the trajectory time to reach full rate from rest (0: a step).",
)
@click.option("--start-offset", "start_offsets", multiple=True, metavar="UAV=S", help="UAV starts S s late.")
@click.option("--stall", "stalls", multiple=True, metavar="UAV=T:S", help="UAV's computer stalls at T s for S s.")
@click.option("--wind", metavar="VX,VY[,GUST]", help="Mean wind (m/s) and the gusts' standard deviation.")
@click.option(
    "--mission",
    type=choice(MISSIONS),
    default="carry",
    show_default=True,
    help="carry: fly the plan holding the object; full: land on it, attach, fly, drop (figure 5.1).",
)
@click.option("--gripper-fault", "faults", multiple=True, metavar="UAV=never-attach", help="A gripper that fails.")
@click.option(
    "--object",
    "object_specs",
    multiple=True,
    metavar="KEY=VALUE",
    help="The carried object, over the map's object block: mass, length, string_length, holding_force, ...",
)
@click.option("--joint", "joints", multiple=True, metavar="UAV=free|locked", help="A gripper's joint (default free).")
@click.option(
    "--object-dynamics/--no-object-dynamics",
    default=True,
    show_default=True,
    help="The object as a body on the grippers' strings (off: massless, it follows the grippers).",
)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seeds gusts and sensors.")
@click.option("--map", "map_file", type=MAP, help="The plan's map (file or shipped name), when it moved.")
@click.option(
    "--plot", type=click.Path(dir_okay=False, path_type=Path), help="Figure 5.3: distance with and without sync (PNG)."
)
@json_option("Print the summary as JSON on stdout (human text goes to stderr).")
@click.option("--no-progress", is_flag=True, help="No progress on stderr.")
def simulate_cmd(
    plan: Path,
    output: Path | None,
    sync: bool,
    sync_ramp: float,
    start_offsets: tuple[str, ...],
    stalls: tuple[str, ...],
    wind: str | None,
    mission: str,
    faults: tuple[str, ...],
    object_specs: tuple[str, ...],
    joints: tuple[str, ...],
    object_dynamics: bool,
    seed: int,
    map_file: Path | None,
    plot: Path | None,
    as_json: bool,
    no_progress: bool,
) -> None:
    """Fly PLAN (from `dualcarry plan`) in simulation: two MPC trackers, one per UAV, with the setpoint handshake
    of thesis §5.2.2, UAVs with their own dynamics, wind, and (--mission full) the attach/detach mission of
    figure 5.1 with two emulated gripper boards. Exit 1 when the mission stops (the state is named). The log's
    topics and the summary's keys: docs/simulation.md; the commands' conventions: docs/reference.md.

    \b
    Example:
      dualcarry simulate np1.plan.json --start-offset uav2=0.6 --plot distance.png -o sim.mcap
      dualcarry simulate np1.plan.json --mission full --gripper-fault uav2=never-attach --json
    """
    from ..errors import JobFailed
    from ..maps import resolve_map
    from ..planfile import load_plan
    from ..simulation import ObjectParams, simulate
    from ..simulation.params import (
        parse_gripper_faults,
        parse_joints,
        parse_object,
        parse_stalls,
        parse_start_offsets,
        parse_wind,
    )

    start_offset = parse_start_offsets(start_offsets)
    stall_list = parse_stalls(stalls)
    wind_model = parse_wind(wind)
    fault_list = parse_gripper_faults(faults)
    joint_list = parse_joints(joints)
    object_changes = parse_object(object_specs)
    doc = load_plan(plan)
    if not doc.success:
        raise JobFailed(f"{plan}: the plan failed ({doc.reason}); there is nothing to fly")
    m = resolve_map(doc, plan, map_file)
    options = SimOptions(
        mission=mission.lower(),
        sync=sync,
        sync_ramp=sync_ramp,
        start_offset=start_offset,
        stalls=stall_list,
        wind=wind_model,
        gripper_faults=fault_list,
        seed=seed,
        object=ObjectParams.of_map(m, **object_changes),
        object_dynamics=object_dynamics,
        joints=joint_list,
    )
    for path, what in ((output, "flight log"), (plot, "plot")):
        check_file(path, what)
    expected = float(doc.trajectory.t[-1]) + (40.0 if options.mission == "full" else 5.0) if doc.trajectory else 60.0
    progress, bar = _progress(not no_progress, expected)
    try:
        result = simulate(doc, options, map=m, progress=progress, log=output)
        other = None
        if plot is not None:
            from dataclasses import replace

            other = simulate(doc, replace(options, sync=not sync), map=m, progress=progress)
        if bar is not None:
            bar.update(bar.length - bar.pos)  # the mission may end before the estimate
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
    written: list[Path] = []
    summary = dict(result.summary)
    if output is not None:
        written.append(output)
        summary["log"] = str(output)
    if plot is not None and other is not None:
        from ..simulation.plot import plot_distance

        runs = [("with synchronization", result), ("without synchronization", other)]
        if not sync:
            runs.reverse()
        written.append(plot_distance(runs, plot, title=f"{doc.map_name}: distance between the UAVs"))
        summary["plot"] = str(plot)
    if other is not None:
        summary["comparison"] = {
            "sync": other.options.sync,
            "max_deviation": other.summary["max_deviation"],
            "within_limits": other.summary["within_limits"],
            "mission_state": other.summary["mission_state"],
            "object": {k: other.summary["object"].get(k) for k in ("tension", "swing", "slack_time", "dropped")},
        }
    if as_json:
        click.echo(dumps(summary, indent=1))
    else:
        say(_describe(summary))
    say_wrote(written, as_json)
    if not result.ok:
        raise JobFailed(f"mission stopped in state {result.mission_state}: {result.failure}")


def _describe(s: dict[str, Any]) -> str:
    lim = s["limits"]
    sync = s["sync"]
    qp = s["qp"]
    lines = [
        f"mission   {s['mission']}: {s['mission_state']} after {s['duration']:.2f} s simulated "
        f"({s['realtime_factor']:.0f}x real time)",
        f"distance  max |d - l| {s['max_deviation']:.3f} m, {s['min_distance']:.3f} to {s['max_distance']:.3f} m "
        f"over the {s['distance_over']}; limits {lim['min_distance']:g} to {lim['max_distance']:g} m: "
        f"{'within' if s['within_limits'] else 'NOT within'}",
        f"sync      {'on' if sync['enabled'] else 'off'}: lag mean {_f(sync['lag_mean'])} s, "
        f"max {_f(sync['lag_max'])} s; waited {sync['waiting_time']['uav1']:.2f} / "
        f"{sync['waiting_time']['uav2']:.2f} s",
        f"tracker   {s['tracker']['control_rate']:g} Hz, {qp['solves']} QPs, {qp['failures']} failed, "
        f"{_f(qp['iterations_mean'], 1)} iterations on average",
    ]
    o = s["object"]
    if o["dynamics"]:
        tension = o["tension"] or {}
        swing = o["swing"] or {}
        margin = s["thrust_margin"]
        lines.append(
            f"object    {o['mass']:g} kg, {o['length']:.2f} m on {o['string_length']:.2f} m strings: tension max "
            f"{_f(tension.get('uav1', {}).get('max'), 1)} / {_f(tension.get('uav2', {}).get('max'), 1)} N "
            f"(holds {o['holding_force']:g} N), swing max {_f(swing.get('max_deg'), 1)} deg, slack "
            f"{o['slack_time']['uav1']:.2f} / {o['slack_time']['uav2']:.2f} s"
        )
        lines.append(f"thrust    margin {_pct(margin['uav1'])} / {_pct(margin['uav2'])} of {s['max_thrust']:.1f} N")
    if "comparison" in s:
        c = s["comparison"]
        lines.append(
            f"compare   sync {'on' if c['sync'] else 'off'}: max |d - l| {c['max_deviation']:.3f} m, "
            f"{'within' if c['within_limits'] else 'NOT within'} limits"
        )
    for e in s["events"]:
        lines.append(f"event     {e['t']:8.2f} s  {e['uav']}: {e['detail']}")
    return "\n".join(lines)


def _f(v: float | None, digits: int = 3) -> str:
    return "n/a" if v is None else f"{v:.{digits}f}"


def _pct(v: float | None) -> str:
    return "n/a" if v is None else f"{100 * v:.0f} %"
