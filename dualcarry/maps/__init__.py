"""Map files (SPEC §1) and the collision world of the carrying pair."""

from .loader import load_map, parse_map, resolve_map
from .model import Circle, Flight, Formation, Map, Polygon, Pose, pair_config
from .yamlnodes import MapError

__all__ = [
    "Circle",
    "Flight",
    "Formation",
    "Map",
    "MapError",
    "Polygon",
    "Pose",
    "load_map",
    "pair_config",
    "parse_map",
    "resolve_map",
]
