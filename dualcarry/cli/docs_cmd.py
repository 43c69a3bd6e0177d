"""`dualcarry docs`: print the documentation installed with the package (`dualcarry.userdocs`)."""

from __future__ import annotations

import click

from .options import choice, say


@click.command("docs")
@click.argument("topic", nargs=-1)
@click.option("--list", "list_topics", is_flag=True, help="List the pages and the user reference's sections.")
@click.option(
    "--layout",
    type=choice(["plan", "simulation"]),
    default=None,
    help="Print the Foxglove layout for a plan's MCAP (export -f mcap) or a simulation's (simulate -o) instead; "
    "save it and import it in Foxglove (Layouts, Import from file).",
)
def docs_cmd(topic: tuple[str, ...], list_topics: bool, layout: str | None) -> None:
    """Print the user reference, or the page or section TOPIC: a page's name (reference, maps, planning,
    trajectories, gripper, analysis, simulation, ros, sweep, grid, architecture) or words of a section heading,
    the reference's sections first. The pages are the ones installed with this dualcarry (the repository's
    docs/ folder).

    \b
    Example:
      dualcarry docs
      dualcarry docs exports
      dualcarry docs gripper | less
      dualcarry docs --list
      dualcarry docs --layout plan > dualcarry-plan.json
    """
    from ..userdocs import contents, lookup
    from ..userdocs import layout as layout_file

    if layout is not None:
        say(layout_file(layout).read_text(encoding="utf-8").rstrip("\n"))
        return
    if list_topics:
        say(contents())
        return
    _, text = lookup(" ".join(topic) if topic else None)
    say(text.rstrip("\n"))
