"""Output files that never stay half-written: write to a temporary file beside the target, then rename."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from .errors import InputError


def _nearest_existing(folder: Path) -> Path:
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    return folder


def _check_creatable(target: Path, folder: Path, what: str) -> None:
    """``folder`` exists as a writable folder, or can be created: its nearest existing ancestor is one."""
    base = _nearest_existing(folder)
    if not base.is_dir():
        raise InputError(f"{target}: cannot write the {what}: {base} is not a folder")
    if not os.access(base, os.W_OK):
        raise InputError(f"{target}: cannot write the {what}: folder {base} is not writable")


def check_output(path: str | os.PathLike[str], what: str = "file") -> Path:
    """Refuse an output file that cannot be written (it is a folder, or its folder cannot be made or is
    read-only) with a one-line `InputError` (exit 2). Missing folders are fine: `atomic_write` creates them.
    Commands call it before their work, `atomic_write` again when writing."""
    target = Path(path)
    if target.is_dir():
        raise InputError(f"{target}: cannot write the {what}: it is a folder")
    _check_creatable(target, target.parent, what)
    return target


def check_output_dir(path: str | os.PathLike[str], what: str = "files") -> Path:
    """Like `check_output` for an output folder: an existing folder, or one that can be created."""
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise InputError(f"{target}: cannot write the {what} there: it is a file, not a folder")
    _check_creatable(target, target, what)
    return target


def make_dirs(folder: str | os.PathLike[str], what: str = "files") -> list[Path]:
    """Create ``folder`` and its missing parents; returns the folders made, outermost first."""
    folder = Path(folder)
    made: list[Path] = []
    probe = folder
    while not probe.exists() and probe != probe.parent:
        made.append(probe)
        probe = probe.parent
    made.reverse()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"{folder}: cannot create the folder for the {what}: {err.strerror or err}") from None
    return made


def remove_empty(folders: list[Path]) -> None:
    """Removes the folders `make_dirs` made (deepest first) where they are still empty."""
    for folder in reversed(folders):
        with contextlib.suppress(OSError):
            folder.rmdir()


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], mode: str = "w", **open_kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary file next to ``path`` (its missing folders created); on success it replaces ``path``, on
    any exception (KeyboardInterrupt included) it is removed, with the folders made for it, and ``path`` is left
    as it was."""
    target = check_output(path)
    made = make_dirs(target.parent, target.name)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as err:
        remove_empty(made)
        raise InputError(f"{target}: cannot write: {err.strerror or err}") from None
    # mkstemp makes the file private (0600); an output file gets the mode any new file would (0666 & ~umask),
    # so that, say, an MRS system running as another user can read its trajectories.
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    try:
        with os.fdopen(fd, mode, **open_kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        remove_empty(made)  # a folder made for this file alone goes with it
        raise


def save_figure(fig: Any, path: str | os.PathLike[str], dpi: int = 110) -> Path:
    """Lays out a matplotlib figure, writes it as a PNG through `atomic_write` and closes it."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=dpi)
    plt.close(fig)
    return Path(path)
