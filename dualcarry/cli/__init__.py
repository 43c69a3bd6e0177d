"""The `dualcarry` command. Thin: parse, call the library, turn its exceptions into exit statuses
(docs/reference.md, "Exit statuses"). Conventions every command follows, and their helpers: `options.py`."""

from __future__ import annotations

import os
import sys
from typing import Any

# One BLAS thread unless the user asks for more, set before anything imports numpy: the commands' numerical work
# is in the core, and starting OpenBLAS's pool of threads is most of numpy's import time on a small machine (60
# of 190 ms on two cores), paid by every command. Sweep workers inherit it (their parallelism is processes).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import click  # noqa: E402

from .._core import __version__  # noqa: E402
from ..errors import DualcarryError
from ..signals import TERMINATED_EXIT, SignalGuard, Terminated, stdout_gone

#: Each command's module and attribute, in the order `--help` lists them. A command's module is imported when
#: the command runs (or `--help` lists it), so `dualcarry --version` and `dualcarry plan` load only what they use.
COMMANDS: dict[str, tuple[str, str]] = {
    "map": ("map_cmd", "map_group"),
    "plan": ("plan_cmd", "plan_command"),
    "bench": ("plan_cmd", "bench_command"),
    "gripper": ("gripper_cmd", "gripper"),
    "analyze": ("analyze_cmd", "analyze_cmd"),
    "convert": ("analyze_cmd", "convert_cmd"),
    "recover": ("analyze_cmd", "recover_cmd"),
    "export": ("export_cmd", "export_cmd"),
    "simulate": ("simulate_cmd", "simulate_cmd"),
    "ros": ("ros_cmd", "ros_group"),
    "sweep": ("sweep_cmd", "sweep_group"),
    "docs": ("docs_cmd", "docs_cmd"),
}


def _click_error(message: str, status: int) -> click.ClickException:
    """A ClickException that exits with ``status`` (click reads ``exit_code`` from the class)."""
    kind = type(f"ExitStatus{status}", (click.ClickException,), {"exit_code": status})
    error: click.ClickException = kind(message)
    return error


class DualcarryGroup(click.Group):
    """Reports dualcarry's own errors as one line with their exit status (2 bad input, 1 the job failed);
    Ctrl-C exits 130, SIGTERM 143 (both after the same clean-up: atomic outputs are never left half-written);
    a reader of stdout that goes away (`--json | head -1`) ends the command quietly with exit 0."""

    def __init__(self, *args: Any, lazy: dict[str, tuple[str, str]] | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.lazy = lazy or {}  # name -> (module of dualcarry.cli, attribute): imported when first asked for

    def list_commands(self, ctx: click.Context) -> list[str]:
        return [*self.commands, *(name for name in self.lazy if name not in self.commands)]

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in self.commands and cmd_name in self.lazy:
            import importlib

            module, attr = self.lazy[cmd_name]
            self.add_command(getattr(importlib.import_module(f"{__name__}.{module}"), attr), cmd_name)
        return super().get_command(ctx, cmd_name)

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


@click.group(cls=DualcarryGroup, lazy=COMMANDS, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dualcarry")
def main() -> None:
    """Two UAVs carrying one object: plan their motion, export trajectories, drive the magnetic
    gripper, analyse flight logs.

    Every command: --json prints its result as JSON on stdout, -o names its output, maps are files or
    shipped names (dualcarry map list). The user reference: dualcarry docs (docs/reference.md).

    \b
    Example:
      dualcarry map list
      dualcarry plan narrow-passage-1 --plot plan.png
    """
