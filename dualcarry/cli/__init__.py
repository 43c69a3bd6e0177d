"""The `dualcarry` command. Thin: parse, call the library, turn its exceptions into exit statuses
(docs/reference.md, "Exit statuses"). Conventions every command follows, and their helpers: `options.py`."""

from __future__ import annotations

import sys
from typing import Any

import click

from .._core import __version__
from ..errors import DualcarryError
from ..signals import TERMINATED_EXIT, SignalGuard, Terminated, stdout_gone


def _click_error(message: str, status: int) -> click.ClickException:
    """A ClickException that exits with ``status`` (click reads ``exit_code`` from the class)."""
    kind = type(f"ExitStatus{status}", (click.ClickException,), {"exit_code": status})
    error: click.ClickException = kind(message)
    return error


class DualcarryGroup(click.Group):
    """Reports dualcarry's own errors as one line with their exit status (2 bad input, 1 the job failed);
    Ctrl-C exits 130, SIGTERM 143 (both after the same clean-up: atomic outputs are never left half-written);
    a reader of stdout that goes away (`--json | head -1`) ends the command quietly with exit 0."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            with SignalGuard():
                return super().invoke(ctx)
        except DualcarryError as err:
            raise _click_error(str(err), err.exit_code) from None
        except Terminated:
            click.echo("terminated", err=True)
            sys.exit(TERMINATED_EXIT)
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            sys.exit(130)
        except BrokenPipeError:
            stdout_gone()
            sys.exit(0)
        except BaseException as err:
            # A Rust panic reaches Python as pyo3's PanicException (a BaseException); it is a bug in the core,
            # but the user still gets one line and exit 1, not a traceback.
            if type(err).__name__ != "PanicException":
                raise
            raise _click_error(f"internal error in the Rust core: {' '.join(str(err).split())}", 1) from None


@click.group(cls=DualcarryGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dualcarry")
def main() -> None:
    """Two UAVs carrying one object: plan their motion, export trajectories, drive the magnetic
    gripper, analyse flight logs.

    Every command: --json prints its result as JSON on stdout, -o names its output, maps are files or
    shipped names (dualcarry map list). The user reference: docs/reference.md.

    \b
    Example:
      dualcarry map list
      dualcarry plan narrow-passage-1 --plot plan.png
    """


from .map_cmd import map_group  # noqa: E402

main.add_command(map_group)
from .plan_cmd import bench_command, plan_command  # noqa: E402

main.add_command(plan_command)
main.add_command(bench_command)

from .gripper_cmd import gripper as _gripper  # noqa: E402

main.add_command(_gripper)

from .analyze_cmd import analyze_cmd, convert_cmd, recover_cmd  # noqa: E402

main.add_command(analyze_cmd)
main.add_command(convert_cmd)
main.add_command(recover_cmd)

from .export_cmd import export_cmd  # noqa: E402

main.add_command(export_cmd)

from .simulate_cmd import simulate_cmd  # noqa: E402

main.add_command(simulate_cmd)

from .ros_cmd import ros_group  # noqa: E402

main.add_command(ros_group)

from .sweep_cmd import sweep_group  # noqa: E402

main.add_command(sweep_group)
