"""Occupancy-grid maps: a nav2 map_server YAML (``image``, ``resolution``, ``origin``, ``negate``,
``occupied_thresh``, ``free_thresh``, ``mode``) and its PGM/PNG image, read exactly as map_server reads them.

map_server (nav2_map_server's map_io, Jazzy and later) turns the image into ``nav_msgs/OccupancyGrid`` values:
the image is converted to 8-bit gray by GraphicsMagick (Rec. 601 luma of the 16-bit channels, rounded, then
truncated to 8 bits), and with ``p = gray / 255`` in float32 (``1 − p`` unless ``negate``):

- trinary: 100 where ``p ≥ occupied_thresh``, 0 where ``p ≤ free_thresh`` (free wins), else −1 (unknown);
- scale: the same, and in between ``round((p − free) / (occupied − free) · 100)``;
- raw: the gray value itself where it is 0..100, else −1;
- trinary and scale: a pixel with alpha below 255 is unknown.

The pair may use exactly the cells map_server calls free (0), and the unknown ones (−1) when the map file says
``unknown: free``; every other cell (occupied, and scale mode's graded values) is an obstacle. See docs/maps.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from yaml.nodes import MappingNode, Node, SequenceNode

from .. import _core
from .yamlnodes import MapError, NodeReader, compose_yaml, node_kind

MODES = ("trinary", "scale", "raw")
UNKNOWN_POLICIES = ("obstacle", "free")
#: Occupancy values of ``nav_msgs/OccupancyGrid``.
FREE, OCCUPIED, UNKNOWN = 0, 100, -1
#: The largest grid read (cells): the core's one limit for the collision world and the grid layer.
MAX_CELLS = _core.MAX_GRID_CELLS


@dataclass(frozen=True)
class GridYaml:
    """The parameters of a map_server YAML, as map_server's ``LoadParameters`` holds them."""

    source: Path
    image: Path  # resolved: relative names are relative to the YAML's folder
    resolution: float
    origin: tuple[float, float, float]  # x, y of the lower-left pixel's corner, yaw (radians)
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str
    image_key: str  # "FILE:LINE: image", for messages about the image file


@dataclass(frozen=True)
class OccupancyGrid:
    """An occupancy grid as map_server publishes it, plus what dualcarry may fly through.

    ``values`` (H, W) int8 in ``nav_msgs/OccupancyGrid`` order: row 0 is the image's bottom row, so cell
    (r, c) covers ``[c·res, (c+1)·res] × [r·res, (r+1)·res]`` of the grid frame (origin at ``origin[:2]``,
    turned by ``origin[2]``). ``unknown``: whether unknown cells are obstacles ("obstacle") or free ("free").
    """

    params: GridYaml
    values: np.ndarray
    unknown: str
    sha256: str  # of the YAML's and the image's bytes

    @property
    def rows(self) -> int:
        return int(self.values.shape[0])

    @property
    def cols(self) -> int:
        return int(self.values.shape[1])

    @property
    def resolution(self) -> float:
        return self.params.resolution

    @property
    def origin(self) -> tuple[float, float, float]:
        return self.params.origin

    @property
    def blocked(self) -> np.ndarray:
        """(H, W) bool, row 0 at the bottom: the cells the pair may not touch."""
        free: np.ndarray = self.values == FREE
        if self.unknown == "free":
            free |= self.values == UNKNOWN
        return ~free

    def to_world(self, u: Any, v: Any) -> np.ndarray:
        """World coordinates (N, 2) of grid-frame points (metres along the columns ``u`` and rows ``v``)."""
        x0, y0, yaw = self.origin
        u, v = np.asarray(u, dtype=float), np.asarray(v, dtype=float)
        c, s = math.cos(yaw), math.sin(yaw)
        if yaw == 0.0:
            return np.column_stack([x0 + u, y0 + v])
        return np.column_stack([x0 + c * u - s * v, y0 + s * u + c * v])

    def corners(self) -> np.ndarray:
        """The grid's extent (the map's border), (4, 2), counter-clockwise from the origin."""
        w, h = self.cols * self.resolution, self.rows * self.resolution
        return self.to_world([0.0, w, w, 0.0], [0.0, 0.0, h, h])

    def pixel_box(self, row: int, col: int, rows: int, cols: int) -> tuple[int, int, int, int]:
        """The image pixels (x0, y0, x1, y1), inclusive, counted from the image's top-left corner, of the
        cell rectangle rows ``row..row+rows``, columns ``col..col+cols`` (row 0 at the bottom)."""
        return col, self.rows - (row + rows), col + cols - 1, self.rows - 1 - row

    def counts(self) -> dict[str, int]:
        """Cells map_server calls free, occupied (100), unknown (−1) and in between (scale mode's 1..99)."""
        v = self.values
        free, occupied, unknown = int((v == FREE).sum()), int((v == OCCUPIED).sum()), int((v == UNKNOWN).sum())
        return {"free": free, "occupied": occupied, "unknown": unknown, "graded": v.size - free - occupied - unknown}


# ---------------------------------------------------------------------------------------------------------
# The YAML


def read_grid_yaml(path: str | Path) -> GridYaml:
    """Parse a map_server YAML; every problem is a `MapError` naming the file, the line and the key."""
    path = Path(path)
    source = str(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as err:
        raise MapError(f"{source}: cannot read occupancy grid YAML: {err.strerror or err}") from None
    except UnicodeDecodeError as err:
        raise MapError(f"{source}: not UTF-8 text (byte {err.start})") from None
    r = NodeReader(source)
    documents = compose_yaml(text, source)
    if len(documents) > 1:
        r.fail(documents[1], "", "an occupancy grid YAML holds one document, found more")
    root = documents[0] if documents else None
    if root is None:
        raise MapError(f"{source}: empty occupancy grid YAML")
    if not isinstance(root, MappingNode):
        r.fail(root, "", f"expected a mapping of map_server keys, got {node_kind(root)}")
    # map_server reads the keys it knows and ignores the rest; so does this reader.
    entries: dict[str, tuple[Node, Node]] = {}
    for key_node, value_node in root.value:
        key = r.scalar(key_node, "")
        if isinstance(key, str):
            if key in entries:
                r.fail(key_node, key, "duplicate key")
            entries[key] = (key_node, value_node)
    for key in ("image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate"):
        if key not in entries:
            r.fail(root, key, "missing required key")

    image_node = entries["image"][1]
    image_name = r.scalar(image_node, "image")
    if not isinstance(image_name, str) or not image_name.strip():
        r.fail(image_node, "image", f"expected the image file name, got {image_name!r}")
    image = Path(image_name)
    if not image.is_absolute():
        image = path.parent / image

    resolution = r.number(entries["resolution"][1], "resolution", positive=True)
    onode = entries["origin"][1]
    if not (isinstance(onode, SequenceNode) and len(onode.value) == 3):
        r.fail(onode, "origin", f"expected [x, y, yaw], got {node_kind(onode)}")
    origin = tuple(r.number(v, f"origin[{i}]") for i, v in enumerate(onode.value))

    thresholds = {}
    for key in ("occupied_thresh", "free_thresh"):
        value = r.number(entries[key][1], key)
        if not 0.0 <= value <= 1.0:
            r.fail(entries[key][1], key, f"must be between 0 and 1, got {value:g}")
        thresholds[key] = value
    if not thresholds["free_thresh"] < thresholds["occupied_thresh"]:
        r.fail(
            entries["free_thresh"][1],
            "free_thresh",
            f"thresholds out of order: free_thresh {thresholds['free_thresh']:g} must be below "
            f"occupied_thresh {thresholds['occupied_thresh']:g}",
        )

    nnode = entries["negate"][1]
    negate = r.scalar(nnode, "negate")
    if negate not in (0, 1) or (isinstance(negate, float)):
        r.fail(nnode, "negate", f"expected 0 or 1, got {negate!r}")

    mode = "trinary"
    if "mode" in entries:
        mnode = entries["mode"][1]
        value = r.scalar(mnode, "mode")
        mode = value.lower() if isinstance(value, str) else str(value)
        if mode not in MODES:
            r.fail(mnode, "mode", f"unknown mode {value!r} (map_server knows {', '.join(MODES)})")

    return GridYaml(
        source=path,
        image=image,
        resolution=resolution,
        origin=(origin[0], origin[1], origin[2]),
        negate=bool(negate),
        occupied_thresh=thresholds["occupied_thresh"],
        free_thresh=thresholds["free_thresh"],
        mode=mode,
        image_key=f"{source}:{image_node.start_mark.line + 1}: image",
    )


# ---------------------------------------------------------------------------------------------------------
# The image, as GraphicsMagick gives it to map_server


def _luma(rgb: np.ndarray) -> np.ndarray:
    """GraphicsMagick's 8-bit gray of 8-bit RGB (Q16 build, as Debian and Ubuntu ship it): Rec. 601 luma of the
    16-bit channel values, rounded, then scaled to 8 bits by truncating division (checked on all 2²⁴ colours
    against the library by benches/occupancy_reference.py)."""
    r16, g16, b16 = (rgb[..., i].astype(np.float64) * 257.0 for i in range(3))
    return (np.floor(0.299 * r16 + 0.587 * g16 + 0.114 * b16 + 0.5) // 257.0).astype(np.uint8)


def _pnm_maxval(raw: bytes) -> int | None:
    """The maxval of a PGM/PPM header (None for other files and for bitmaps, which have none)."""
    if len(raw) < 2 or raw[:1] != b"P" or raw[1:2] not in (b"2", b"3", b"5", b"6"):
        return None
    tokens: list[bytes] = []
    pos = 2
    while len(tokens) < 3 and pos < len(raw):
        if raw[pos : pos + 1] == b"#":
            end = raw.find(b"\n", pos)
            pos = len(raw) if end < 0 else end + 1
        elif raw[pos : pos + 1].isspace():
            pos += 1
        else:
            end = pos
            while end < len(raw) and not raw[end : end + 1].isspace() and raw[end : end + 1] != b"#":
                end += 1
            tokens.append(raw[pos:end])
            pos = end
    try:
        return int(tokens[2])
    except (IndexError, ValueError):
        return None


def read_image(path: Path, where: str = "image") -> tuple[np.ndarray, np.ndarray | None]:
    """The image's 8-bit gray (H, W) uint8, image row 0 at the top, and its alpha (H, W) uint8 or None when it
    has none, as GraphicsMagick hands them to map_server. Raises `MapError` naming ``where``."""
    from PIL import Image, UnidentifiedImageError

    try:
        raw = path.read_bytes()
    except OSError as err:
        raise MapError(f"{where}: cannot read image file {path}: {err.strerror or err}") from None
    maxval = _pnm_maxval(raw)
    if maxval is not None and maxval not in (255, 65535):
        raise MapError(f"{where}: {path}: PGM/PPM maxval {maxval}; only 255 and 65535 are read the way map_server does")
    if raw[:8] == b"\x89PNG\r\n\x1a\n" and len(raw) >= 26 and raw[24] == 16 and raw[25] in (2, 4, 6):
        raise MapError(f"{where}: {path}: 16-bit colour or grey+alpha PNG is not supported; save it with 8 bits")
    import io

    try:
        with Image.open(io.BytesIO(raw)) as im:
            im.load()
            mode = im.mode
            info = dict(im.info)
            image: Image.Image = im
            if mode == "P" or mode == "PA":
                image = im.convert("RGBA" if mode == "PA" or "transparency" in info else "RGB")
                mode = image.mode
            pixels = np.asarray(image)
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as err:
        raise MapError(f"{where}: {path}: not a readable image ({' '.join(str(err).split())})") from None
    if pixels.ndim < 2 or pixels.size == 0:
        raise MapError(f"{where}: {path}: the image has no pixels")
    alpha = None
    transparent = info.get("transparency")
    if mode == "1":
        gray = np.where(pixels, 255, 0).astype(np.uint8)
    elif mode == "L":
        gray = pixels.astype(np.uint8)
        if isinstance(transparent, int):
            alpha = np.where(pixels == transparent, 0, 255).astype(np.uint8)
    elif mode == "LA":
        gray, alpha = pixels[..., 0].astype(np.uint8), pixels[..., 1].astype(np.uint8)
    elif mode in ("I", "I;16", "I;16B", "I;16L"):
        wide = pixels.astype(np.int64)
        if wide.min() < 0 or wide.max() > 65535:
            raise MapError(f"{where}: {path}: pixel values outside 0..65535")
        gray = (wide // 257).astype(np.uint8)
        if isinstance(transparent, int):
            alpha = np.where(wide == transparent, 0, 255).astype(np.uint8)
    elif mode == "RGB":
        # GraphicsMagick 1.3 gives an RGB PNG with a tRNS colour an alpha channel, but every pixel opaque, so
        # the colour is ignored here too (benches/occupancy_reference.py).
        gray = _luma(pixels)
    elif mode == "RGBA":
        gray, alpha = _luma(pixels), pixels[..., 3].astype(np.uint8)
    else:
        raise MapError(f"{where}: {path}: image mode {mode} is not supported (gray, RGB, RGBA or palette)")
    return np.ascontiguousarray(gray), alpha


def occupancy_values(gray: np.ndarray, alpha: np.ndarray | None, params: GridYaml) -> np.ndarray:
    """map_server's occupancy values (H, W) int8 for the image's gray and alpha, image row 0 at the top.

    As map_io computes them: float32 arrays, the thresholds converted to float32, scale mode's fraction
    rounded half away from zero (Eigen's ``round``), raw mode's gray cast to int8 (so 128..255 wrap negative).
    """
    if params.mode == "raw":
        wrapped = gray.astype(np.int8)
        return np.where((wrapped < FREE) | (wrapped > OCCUPIED), np.int8(UNKNOWN), wrapped).astype(np.int8)
    f32 = np.float32
    p = gray.astype(f32) / f32(255.0)
    if not params.negate:
        p = f32(1.0) - p
    occupied_t, free_t = f32(params.occupied_thresh), f32(params.free_thresh)
    out = np.full(gray.shape, UNKNOWN, dtype=np.int8)
    out[p >= occupied_t] = OCCUPIED
    out[p <= free_t] = FREE
    if params.mode == "scale":
        between = (p > free_t) & (p < occupied_t)
        scaled = ((p - free_t) / f32(params.occupied_thresh - params.free_thresh)) * f32(100.0)
        low = np.floor(scaled)
        rounded = np.where(scaled - low >= f32(0.5), low + f32(1.0), low)
        out[between] = rounded[between].astype(np.int8)
    if alpha is not None:
        out[alpha < 255] = UNKNOWN
    return out


def _file_sha256(*paths: Path) -> str:
    import hashlib  # here, not at the top: this module loads with every map, hashlib's OpenSSL only for grids

    h = hashlib.sha256()
    for p in paths:
        data = p.read_bytes()
        h.update(len(data).to_bytes(8, "little"))
        h.update(data)
    return h.hexdigest()


def combined_sha256(map_sha256: str, grid: OccupancyGrid) -> str:
    """The identity of an occupancy map: its file's sha256 and the grid's (YAML and image), hashed together, so
    a plan made on it no longer matches once the image changes."""
    import hashlib

    return hashlib.sha256(f"{map_sha256}:{grid.sha256}".encode()).hexdigest()


def load_occupancy(path: str | Path, unknown: str = "obstacle") -> OccupancyGrid:
    """Read a map_server YAML and its image; ``unknown`` says whether unknown cells are obstacles or free."""
    if unknown not in UNKNOWN_POLICIES:
        raise MapError(f"unknown must be one of {', '.join(UNKNOWN_POLICIES)}, not {unknown!r}")
    params = read_grid_yaml(path)
    where = params.image_key
    gray, alpha = read_image(params.image, where)
    if gray.size > MAX_CELLS:
        raise MapError(f"{where}: {params.image}: {gray.shape[1]} × {gray.shape[0]} pixels, more than {MAX_CELLS}")
    values = occupancy_values(gray, alpha, params)[::-1].copy()  # nav_msgs order: row 0 at the bottom
    digest = _file_sha256(params.source, params.image)
    return OccupancyGrid(params=params, values=values, unknown=unknown, sha256=digest)


def occupancy_from_node(r: NodeReader, node: Node, base: Path) -> OccupancyGrid:
    """The map file's ``occupancy`` value: a map_server YAML path (relative to the map file's folder) or a
    mapping ``{file: PATH, unknown: obstacle|free}``."""
    unknown = "obstacle"
    file_node = node
    if isinstance(node, MappingNode):
        entries = r.mapping(node, "occupancy", {"file"}, {"unknown"})
        file_node = entries["file"][1]
        if "unknown" in entries:
            unode = entries["unknown"][1]
            unknown = r.text(unode, "occupancy.unknown")
            if unknown not in UNKNOWN_POLICIES:
                r.fail(unode, "occupancy.unknown", f"expected one of {', '.join(UNKNOWN_POLICIES)}, got {unknown!r}")
        key = "occupancy.file"
    else:
        key = "occupancy"
    name = r.text(file_node, key)
    target = Path(name)
    if not target.is_absolute():
        target = base / target
    if not target.is_file():
        r.fail(file_node, key, f"occupancy grid YAML {target} does not exist")
    return load_occupancy(target, unknown)
