"""The documentation shipped inside the package (``dualcarry/data/docs/*.md``: the repository's ``docs/`` pages,
package data in a wheel as in a checkout), read by `dualcarry docs`.

A topic is a page's name (``reference``, ``gripper``, ...: the file stem, any case) or words of a section heading
of any page (``exports``, ``"exit statuses"``), the user reference's sections first.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .errors import InputError

#: The folder of the shipped pages. In the repository each file is a link to ``docs/NAME.md``, the one copy.
DOCS_DIR = Path(str(resources.files("dualcarry").joinpath("data", "docs")))
#: The Foxglove layouts shipped for the MCAPs dualcarry writes: ``plan`` (`dualcarry export -f mcap`, `plan --export
#: mcap`) and ``simulation`` (`dualcarry simulate -o`).
LAYOUTS_DIR = Path(str(resources.files("dualcarry").joinpath("data", "foxglove")))
LAYOUTS = ("plan", "simulation")
#: The page `dualcarry docs` prints without a topic, and whose sections are searched first.
REFERENCE = "reference"

_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*$")


@dataclass(frozen=True)
class Page:
    name: str  # the file stem, lower case
    title: str  # its first heading
    path: Path


def pages() -> list[Page]:
    """Every shipped page, the user reference first, then by name."""
    found = []
    for path in DOCS_DIR.glob("*.md"):
        text = path.read_text(encoding="utf-8")
        title = next((m.group(2) for line in text.splitlines() if (m := _HEADING.match(line))), path.stem)
        found.append(Page(path.stem.lower(), title, path))
    if not found:
        raise InputError(f"no documentation is installed in {DOCS_DIR}: reinstall dualcarry")
    return sorted(found, key=lambda p: (p.name != REFERENCE, p.name))


def _sections(text: str) -> list[tuple[int, str, int, int]]:
    """(level, heading, first line, end line) of each section of a Markdown page (headings inside code blocks
    are not headings); a section runs to the next heading of the same or a higher level."""
    lines = text.splitlines()
    heads: list[tuple[int, str, int]] = []
    fenced = False
    for i, line in enumerate(lines):
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced and (m := _HEADING.match(line)):
            heads.append((len(m.group(1)), m.group(2), i))
    out = []
    for k, (level, heading, start) in enumerate(heads):
        end = next((s for lv, _, s in heads[k + 1 :] if lv <= level), len(lines))
        out.append((level, heading, start, end))
    return out


def _words(text: str) -> str:
    return " ".join(re.sub(r"[^a-z0-9]+", " ", text.lower()).split())


def lookup(topic: str | None) -> tuple[str, str]:
    """(where it comes from, the text) of ``topic``: a whole page by its name, else the first section (the user
    reference's first) whose heading contains the topic's words. `InputError` names the topics there are."""
    every = pages()
    if topic is None:
        topic = REFERENCE
    wanted = _words(topic)
    for page in every:
        if wanted == _words(page.name):
            return str(page.path.name), page.path.read_text(encoding="utf-8")
    for page in every:
        text = page.path.read_text(encoding="utf-8")
        lines = text.splitlines()
        for level, heading, start, end in _sections(text):
            if level > 1 and wanted and re.search(rf"\b{re.escape(wanted)}\b", _words(heading)):
                return f"{page.path.name}, {heading!r}", "\n".join(lines[start:end]).rstrip() + "\n"
    raise InputError(
        f"no documentation page or section named {topic!r}; pages: {', '.join(p.name for p in every)} "
        "(dualcarry docs --list shows the sections too)"
    )


def contents() -> str:
    """The pages and the user reference's sections, one per line."""
    out = []
    for page in pages():
        out.append(f"{page.name:14s} {page.title}")
        if page.name == REFERENCE:
            text = page.path.read_text(encoding="utf-8")
            out += [f"  {heading}" for level, heading, _, _ in _sections(text) if level == 2]
    return "\n".join(out)


def layout(name: str) -> Path:
    """The shipped Foxglove layout ``name`` (one of `LAYOUTS`)."""
    if name not in LAYOUTS:
        raise InputError(f"no Foxglove layout named {name!r}; there are: {', '.join(LAYOUTS)}")
    return LAYOUTS_DIR / f"{name}.json"
