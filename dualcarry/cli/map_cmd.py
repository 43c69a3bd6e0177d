"""`dualcarry map`: check and draw map files."""

from __future__ import annotations

from pathlib import Path

import click

from ..maps import load_map
from ..maps.summary import summarize


@click.group("map")
def map_group() -> None:
    """Validate and draw map files (SPEC §1).

    \b
    Example:
      dualcarry map check maps/*.yaml
    """


@map_group.command("check")
@click.argument("maps", nargs=-1, required=True, type=click.Path(path_type=Path))
def check(maps: tuple[Path, ...]) -> None:
    """Validate MAPS; print one summary line per map (obstacles, free area, start and goal).

    Stops at the first broken map with its file, line and key (exit 2).

    \b
    Example:
      dualcarry map check maps/narrow-passage-1.yaml maps/forest.yaml
    """
    for path in maps:
        click.echo(summarize(load_map(path)))


@map_group.command("show")
@click.argument("map_file", metavar="MAP", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path), help="PNG to write (default: MAP stem + .png).")
def show(map_file: Path, output: Path | None) -> None:
    """Draw MAP as a PNG: border, obstacles, start (green) and goal (red) pairs with the object.

    \b
    Example:
      dualcarry map show maps/narrow-passage-1.yaml -o narrow-passage-1.png
    """
    from ..maps.plot import render_map  # matplotlib loads only for commands that draw

    m = load_map(map_file)
    written = render_map(m, output or Path(map_file.stem + ".png"))
    click.echo(f"wrote {written}")
