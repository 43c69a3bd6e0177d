"""The command line as a whole: every command documents itself with an example; exit statuses (SPEC §2)."""

import click
import pytest
from conftest import run_cli

from dualcarry.cli import main


def _commands(group, prefix=()):
    ctx = click.Context(group)
    for name in sorted(group.list_commands(ctx)):  # the commands load when asked for (dualcarry.cli.COMMANDS)
        command = group.get_command(ctx, name)
        yield prefix + (name,), command
        if isinstance(command, click.Group):
            yield from _commands(command, prefix + (name,))


ALL = [(" ".join(path), command) for path, command in _commands(main)]


@pytest.mark.parametrize("name, command", ALL, ids=[name for name, _ in ALL])
def test_every_command_has_help_with_an_example(name, command):
    ctx = click.Context(command, info_name=name)
    text = command.get_help(ctx)
    assert "Example" in text, f"`dualcarry {name} --help` shows no example"


def test_usage_errors_exit_2():
    result = run_cli("map", "check")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    result = run_cli("no-such-command")
    assert result.returncode == 2 and "No such command" in result.stderr


def test_version():
    result = run_cli("--version")
    assert result.returncode == 0 and "dualcarry, version" in result.stdout


def test_a_core_panic_is_one_line_and_exit_1():
    from click.testing import CliRunner

    from dualcarry.cli import DualcarryGroup

    PanicException = type("PanicException", (BaseException,), {})  # the name pyo3 gives a Rust panic

    @click.group(cls=DualcarryGroup)
    def group():
        pass

    @group.command()
    def boom():
        raise PanicException("index out of bounds\nnote: run with RUST_BACKTRACE=1")

    result = CliRunner().invoke(group, ["boom"])
    assert result.exit_code == 1
    assert result.output.strip().splitlines() == [
        "Error: internal error in the Rust core: index out of bounds note: run with RUST_BACKTRACE=1"
    ]
