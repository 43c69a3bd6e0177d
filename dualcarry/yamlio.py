"""The one YAML loader every input file is read with, and the one way a YAML error is told.

The loader is libyaml's safe loader when PyYAML was built with it (about 14 times faster than the pure-Python
one on a map file), else PyYAML's own safe loader. Both keep the nodes' marks (lines), which the one-line errors
name; their wording of a syntax error differs slightly."""

from __future__ import annotations

import yaml

LOADER: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def one_line(text: str) -> str:
    """``text`` with every run of whitespace (line breaks included) made one space."""
    return " ".join(text.split())


def describe_error(err: yaml.YAMLError) -> tuple[int | None, str]:
    """(line, problem) of a YAML error: the 1-based line when the error has a mark, and what is wrong in one
    line. A marked error names its problem (``expected ',' or ']'...``); a reader error (a control character, bytes
    that are not UTF-8) says which character, without the library's second line."""
    mark = getattr(err, "problem_mark", None) or getattr(err, "context_mark", None)
    line = mark.line + 1 if mark is not None else None
    if isinstance(err, yaml.MarkedYAMLError):
        problem = err.problem or err.context or "invalid YAML"
    elif isinstance(err, yaml.reader.ReaderError):
        what = err.character
        char = f"#x{what:04x}" if isinstance(what, int) else repr(what)
        problem = f"unacceptable character {char} at position {err.position}: {err.reason}"
    else:
        problem = str(err) or type(err).__name__
    return line, one_line(problem)
