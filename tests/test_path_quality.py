"""Issue #10: the asymmetric cost (thesis §6.3) and the path's formation figures beside Table 6.1's node sum
(max and mean |d − l| over the nodes, the cost integrated along the path per metre), in the API, the plan file,
`plan --json` and `bench`. Contract values are computed by hand from the documented definitions. The planner's
edges as straight 4-D motions (`_core.path_statistics`) here; the raw path as flown (body motions) and the other
figures of issue #25 in tests/test_figures.py."""

import json

import numpy as np
import pytest
from conftest import MAPS, assert_one_line_error, run_cli

import dualcarry as dc
from dualcarry import _core
from dualcarry.planfile import load_plan
from dualcarry.planning import bench


def translation(d, nodes=9, step=0.25):
    """A pair side by side along x, d apart, translating in y by ``step`` per node."""
    y = np.arange(nodes) * step
    return np.column_stack([np.zeros(nodes), y, np.full(nodes, d), y])


def test_asymmetric_cost_is_eq_6_1_stretched_and_16x_cheaper_closer():
    d = np.array([2.6, 2.8, 2.9, 3.0, 3.1, 3.2])
    np.testing.assert_allclose(_core.distance_cost(d, 3.0), [256, 16, 1, 0, 1, 16], atol=1e-9)
    np.testing.assert_allclose(_core.distance_cost(d, 3.0, "thesis"), [256, 16, 1, 0, 1, 16], atol=1e-9)
    np.testing.assert_allclose(_core.distance_cost(d, 3.0, "asymmetric"), [16, 1, 0.0625, 0, 1, 16], atol=1e-9)
    np.testing.assert_allclose(
        _core.distance_cost(d, 3.0, dc.CostKind.ASYMMETRIC), _core.distance_cost(d, 3.0, "asymmetric")
    )
    with pytest.raises(ValueError, match="cost"):
        _core.distance_cost(d, 3.0, "cubic")


def test_statistics_of_a_straight_pair_at_the_ideal_distance_are_zero():
    s = _core.path_statistics(translation(3.0), 3.0)
    assert (s["path_cost"], s["max_deviation"], s["mean_deviation"]) == (0.0, 0.0, 0.0)
    assert (s["integrated_cost"], s["cost_per_metre"]) == (0.0, 0.0)
    assert s["length"] == pytest.approx(2.0, rel=1e-12)


def test_statistics_of_known_deviations():
    # d = 3.1 throughout: c = 1 at each of 9 nodes, 2 m travelled, so ∫ c dσ = 2 and 1 per metre.
    s = _core.path_statistics(translation(3.1), 3.0)
    assert s["path_cost"] == pytest.approx(9.0, rel=1e-12)
    assert s["max_deviation"] == pytest.approx(0.1, rel=1e-12)
    assert s["mean_deviation"] == pytest.approx(0.1, rel=1e-12)
    assert s["integrated_cost"] == pytest.approx(2.0, rel=1e-12)
    assert s["cost_per_metre"] == pytest.approx(1.0, rel=1e-12)
    # UAV2 moves 0.2 m away along the axis, UAV1 still: d = 3 + 0.2λ, c = 16λ⁴, σ = 0.1 m, ∫ = 0.1·16/5.
    edge = np.array([[0.0, 0.0, 3.0, 0.0], [0.0, 0.0, 3.2, 0.0]])
    s = _core.path_statistics(edge, 3.0)
    assert (s["path_cost"], s["max_deviation"], s["mean_deviation"]) == pytest.approx((16.0, 0.2, 0.1), rel=1e-12)
    assert s["length"] == pytest.approx(0.1, rel=1e-12)
    assert s["integrated_cost"] == pytest.approx(0.32, rel=1e-12)
    assert s["cost_per_metre"] == pytest.approx(s["integrated_cost"] / s["length"], rel=1e-15)
    # Closing in by 0.2 m under the asymmetric cost: c = ((0.2λ)·5)⁴ = λ⁴, ∫ = 0.1/5.
    s = _core.path_statistics(np.array([[0.0, 0.0, 3.0, 0.0], [0.0, 0.0, 2.8, 0.0]]), 3.0, "asymmetric")
    assert (s["path_cost"], s["integrated_cost"]) == pytest.approx((1.0, 0.02), rel=1e-12)


def test_cost_per_metre_does_not_depend_on_the_node_count():
    t = np.arange(6.0)
    yaw, d = 0.3 * t, 3.0 + 0.04 * (t - 2.5)
    c = np.column_stack([0.5 * t, 0.2 * t])
    h = 0.5 * d[:, None] * np.column_stack([np.cos(yaw), np.sin(yaw)])
    coarse = np.hstack([c - h, c + h])
    lam = np.linspace(0, 1, 6)[1:, None]
    fine = np.vstack([coarse[:1]] + [a + lam * (b - a) for a, b in zip(coarse[:-1], coarse[1:])])
    for kind in ("thesis", "asymmetric"):
        sc, sf = _core.path_statistics(coarse, 3.0, kind), _core.path_statistics(fine, 3.0, kind)
        assert sf["integrated_cost"] == pytest.approx(sc["integrated_cost"], rel=1e-9)
        assert sf["cost_per_metre"] == pytest.approx(sc["cost_per_metre"], rel=1e-9)
        assert sf["path_cost"] > 1.5 * sc["path_cost"]  # the node sum grows with the nodes
        # The edge integrals, one by one, are the same core function.
        edges = _core.segment_integrated_costs(coarse[:-1], coarse[1:], 3.0, kind)
        assert edges.sum() == pytest.approx(sc["integrated_cost"], rel=1e-12)


def test_statistics_reject_bad_paths():
    with pytest.raises(ValueError, match="at least one node"):
        _core.path_statistics(np.zeros((0, 4)), 3.0)
    with pytest.raises(ValueError, match="shape"):
        _core.path_statistics(np.zeros((3, 3)), 3.0)


@pytest.mark.parametrize("cost", ["thesis", "asymmetric"])
def test_plan_reports_the_figures_of_its_path_in_its_cost(cost):
    m = dc.load_map(MAPS / "two-corners.yaml")
    r = dc.plan(m, algorithm="trrt-path", seed=2, cost=cost)
    assert r.success and r.parameters.cost.value == cost
    # Independent of the core's statistics: from the returned path's nodes.
    d = np.hypot(r.path[:, 2] - r.path[:, 0], r.path[:, 3] - r.path[:, 1])
    e = d - m.formation.ideal_distance
    scale = np.where((e < 0) & (cost == "asymmetric"), 5.0, 10.0)
    assert r.stats["path_cost"] == pytest.approx(float(np.sum((e * scale) ** 4)), rel=1e-9)
    assert r.stats["max_deviation"] == pytest.approx(float(np.abs(e).max()), rel=1e-12)
    assert r.stats["mean_deviation"] == pytest.approx(float(np.abs(e).mean()), rel=1e-12)
    # the raw path as flown: each edge a straight body motion, whose UAVs fly arcs a little longer than the chords
    steps = np.diff(r.path, axis=0)
    chords = float((np.hypot(steps[:, 0], steps[:, 1]) + np.hypot(steps[:, 2], steps[:, 3])).sum() / 2)
    length = r.stats["path_length"]
    assert r.stats["figures"]["raw"]["path_length"] == length
    assert chords <= length <= chords * (1 + 1e-4)
    assert r.stats["cost_per_metre"] == pytest.approx(r.stats["integrated_cost"] / length, rel=1e-12)
    # The trapezoid rule over the nodes comes near the integral (each edge is short).
    c = (e * scale) ** 4
    w = (np.hypot(steps[:, 0], steps[:, 1]) + np.hypot(steps[:, 2], steps[:, 3])) / 2
    assert r.stats["integrated_cost"] == pytest.approx(float(np.sum(w * (c[1:] + c[:-1]) / 2)), rel=0.1, abs=1e-3)


def test_asymmetric_cost_changes_the_planner_not_only_the_report():
    # The body expansion keeps d = l wherever the map allows, so only a map that forces the pair to close up
    # shows the transition test weighing the two kinds differently.
    from dualcarry.maps.generate import generated_map

    # A contiguous seed range of the generator's acute corners, each of which forces the pair to close up by
    # construction (issue #21), so the two kinds price different paths.
    for seed in range(6):
        m = generated_map("acute", seed)
        thesis = dc.plan(m, algorithm="trrt-path", seed=1)
        asym = dc.plan(m, algorithm="trrt-path", seed=1, cost="asymmetric")
        assert thesis.success and asym.success, f"acute-{seed}"
        assert thesis.stats["max_deviation"] > 0.05, f"acute-{seed}: the corner forced no deviation"
        assert not np.array_equal(thesis.path, asym.path), f"acute-{seed}: the transition test saw the same costs"


def test_failed_run_has_no_figures():
    m = dc.load_map(MAPS / "narrow-passage-1.yaml")
    r = dc.plan(m, algorithm="rrt", max_nodes=20)
    assert not r.success
    assert all(r.stats[k] is None for k in ("max_deviation", "mean_deviation", "cost_per_metre", "integrated_cost"))
    assert r.stats["figures"] == {"raw": None, "smoothed": None, "flown": None}


def test_plan_cli_cost_option_json_and_plan_file(tmp_path):
    out = tmp_path / "p.plan.json"
    r = run_cli("plan", "without-obstacles", "--cost", "asymmetric", "-o", out, "--json")
    assert r.returncode == 0, r.stderr
    shown = json.loads(r.stdout)
    doc = load_plan(out)
    assert doc.parameters.cost.value == "asymmetric"
    for key in ("max_deviation", "mean_deviation", "path_length", "integrated_cost", "cost_per_metre"):
        assert isinstance(shown[key], float) and shown[key] == doc.stats[key]
    s = _core.path_statistics(doc.path, 3.0, "asymmetric")
    raw = doc.stats["figures"]["raw"]
    assert doc.stats["integrated_cost"] == raw["integrated_cost"] and doc.stats["path_length"] == raw["path_length"]
    assert doc.stats["path_cost"] == pytest.approx(s["path_cost"])
    # --cost is the parameter: the same as --param cost=asymmetric; a bad name is a usage error (exit 2).
    r2 = run_cli("plan", "without-obstacles", "--param", "cost=asymmetric", "-o", tmp_path / "q.plan.json", "--json")
    assert json.loads(r2.stdout)["path_cost"] == shown["path_cost"]
    bad = run_cli("plan", "without-obstacles", "--cost", "cubic", "-o", tmp_path / "x.json")
    assert bad.returncode == 2 and "'--cost'" in bad.stderr and "Traceback" not in bad.stderr
    assert_one_line_error(
        run_cli("plan", "without-obstacles", "--param", "cost=cubic", "-o", tmp_path / "x.json"), 2, "cost", "cubic"
    )
    assert not (tmp_path / "x.json").exists()


def test_bench_quality_table_against_table_6_1():
    summary = bench.run_bench(["without-obstacles", "narrow-passage-2"], ["trrt", "trrt-path"], runs=2, jobs=1)
    by = {(c["map"], c["algorithm"]): c for c in summary["cells"]}
    tp = by[("without-obstacles", "trrt-path")]
    assert tp["cost"] == "thesis" and tp["thesis"]["path_cost"] == 11.65
    assert tp["cost_ratio"] == pytest.approx(tp["path_cost"] / 11.65, rel=1e-12)
    assert tp["max_deviation"] >= tp["mean_deviation"] >= 0
    assert by[("narrow-passage-2", "trrt")]["cost_ratio"] is None  # the thesis's T-RRT did not finish there
    table = bench.format_quality_table(summary)
    assert "11.65" in table and "failed" in table
    figures = bench.format_figures_table(summary)
    assert "max |d - l| (m)" in figures and "raw (planner's)" in figures and "flown" not in figures
    assert tp["figures"]["raw"]["max_deviation"] == tp["max_deviation"]
    json.dumps(summary, allow_nan=False)
    # Another cost kind: no ratio against eq. 6.1's figures, and the table says which cost the thesis's is.
    asym = dc.PlanParams(algorithm="trrt-path", cost="asymmetric")
    summary = bench.run_bench(["without-obstacles"], [asym], runs=1, jobs=1)
    (cell,) = summary["cells"]
    assert cell["cost"] == "asymmetric" and cell["cost_ratio"] is None
    assert "(eq. 6.1)" in bench.format_quality_table(summary)


def test_bench_cli_prints_the_quality_table():
    r = run_cli("bench", "two-corners", "-a", "trrt-path", "--runs", "1", "--cost", "asymmetric")
    assert r.returncode == 0, r.stderr
    assert "path quality" in r.stdout and "asymmetric" in r.stdout and "31.21 (eq. 6.1)" in r.stdout


def test_bench_plans_the_thesis_problem_without_a_clearance_margin_unless_asked():
    """Table 6.1 like for like: the thesis planned on the exact world, so `bench` asks for no margin by default;
    `--clearance-margin map` plans each map as `plan` does."""
    m = dc.load_map("narrow-passage-1")
    assert m.flight.clearance_margin == 0.1
    thesis = m.with_clearance_margin(0.0)
    assert thesis.flight.clearance_margin == 0.0 and thesis.world is thesis.exact_world
    assert m.world is not m.exact_world  # the original keeps its margin
    assert (
        bench.run_bench(["narrow-passage-1"], ["rrt-path"], runs=1, jobs=1)["cells"][0]["figures"]["raw"][
            "min_clearance"
        ]
        < bench.run_bench(["narrow-passage-1"], ["rrt-path"], runs=1, jobs=1, clearance_margin=None)["cells"][0][
            "figures"
        ]["raw"]["min_clearance"]
    )
    r = run_cli("bench", "narrow-passage-1", "-a", "rrt-path", "--runs", "1", "--clearance-margin", "-1")
    assert_one_line_error(r, 2, "--clearance-margin")
