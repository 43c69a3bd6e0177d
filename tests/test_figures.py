"""Issue #25 item 1 and #21 item 6: one definition per figure. For the raw path, the smoothed one and the flown
trajectory, max |d − l|, the integrated cost, the path length and the smallest clearance are computed once (the
core) and the CLI summary, `plan --json`, the plan file, the plot's title, `bench --json` and a sweep row give the
same numbers; the flown ones match an independent recomputation from the exported CSV (numpy and the geometry
below, none of the package's code). A value zero up to rounding is 0, printed as 0."""

import csv
import json

import numpy as np
import pytest
from conftest import run_cli

import dualcarry as dc
from dualcarry import _core
from dualcarry.numfmt import figure
from dualcarry.pipeline import finish
from dualcarry.planfile import load_plan
from dualcarry.planning import bench
from dualcarry.planning.figures import FIGURES, STAGES, figures_sentence, figures_table
from dualcarry.planning.plot import _title
from dualcarry.sweep import expand, parse_spec
from dualcarry.sweep.runs import execute_batch
from dualcarry.trajectories.report import format_figures

ALGORITHMS = ("rrt", "rrt-path", "trrt", "trrt-path")

#: A depot of a kind the shipped maps are not: a wall with a 2 m door between a loading bay and the store, three
#: shelf rows in the store, a pillar; the pair at 2.5 m (2.0–2.9 m), UAV radius 0.3 m.
DEPOT = {
    "border": [[0, 0], [34, 0], [34, 22], [0, 22]],
    "walls": [[[9, 0], [9.4, 0], [9.4, 10], [9, 10]], [[9, 12], [9.4, 12], [9.4, 22], [9, 22]]],
    "shelves": [
        [[14, 4], [30, 4], [30, 5], [14, 5]],
        [[14, 10.5], [30, 10.5], [30, 11.5], [14, 11.5]],
        [[14, 17], [30, 17], [30, 18], [14, 18]],
    ],
    "pillar": ([32, 14], 0.5),
    "formation": {
        "ideal_distance": 2.5,
        "min_distance": 2.0,
        "max_distance": 2.9,
        "uav_radius": 0.3,
        "object_width": 0.2,
    },
}


def depot_yaml():
    obstacles = [*DEPOT["walls"], *DEPOT["shelves"]]
    lines = ["name: depot", f"border: {DEPOT['border']}", "obstacles:"]
    lines += [f"  - polygon: {p}" for p in obstacles]
    centre, radius = DEPOT["pillar"]
    lines.append(f"  - circle: {{center: {centre}, radius: {radius}}}")
    f = DEPOT["formation"]
    lines.append("formation: {" + ", ".join(f"{k}: {v}" for k, v in f.items()) + "}")
    lines += ["start: {x: 4, y: 5, yaw_deg: 90}", "goal: {x: 22, y: 14.25, yaw_deg: 0}"]
    return "\n".join(lines) + "\n"


# ---- the independent recomputation: numpy only ------------------------------------------------------------------


def _point_segment(p, a, b):
    """Distances from points p (N, 2) to the segments a -> b ((M, 2) each): (N, M)."""
    ab = b - a
    t = np.clip(((p[:, None] - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0, 1)
    return np.hypot(*(a + t[..., None] * ab - p[:, None]).transpose(2, 0, 1))


def _row_segment(p, a, b):
    """Distance from each point p[n] to its own segment a[n] -> b[n] ((N, 2) each): (N,)."""
    ab = b - a
    t = np.clip(((p - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
    return np.hypot(*(a + t[:, None] * ab - p).T)


def _inside(p, poly):
    """Even-odd test of points p (N, 2) against a polygon (K, 2)."""
    x, y = p[:, 0:1], p[:, 1:2]
    a, b = poly, np.roll(poly, -1, axis=0)
    straddles = (a[:, 1] > y) != (b[:, 1] > y)  # never for a horizontal edge, whose slope is not needed
    with np.errstate(divide="ignore", invalid="ignore"):
        crosses = straddles & (x < a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1]))
    return crosses.sum(axis=1) % 2 == 1


def _segments_cross(a, b, c, d):
    """Whether segments a[n] -> b[n] (N, 2) cross any of c[m] -> d[m] (M, 2): (N,) bool."""

    def orient(p, q, r):
        return np.sign(
            (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])
        )

    a, b, c, d = a[:, None], b[:, None], c[None], d[None]
    return ((orient(a, b, c) != orient(a, b, d)) & (orient(c, d, a) != orient(c, d, b))).any(axis=1)


def pair_distance(q):
    """The pair's distance (both discs and the object rectangle) to the depot's obstacles and border, (N,)."""
    f = DEPOT["formation"]
    r, w = f["uav_radius"], f["object_width"]
    p1, p2 = q[:, :2], q[:, 2:]
    u = (p2 - p1) / np.hypot(*(p2 - p1).T)[:, None]
    n = np.column_stack([-u[:, 1], u[:, 0]]) * w / 2
    corners = [p1 - n, p2 - n, p2 + n, p1 + n]  # the object rectangle, in order
    edges = [(corners[k], corners[(k + 1) % 4]) for k in range(4)]
    out = np.full(len(q), np.inf)
    polygons = [np.array(p, float) for p in (*DEPOT["walls"], *DEPOT["shelves"])]
    for poly in polygons:
        a, b = poly, np.roll(poly, -1, axis=0)
        for p in (p1, p2):
            disc = np.where(_inside(p, poly), 0.0, _point_segment(p, a, b).min(axis=1) - r)
            out = np.minimum(out, np.maximum(disc, 0.0))
        # apart, the closest points of two polygons are a corner of one and an edge of the other
        rect = np.min([_point_segment(c, a, b).min(axis=1) for c in corners], axis=0)
        for vertex in poly:
            v = np.broadcast_to(vertex, p1.shape)
            rect = np.minimum(rect, np.min([_row_segment(v, s, e) for s, e in edges], axis=0))
        touching = np.any([_segments_cross(s, e, a, b) for s, e in edges], axis=0) | _inside(p1, poly)
        out = np.minimum(out, np.where(touching, 0.0, rect))
    centre, radius = np.array(DEPOT["pillar"][0], float), DEPOT["pillar"][1]
    for p in (p1, p2):
        out = np.minimum(out, np.maximum(np.hypot(*(p - centre).T) - r - radius, 0.0))
    along = np.clip(((centre - p1) * u).sum(1), 0, np.hypot(*(p2 - p1).T))
    side = np.abs(((centre - p1) * np.column_stack([-u[:, 1], u[:, 0]])).sum(1))
    gap = np.hypot(np.abs(((centre - p1) * u).sum(1) - along), np.maximum(side - w / 2, 0.0))
    out = np.minimum(out, np.maximum(gap - radius, 0.0))
    border = np.array(DEPOT["border"], float)
    a, b = border, np.roll(border, -1, axis=0)
    for p in (p1, p2):
        out = np.minimum(out, _point_segment(p, a, b).min(axis=1) - r)
    out = np.minimum(out, np.min([_point_segment(c, a, b).min(axis=1) for c in corners], axis=0))
    return out


def read_samples(csv_path):
    """The (N, 4) configurations x1, y1, x2, y2 of an exported CSV (positions to 1 µm)."""
    with open(csv_path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return np.array([[float(r[k]) for k in ("uav1_x", "uav1_y", "uav2_x", "uav2_y")] for r in rows])


def read_json_samples(json_path):
    """The (N, 4) configurations of a JSON export (the plan file: every sample to full precision), read with the
    json module alone."""
    with open(json_path) as handle:
        trajectory = json.load(handle)["trajectory"]
    return np.array([[u1[0], u1[1], u2[0], u2[1]] for u1, u2 in zip(trajectory["uav1"], trajectory["uav2"])])


def _line_minima(a, b, points, refine):
    """The smallest pair distance along each straight line a[n] -> b[n]: ``points`` + 1 even parameters, then
    ``refine`` + 1 around each of the three smallest (the distance need not be unimodal along a line); (N,)."""
    tt = np.linspace(0, 1, points + 1)
    dense = (a[:, None] + tt[None, :, None] * (b - a)[:, None]).reshape(-1, 4)
    coarse = pair_distance(dense).reshape(len(a), points + 1)
    best = coarse.min(axis=1)
    for k in np.argsort(coarse, axis=1)[:, :3].T:
        lo, hi = tt[np.maximum(k - 1, 0)], tt[np.minimum(k + 1, points)]
        u = lo[:, None] + np.linspace(0, 1, refine + 1)[None, :] * (hi - lo)[:, None]
        fine = (a[:, None] + u[..., None] * (b - a)[:, None]).reshape(-1, 4)
        best = np.minimum(best, pair_distance(fine).reshape(len(a), refine + 1).min(axis=1))
    return best


def recompute_flown(q, cost_rounding=0.0):
    """The flown figures of the samples ``q`` (N, 4) and the straight lines between them. The cost is given as the
    interval it may take for samples whose |d − l| is known to ± ``cost_rounding`` (0 for exact samples); the
    clearance along each line from 100 even samples refined 200-fold around the smallest (`_line_minima`: the pair
    moves some 0.2 m per line, so to 2e-5 m at worst), the lines within 1e-4 m of the smallest 2 000-fold (2e-6 m)."""
    ideal = DEPOT["formation"]["ideal_distance"]
    a, b = q[:-1], q[1:]
    v0 = a[:, 2:] - a[:, :2]
    dv = (b[:, 2:] - b[:, :2]) - v0
    # d(t) = |v0 + t dv| is convex: largest at an end, smallest in closed form
    t_min = np.clip(-(v0 * dv).sum(1) / np.maximum((dv * dv).sum(1), 1e-300), 0, 1)
    d_min = np.hypot(*(v0 + t_min[:, None] * dv).T)
    d_ends = np.hypot(*(q[:, 2:] - q[:, :2]).T)
    max_dev = max(d_ends.max() - ideal, ideal - d_min.min())
    step = (np.hypot(*(b[:, :2] - a[:, :2]).T) + np.hypot(*(b[:, 2:] - a[:, 2:]).T)) / 2
    x, wts = np.polynomial.legendre.leggauss(24)
    t = (x + 1) / 2
    e = np.abs(np.hypot(*(v0[:, None] + t[None, :, None] * dv[:, None]).transpose(2, 0, 1)) - ideal)
    cost = [((np.maximum(e + s, 0) * 10) ** 4 * wts / 2).sum(1) @ step for s in (-cost_rounding, cost_rounding)]
    per_line = _line_minima(a, b, 100, 200)
    close = per_line <= per_line.min() + 1e-4
    per_line[close] = np.minimum(per_line[close], _line_minima(a[close], b[close], 100, 2000))
    return {
        "max_deviation": max_dev,
        "integrated_cost": tuple(cost),
        "path_length": float(step.sum()),
        "min_clearance": float(per_line.min()),
        "per_line": per_line,
    }


# ---- the figures, planner by planner ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def depot(tmp_path_factory):
    folder = tmp_path_factory.mktemp("depot")
    path = folder / "depot.yaml"
    path.write_text(depot_yaml())
    return path


@pytest.fixture(scope="module", params=ALGORITHMS)
def planned(request, depot):
    """`dualcarry plan depot.yaml -a ALG --json --export csv,json`: its JSON, plan file, CSV and JSON export."""
    a = request.param
    out = depot.parent / f"{a}.plan.json"
    r = run_cli("plan", depot, "-a", a, "-o", out, "--export", "csv,json", "--json", timeout=600)
    assert r.returncode == 0, r.stderr
    return a, json.loads(r.stdout), load_plan(out), depot.parent / f"{a}.csv"


def test_the_cli_json_and_the_plan_file_give_the_same_figures(planned):
    a, shown, doc, _ = planned
    figures = doc.stats["figures"]
    assert set(figures) == set(STAGES) and all(set(figures[s]) == set(FIGURES) for s in STAGES)
    assert shown["figures"] == figures
    # the raw path's at the top level too (the keys of earlier versions), the same numbers
    for key in ("max_deviation", "integrated_cost", "path_length"):
        assert shown[key] == doc.stats[key] == figures["raw"][key]
    # the trajectory figures name the flown ones
    traj = doc.extra["trajectory"]
    assert traj["flown"] == figures["flown"] and traj["min_clearance"] == figures["flown"]["min_clearance"]
    assert traj["max_deviation"]["samples"] == figures["flown"]["max_deviation"]
    # smoothing never raises the cost or the deviation of the curve it starts from (both along body motions)
    assert doc.extra["smoothing"]["integrated_cost_before"] == pytest.approx(
        figures["raw"]["integrated_cost"], rel=1e-9
    )
    assert figures["smoothed"]["max_deviation"] <= figures["raw"]["max_deviation"] + 1e-12
    print(a, {s: figures[s] for s in STAGES})


def test_the_summary_and_the_plot_title_print_the_same_figures(planned, depot):
    a, _, doc, _ = planned
    figures = doc.stats["figures"]
    table = figures_table(figures)
    header, rows = table[0], table[1:]
    assert "raw" in header and "smoothed" in header and "flown" in header
    for row, key in zip(rows, FIGURES):
        cells = row.split()
        assert cells[-3:] == [figure(figures[s][key]) for s in STAGES], row
    r = dc.plan(dc.load_map(depot), algorithm=a)  # the same run in this process
    again = finish(r)
    assert again.stats["figures"] == figures
    title = _title(r, again)
    assert figures_sentence(figures["flown"]) in title and "flown" in title


def test_bench_and_a_sweep_row_give_the_same_figures(planned, depot):
    a, _, doc, _ = planned
    # on the map's own clearance margin, as the plan and the sweep (bench's default is the thesis's 0)
    summary = bench.run_bench([depot], [a], runs=1, jobs=1, first_seed=doc.seed, flown=finish, clearance_margin=None)
    (cell,) = summary["cells"]
    assert cell["figures"] == doc.stats["figures"]
    spec = parse_spec(
        f"maps: [{depot}]\nplanners: [{{algorithm: {a}}}]\nseeds: [{doc.seed}]\ntrajectories: true\n", "s.yaml"
    )
    (row,) = execute_batch(expand(spec))
    for stage in STAGES:
        for key in FIGURES:
            assert row[f"{stage}_{key}"] == doc.stats["figures"][stage][key], (stage, key)


def test_the_flown_figures_are_those_of_the_exported_samples(planned):
    a, _, doc, csv_path = planned
    flown = doc.stats["figures"]["flown"]
    # the JSON export holds every sample to full precision: the figures to rounding, the clearance to what the
    # sampling resolves (`recompute_flown`); the core's is within its tolerance (10 µm) below the true one, never above
    exact = read_json_samples(csv_path.with_suffix(".json"))
    assert len(exact) == len(doc.trajectory.t)
    mine = recompute_flown(exact)
    assert abs(mine["max_deviation"] - flown["max_deviation"]) <= 1e-12
    low, high = mine["integrated_cost"]
    assert low == high and flown["integrated_cost"] == pytest.approx(low, rel=1e-9, abs=1e-300)
    assert flown["path_length"] == pytest.approx(mine["path_length"], rel=1e-12)
    assert flown["min_clearance"] - _core.CLEARANCE_TOLERANCE <= mine["min_clearance"] <= flown["min_clearance"] + 2e-6
    # the CSV (what a tracker reads) holds positions to 1 µm: d to 2·√2 µm, so |d − l| is known to that much
    rounding = 2 * np.sqrt(2) * 1e-6
    rounded = recompute_flown(read_samples(csv_path), cost_rounding=rounding)
    assert abs(rounded["max_deviation"] - flown["max_deviation"]) <= rounding
    # and each line's length (its weight dσ) to 2·√2 µm of some 0.2 m
    low, high = rounded["integrated_cost"]
    assert low * (1 - 1e-4) <= flown["integrated_cost"] <= high * (1 + 1e-4), (low, flown, high)
    assert abs(flown["path_length"] - rounded["path_length"]) <= len(exact) * rounding
    assert abs(rounded["min_clearance"] - mine["min_clearance"]) <= 1e-3
    # line by line too (a flown clearance of 0, a line touching an obstacle, would match trivially): the core's
    # smallest distance along each line against the independent geometry's
    m = dc.load_map(csv_path.parent / "depot.yaml")
    ideal = m.formation.ideal_distance
    q = np.ascontiguousarray(exact)
    core = np.array([_core.polyline_figures(m.world, q[i : i + 2], ideal)["min_clearance"] for i in range(len(q) - 1)])
    assert (core > 0.05).sum() > len(core) / 2, "most lines are clear of the obstacles: the check means something"
    assert (mine["per_line"] >= core - _core.CLEARANCE_TOLERANCE).all()
    assert (mine["per_line"] <= core + 1e-4).all()
    print(a, flown, {k: v for k, v in mine.items() if k != "per_line"}, f"{(core == 0).sum()} lines touch")


# ---- zero up to rounding -----------------------------------------------------------------------------------------


def test_figures_zero_up_to_rounding_are_zero_and_print_as_zero():
    m = dc.load_map("without-obstacles")
    r = dc.plan(m, seed=1)
    raw = r.stats["figures"]["raw"]
    # every node at d = l: the body motions keep it exactly, the rounding of the nodes' distances is no figure
    assert (raw["max_deviation"], raw["integrated_cost"], r.stats["path_cost"]) == (0.0, 0.0, 0.0)
    doc = finish(r)
    smoothed = doc.stats["figures"]["smoothed"]
    assert smoothed["max_deviation"] == 0.0 and smoothed["integrated_cost"] == 0.0
    assert doc.extra["smoothing"]["integrated_cost_after"] == 0.0
    # the trajectory's max |d − l| before blending (1.3e-15 computed) is 0 as well, stored and printed
    traj = doc.extra["trajectory"]
    assert traj["max_deviation"]["raw_path"] == 0.0 and traj["blending"]["max_deviation_path"] == 0.0
    assert "max |d - l| of the path before blending 0 m" in format_figures(traj)
    # the lines between samples are chords of the pair's turn: a figure, not rounding
    assert doc.stats["figures"]["flown"]["max_deviation"] > 1e-9
    assert figure(0.0) == "0" and figure(3.838e-11) == "3.838e-11" and figure(0.002673) == "0.002673"
    assert figure(25317.4) == "2.532e+04" and figure(None) == "-" and figure(0.5, "m") == "0.5 m"
    length, cost = _core.rounding_limits(3.0, np.array([[0.0, 0.0, 40.0, 20.0]]))
    assert length == pytest.approx(4e-11) and 0 < cost < 1e-35


def test_plan_files_of_the_previous_version_still_load_and_export(tmp_path):
    # a plan file as the previous version wrote it: no figures in its stats
    m = dc.load_map("without-obstacles")
    doc = finish(dc.plan(m, seed=1))
    data = doc.to_dict()
    del data["stats"]["figures"]
    for key in ("flown",):
        data["extra"]["trajectory"].pop(key)
    old = tmp_path / "old.plan.json"
    old.write_text(json.dumps(data))
    loaded = load_plan(old)
    assert "figures" not in loaded.stats
    r = run_cli("export", old, "-f", "csv", "--dt", "0.1", "--json")
    assert r.returncode == 0, r.stderr
    shown = json.loads(r.stdout)
    assert shown["trajectory"]["flown"]["path_length"] > 0
