"""The shipped maps (``maps/*.yaml`` at the repository's top level, written by ``scripts/make_maps.py``): the
thesis's four Table 6.1 benchmark maps and its four chapter 7 experiment maps.

They have one source, the top-level ``maps/`` folder. The package reaches it through the link
``dualcarry/data/maps -> ../../maps``; the wheel's ``include`` (pyproject's ``[tool.maturin]``) takes the files
through that link and carries them inside the package (``dualcarry/data/maps/`` in site-packages, no top-level
``maps`` folder there), so an installed wheel finds them at the same place in the package as a checkout or an
editable install does.

Every command and `dualcarry.load_map` take a shipped map by its name (``narrow-passage-1``) wherever they take
a map file; a file that exists always wins over a shipped name.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

#: The folder of the shipped map files: the package's ``data/maps``, resolved (in a checkout, through the link, the
#: top-level ``maps/``; in an installed wheel, the copy inside the package).
SHIPPED_DIR = Path(str(resources.files("dualcarry").joinpath("data", "maps"))).resolve()
_SUFFIXES = (".yaml", ".yml")


def shipped_names() -> list[str]:
    """The names of the shipped maps, sorted (a map's name is its file stem and its ``name:`` key)."""
    return sorted(p.stem for p in SHIPPED_DIR.glob("*.yaml"))


def shipped_path(name: str) -> Path | None:
    """The file of the shipped map ``name`` (``forest`` or ``forest.yaml``), or None."""
    stem = name[: -len(Path(name).suffix)] if Path(name).suffix in _SUFFIXES else name
    if not stem or os.sep in stem or (os.altsep and os.altsep in stem):
        return None
    candidate = SHIPPED_DIR / f"{stem}.yaml"
    return candidate if candidate.is_file() else None


def resolve_map_path(name_or_path: str | os.PathLike[str]) -> Path:
    """A map argument as a file: the path when it exists, else the shipped map of that name, else the path
    unchanged (reading it then fails with the file's name and a hint at `dualcarry map list`)."""
    path = Path(name_or_path)
    if path.exists():
        return path
    return shipped_path(str(name_or_path)) or path


def missing_map_hint(path: Path) -> str:
    """What to say when a map argument is neither a file nor a shipped name."""
    near = shipped_path(path.name)
    if near is not None:
        return f"; the shipped map is named {near.stem!r} (without a folder)"
    return f"; shipped maps: {', '.join(shipped_names())} (dualcarry map list)"
