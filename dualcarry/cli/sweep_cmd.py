"""`dualcarry sweep SPEC.yaml` and `dualcarry sweep report RESULTS` (docs/sweep.md). Thin: parse, call
`dualcarry.sweep`, print."""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import click

from ..errors import InputError
from .options import check_file, emit_json, json_option, output_option, say, say_wrote, split_list


@dataclass(frozen=True)
class EngineArgs:
    """Where the runs go, as the command line says it: ``--scheduler``, ``--workers``, ``--batch-size`` and the TLS
    files (`engine_options`), one object for every command that takes them."""

    scheduler: str | None = None
    workers: int | None = None
    batch_size: int | None = None
    tls_ca_file: str | None = None
    tls_cert: str | None = None
    tls_key: str | None = None

    def given(self) -> bool:
        """Whether any of them was given."""
        return any(getattr(self, f.name) for f in fields(self))

    def build(self, progress: bool) -> Any:
        """The `EngineOptions` they give; TLS files need a tls:// scheduler and are checked before any work."""
        from ..sweep.engine import EngineOptions

        tls = {"tls_ca_file": self.tls_ca_file, "tls_client_cert": self.tls_cert, "tls_client_key": self.tls_key}
        given = {k: v for k, v in tls.items() if v is not None}
        security = None
        if self.scheduler is not None and self.workers is not None:
            raise InputError("--workers sizes the embedded LocalCluster: it cannot be given with --scheduler")
        if given:
            if self.scheduler is None or not self.scheduler.startswith("tls://"):
                raise InputError("--tls-ca-file, --tls-cert and --tls-key are for a tls:// --scheduler")
            for option, value in given.items():
                if not Path(value).is_file():
                    raise InputError(f"{value}: no such file (--{option.replace('_client', '').replace('_', '-')})")
            from ..sweep.engine import require_extra

            require_extra("distributed")
            from distributed.security import Security

            security = Security(**given, require_encryption=True)
        return EngineOptions(
            scheduler=self.scheduler,
            workers=self.workers,
            security=security,
            batch_size=self.batch_size,
            progress=progress,
        )


def engine_options(command: Any, progress: bool = True) -> Any:
    """``--scheduler``, ``--workers``, ``--batch-size``, the TLS files and ``--no-progress`` (unless ``progress``
    is False): where the runs go (shared with `analyze --table`). The command takes the first six as one
    ``engine`` (`EngineArgs`)."""
    names = [f.name for f in fields(EngineArgs)]

    @functools.wraps(command)
    def packed(*args: Any, **kwargs: Any) -> Any:
        engine = EngineArgs(**{name: kwargs.pop(name) for name in names})
        return command(*args, engine=engine, **kwargs)

    decorators = [
        click.option(
            "--scheduler",
            metavar="ADDRESS",
            help="A running Dask scheduler (tcp://HOST:8786, tls://HOST:8786) instead of the embedded "
            "LocalCluster, which listens on 127.0.0.1 only.",
        ),
        click.option(
            "--workers",
            type=click.IntRange(min=1),
            help="Worker processes of the embedded LocalCluster.  [default: the CPU count]",
        ),
        click.option("--batch-size", type=click.IntRange(min=1), help="Runs per Dask task (default: chosen)."),
        click.option("--tls-ca-file", type=click.Path(dir_okay=False), help="tls:// scheduler: CA certificate."),
        click.option("--tls-cert", type=click.Path(dir_okay=False), help="tls:// scheduler: client certificate."),
        click.option("--tls-key", type=click.Path(dir_okay=False), help="tls:// scheduler: client private key."),
    ]
    if progress:
        decorators.append(click.option("--no-progress", is_flag=True, help="No progress bar on stderr."))
    wrapped: Any = packed
    for decorator in reversed(decorators):
        wrapped = decorator(wrapped)
    return wrapped


class SweepGroup(click.Group):
    """``dualcarry sweep SWEEP_FILE ...`` runs a sweep; ``dualcarry sweep report ...`` reports one: a first word that
    is not a subcommand is the sweep file of ``run``."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        if args and args[0] not in self.commands and args[0] not in ("-h", "--help"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


@click.group("sweep", cls=SweepGroup)
def sweep_group() -> None:
    """Many plans, and simulated flights, on Dask distributed: the maps, planners with their parameter grids,
    seeds and flight distributions of a sweep file, one Parquet row per run (docs/sweep.md).

    \b
    Example:
      dualcarry sweep sweep.yaml -o results.parquet --workers 2
      dualcarry sweep report results.parquet --plot sweep.png
    """


@sweep_group.command("run")
@click.argument("sweep_file", metavar="SWEEP_FILE", type=click.Path(path_type=Path))
@output_option("file", help="Results file (Parquet).  [default: results.parquet]")
@engine_options
@json_option("Print what was run as JSON on stdout.")
def run_cmd(
    sweep_file: Path,
    output: Path | None,
    engine: EngineArgs,
    no_progress: bool,
    as_json: bool,
) -> None:
    """Run a sweep file (YAML: maps, planners with their parameter grids, seeds, optionally simulated flights;
    docs/sweep.md). An interrupted sweep run again with the same file and output continues where it stopped.

    \b
    Example:
      dualcarry sweep sweep.yaml -o results.parquet
    """
    from ..sweep import load_spec, run_sweep

    target = check_file(output or Path("results.parquet"), "results")
    assert target is not None
    checked = load_spec(sweep_file)  # every entry checked before any work (exit 2)
    outcome = run_sweep(checked, target, engine.build(progress=not no_progress))
    if as_json:
        emit_json(outcome.to_dict())
    say(
        f"{outcome.total} runs: {outcome.computed} run now, {outcome.skipped} already done"
        + (f", on {outcome.workers} workers in {outcome.wall_time:.1f} s" if outcome.computed else ""),
        as_json,
    )
    say_wrote([target], as_json)


@sweep_group.command("report")
@click.argument("results", type=click.Path(path_type=Path))
@click.option("--plot", "plot_out", type=click.Path(dir_okay=False, path_type=Path), help="Write a PNG plot.")
@click.option("--by", "by", multiple=True, metavar="COLUMNS", help="Group by these columns.  [default: map,config]")
@json_option("Print the report as JSON on stdout.")
@output_option("file", help="Write the JSON report to this file.")
def report_cmd(results: Path, plot_out: Path | None, by: tuple[str, ...], as_json: bool, output: Path | None) -> None:
    """Report a sweep's results: success rates, quantiles of path cost, time and max |d - l| per group, and for
    simulated flights the probability of leaving the distance limits with its 95% confidence interval.

    \b
    Example:
      dualcarry sweep report results.parquet --plot sweep.png
    """
    from ..fileio import atomic_write
    from ..sweep import report
    from .options import dumps

    for path, what in ((plot_out, "plot"), (output, "report")):
        check_file(path, what)
    columns = report.read_results(results)
    keys = split_list(by) or tuple(k for k in ("map", "config") if k in columns)
    groups = report.summarize(columns, keys)
    written: list[Path] = []
    if output is not None:
        with atomic_write(output) as handle:
            handle.write(dumps({"file": str(results), "by": list(keys), "groups": groups}, indent=2) + "\n")
        written.append(output)
    if plot_out is not None:
        written.append(report.write_plot(columns, groups, keys, plot_out))
    if as_json:
        emit_json({"file": str(results), "by": list(keys), "groups": groups})
    say(report.text(groups), as_json)
    say_wrote(written, as_json)
