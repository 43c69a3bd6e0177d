"""The sweep file, its expansion into runs, one run, and the report (no cluster: tests/test_sweep_engine.py)."""

import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from click.testing import CliRunner

import dualcarry as dc
from dualcarry.cli import main
from dualcarry.pipeline import finish
from dualcarry.simulation.result import OBJECT_NUMBERS, object_numbers
from dualcarry.sweep import engine, expand, parse_spec
from dualcarry.sweep.report import read_results, summarize, wilson_interval
from dualcarry.sweep.runs import FIGURE_COLUMNS, FLIGHT_COLUMNS, TIMING_COLUMNS, columns, execute_batch, run_seed

ISSUE_FORM = """\
maps: [narrow-passage-1, two-corners]        # shipped names or paths
planners: [{algorithm: trrt-path}, {algorithm: rrt-path, guide: astar}]
seeds: 50                                     # or a list
"""


def test_the_issues_form_expands_to_maps_times_planners_times_seeds():
    spec = parse_spec(ISSUE_FORM, "sweep.yaml")
    runs = expand(spec)
    assert len(runs) == 2 * 2 * 50
    assert [r.index for r in runs] == list(range(200))
    assert (runs[0].map.label, runs[0].planner.label) == ("narrow-passage-1", "trrt-path")
    assert (runs[50].map.label, runs[50].planner.label) == ("narrow-passage-1", "rrt-path guide=astar")
    assert runs[100].map.label == "two-corners"
    seeds = [r.seed for r in runs]
    assert len(set(seeds)) == len(seeds)  # every run its own seed ...
    assert seeds == [run_seed(0, i) for i in range(200)]  # ... from the sweep seed and the run's index
    other = expand(parse_spec("seed: 7\n" + ISSUE_FORM, "sweep.yaml"))
    assert [r.seed for r in other] != seeds
    assert [r.seed for r in expand(parse_spec(ISSUE_FORM, "again.yaml"))] == seeds


def test_grids_seed_lists_and_generated_maps():
    spec = parse_spec(
        "maps: [{generator: random, seeds: [3, 8]}]\n"
        "planners: [{algorithm: RRT, step: [0.2, 0.3], goal_bias: [0.05, 0.1]}]\n"
        "seeds: [11, 12]\n",
        "grid.yaml",
    )
    runs = expand(spec)
    assert len(runs) == 2 * 4 * 2
    assert runs[0].map.label == "generated-3" and runs[-1].map.label == "generated-8"
    labels = [p.label for p in spec.planners]
    assert labels == [
        "rrt step=0.2 goal_bias=0.05",
        "rrt step=0.2 goal_bias=0.1",
        "rrt step=0.3 goal_bias=0.05",
        "rrt step=0.3 goal_bias=0.1",
    ]
    assert [r.seed for r in runs[:4]] == [11, 12, 11, 12]


def test_flights_draw_their_inputs_from_the_run_index():
    spec = parse_spec(
        "maps: [two-corners]\nplanners: [{algorithm: trrt-path}]\nseeds: 2\n"
        "simulate:\n  flights: 20\n  start_offset: {uav2: {uniform: [0, 1.0]}}\n"
        "  stall: {uav: {choice: [uav1, uav2]}, start: {uniform: [2, 4]}, duration: 0.5, probability: 0.5}\n"
        "  wind: {mean_x: {normal: [0, 1]}, gust: {choice: [0, 0.5]}}\n",
        "mc.yaml",
    )
    runs = expand(spec)
    assert len(runs) == 40
    assert len({r.seed for r in runs[:20]}) == 1 and runs[0].seed != runs[20].seed  # one plan per planner seed
    offsets = np.array([r.flight.start_offset for r in runs])
    assert np.all(offsets[:, 0] == 0) and np.all((offsets[:, 1] >= 0) & (offsets[:, 1] <= 1))
    assert len(set(offsets[:, 1])) == 40
    stalls = [r.flight.stall for r in runs]
    assert 5 < sum(s is not None for s in stalls) < 35
    assert {s[0] for s in stalls if s} == {0, 1} and all(2 <= s[1] <= 4 and s[2] == 0.5 for s in stalls if s)
    assert {r.flight.wind[2] for r in runs} == {0.0, 0.5}
    assert [r.flight for r in expand(spec)] == [r.flight for r in runs]


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        (
            "maps: [two-corners]\nplanners:\n  - {algorithm: trrt-path}\n  - {algorithm: prm}\nseeds: 2\n",
            ["sweep.yaml:4", "planners[1].algorithm", "unknown planner 'prm'"],
        ),
        ("maps: [two-corners]\nplanners: [{algorithm: rrt, step: []}]\nseeds: 2\n", ["planners[0].step", "empty grid"]),
        ("maps: [two-corners]\nplanners: []\nseeds: 2\n", ["sweep.yaml:2", "planners", "non-empty"]),
        ("maps: []\nplanners: [{algorithm: rrt}]\nseeds: 2\n", ["sweep.yaml:1", "maps"]),
        ("maps: [two-corners]\nplanners: [{algorithm: rrt}]\nseeds: []\n", ["seeds", "empty list"]),
        ("maps: [two-corners]\nplanners: [{algorithm: rrt}]\nseeds: 0\n", ["seeds", "integer >= 1"]),
        ("maps: [no-such-hall.yaml]\nplanners: [{algorithm: rrt}]\nseeds: 2\n", ["maps[0]", "no-such-hall.yaml"]),
        (
            "maps: [broken.yaml]\nplanners: [{algorithm: rrt}]\nseeds: 2\n",
            ["maps[0]", "broken.yaml", "formation: missing"],
        ),
        ("maps: [two-corners]\nplanners: [{algorithm: rrt, stepp: 0.2}]\nseeds: 2\n", ["planners[0].stepp"]),
        ("maps: [two-corners]\nplanners: [{algorithm: rrt, step: -1}]\nseeds: 2\n", ["planners[0]", "step"]),
        (
            "maps: [two-corners]\nplanners: [{algorithm: rrt}]\nseeds: 2\nsimulate: {wind: {gust: -1}}\n",
            ["simulate.wind.gust", "negative"],
        ),
        ("maps: [two-corners]\nplanners: [{algorithm: rrt}]\nseeds: 2\nsimulat: {}\n", ["sweep.yaml:4", "simulat"]),
        ("maps: [two-corners\n", ["sweep.yaml", "not valid YAML"]),
    ],
)
def test_a_malformed_sweep_file_is_exit_2_naming_the_entry_before_any_work(tmp_path, monkeypatch, text, fragments):
    (tmp_path / "broken.yaml").write_text("name: broken\nborder: [[0, 0], [1, 0]]\n")
    spec = tmp_path / "sweep.yaml"
    spec.write_text(text)

    def no_cluster(*_args, **_kwargs):
        raise AssertionError("the cluster was started for a malformed sweep")

    monkeypatch.setattr(engine, "connect", no_cluster)
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, ["sweep", str(spec), "-o", "out/results.parquet"])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in result.output
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    assert not (tmp_path / "out").exists()  # nothing written, no part folder


def test_an_unwritable_output_is_refused_before_the_spec_is_run(tmp_path):
    (tmp_path / "file").write_text("")
    spec = tmp_path / "sweep.yaml"
    spec.write_text(ISSUE_FORM)
    result = CliRunner().invoke(main, ["sweep", str(spec), "-o", str(tmp_path / "file" / "r.parquet")])
    assert result.exit_code == 2 and "is not a folder" in result.output


def test_one_run_gives_the_plan_of_dualcarry_plan():
    spec = parse_spec("maps: [two-corners]\nplanners: [{algorithm: rrt-path, guide: astar}]\nseeds: [5]\n", "s.yaml")
    (row,) = execute_batch(expand(spec))
    r = dc.plan(dc.load_map("two-corners"), algorithm="rrt-path", guide="astar", seed=5)
    assert row["success"] == r.success and row["path_cost"] == r.stats["path_cost"]
    assert row["iterations"] == r.stats["iterations"] and row["guide"] == "astar"
    # the path figures, named <path>_<figure>: the raw path's as the plan reports them, no trajectory made
    for name in ("max_deviation", "integrated_cost", "path_length", "min_clearance"):
        assert row[f"raw_{name}"] == r.stats["figures"]["raw"][name]
        assert row[f"smoothed_{name}"] is None and row[f"flown_{name}"] is None
    # max |d - l| is the largest error at a node: each edge is flown as a straight body motion, d linear along it
    d = np.hypot(r.path[:, 2] - r.path[:, 0], r.path[:, 3] - r.path[:, 1])
    assert row["raw_max_deviation"] == pytest.approx(np.max(np.abs(d - r.map.formation.ideal_distance)), abs=1e-12)
    assert set(row) <= {name for name, _ in columns(spec)} and "max_distance_error" not in row
    assert row["plan"] == row["run"] == 0


def test_a_run_with_trajectories_gives_the_figures_of_dualcarry_plan():
    spec = parse_spec(
        "maps: [two-corners]\nplanners: [{algorithm: trrt-path}]\nseeds: [3]\ntrajectories: true\n", "s.yaml"
    )
    (row,) = execute_batch(expand(spec))
    figures = finish(dc.plan(dc.load_map("two-corners"), seed=3)).stats["figures"]
    assert {name for name, _ in FIGURE_COLUMNS} <= set(row)
    for name, _ in FIGURE_COLUMNS:
        stage, _, figure = name.partition("_")
        assert row[name] == figures[stage][figure], name
    with pytest.raises(dc.InputError, match="trajectories: must be true or false"):
        parse_spec("maps: [two-corners]\nplanners: [{algorithm: rrt}]\nseeds: 1\ntrajectories: 1\n", "s.yaml")


def test_wilson_interval_matches_the_textbook_values():
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson_interval(5, 10)
    assert (lo, hi) == (pytest.approx(0.2366, abs=1e-4), pytest.approx(0.7634, abs=1e-4))
    assert wilson_interval(0, 0) is None


def _results(tmp_path, rows, spec):
    schema = engine.arrow_schema(columns(spec))
    path = tmp_path / "results.parquet"
    pq.write_table(pa.Table.from_pylist(rows, schema=schema), path)
    return path


def test_report_counts_plans_and_flights_apart(tmp_path):
    # 2 configurations x 2 plans x 2 flights; one trrt plan fails (its flights are not simulated), 3 of rrt's 4
    # flights leave the limits. The plan columns repeat on each flight row of a plan.
    spec = parse_spec(
        "maps: [two-corners]\nplanners: [{algorithm: rrt}, {algorithm: trrt}]\nseeds: 2\nsimulate: {flights: 2}\n",
        "s.yaml",
    )
    rows = []
    for r in expand(spec):
        i = r.index
        ok = r.plan != 6  # the second trrt plan fails
        rows.append(
            {
                "run": i,
                "plan": r.plan,
                "map": "two-corners",
                "config": r.planner.label,
                "algorithm": r.planner.algorithm,
                "seed": r.seed,
                "flight": r.flight.number,
                "success": ok,
                "path_cost": float(r.plan),
                "total_time": 0.01 * (r.plan + 1),
                "raw_max_deviation": 0.1 * (r.plan + 1) if ok else None,
                "mission_state": ("done" if ok else None),
                "mission_ok": ok and i != 3,
                "left_limits": (i in (0, 1, 2)) if ok else None,
                "sim_max_deviation": 0.2 + 0.01 * i if ok else None,
            }
        )
    path = _results(tmp_path, rows, spec)
    groups = summarize(read_results(path))
    rrt, trrt = groups
    assert rrt["group"] == {"map": "two-corners", "config": "rrt"} and rrt["runs"] == 4
    # plans: each counted once, its interval from the plan count
    assert (rrt["plans"]["count"], rrt["plans"]["successes"]) == (2, 2)
    assert (trrt["plans"]["count"], trrt["plans"]["successes"]) == (2, 1)
    assert trrt["plans"]["ci95"] == wilson_interval(1, 2) and rrt["plans"]["ci95"] == wilson_interval(2, 2)
    # quantiles over the plans (0 and 2), not over the rows (0, 0, 2, 2 would weigh each plan by its flights)
    assert rrt["plans"]["path_cost"]["p10"] == pytest.approx(0.2) and rrt["plans"]["path_cost"]["p50"] == 1.0
    assert rrt["plans"]["raw_max_deviation"]["p50"] == pytest.approx(0.2)
    # flights: the simulated ones, each counted once
    f = rrt["flights"]
    assert f["count"] == 4 and f["left_limits"]["successes"] == 3 and f["left_limits"]["rate"] == 0.75
    assert f["left_limits"]["ci95"] == wilson_interval(3, 4)
    assert f["missions_ok"]["successes"] == 3 and f["missions_ok"]["ci95"] == wilson_interval(3, 4)
    assert trrt["flights"]["count"] == 2 and trrt["flights"]["left_limits"]["rate"] == 0.0
    assert f["sim_max_deviation"]["p50"] == pytest.approx(0.215)
    out = CliRunner().invoke(
        main,
        ["sweep", "report", str(path), "--plot", str(tmp_path / "p.png"), "--json", "-o", str(tmp_path / "r.json")],
    )
    assert out.exit_code == 0, out.output
    doc = json.loads(out.stdout)
    assert doc["groups"][0]["flights"]["left_limits"]["successes"] == 3
    assert json.loads((tmp_path / "r.json").read_text())["groups"] == doc["groups"]
    png = (tmp_path / "p.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    text = CliRunner().invoke(main, ["sweep", "report", str(path)]).output
    assert "plans: 2/2 (100%, 95% CI 34%-100%) found a path" in text
    assert "plans: 1/2 (50%" in text and "flights: 4 simulated" in text
    assert "left the limits 3/4: p = 0.750" in text and "missions completed 3/4" in text


def test_report_of_a_sweep_with_flights(tmp_path):
    # a real sweep: 3 plans x 2 flights; the report's plan figures are those of the 3 plans, its flights the 6
    spec = parse_spec(
        "maps: [without-obstacles]\nplanners: [{algorithm: rrt-path}]\nseeds: 3\n"
        "simulate: {flights: 2, grippers: false, start_offset: {uav2: {uniform: [0, 0.5]}}}\n",
        "mc.yaml",
    )
    rows = execute_batch(expand(spec))
    path = _results(tmp_path, rows, spec)
    (group,) = summarize(read_results(path))
    assert group["runs"] == 6 and group["plans"]["count"] == 3 and group["flights"]["count"] == 6
    plans = [r for r in rows if r["flight"] == 0]
    assert group["plans"]["successes"] == sum(r["success"] for r in plans) == 3
    assert group["plans"]["ci95"] == wilson_interval(3, 3)
    costs = [r["flown_integrated_cost"] for r in plans]
    assert group["plans"]["flown_integrated_cost"]["p50"] == pytest.approx(float(np.median(costs)))
    assert all(r["flown_max_deviation"] is not None for r in rows)  # a flight's plan has its trajectory figures
    left = sum(bool(r["left_limits"]) for r in rows)
    assert group["flights"]["left_limits"]["ci95"] == wilson_interval(left, 6)
    assert group["flights"]["sim_max_deviation"]["p50"] == pytest.approx(
        np.median([r["sim_max_deviation"] for r in rows])
    )


def test_report_of_a_file_that_is_not_results(tmp_path):
    bad = tmp_path / "x.parquet"
    bad.write_text("not parquet")
    out = CliRunner().invoke(main, ["sweep", "report", str(bad)])
    assert out.exit_code == 2 and "not a results file" in out.output
    out = CliRunner().invoke(main, ["sweep", "report", str(tmp_path / "missing.parquet")])
    assert out.exit_code == 2 and "no such results file" in out.output


def test_flights_are_simulated_with_their_draws_and_repeat_exactly():
    spec = parse_spec(
        "maps: [without-obstacles]\nplanners: [{algorithm: rrt-path}]\nseeds: 1\n"
        "simulate:\n  flights: 2\n  start_offset: {uav2: {uniform: [0, 1.0]}}\n"
        "  stall: {uav: uav1, start: {uniform: [2, 4]}, duration: 0.5}\n"
        "  wind: {mean_x: {normal: [0, 1]}, gust: 0.3}\n",
        "mc.yaml",
    )
    runs = expand(spec)
    rows = execute_batch(runs)
    again = execute_batch(list(reversed(runs)))[::-1]
    strip = [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]
    assert strip == [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in again]
    m = dc.load_map("without-obstacles")
    lo, hi = m.formation.min_distance, m.formation.max_distance
    for row, run in zip(rows, runs):
        assert row["error"] is None and row["mission_state"] is not None
        assert (row["start_offset_uav2"], row["stall_start"], row["wind_x"]) == (
            run.flight.start_offset[1],
            run.flight.stall[1],
            run.flight.wind[0],
        )
        outside = row["sim_min_distance"] < lo or row["sim_max_distance"] > hi
        assert row["left_limits"] == outside
    assert rows[0]["sim_max_deviation"] != rows[1]["sim_max_deviation"]  # two flights, two draws
    for row in rows:  # the object's figures (the default object's dynamics): present and physical
        assert row["sim_peak_tension"] > 0 and 0 <= row["sim_max_swing"] < 90
        assert 0 < row["sim_min_thrust_margin"] < 1 and row["sim_slack_time"] >= 0


def test_the_object_columns_are_the_summary_figures_reduced_one_way():
    summary = {
        "object": {
            "dynamics": True,
            "tension": {"uav1": {"max": 12.5, "mean": 11.0, "min": 9.0}, "uav2": {"max": 14.0, "mean": 11, "min": 8}},
            "swing": {"max_deg": 7.5, "rms_deg": 2.0},
            "slack_time": {"uav1": 0.1, "uav2": 0.25},
        },
        "thrust_margin": {"uav1": 0.3, "uav2": 0.12},
    }
    assert object_numbers(summary) == {
        "peak_tension": 14.0,
        "max_swing": 7.5,
        "min_thrust_margin": 0.12,
        "slack_time": pytest.approx(0.35),
    }
    massless = {"object": {"dynamics": False, "tension": None, "swing": None}, "thrust_margin": {"uav1": 0.4}}
    assert object_numbers(massless) == {
        "peak_tension": None,
        "max_swing": None,
        "min_thrust_margin": 0.4,
        "slack_time": None,
    }
    assert [f"sim_{name}" for name, _, _ in OBJECT_NUMBERS] == [c for c, _ in FLIGHT_COLUMNS[-4:]]
