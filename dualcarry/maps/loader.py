"""Strict map files (SPEC §1): YAML composed into nodes that keep their line numbers (`yamlnodes`), checked key by
key, built into a `Map`; and the map a plan was made on (`resolve_map`).

Every problem is a `MapError` whose message is one line: ``FILE:LINE: KEY.PATH: what is wrong``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from ..errors import InputError
from .model import Circle, Flight, Formation, Map, Polygon, Pose
from .yamlnodes import MapError, NodeReader, compose_yaml, node_kind

if TYPE_CHECKING:
    from ..planfile import PlanDocument


_FLIGHT_DEFAULTS = Flight()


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


def resolve_map(doc: PlanDocument, plan_file: str | Path | None = None, map_file: str | Path | None = None) -> Map:
    """Load the map a plan was made on and verify it is the same file (sha256). Looks at ``map_file`` when
    given, else at the plan's map path as written, then relative to the plan file's directory, then at the
    shipped map of the plan's map name."""
    if map_file is not None:
        candidates = [Path(map_file)]
    else:
        stored = Path(doc.map_file)
        candidates = [stored]
        if plan_file is not None and not stored.is_absolute():
            candidates.append(Path(plan_file).parent / stored)
    found = next((c for c in candidates if c.is_file()), None)
    if found is None and map_file is None:  # a shipped map, from another install or version of dualcarry
        from .shipped import shipped_path

        shipped = shipped_path(doc.map_name)
        if shipped is not None and load_map(shipped).sha256 == doc.map_sha256:
            found = shipped
    if found is None:
        raise InputError(f"{candidates[0]}: map file of the plan not found (give it with --map)")
    # The map's identity is the loader's (its file, and an occupancy map's grid YAML and image too).
    m = load_map(found)
    if m.sha256 != doc.map_sha256:
        raise InputError(
            f"{found}: map changed since the plan was made (sha256 {m.sha256[:12]}…, plan has {doc.map_sha256[:12]}…)"
        )
    return m


def parse_map(raw: bytes | str, source: str = "<map>", file: Path | None = None) -> Map:
    """Validate a map given as YAML text or bytes; `source` names it in messages."""
    data = raw.encode() if isinstance(raw, str) else raw
    sha256 = _digest(data)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise MapError(f"{source}: not UTF-8 text (byte {err.start})") from None
    reader = NodeReader(source)
    nodes = compose_yaml(text, source)
    if not nodes or nodes[0] is None:
        raise MapError(f"{source}: empty map file")
    if len(nodes) > 1:
        reader.fail(nodes[1], "", "a map file holds one YAML document, found more")
    return _build(reader, nodes[0], sha256, file)


def _digest(data: bytes) -> Callable[[], str]:
    """The sha256 of ``data``, worked out when first asked for (`Map.sha256`)."""

    def sha256() -> str:
        import hashlib  # here: its OpenSSL takes milliseconds to load, and `map check` never needs it

        return hashlib.sha256(data).hexdigest()

    return sha256


def _build(r: NodeReader, root: Node, sha256: Callable[[], str], file: Path | None) -> Map:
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
    identity: str | Callable[[], str] = sha256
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
        identity = combined_sha256(sha256(), occupancy)
    else:
        border = r.polygon(top["border"][1], "border")

    obstacles = []
    if "obstacles" in top:
        node = top["obstacles"][1]
        if isinstance(node, ScalarNode) and node.value in ("", "~", "null"):
            node = SequenceNode("tag:yaml.org,2002:seq", [], node.start_mark, node.end_mark)
        if not isinstance(node, SequenceNode):
            r.fail(node, "obstacles", f"expected a list of obstacles, got {node_kind(node)}")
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
            sha256=identity,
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
    for index in m.exact_world.obstacles_outside_border():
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


def _obstacle(r: NodeReader, node: Node, path: str) -> Polygon | Circle:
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


def _pose(r: NodeReader, node: Node, path: str) -> Pose:
    e = r.mapping(node, path, {"x", "y", "yaw_deg"}, set())
    return Pose(*(r.number(e[k][1], f"{path}.{k}") for k in ("x", "y", "yaw_deg")))


def _flight(r: NodeReader, node: Node) -> Flight:
    keys = ("altitude", "max_speed", "max_acceleration", "dt", "clearance_margin")
    e = r.mapping(node, "flight", set(), set(keys))
    values = {k: r.number(e[k][1], f"flight.{k}", positive=k != "clearance_margin") for k in keys if k in e}
    if values.get("clearance_margin", 0.0) < 0:
        margin = values["clearance_margin"]
        r.fail(e["clearance_margin"][1], "flight.clearance_margin", f"must be 0 or more, got {margin:g}")
    return Flight(**values)


#: The keys of the `object:` block: the carried object as `dualcarry simulate` flies it (docs/reference.md).
OBJECT_KEYS = ("mass", "length", "string_length")


def _object(r: NodeReader, node: Node, formation: Formation) -> dict[str, float]:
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
