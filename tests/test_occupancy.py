"""Occupancy-grid maps (issue #16): map_server YAML + image read as map_server reads them, the collision world
exact against the grid's cells, the depot planned through, and every malformed grid a one-line exit 2."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import DATA as TEST_DATA
from conftest import assert_one_line_error, run_cli
from PIL import Image

import dualcarry as dc
from dualcarry.maps.occupancy import load_occupancy

DATA = TEST_DATA / "occupancy"

# The pair of the issue: fits between the depot's shelves (gaps of about 1.6 m, an aisle of about 1 m).
DEPOT_FORMATION = ("2", "1.6", "2.4", "0.3", "0.2")


def grid_yaml(folder: Path, image: str | None, name: str = "grid.yaml", **keys) -> Path:
    """A map_server YAML in `folder` for `image` (None: no image key); `keys` override or drop (None) keys."""
    params = {
        "image": image,
        "resolution": 0.05,
        "origin": "[0.0, 0.0, 0.0]",
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.25,
        **keys,
    }
    text = "".join(f"{k}: {v}\n" for k, v in params.items() if v is not None)
    path = folder / name
    path.write_text(text)
    return path


def values_of(folder: Path, pixels, fmt: str, pil_mode: str = "L", **keys) -> np.ndarray:
    """map_server's values (image row 0 first) of a one-off image with the given pixels."""
    Image.fromarray(np.asarray(pixels, dtype=np.uint8), pil_mode).save(folder / f"img.{fmt}")
    grid = load_occupancy(grid_yaml(folder, f"img.{fmt}", **keys))
    return grid.values[::-1]


# Gray levels around the thresholds 0.65 / 0.25 (p = 1 - v/255: 89 -> 0.651, 90 -> 0.647, 191 -> 0.251, 192 -> 0.247)
LEVELS = [0, 26, 89, 90, 150, 191, 192, 205, 254, 255]


@pytest.mark.parametrize("fmt", ["pgm", "png"])
def test_each_mode_gives_map_servers_values(tmp_path, fmt):
    # Expected values derived by hand from map_io's rules (see dualcarry/maps/occupancy.py's docstring).
    expected = {
        # occupied where p >= 0.65, free where p <= 0.25, else unknown
        ("trinary", 0): [100, 100, 100, -1, -1, -1, 0, 0, 0, 0],
        # in between: round((p - 0.25) / 0.4 * 100): 90 -> 99.26, 150 -> 40.44, 191 -> 0.25
        ("scale", 0): [100, 100, 100, 99, 40, 0, 0, 0, 0, 0],
        # negate: p = v / 255
        ("trinary", 1): [0, 0, -1, -1, -1, 100, 100, 100, 100, 100],
        # 1 - p of the above: 89 -> (0.349-0.25)/0.4 = 24.8, 90 -> 25.7, 150 -> 84.7, 191 -> 99.75
        ("scale", 1): [0, 0, 25, 26, 85, 100, 100, 100, 100, 100],
        # the gray value itself where it is 0..100
        ("raw", 0): [0, 26, 89, 90, -1, -1, -1, -1, -1, -1],
        ("raw", 1): [0, 26, 89, 90, -1, -1, -1, -1, -1, -1],
    }
    for (mode, negate), want in expected.items():
        got = values_of(tmp_path, [LEVELS], fmt, negate=negate, mode=mode)
        assert got[0].tolist() == want, (mode, negate)
    # The thresholds are inclusive (map_io since Jazzy; Humble compared strictly): p = 1 is occupied at
    # occupied_thresh 1, p = 0 free at free_thresh 0.
    got = values_of(tmp_path, [LEVELS], fmt, occupied_thresh=1.0, free_thresh=0.0)
    assert got[0].tolist() == [100, -1, -1, -1, -1, -1, -1, -1, -1, 0]


def test_alpha_colour_and_bit_depth_as_graphicsmagick_gives_them(tmp_path):
    # RGBA: a pixel that is not fully opaque is unknown in trinary and scale mode, ignored in raw mode.
    rgba = [[(0, 0, 0, 255), (0, 0, 0, 254), (255, 255, 255, 255), (255, 255, 255, 0), (50, 50, 50, 255)]]
    assert values_of(tmp_path, rgba, "png", "RGBA")[0].tolist() == [100, -1, 0, -1, 100]
    assert values_of(tmp_path, rgba, "png", "RGBA", mode="raw")[0].tolist() == [0, 0, -1, -1, 50]
    # Colour: GraphicsMagick's gray is Rec. 601 luma of the 16-bit channels (pure red 76, green 149, blue 29).
    rgb = [[(255, 0, 0), (0, 255, 0), (0, 0, 255), (200, 200, 200)]]
    assert values_of(tmp_path, rgb, "png", "RGB", mode="raw")[0].tolist() == [76, -1, 29, -1]
    assert values_of(tmp_path, rgb, "png", "RGB")[0].tolist() == [100, -1, 100, 0]
    # 16-bit gray: 8 bits by truncating division by 257.
    wide = np.array([[0, 256, 257, 25700, 25957, 65535]], dtype=np.uint16)
    Image.fromarray(wide).save(tmp_path / "w.png")
    grid = load_occupancy(grid_yaml(tmp_path, "w.png", mode="raw"))
    assert grid.values[0].tolist() == [0, 0, 1, 100, -1, -1]


def test_map_servers_own_test_map_in_png_pgm_and_bmp(tmp_path):
    # nav2_map_server/test/test_constants.cpp: g_valid_image_content, lower-left pixel first.
    want = np.array(
        [
            [0, 0, 0, 0, 0, 0, 0, 0, 0, 0],
            [100, 100, 100, 100, 0, 0, 100, 100, 100, 0],
            [100, 100, 100, 100, 0, 0, 100, 100, 100, 0],
            [100, 0, 0, 0, 0, 0, 0, 0, 0, 0],
            [100, 0, 0, 0, 0, 0, 0, 0, 0, 0],
            [100, 0, 0, 0, 0, 0, 100, 100, 0, 0],
            [100, 0, 0, 0, 0, 0, 100, 100, 0, 0],
            [100, 0, 0, 0, 0, 0, 100, 100, 0, 0],
            [100, 0, 0, 0, 0, 0, 100, 100, 0, 0],
            [100, 0, 0, 0, 0, 0, 0, 0, 0, 0],
        ]
    )
    for image in ("testmap.png", "testmap.pgm", "testmap.bmp"):
        text = (DATA / "testmap.yaml").read_text().replace("testmap.png", str(DATA / image))
        (tmp_path / "t.yaml").write_text(text)
        grid = load_occupancy(tmp_path / "t.yaml")
        assert np.array_equal(grid.values, want), image
        assert grid.origin == (2.0, 3.0, 1.0) and grid.resolution == 0.1
    # The origin's yaw turns the grid about its lower-left corner.
    corners = grid.corners()
    assert np.allclose(corners[0], [2.0, 3.0])
    assert np.allclose(corners[1], [2.0 + math.cos(1.0), 3.0 + math.sin(1.0)])


def test_the_two_real_maps_split_as_map_server_splits_them():
    for name, free_thresh, split in (
        # depot: free_thresh 0.25, so grey 205 (p = 0.196) is free; tb3: free_thresh 0.196 < 0.19608: unknown
        ("depot", 0.25, {0: 100, 205: 0, 254: 0}),
        ("tb3_sandbox", 0.196, {0: 100, 205: -1, 254: 0}),
    ):
        pixels = np.asarray(Image.open(DATA / f"{name}.pgm"))[::-1]
        grid = load_occupancy(DATA / f"{name}.yaml")
        assert grid.params.free_thresh == free_thresh
        assert set(np.unique(pixels).tolist()) == set(split)
        for value, cell in split.items():
            assert np.all(grid.values[pixels == value] == cell), (name, value)
        assert np.array_equal(grid.blocked, pixels != 254 if name == "tb3_sandbox" else pixels == 0)
        assert not load_occupancy(DATA / f"{name}.yaml", unknown="free").blocked[pixels == 205].any()


# ---------------------------------------------------------------------------------------------------------
# Independent checks from the image alone (Pillow + numpy, not the world)


def blocked_from_pgm(name: str) -> np.ndarray:
    """The cells a map_server trinary grid does not call free, row 0 at the bottom, from the pixels."""
    yaml_text = (DATA / f"{name}.yaml").read_text()
    free_thresh = float(next(line.split(":")[1] for line in yaml_text.splitlines() if line.startswith("free_thresh")))
    pixels = np.asarray(Image.open(DATA / f"{name}.pgm")).astype(np.float64)
    return ((255.0 - pixels) / 255.0 > free_thresh)[::-1]


def distance_to_cells(blocked: np.ndarray, res: float, points: np.ndarray, radius: float) -> np.ndarray:
    """Exact distance from each point (grid frame) to the nearest blocked cell square, looked for within
    `radius` (+ one cell); outside the grid counts as blocked. Returns min(distance, radius + res)."""
    k = int(math.ceil(radius / res)) + 1
    if len(points) == 0:
        return np.zeros(0)
    padded = np.pad(blocked, k, constant_values=True)
    col = np.floor(points[:, 0] / res).astype(int)
    row = np.floor(points[:, 1] / res).astype(int)
    offsets = np.arange(-k, k + 1)
    rr = row[:, None, None] + offsets[None, :, None]
    cc = col[:, None, None] + offsets[None, None, :]
    hit = padded[np.clip(rr + k, 0, padded.shape[0] - 1), np.clip(cc + k, 0, padded.shape[1] - 1)]
    dx = np.maximum.reduce([cc * res - points[:, 0, None, None], points[:, 0, None, None] - (cc + 1) * res, 0 * cc])
    dy = np.maximum.reduce([rr * res - points[:, 1, None, None], points[:, 1, None, None] - (rr + 1) * res, 0 * rr])
    d = np.where(hit, np.hypot(dx, dy), np.inf).reshape(len(points), -1).min(axis=1)
    return np.minimum(d, radius + res)


def rectangle_hits_cells(blocked: np.ndarray, res: float, q: np.ndarray, width: float) -> bool:
    """Separating-axis test of the object rectangle of configuration q against every blocked cell square."""
    p1, p2 = q[:2], q[2:]
    c, axis = (p1 + p2) / 2, p2 - p1
    length = float(np.hypot(*axis))
    u = axis / length
    n = np.array([-u[1], u[0]])
    reach = length / 2 + width / 2
    cols = np.arange(int((c[0] - reach) // res) - 1, int((c[0] + reach) // res) + 2)
    rows = np.arange(int((c[1] - reach) // res) - 1, int((c[1] + reach) // res) + 2)
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    inside = (rr >= 0) & (cc >= 0) & (rr < blocked.shape[0]) & (cc < blocked.shape[1])
    hit = np.where(inside, blocked[np.clip(rr, 0, blocked.shape[0] - 1), np.clip(cc, 0, blocked.shape[1] - 1)], True)
    sx, sy, h = (cc + 0.5) * res - c[0], (rr + 0.5) * res - c[1], res / 2
    hl, hw, eps = length / 2, width / 2, 1e-9
    overlap = (
        (np.abs(sx) < h + hl * abs(u[0]) + hw * abs(n[0]) - eps)
        & (np.abs(sy) < h + hl * abs(u[1]) + hw * abs(n[1]) - eps)
        & (np.abs(sx * u[0] + sy * u[1]) < hl + h * (abs(u[0]) + abs(u[1])) - eps)
        & (np.abs(sx * n[0] + sy * n[1]) < hw + h * (abs(n[0]) + abs(n[1])) - eps)
    )
    return bool((hit & overlap).any())


def corner_distance(blocked: np.ndarray, res: float) -> np.ndarray:
    """Exact distance from every cell corner to the blocked cells (outside the grid blocked), by scipy's EDT:
    the point of a cell square nearest to a corner is a corner of that square."""
    from scipy.ndimage import distance_transform_edt

    padded = np.pad(blocked, 1, constant_values=True)
    corners = padded[:-1, :-1] | padded[1:, :-1] | padded[:-1, 1:] | padded[1:, 1:]
    return distance_transform_edt(~corners) * res


def lower_bound(field: np.ndarray, res: float, points: np.ndarray) -> np.ndarray:
    """Distance at the nearest corner less the way there: the distance is 1-Lipschitz."""
    i = np.clip(np.rint(points[:, 1] / res).astype(int), 0, field.shape[0] - 1)
    j = np.clip(np.rint(points[:, 0] / res).astype(int), 0, field.shape[1] - 1)
    return field[i, j] - np.hypot(points[:, 0] - j * res, points[:, 1] - i * res)


def pair_clear_of_cells(blocked: np.ndarray, res: float, configs: np.ndarray, radius: float, width: float):
    """Per configuration: both UAV discs more than `radius` from every blocked cell (1e-9 slack for rounding),
    and the object rectangle overlapping none. Cheap sufficient tests first (the corner distance field's lower
    bound for the discs; discs of radius rho along the object's axis, which it lies within), then the exact
    tests (window distances, separating axes) for whatever they cannot clear."""
    field = corner_distance(blocked, res)
    ok = np.ones(len(configs), dtype=bool)
    for part in (configs[:, :2], configs[:, 2:]):
        unsure = np.flatnonzero(lower_bound(field, res, part) <= radius)
        ok[unsure] &= distance_to_cells(blocked, res, part[unsure], radius) > radius - 1e-9
    d = np.hypot(*(configs[:, 2:] - configs[:, :2]).T)
    pieces = int(np.ceil(d.max() / width))
    rho = np.hypot(d / pieces / 2, width / 2)
    t = (np.arange(pieces) + 0.5) / pieces
    centres = configs[:, None, :2] + (configs[:, None, 2:] - configs[:, None, :2]) * t[None, :, None]
    near = lower_bound(field, res, centres.reshape(-1, 2)).reshape(len(configs), pieces)
    for i in np.flatnonzero(ok & ~(near > rho[:, None]).all(axis=1)):
        ok[i] = not rectangle_hits_cells(blocked, res, configs[i], width)
    return ok


def test_depot_world_is_exact_against_the_pgm_cells(tmp_path):
    m = imported_depot(tmp_path)
    blocked = blocked_from_pgm("depot")
    rng = np.random.default_rng(16)
    n = 4000
    centre = rng.uniform([0.5, 0.5], [29.7, 14.85], size=(n, 2))
    angle = rng.uniform(0, 2 * np.pi, n)
    half = rng.uniform(1.6, 2.4, n)[:, None] / 2 * np.column_stack([np.cos(angle), np.sin(angle)])
    q = np.hstack([centre - half, centre + half])
    independent = pair_clear_of_cells(blocked, 0.05, q, 0.3, 0.2)
    world = m.feasible(q)
    assert 0.2 < world.mean() < 0.9
    assert np.array_equal(world, independent), np.flatnonzero(world != independent)[:10]


def imported_depot(tmp_path: Path, start=("3", "8", "0"), goal=("24.95", "4.3", "90")):
    out = tmp_path / "depot.map.yaml"
    r = run_cli(
        "map", "import", DATA / "depot.yaml", "--formation", *DEPOT_FORMATION, "--start", *start, "--goal", *goal,
        "-o", out,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "occupancy depot.pgm 604 × 307 cells" in r.stdout
    return dc.load_map(out)


def test_depot_import_then_plan_between_the_shelves(tmp_path):
    """The issue's check: from the open floor to a goal between four shelves, a path for at least 95 % of 20
    seeds; every node's and every 1 cm interpolated configuration's UAV discs (and object) clear of the PGM's
    occupied cells, checked from the image, not through the world."""
    m = imported_depot(tmp_path)
    blocked = blocked_from_pgm("depot")
    found = 0
    for seed in range(1, 21):
        r = dc.plan(m, seed=seed)
        if not r.success:
            continue
        found += 1
        path = r.path
        assert np.allclose(path[0], m.start_config) and np.allclose(path[-1], m.goal_config)
        assert pair_clear_of_cells(blocked, 0.05, path, 0.3, 0.2).all(), seed
        samples = []
        for a, b in zip(path[:-1], path[1:]):
            steps = max(1, int(np.ceil(max(np.hypot(*(b[:2] - a[:2])), np.hypot(*(b[2:] - a[2:]))) / 0.01)))
            t = np.linspace(0.0, 1.0, steps + 1)[:, None]
            samples.append(a + (b - a) * t)
        samples = np.vstack(samples)
        assert pair_clear_of_cells(blocked, 0.05, samples, 0.3, 0.2).all(), seed
        d = np.hypot(*(samples[:, 2:] - samples[:, :2]).T)
        assert d.min() >= 1.6 - 1e-9 and d.max() <= 2.4 + 1e-9
    assert found >= 19, f"{found} of 20 seeds found a path"


FORMATION = "formation: {ideal_distance: 1, min_distance: 0.8, max_distance: 1.2, uav_radius: 0.2, object_width: 0.1}\n"
POSES = "start: {x: 1, y: 1, yaw_deg: 0}\ngoal: {x: 2, y: 1, yaw_deg: 0}\n"


def grid_map(folder: Path, occupancy: str, extra: str = "", poses: str = POSES) -> Path:
    path = folder / "m.yaml"
    path.write_text(f"name: g\noccupancy: {occupancy}\n{extra}{FORMATION}{poses}")
    return path


GRID_CASES = [
    # (overrides of the grid YAML, the field named, a fragment of the message, through the CLI)
    ({"image": None}, "image", "missing required key", True),
    ({"resolution": -0.05}, "resolution", "must be positive", True),
    ({"free_thresh": 0.7}, "free_thresh", "thresholds out of order", True),
    ({"image": "missing.pgm"}, "image", "cannot read image file", True),
    ({"mode": "fuzzy"}, "mode", "unknown mode", False),
    ({"origin": "[0, 0]"}, "origin", "expected [x, y, yaw]", False),
    ({"negate": 2}, "negate", "expected 0 or 1", False),
    ({"negate": None}, "negate", "missing required key", False),
    ({"occupied_thresh": 1.5}, "occupied_thresh", "between 0 and 1", False),
    ({"image": "notimage.pgm"}, "image", "not a readable image", False),
    ({"image": "m100.pgm"}, "image", "maxval 100", False),
]


@pytest.mark.parametrize("overrides, field, fragment, cli", GRID_CASES, ids=[c[2] for c in GRID_CASES])
def test_malformed_grid_yaml_is_one_line_naming_the_file_and_field(tmp_path, overrides, field, fragment, cli):
    Image.fromarray(np.full((40, 60), 254, np.uint8)).save(tmp_path / "ok.pgm")
    (tmp_path / "notimage.pgm").write_bytes(b"P5 garbage")
    (tmp_path / "m100.pgm").write_bytes(b"P5\n2 1\n100\n\x00\x01")
    keys = {"image": "ok.pgm", **overrides}
    grid_yaml(tmp_path, keys.pop("image"), **keys)
    m = grid_map(tmp_path, "grid.yaml")
    if cli:  # exit 2, one line on stderr
        line = assert_one_line_error(run_cli("map", "check", m), 2, "grid.yaml:", f" {field}:", fragment)
    else:
        with pytest.raises(dc.MapError) as err:
            dc.load_map(m)
        line = str(err.value)
        assert "\n" not in line and "grid.yaml:" in line and f" {field}:" in line and fragment in line, line
    assert "m.yaml" not in line, line


@pytest.mark.parametrize(
    "occupancy, extra, field, fragment",
    [
        ("grid.yaml", "border: [[0, 0], [3, 0], [3, 2]]\n", "border", "not both"),
        ("nowhere.yaml", "", "occupancy", "does not exist"),
        ("{file: grid.yaml, unknown: maybe}", "", "occupancy.unknown", "expected one of obstacle, free"),
        ("{file: grid.yaml, colour: red}", "", "occupancy.colour", "unknown key"),
    ],
)
def test_map_file_errors_about_the_occupancy_key(tmp_path, occupancy, extra, field, fragment):
    Image.fromarray(np.full((40, 60), 254, np.uint8)).save(tmp_path / "ok.pgm")
    grid_yaml(tmp_path, "ok.pgm")
    with pytest.raises(dc.MapError) as err:
        dc.load_map(grid_map(tmp_path, occupancy, extra))
    line = str(err.value)
    assert "\n" not in line and "m.yaml:" in line and f" {field}:" in line and fragment in line, line


def blob_grid(tmp_path: Path, origin: str, unknown_pixels: bool = False) -> Path:
    """A 160 x 100 px grid at 5 cm with seeded rectangular blobs (black), some grey (unknown) ones."""
    rng = np.random.default_rng(21)
    pixels = np.full((100, 160), 254, np.uint8)
    for _ in range(40):
        r, c = rng.integers(0, 100), rng.integers(0, 160)
        h, w = rng.integers(1, 8, size=2)
        pixels[r : r + h, c : c + w] = 205 if unknown_pixels and rng.random() < 0.3 else 0
    pixels[80:] = 254  # a clear strip along the bottom 1 m for start and goal
    Image.fromarray(pixels).save(tmp_path / "blobs.pgm")
    return grid_yaml(tmp_path, "blobs.pgm", name="blobs.yaml", origin=origin, free_thresh=0.196)


def grid_frame_configs(rng, n: int) -> np.ndarray:
    """Pairs (formation 1 m, 0.8..1.2, r 0.2, w 0.1) inside the 8 x 5 m grid, in grid-frame coordinates."""
    centre = rng.uniform([0.8, 0.8], [7.2, 4.2], size=(n, 2))
    angle = rng.uniform(0, 2 * np.pi, n)
    half = rng.uniform(0.8, 1.2, n)[:, None] / 2 * np.column_stack([np.cos(angle), np.sin(angle)])
    return np.hstack([centre - half, centre + half])


def test_a_turned_grid_is_exact_against_its_cells_and_unknown_cells_follow_the_key(tmp_path):
    yaw = 0.7
    blob_grid(tmp_path, f"[5.0, -3.0, {yaw}]", unknown_pixels=True)
    rng = np.random.default_rng(4)
    q_grid = grid_frame_configs(rng, 3000)
    c, s = np.cos(yaw), np.sin(yaw)
    to_world = lambda p: np.column_stack([5.0 + c * p[:, 0] - s * p[:, 1], -3.0 + s * p[:, 0] + c * p[:, 1]])  # noqa: E731
    q_world = np.hstack([to_world(q_grid[:, :2]), to_world(q_grid[:, 2:])])
    pixels = np.asarray(Image.open(tmp_path / "blobs.pgm"))[::-1]
    ends = to_world(np.array([[1.0, 0.5], [3.0, 0.5]]))
    deg = np.degrees(yaw)
    poses = "".join(
        f"{k}: {{x: {float(x)!r}, y: {float(y)!r}, yaw_deg: {float(deg)!r}}}\n"
        for k, (x, y) in zip(("start", "goal"), ends)
    )
    for unknown, blocked in (("obstacle", pixels != 254), ("free", pixels == 0)):
        m = dc.load_map(grid_map(tmp_path, f"{{file: blobs.yaml, unknown: {unknown}}}", poses=poses))
        assert np.array_equal(m.occupancy.blocked, blocked)
        independent = pair_clear_of_cells(blocked, 0.05, q_grid, 0.2, 0.1)
        assert 0.2 < independent.mean() < 0.95
        assert np.array_equal(m.feasible(q_world), independent), unknown
    # the guide works on the grid itself, at its resolution and turned with it
    dm = dc.grid.distance_map(m, resolution=0.3)
    assert dm.resolution == 0.05 and dm.yaw == yaw and dm.occupied.shape == (102, 162)
    centres = dm.cell_centres([[1, 1], [5, 9]])
    assert np.allclose(centres[0], to_world(np.array([[0.025, 0.025]]))[0])
    assert dm.occupied[0].all() and not dm.occupied[1:-1, 1:-1][~blocked].any()


def test_extra_obstacles_on_a_grid_map(tmp_path):
    blob_grid(tmp_path, "[0.0, 0.0, 0.0]")
    rng = np.random.default_rng(8)
    q = grid_frame_configs(rng, 2000)
    path = grid_map(
        tmp_path,
        "blobs.yaml",
        extra="obstacles:\n  - circle: {center: [4.0, 2.5], radius: 0.6}\n",
        poses="start: {x: 1, y: 0.5, yaw_deg: 0}\ngoal: {x: 3, y: 0.5, yaw_deg: 0}\n",
    )
    m = dc.load_map(path)
    pixels = np.asarray(Image.open(tmp_path / "blobs.pgm"))[::-1]
    cells = pair_clear_of_cells(pixels == 0, 0.05, q, 0.2, 0.1)
    # the circle, independently: each disc and the object rectangle farther than its radius from its centre
    centre, radius = np.array([4.0, 2.5]), 0.6
    discs = np.minimum(*(np.hypot(*(q[:, k : k + 2] - centre).T) for k in (0, 2))) - 0.2
    axis = q[:, 2:] - q[:, :2]
    d = np.hypot(*axis.T)
    u = axis / d[:, None]
    rel = centre - (q[:, :2] + q[:, 2:]) / 2
    along, across = np.abs((rel * u).sum(1)), np.abs(rel[:, 0] * -u[:, 1] + rel[:, 1] * u[:, 0])
    rect = np.hypot(np.maximum(along - d / 2, 0), np.maximum(across - 0.05, 0))
    margin = np.minimum(discs, rect) - radius
    decided = np.abs(margin) > 1e-6
    assert np.array_equal(m.feasible(q)[decided], (cells & (margin > 0))[decided])
    assert (margin < 0).sum() > 50
    assert "obstacles[0] (line 4)" in m.explain([4.0, 2.5, 4.0, 3.5])
    # the grid layer marks the circle's cells occupied (one ring of border cells shifts the indices by one)
    dm = dc.grid.distance_map(m)
    rows, cols = np.mgrid[0 : pixels.shape[0], 0 : pixels.shape[1]]
    dist = np.hypot((cols + 0.5) * 0.05 - 4.0, (rows + 0.5) * 0.05 - 2.5)
    inner = dm.occupied[1:-1, 1:-1]
    assert inner[dist < radius - 0.05].all()
    assert not inner[(dist > radius + 0.05) & (pixels != 0)].any()


def test_plan_export_and_show_on_a_grid_map_through_the_cli(tmp_path):
    m = imported_depot(tmp_path)
    plan_file = tmp_path / "depot.plan.json"
    r = run_cli("plan", m.file, "-o", plan_file, "--export", "csv", "--seed", "3")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "depot.csv").exists()
    # re-timed at another dt: 0.1 s, whose lines between samples keep the margin as the plan's 0.2 s ones do; at 0.5 s
    # they cut into it at the depot's shelves, which export refuses in one line
    r = run_cli("export", plan_file, "--format", "mrs", "--dt", "0.1", "-o", tmp_path)
    assert r.returncode == 0, r.stderr
    r = run_cli("export", plan_file, "--format", "mrs", "--dt", "0.5", "-o", tmp_path / "coarse")
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1 and "a smaller dt" in r.stderr, r.stderr
    assert not list((tmp_path / "coarse").glob("*.txt"))
    # bench forks its workers after loading the map: building a grid world must leave no thread pool behind
    r = run_cli("bench", m.file, "--runs", "2", "--algorithms", "trrt-path", "--jobs", "2", "--json")
    assert r.returncode == 0 and '"depot"' in r.stdout, r.stderr
    r = run_cli("map", "show", m.file, "--guide", "dijkstra", "-o", tmp_path / "depot.png")
    assert r.returncode == 0 and (tmp_path / "depot.png").stat().st_size > 10_000, r.stderr
    # the map's identity covers the image: a changed PGM no longer matches the plan
    image = Image.open(DATA / "depot.pgm")
    pixels = np.asarray(image).copy()
    pixels[0, 0] = 0 if pixels[0, 0] else 254
    local = tmp_path / "grid"
    local.mkdir()
    Image.fromarray(pixels).save(local / "depot.pgm")
    (local / "depot.yaml").write_text((DATA / "depot.yaml").read_text())
    text = m.file.read_text().replace(str(DATA / "depot.yaml"), str(local / "depot.yaml"))
    (tmp_path / "changed.map.yaml").write_text(text)
    assert dc.load_map(tmp_path / "changed.map.yaml").sha256 != m.sha256
