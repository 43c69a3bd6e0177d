"""Smoothing and sampling on the shipped maps, every result checked independently through the map."""

import numpy as np
import pytest
from test_trajectories_blending import assert_checked, curve_configs
from traj_helpers import (
    MAPS,
    POSES,
    assert_flyable,
    assert_smoothing_gains,
    jittered_path,
    plan_doc,
)

import dualcarry as dc
from dualcarry.errors import JobFailed
from dualcarry.trajectories import configs, finish_plan, plan_trajectory, sample_path, smooth_path


@pytest.fixture(scope="module", params=sorted(POSES))
def case(request):
    m = dc.load_map(MAPS / f"{request.param}.yaml")
    raw = jittered_path(m, POSES[request.param], seed=3)
    return m, raw, smooth_path(m, raw, seed=1)


def test_smoothing_shortens_keeps_feasibility_and_cost(case):
    m, raw, result = case
    path = result.path
    assert np.asarray(m.feasible(path)).all()
    flown0, after = assert_smoothing_gains(m, raw, path)
    assert result.stats["length_after"] == pytest.approx(after, rel=1e-4)
    assert result.stats["integrated_cost_after"] <= result.stats["integrated_cost_body_before"]
    assert result.stats["integrated_cost_body_before"] == pytest.approx(flown0, rel=1e-2)


def test_smoothing_is_deterministic_per_seed(case):
    m, raw, result = case
    assert np.array_equal(smooth_path(m, raw, seed=1).path, result.path)


def test_sampled_trajectory_is_feasible_and_within_limits(case):
    m, raw, result = case
    for path in (raw, result.path):
        traj = sample_path(m, path)
        assert_flyable(m, traj)
        assert np.array_equal(configs(traj)[0], m.start_config)
        assert np.array_equal(configs(traj)[-1], m.goal_config)


def test_finish_plan_smooths_by_default_and_not_with_smooth_false(case):
    m, raw, _ = case
    doc = finish_plan(m, plan_doc(m, raw))
    assert doc.smoothed_path is not None and len(doc.smoothed_path) < len(raw)
    assert doc.extra["smoothing"]["length_after"] < doc.extra["smoothing"]["length_before"]
    assert doc.trajectory is not None
    raw_doc = finish_plan(m, plan_doc(m, raw), smooth=False)
    assert raw_doc.smoothed_path is None
    assert len(raw_doc.trajectory.t) > len(doc.trajectory.t)


def test_infeasible_path_is_refused():
    m = dc.load_map(MAPS / "narrow-passage-1.yaml")
    through_wall = np.array([m.start_config, m.goal_config])  # vertical formation cannot pass the gap
    with pytest.raises(JobFailed, match="segment 0 is not a feasible motion"):
        sample_path(m, through_wall)


def test_a_deviating_path_keeps_its_deviation_bound(case):
    # the jittered paths stretch and slacken the pair (d within l ± 0.125 m): flown in body coordinates, d along
    # every segment and blend stays within the range of the nodes' distances
    m, raw, result = case
    ideal = m.formation.ideal_distance
    for path in (raw, result.path):
        sampled = plan_trajectory(m, path)
        assert_checked(m, sampled, path)
        node_dev = np.abs(np.hypot(path[:, 2] - path[:, 0], path[:, 3] - path[:, 1]) - ideal).max()
        if sampled.path.blending["segments_split"] == 0:
            dense = curve_configs(sampled.path)
            d = np.hypot(dense[..., 2] - dense[..., 0], dense[..., 3] - dense[..., 1])
            assert np.abs(d - ideal).max() <= node_dev + 1e-9
            assert np.abs(sampled.trajectory.distance() - ideal).max() <= node_dev + 1e-9
