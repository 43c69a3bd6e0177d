"""Anytime refinement (issue #21 item 5, `rust/planning/refine.rs`): it never worsens the objective or the
deformation, lowers both where the map forces a deformation, keeps every refined edge exactly feasible, keeps its
time limit, repeats a time-limited run from its round count in a fresh process, and refuses bad values by name."""

import hashlib
import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import DATA, ROOT, assert_one_line_error, run_cli

import dualcarry as dc
from dualcarry import _core
from dualcarry.maps.generate import FORCED_KINDS, generated_map
from dualcarry.planning.core import PROGRESS_COLUMNS

#: A quick acute corner for the mechanics (time limit, determinism, the command line): RRT-Path's first paths
#: close up there, though a path at l exists (tests/data/README.md).
FORCED = DATA / "forced-corner.yaml"
#: The slack the time limit is kept within (s): the clock is read before every refinement attempt and at every
#: iteration of a re-planning search, and an attempt's exact checks take milliseconds even on a loaded machine;
#: the rest is the final path's figures.
TIME_SLACK = 0.1


@pytest.fixture(scope="module")
def corner():
    return dc.load_map(FORCED)


def check_refined(m, r):
    """The refined path, independently: exact ends, every node and edge through the world both as the planner
    moves (straight 4-D) and as the trajectories fly it (straight in body coordinates), one step per UAV."""
    assert r.success, r.reason
    path = r.path
    np.testing.assert_array_equal(path[0], m.start_config)
    np.testing.assert_array_equal(path[-1], m.goal_config)
    assert m.feasible(path).all()
    assert m.motion_feasible(path[:-1], path[1:]).all()
    bodies = _core.path_bodies(np.ascontiguousarray(path))
    a, b = bodies[:-1], bodies[1:]
    assert m.body_motion_feasible(a, (a + b) / 2, b).all()
    steps = np.maximum(np.hypot(*(path[1:, :2] - path[:-1, :2]).T), np.hypot(*(path[1:, 2:] - path[:-1, 2:]).T))
    p = r.parameters
    assert steps.max() <= max(p.step, p.goal_tolerance) + 1e-9


def check_progress(m, r):
    """The best-cost progress: J = length + λ·∫c, J strictly falling, max |d − l| never rising, time rising, the
    last point the returned path's own figures."""
    progress = r.stats["best_cost_progress"]
    assert progress and all(tuple(p) == PROGRESS_COLUMNS for p in progress)
    weight = r.parameters.integrated_cost_weight
    for p in progress:
        assert p["objective"] == pytest.approx(p["length"] + weight * p["integrated_cost"], rel=1e-12)
    for a, b in zip(progress, progress[1:]):
        assert b["objective"] < a["objective"]
        assert b["max_deviation"] <= a["max_deviation"]
        assert b["time"] >= a["time"]
    last = progress[-1]
    s = _core.path_statistics(np.ascontiguousarray(r.path), m.formation.ideal_distance, r.parameters.cost)
    assert (last["length"], last["integrated_cost"], last["max_deviation"]) == (
        s["length"],
        s["integrated_cost"],
        s["max_deviation"],
    )
    assert r.stats["objective"] == last["objective"]
    assert r.stats["max_deviation"] == last["max_deviation"]


@pytest.mark.parametrize("algorithm", ["trrt-path", "rrt-path"])
def test_refinement_lowers_deformation_cost_and_length_on_a_forced_corner(algorithm):
    # The shipped acute-corner (thesis figure 6.3) forces at least 0.33 m (docs/planning.md, the reference).
    m = dc.load_map("acute-corner")
    for seed in range(1, 4):
        r = dc.plan(m, algorithm=algorithm, seed=seed, refine_rounds=30)
        check_refined(m, r)
        check_progress(m, r)
        first, last = r.stats["best_cost_progress"][0], r.stats["best_cost_progress"][-1]
        assert r.stats["refine_rounds"] == 30
        assert last["max_deviation"] <= first["max_deviation"], (seed, first, last)
        assert last["integrated_cost"] < first["integrated_cost"], (seed, first, last)
        assert last["length"] < first["length"], (seed, first, last)
        if algorithm == "rrt-path":
            # RRT-Path's first path deforms well beyond what the corner needs: 30 rounds remove much of the
            # excess and most of the integrated cost. (T-RRT-Path's comes tightened by its own search.)
            assert last["max_deviation"] < 0.9 * first["max_deviation"], (seed, first, last)
            assert last["integrated_cost"] < 0.6 * first["integrated_cost"], (seed, first, last)


def test_refinement_on_generated_forced_maps_lowers_all_three_figures():
    planned = 0
    for kind in FORCED_KINDS:
        for seed in range(1, 4):
            m = generated_map(kind, seed)
            r = dc.plan(m, algorithm="rrt-path", seed=seed, refine_rounds=30)
            if not r.success:  # the first search's limits, not the refinement's (issue #21 item 3)
                continue
            planned += 1
            check_refined(m, r)
            check_progress(m, r)
            first, last = r.stats["best_cost_progress"][0], r.stats["best_cost_progress"][-1]
            for figure in ("max_deviation", "integrated_cost", "length"):
                assert last[figure] < first[figure], (kind, seed, figure, first, last)
    assert planned >= 8, planned


def test_without_refinement_the_first_path_is_returned(corner):
    r = dc.plan(corner, seed=2)
    assert r.stats["refine_rounds"] == 0
    progress = r.stats["best_cost_progress"]
    assert len(progress) == 1 and progress[0]["time"] == r.stats["plan_time"]
    check_progress(corner, r)
    # Asking for no rounds and no time is the same run.
    again = dc.plan(corner, seed=2, refine_rounds=0, time_limit=None)
    np.testing.assert_array_equal(again.path, r.path)


def test_the_time_limit_is_kept(corner):
    for limit in (0.05, 0.3):
        r = dc.plan(corner, algorithm="rrt-path", seed=4, time_limit=limit)
        check_refined(corner, r)
        check_progress(corner, r)
        # The search runs to its own end (a time limit never costs the path), so a slow first path ends later.
        first = r.stats["best_cost_progress"][0]["time"]
        assert limit <= r.stats["plan_time"] <= max(limit, first) + TIME_SLACK, r.stats["plan_time"]
        # (50 ms may end before the first round: the first path takes 10-60 ms here.)
        assert r.stats["refine_rounds"] >= 1 or limit < 0.1
        assert all(p["time"] <= r.stats["plan_time"] for p in r.stats["best_cost_progress"])
    # A round limit reached first ends the run before the time limit.
    r = dc.plan(corner, seed=4, time_limit=30.0, refine_rounds=2)
    assert r.stats["refine_rounds"] == 2 and r.stats["plan_time"] < 30.0


_RUN = """
import hashlib, json, sys
import dualcarry as dc
m = dc.load_map(sys.argv[1])
fields = json.loads(sys.argv[2])
r = dc.plan(m, algorithm="rrt-path", seed=7, **fields)
print(json.dumps({"rounds": r.stats["refine_rounds"], "path": hashlib.sha256(r.path.tobytes()).hexdigest(),
                  "objective": r.stats["objective"]}))
"""


def _run_in_process(fields):
    out = subprocess.run(
        [sys.executable, "-c", _RUN, str(FORCED), json.dumps(fields)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
        check=True,
    )
    return json.loads(out.stdout)


def test_a_time_limited_run_is_repeated_by_its_round_count_in_fresh_processes():
    timed = _run_in_process({"time_limit": 0.4})
    assert timed["rounds"] >= 1
    repeated = _run_in_process({"refine_rounds": timed["rounds"]})
    again = _run_in_process({"refine_rounds": timed["rounds"]})
    assert repeated == again == timed, (timed, repeated, again)
    # The rounds are a sequence: one fewer ends no better.
    fewer = _run_in_process({"refine_rounds": timed["rounds"] - 1}) if timed["rounds"] > 1 else timed
    assert fewer["objective"] >= timed["objective"]


@pytest.mark.parametrize(
    ("field", "value", "error"),
    [
        ("time_limit", -1.0, ValueError),
        ("time_limit", 0.0, ValueError),
        ("time_limit", float("nan"), ValueError),
        ("time_limit", float("inf"), ValueError),
        ("refine_rounds", -1, ValueError),
        ("refine_rounds", 2.5, TypeError),
        ("integrated_cost_weight", -0.5, ValueError),
        ("integrated_cost_weight", float("nan"), ValueError),
        ("integrated_cost_weight", float("inf"), ValueError),
    ],
)
def test_bad_values_are_refused_naming_the_field(field, value, error):
    with pytest.raises(error, match=field):
        dc.PlanParams(**{field: value})


def test_plan_command_time_limit(tmp_path):
    out = tmp_path / "corner.plan.json"
    r = run_cli("plan", FORCED, "-a", "rrt-path", "--time-limit", "0.2", "--seed", "3", "-o", out, "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["refine_rounds"] >= 1
    progress = result["best_cost_progress"]
    assert progress[0]["time"] < progress[-1]["time"] <= result["plan_time"]
    assert progress[-1]["objective"] < progress[0]["objective"]
    doc = json.loads(out.read_text())
    assert doc["parameters"]["time_limit"] == 0.2
    assert doc["stats"]["best_cost_progress"] == progress
    assert doc["stats"]["refine_rounds"] == result["refine_rounds"]
    # The plan file's parameters with the recorded rounds repeat the path without the time limit.
    repeat = tmp_path / "repeat.plan.json"
    r = run_cli(
        "plan", FORCED, "--params", out, "--param", "time_limit=none", "--param",
        f"refine_rounds={result['refine_rounds']}", "-o", repeat,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "refined:" in r.stdout and "objective" in r.stdout
    assert json.loads(repeat.read_text())["path"] == doc["path"]


@pytest.mark.parametrize("value", ["-1", "0", "nan"])
def test_plan_command_refuses_a_bad_time_limit(tmp_path, value):
    out = tmp_path / "x.plan.json"
    r = run_cli("plan", FORCED, "--time-limit", value, "-o", out)
    assert_one_line_error(r, 2, "time_limit")
    assert not out.exists()


def test_bench_time_limit_reports_first_and_refined_paths():
    r = run_cli("bench", FORCED, "-a", "rrt-path", "--runs", "2", "--time-limit", "0.1", "--jobs", "1", "--json")
    assert r.returncode == 0, r.stderr
    (cell,) = json.loads(r.stdout)["cells"]
    assert cell["success_rate"] == 1.0 and cell["refine_rounds"] >= 1
    assert cell["objective"] < cell["first_objective"]
    assert cell["max_deviation"] <= cell["first_max_deviation"]
    assert cell["first_solution_time"] < 0.1 <= cell["total_time"]
    text = run_cli("bench", FORCED, "-a", "rrt-path", "--runs", "1", "--param", "refine_rounds=2", "--jobs", "1")
    assert text.returncode == 0, text.stderr
    assert "anytime refinement" in text.stdout and "->" in text.stdout


def test_progress_in_the_stats_survives_the_plan_file(tmp_path, corner):
    from dualcarry.planfile import load_plan, save_plan
    from dualcarry.planning import to_document

    r = dc.plan(corner, seed=5, refine_rounds=4)
    doc = load_plan(save_plan(to_document(r), tmp_path / "p.plan.json"))
    assert doc.stats["best_cost_progress"] == r.stats["best_cost_progress"]
    digest = hashlib.sha256(np.asarray(doc.path).tobytes()).hexdigest()
    assert digest == hashlib.sha256(r.path.tobytes()).hexdigest()
