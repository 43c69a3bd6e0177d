"""Planner parameter files: a YAML or JSON mapping of `PlanParams` field names to values (docs/planning.md), or a
plan file, whose stored parameters are taken."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml

from .._core import PlanParams
from ..errors import InputError
from ..yamlio import LOADER, describe_error


def read_parameters(path: str | Path) -> dict[str, Any]:
    """The fields a parameter file sets, each checked by `PlanParams` (unknown name, type, range: `InputError`
    naming the file and the field). ``.json`` files are read as JSON, everything else as YAML."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"{path}: cannot read the parameter file: {getattr(err, 'strerror', None) or err}") from None
    try:
        data = json.loads(text) if path.suffix.lower() == ".json" else yaml.load(text, Loader=LOADER)
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: line {err.lineno}: not valid JSON: {err.msg}") from None
    except yaml.YAMLError as err:
        line, problem = describe_error(err)
        where = f"line {line}: " if line is not None else ""
        raise InputError(f"{path}: {where}not valid YAML: {problem}") from None
    if isinstance(data, dict) and data.get("format") == "dualcarry-plan":
        data = data.get("parameters")
    if data is None:
        return {}
    if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):
        raise InputError(f"{path}: a parameter file is a mapping of parameter names to values")
    try:
        PlanParams(**data)
    except (TypeError, ValueError) as err:
        raise InputError(f"{path}: {err}") from None
    return dict(data)
