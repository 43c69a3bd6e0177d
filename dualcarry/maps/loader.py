"""Strict map files (SPEC §1): YAML composed into nodes that keep their line numbers, checked key by key.

Every problem is a `MapError` whose message is one line: ``FILE:LINE: KEY.PATH: what is wrong``.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
import yaml
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from ..errors import InputError
from .model import Circle, Flight, Formation, Map, Polygon, Pose


class MapError(InputError):
    """A map file that cannot be used; the message names the file, the line and the key path."""


_SCALARS = SafeConstructor()
_LINE_BREAKS = {ord(c): repr(c)[1:-1] for c in "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"}
_FLIGHT_DEFAULTS = Flight()


class _Reader:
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
            self.fail(node, path, f"expected a mapping, got {_kind(node)}")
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
            self.fail(node, path, f"expected a single value, got {_kind(node)}")
        try:
            return _SCALARS.construct_object(node)
        except (ConstructorError, ValueError) as err:
            self.fail(node, path, f"unreadable value: {err}")

    def number(self, node: Node, path: str, positive: bool = False) -> float:
        value = self.scalar(node, path)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(node, path, f"expected a number, got {_describe(value)}")
        if not math.isfinite(value):
            self.fail(node, path, f"expected a finite number, got {value}")
        if positive and value <= 0:
            self.fail(node, path, f"must be positive, got {value:g}")
        return float(value)

    def text(self, node: Node, path: str) -> str:
        value = self.scalar(node, path)
        if not isinstance(value, str) or not value.strip():
            self.fail(node, path, f"expected a non-empty text, got {_describe(value)}")
        return value

    def point(self, node: Node, path: str) -> list[float]:
        if not isinstance(node, SequenceNode) or len(node.value) != 2:
            self.fail(node, path, f"expected a point [x, y], got {_kind(node)}")
        return [self.number(v, f"{path}[{i}]") for i, v in enumerate(node.value)]

    def polygon(self, node: Node, path: str) -> np.ndarray:
        if not isinstance(node, SequenceNode):
            self.fail(node, path, f"expected a list of points, got {_kind(node)}")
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
    from .. import _core

    return _core.polygon_self_intersection(points.tolist())


def _area(points: np.ndarray) -> float:
    from .. import _core

    return float(_core.polygon_area(points.tolist()))


def _kind(node: Node) -> str:
    if isinstance(node, MappingNode):
        return "a mapping"
    if isinstance(node, SequenceNode):
        return f"a list of {len(node.value)}"
    return f"{node.value!r}" if isinstance(node, ScalarNode) else "nothing"


def _describe(value: Any) -> str:
    return "nothing" if value is None else f"{type(value).__name__} {value!r}"


def load_map(path: str | Path) -> Map:
    """Read and validate a map file (docs/reference.md, "Map file"), or a shipped map by its name
    (``"narrow-passage-1"``). Raises `MapError` with a one-line message."""
    from .shipped import missing_map_hint, resolve_map_path

    path = resolve_map_path(path)
    try:
        raw = path.read_bytes()
    except OSError as err:
        hint = missing_map_hint(path) if isinstance(err, FileNotFoundError) else ""
        raise MapError(f"{path}: cannot read map: {err.strerror or err}{hint}") from None
    return parse_map(raw, source=str(path), file=path)


def parse_map(raw: bytes | str, source: str = "<map>", file: Path | None = None) -> Map:
    """Validate a map given as YAML text or bytes; `source` names it in messages."""
    data = raw.encode() if isinstance(raw, str) else raw
    sha256 = hashlib.sha256(data).hexdigest()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise MapError(f"{source}: not UTF-8 text (byte {err.start})") from None
    reader = _Reader(source)
    nodes = compose_yaml(text, source)
    if not nodes or nodes[0] is None:
        raise MapError(f"{source}: empty map file")
    if len(nodes) > 1:
        reader.fail(nodes[1], "", "a map file holds one YAML document, found more")
    return _build(reader, nodes[0], sha256, file)


def compose_yaml(text: str, source: str) -> list[Node]:
    """The YAML documents of ``text`` as node trees (keeping their lines); a syntax error is a one-line `MapError`."""
    try:
        return list(yaml.compose_all(text, Loader=yaml.SafeLoader))
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = f":{mark.line + 1}" if mark is not None else ""
        problem = " ".join(str(err.problem or err.context or "invalid YAML").split())
        raise MapError(f"{source}{line}: YAML syntax error: {problem}") from None
    except yaml.YAMLError as err:
        raise MapError(f"{source}: YAML error: {' '.join(str(err).split())}") from None


def _build(r: _Reader, root: Node, sha256: str, file: Path | None) -> Map:
    # An occupancy-grid map (docs/maps.md) takes its border from the grid instead of 'border'.
    gridded = isinstance(root, MappingNode) and any(
        isinstance(k, ScalarNode) and k.value == "occupancy" for k, _ in root.value
    )
    required = {"name", "formation", "start", "goal"} | (set() if gridded else {"border"})
    optional = {"description", "obstacles", "flight", "object"} | ({"occupancy", "border"} if gridded else set())
    top = r.mapping(root, "", required, optional)
    name = r.text(top["name"][1], "name")
    description = r.text(top["description"][1], "description") if "description" in top else ""
    occupancy = None
    if gridded:
        from .occupancy import combined_sha256, occupancy_from_node

        if "border" in top:
            r.fail(
                top["border"][0],
                "border",
                "an occupancy map's border is the grid's extent: give border or occupancy, not both",
            )
        occupancy = occupancy_from_node(r, top["occupancy"][1], file.parent if file is not None else Path("."))
        border = occupancy.corners()
        sha256 = combined_sha256(sha256, occupancy)
    else:
        border = r.polygon(top["border"][1], "border")

    obstacles = []
    if "obstacles" in top:
        node = top["obstacles"][1]
        if isinstance(node, ScalarNode) and node.value in ("", "~", "null"):
            node = SequenceNode("tag:yaml.org,2002:seq", [], node.start_mark, node.end_mark)
        if not isinstance(node, SequenceNode):
            r.fail(node, "obstacles", f"expected a list of obstacles, got {_kind(node)}")
        for i, item in enumerate(node.value):
            obstacles.append(_obstacle(r, item, f"obstacles[{i}]"))

    fnode = top["formation"][1]
    fkeys = ("ideal_distance", "min_distance", "max_distance", "uav_radius", "object_width")
    fe = r.mapping(fnode, "formation", set(fkeys), set())
    values = {k: r.number(fe[k][1], f"formation.{k}", positive=True) for k in fkeys}
    formation = Formation(**values)
    if formation.min_distance > formation.ideal_distance:
        r.fail(
            fe["min_distance"][1],
            "formation.min_distance",
            f"min_distance {formation.min_distance:g} is greater than ideal_distance {formation.ideal_distance:g}",
        )
    if formation.ideal_distance > formation.max_distance:
        r.fail(
            fe["ideal_distance"][1],
            "formation.ideal_distance",
            f"ideal_distance {formation.ideal_distance:g} is greater than max_distance {formation.max_distance:g}",
        )

    start = _pose(r, top["start"][1], "start")
    goal = _pose(r, top["goal"][1], "goal")
    flight = _flight(r, top["flight"][1]) if "flight" in top else _FLIGHT_DEFAULTS
    carried = _object(r, top["object"][1], formation) if "object" in top else None

    try:
        m = Map(
            name=name,
            description=description,
            file=file,
            sha256=sha256,
            border=border,
            obstacles=obstacles,
            formation=formation,
            start=start,
            goal=goal,
            flight=flight,
            occupancy=occupancy,
            object=carried,
        )
    except ValueError as err:  # the core refused the geometry; say where
        r.fail(root, "", f"unusable geometry: {err}")
    for index in m.world.obstacles_outside_border():
        r.fail(
            _line_node(root, obstacles[index].line), f"obstacles[{index}]", "obstacle lies wholly outside the border"
        )
    for label, config in (("start", m.start_config), ("goal", m.goal_config)):
        why = m.explain(config)
        if why is not None:
            r.fail(top[label][1], label, f"{label} configuration is infeasible: {why}")
    return m


def _line_node(root: Node, line: int) -> Node:
    """A stand-in node carrying a known line, for checks made after the tree was walked."""
    mark = yaml.Mark("", 0, line - 1, 0, None, None)  # type: ignore[arg-type]  # no buffer, as PyYAML allows
    return ScalarNode("tag:yaml.org,2002:null", "", mark, mark)


def _obstacle(r: _Reader, node: Node, path: str) -> Polygon | Circle:
    entries = r.mapping(node, path, set(), {"polygon", "circle"})
    if len(entries) != 1:
        r.fail(node, path, "an obstacle is exactly one of 'polygon' or 'circle'")
    line = node.start_mark.line + 1
    if "polygon" in entries:
        return Polygon(points=r.polygon(entries["polygon"][1], f"{path}.polygon"), line=line)
    cnode = entries["circle"][1]
    ce = r.mapping(cnode, f"{path}.circle", {"center", "radius"}, set())
    center = np.array(r.point(ce["center"][1], f"{path}.circle.center"))
    radius = r.number(ce["radius"][1], f"{path}.circle.radius", positive=True)
    return Circle(center=center, radius=radius, line=line)


def _pose(r: _Reader, node: Node, path: str) -> Pose:
    e = r.mapping(node, path, {"x", "y", "yaw_deg"}, set())
    return Pose(*(r.number(e[k][1], f"{path}.{k}") for k in ("x", "y", "yaw_deg")))


def _flight(r: _Reader, node: Node) -> Flight:
    keys = ("altitude", "max_speed", "max_acceleration", "dt")
    e = r.mapping(node, "flight", set(), set(keys))
    values = {k: r.number(e[k][1], f"flight.{k}", positive=True) for k in keys if k in e}
    return Flight(**values)


#: The keys of the `object:` block: the carried object as `dualcarry simulate` flies it (docs/reference.md).
OBJECT_KEYS = ("mass", "length", "string_length")


def _object(r: _Reader, node: Node, formation: Formation) -> dict[str, float]:
    """The `object:` block: each key a positive number; the whole checked by the core (the strings must span the
    ideal distance; a derived string length needs a bar shorter than max_distance)."""
    from .. import _core

    e = r.mapping(node, "object", set(), set(OBJECT_KEYS))
    values = {k: r.number(e[k][1], f"object.{k}", positive=True) for k in OBJECT_KEYS if k in e}
    f = formation
    try:
        _core.object_geometry(values, (f.ideal_distance, f.min_distance, f.max_distance))
    except ValueError as err:
        r.fail(node, "object", str(err).removeprefix("invalid input: "))
    return values
