"""Smoothing and sampling of real T-RRT-Path plans on every shipped map, and `dualcarry plan --export`."""

import json

import numpy as np
import pytest
from conftest import MAPS, assert_one_line_error, run_cli
from test_trajectories_blending import assert_checked
from traj_helpers import assert_flyable, assert_smoothing_gains

import dualcarry as dc
from dualcarry.planfile import load_plan
from dualcarry.trajectories import (
    configs,
    plan_trajectory,
    read_mrs,
    sample_path,
    slowdowns,
    smooth_path,
    trajectory_figures,
)

SHIPPED = sorted(p.stem for p in MAPS.glob("*.yaml"))


@pytest.fixture(scope="module", params=SHIPPED)
def planned(request):
    m = dc.load_map(MAPS / f"{request.param}.yaml")
    result = dc.plan(m, algorithm="trrt-path", seed=1)
    assert result.success, result.reason
    return m, result.path, smooth_path(m, result.path, seed=1)


def test_smoothing_shortens_planned_paths_without_raising_cost(planned):
    m, raw, result = planned
    assert_smoothing_gains(m, raw, result.path)


def test_planned_trajectories_are_feasible_and_within_limits(planned):
    m, raw, result = planned
    for path in (raw, result.path):
        assert_flyable(m, sample_path(m, path))


def test_planned_trajectories_are_blended_checked_on_the_curve_and_flow(planned):
    m, raw, result = planned
    sampled = plan_trajectory(m, result.path)
    assert_checked(m, sampled, result.path)
    fl = m.flight
    fig = trajectory_figures(
        m, sampled.trajectory, max_speed=fl.max_speed, max_acceleration=fl.max_acceleration, blended=sampled.path
    )
    print(
        f"{m.name}: {fig['flight_time']:.1f} s, bound {fig['lower_bound']:.1f} s ({fig['lower_bound_ratio']:.3f}x), "
        f"slow-downs {fig['slowdowns']}, {sampled.path.blending}"
    )
    assert slowdowns(sampled.trajectory, fl.max_speed) <= 1
    assert fig["lower_bound"] <= fig["flight_time"]
    # issue #12: at most 1.2x the path's lower bound on narrow passage 1 (flight times are geometry, not timing)
    if m.name == "narrow-passage-1":
        assert fig["lower_bound_ratio"] <= 1.2, fig


def test_plan_command_smooths_samples_and_exports(tmp_path):
    out = run_cli("plan", MAPS / "narrow-wall.yaml", "-o", tmp_path / "nw.plan.json", "--export", "mrs,csv", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["smoothing"]["length_after"] < report["smoothing"]["length_before"]
    doc = load_plan(tmp_path / "nw.plan.json")
    assert doc.smoothed_path is not None and doc.trajectory is not None
    assert report["exported"] == [str(tmp_path / f"nw.{s}") for s in ("uav1.txt", "uav2.txt", "csv")]
    m = dc.load_map(MAPS / "narrow-wall.yaml")
    uav1, uav2 = read_mrs(tmp_path / "nw.uav1.txt"), read_mrs(tmp_path / "nw.uav2.txt")
    assert len(uav1) == len(uav2) == len(doc.trajectory.t)
    assert np.asarray(m.feasible(np.column_stack([uav1[:, :2], uav2[:, :2]]))).all()
    assert np.array_equal(doc.trajectory.uav1, uav1)


def test_plan_command_no_smooth_keeps_the_tree_path(tmp_path):
    out = run_cli("plan", MAPS / "narrow-wall.yaml", "-o", tmp_path / "raw.plan.json", "--no-smooth")
    assert out.returncode == 0, out.stderr
    doc = load_plan(tmp_path / "raw.plan.json")
    assert doc.smoothed_path is None and "smoothing" not in doc.extra
    assert np.array_equal(configs(doc.trajectory)[[0, -1]], doc.path[[0, -1]])


def test_plan_command_refuses_an_unknown_export_format_before_planning(tmp_path):
    out = run_cli("plan", MAPS / "narrow-wall.yaml", "-o", tmp_path / "x.plan.json", "--export", "mrs,kml")
    assert_one_line_error(out, 2, "unknown export format 'kml'")
    assert not (tmp_path / "x.plan.json").exists()
