"""The YAML node toolkit of every strict file the maps read (map files, map_server YAMLs): YAML composed into nodes
that keep their line numbers, and `NodeReader`, which checks them key by key. Every problem is a `MapError` whose
message is one line: ``FILE:LINE: KEY.PATH: what is wrong``."""

from __future__ import annotations

import math
from typing import Any, NoReturn

import numpy as np
import yaml
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from .. import _core
from ..errors import InputError
from ..yamlio import LOADER, describe_error


class MapError(InputError):
    """A map file that cannot be used; the message names the file, the line and the key path."""


_SCALARS = SafeConstructor()
_LINE_BREAKS = {ord(c): repr(c)[1:-1] for c in "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"}


class NodeReader:
    """Walks the composed YAML tree; `fail` raises with the file, a node's line and a key path."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, node: Node | None, path: str, message: str) -> NoReturn:
        line = f":{node.start_mark.line + 1}" if node is not None else ""
        where = f" {path}:" if path else ""
        text = f"{self.source}{line}:{where} {message}"
        # One line, whatever the file holds: keys and values are echoed with their line breaks escaped.
        raise MapError(text.translate(_LINE_BREAKS))

    def mapping(self, node: Node, path: str, required: set[str], optional: set[str]) -> dict[str, tuple[Node, Node]]:
        if not isinstance(node, MappingNode):
            self.fail(node, path, f"expected a mapping, got {node_kind(node)}")
        entries: dict[str, tuple[Node, Node]] = {}
        for key_node, value_node in node.value:
            key = self.scalar(key_node, path)
            if not isinstance(key, str):
                self.fail(key_node, path, f"keys must be names, got {key!r}")
            child = f"{path}.{key}" if path else key
            if key in entries:
                self.fail(key_node, child, "duplicate key")
            if key not in required | optional:
                allowed = ", ".join(sorted(required | optional))
                self.fail(key_node, child, f"unknown key (allowed here: {allowed})")
            entries[key] = (key_node, value_node)
        for key in sorted(required - entries.keys()):
            self.fail(node, f"{path}.{key}" if path else key, "missing required key")
        return entries

    def scalar(self, node: Node, path: str) -> Any:
        if not isinstance(node, ScalarNode):
            self.fail(node, path, f"expected a single value, got {node_kind(node)}")
        try:
            return _SCALARS.construct_object(node)
        except (ConstructorError, ValueError) as err:
            self.fail(node, path, f"unreadable value: {err}")

    def number(self, node: Node, path: str, positive: bool = False) -> float:
        value = self.scalar(node, path)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(node, path, f"expected a number, got {describe_value(value)}")
        if not math.isfinite(value):
            self.fail(node, path, f"expected a finite number, got {value}")
        if positive and value <= 0:
            self.fail(node, path, f"must be positive, got {value:g}")
        return float(value)

    def text(self, node: Node, path: str) -> str:
        value = self.scalar(node, path)
        if not isinstance(value, str) or not value.strip():
            self.fail(node, path, f"expected a non-empty text, got {describe_value(value)}")
        return value

    def point(self, node: Node, path: str) -> list[float]:
        if not isinstance(node, SequenceNode) or len(node.value) != 2:
            self.fail(node, path, f"expected a point [x, y], got {node_kind(node)}")
        return [self.number(v, f"{path}[{i}]") for i, v in enumerate(node.value)]

    def polygon(self, node: Node, path: str) -> np.ndarray:
        if not isinstance(node, SequenceNode):
            self.fail(node, path, f"expected a list of points, got {node_kind(node)}")
        if len(node.value) < 3:
            self.fail(node, path, f"a polygon needs at least 3 points, got {len(node.value)}")
        points = np.array([self.point(v, f"{path}[{i}]") for i, v in enumerate(node.value)])
        crossing = _core_self_intersection(points)
        if crossing is not None:
            i, j = crossing
            self.fail(
                node,
                path,
                f"self-intersecting polygon: edge {i} (points {i}-{(i + 1) % len(points)}) "
                f"meets edge {j} (points {j}-{(j + 1) % len(points)})",
            )
        if _area(points) <= 0:
            self.fail(node, path, "polygon has no area")
        return points


def _core_self_intersection(points: np.ndarray) -> tuple[int, int] | None:
    return _core.polygon_self_intersection(points.tolist())


def _area(points: np.ndarray) -> float:
    return float(_core.polygon_area(points.tolist()))


def node_kind(node: Node) -> str:
    """What a node is, for messages: "a mapping", "a list of 3", the scalar's text, or "nothing"."""
    if isinstance(node, MappingNode):
        return "a mapping"
    if isinstance(node, SequenceNode):
        return f"a list of {len(node.value)}"
    return f"{node.value!r}" if isinstance(node, ScalarNode) else "nothing"


def describe_value(value: Any) -> str:
    """A scalar's value with its type, for messages."""
    return "nothing" if value is None else f"{type(value).__name__} {value!r}"


def compose_yaml(text: str, source: str) -> list[Node]:
    """The YAML documents of ``text`` as node trees (keeping their lines); a syntax error is a one-line `MapError`."""
    try:
        return list(yaml.compose_all(text, Loader=LOADER))
    except yaml.YAMLError as err:
        line, problem = describe_error(err)
        kind = "YAML syntax error" if isinstance(err, yaml.MarkedYAMLError) else "YAML error"
        raise MapError(f"{source}{'' if line is None else f':{line}'}: {kind}: {problem}") from None
