"""Corner blends and the time-optimal timing: every sample and every interval between samples feasible on
the curve, limits on the samples' finite differences, max |d − l| not above the raw path's, checked
independently through the map, on hand-made corners and on planned paths of seeded random maps."""

import numpy as np
import pytest
from traj_helpers import MAPS, POSES, finite_differences, formation_path

import dualcarry as dc
from dualcarry.errors import InputError
from dualcarry.maps.generate import random_map
from dualcarry.maps.loader import parse_map
from dualcarry.planning.quality import max_deviation
from dualcarry.trajectories import (
    blend_corners,
    configs,
    plan_trajectory,
    polyline,
    slowdowns,
    smooth_path,
    time_optimal,
    trajectory_figures,
)
from dualcarry.trajectories.timing import interval_pieces

GENERATED = [0, 2, 5, 7, 9]


def open_room(obstacles="", margin=None):
    """A 40 × 20 m room with the shipped formation, start (6, 10) and goal (34, 10) along x; ``margin`` the
    flight block's clearance margin (the default without)."""
    return parse_map(
        "name: room\nborder: [[0, 0], [40, 0], [40, 20], [0, 20]]\n"
        + (f"obstacles:\n{obstacles}" if obstacles else "")
        + "formation: {ideal_distance: 3, min_distance: 2.2, max_distance: 3.4, uav_radius: 0.5, object_width: 0.4}\n"
        "start: {x: 6, y: 10, yaw_deg: 0}\ngoal: {x: 34, y: 10, yaw_deg: 0}\n"
        + ("" if margin is None else f"flight: {{clearance_margin: {margin}}}\n")
    )


def along(*centres):
    """A path of horizontal pairs (d = 3) through the given object centres."""
    return np.array([[x - 1.5, y, x + 1.5, y] for x, y in centres])


def body_to_config(b):
    """Configurations of body coordinates (cx, cy, θ, d), written here independently of the core."""
    u = np.stack([np.cos(b[..., 2]), np.sin(b[..., 2])], axis=-1)
    return np.concatenate([b[..., :2] - b[..., 3:4] / 2 * u, b[..., :2] + b[..., 3:4] / 2 * u], axis=-1)


def bezier_at(c, t):
    """Quadratic Béziers c (N, 3, 4) at parameters t (N,), in the Bernstein form (independent of the core)."""
    t = t[:, None]
    return (1 - t) ** 2 * c[:, 0] + 2 * t * (1 - t) * c[:, 1] + t**2 * c[:, 2]


def curve_configs(curve, n=64):
    """Dense configurations (P, n + 1, 4) along every piece of a body curve, evaluated independently."""
    c = curve.control
    t = np.linspace(0, 1, n + 1)[None, :, None]
    pts = (1 - t) ** 2 * c[:, None, 0] + 2 * t * (1 - t) * c[:, None, 1] + t**2 * c[:, None, 2]
    return body_to_config(pts)


def assert_checked(m, sampled, raw_path):
    """Independent checks of a blended, timed trajectory: samples and the curve pieces between them through the
    world, finite-difference limits at rest outside, max |d − l| on the samples and on the whole curve (densely,
    in independent formulas) not above the raw path's (its straight 4-D segments, exact)."""
    traj = sampled.trajectory
    q = configs(traj)
    assert np.asarray(m.feasible(q)).all()
    as_config = body_to_config
    pieces, owner = interval_pieces(sampled)
    assert set(owner) == set(range(len(q) - 1)), "every interval between samples has its piece of curve"
    # the pieces join the samples: each interval starts at its sample and ends at the next one
    first = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    last = np.r_[first[1:] - 1, len(owner) - 1]
    assert np.allclose(as_config(pieces[first, 0]), q[owner[first]], atol=1e-12)
    assert np.allclose(as_config(pieces[last, 2]), q[owner[last] + 1], atol=1e-12)
    # within one path piece, the checked piece is that part of the curve (its middle is the curve's), not a chord
    same = np.flatnonzero(sampled.piece[:-1] == sampled.piece[1:])
    single = first[np.isin(owner[first], same) & (np.bincount(owner, minlength=len(q))[owner[first]] == 1)]
    i = owner[single]
    middle = sampled.path.at(sampled.piece[i], (sampled.lam[i] + sampled.lam[i + 1]) / 2)
    assert len(single) > len(q) // 2
    assert np.allclose(as_config(bezier_at(pieces[single], np.full(len(single), 0.5))), middle, atol=1e-9)
    assert np.asarray(m.body_motion_feasible(pieces[:, 0], pieces[:, 1], pieces[:, 2])).all()
    fl = m.flight
    for uav in (traj.uav1, traj.uav2):
        speed, accel = finite_differences(uav[:, :2], traj.dt)
        assert speed.max(initial=0.0) <= fl.max_speed * (1 + 1e-9)
        assert accel.max() <= fl.max_acceleration * (1 + 1e-9)
    ideal = m.formation.ideal_distance
    bound = max_deviation(raw_path, ideal)
    assert np.abs(traj.distance() - ideal).max() <= bound + 1e-9
    dense = curve_configs(sampled.path)
    d = np.hypot(dense[..., 2] - dense[..., 0], dense[..., 3] - dense[..., 1])
    assert np.abs(d - ideal).max() <= bound + 1e-9
    assert np.array_equal(q[0], raw_path[0]) and np.array_equal(q[-1], raw_path[-1])


def test_open_corners_are_blended_and_flown_without_stopping():
    m = open_room()
    raw = along((6, 10), (20, 10), (20, 16), (34, 16), (34, 10))
    sampled = plan_trajectory(m, raw)
    assert sampled.path.blending["blended"] == sampled.path.blending["corners"] == 3
    assert_checked(m, sampled, raw)
    stops = time_optimal(polyline(raw), m.flight).trajectory
    assert slowdowns(stops, 1.0) == 3 and slowdowns(sampled.trajectory, 1.0) == 0
    assert sampled.trajectory.t[-1] < stops.t[-1] - 2.0


def test_blended_path_is_c1_in_the_path_parameter():
    raw = along((6, 10), (20, 10), (24, 13), (34, 13))
    blended = blend_corners(open_room(), raw)
    c, length = blended.control, blended.spans
    start_tangent = 2 * (c[1:, 1] - c[1:, 0]) / length[1:, None]
    end_tangent = 2 * (c[:-1, 2] - c[:-1, 1]) / length[:-1, None]
    assert np.allclose(start_tangent, end_tangent, atol=1e-12)
    assert np.array_equal(c[1:, 0], c[:-1, 2]), "pieces join exactly"


def test_a_pole_inside_the_corner_shrinks_the_blend_and_the_curve_stays_feasible():
    raw = along((6, 10), (20, 10), (20, 16))
    # UAV1 turns at (18.5, 10); the pole sits 1.2 m inside its corner, clear of the raw path, where the
    # largest blend would take UAV1's disc
    m = open_room("  - circle: {center: [17.3, 12.0], radius: 0.2}\n")
    assert np.asarray(m.motion_feasible(raw[:-1], raw[1:])).all()
    sampled = plan_trajectory(m, raw)
    assert sampled.path.blending["shrunk"] == 1 and sampled.path.blending["raw"] == 0
    assert_checked(m, sampled, raw)
    assert blend_corners(open_room(), raw).blending["shrunk"] == 0
    # with a single try the refused blend leaves the raw corner, which the pair passes at rest
    fallback = blend_corners(m, raw, tries=1)
    assert fallback.blending["raw"] == 1 and fallback.stop.sum() == 1
    stopped = time_optimal(fallback, m.flight)
    assert slowdowns(stopped.trajectory, 1.0) == 1 and slowdowns(sampled.trajectory, 1.0) == 0
    assert np.asarray(m.feasible(configs(stopped.trajectory))).all()


def test_a_turning_pair_at_the_ideal_distance_stays_at_it():
    # a bend in three segments, the pair turning by 30° at each node at d = 3: the straight 4-D chords of the
    # turns bring the UAVs 10 cm closer, every body blend keeps d = 3 exactly, so none is refused
    m = open_room()
    centres = np.array([[6.0, 10.0], [14.0, 10.0], [18.0, 12.0], [20.0, 16.0], [24.0, 15.0]])
    yaw = np.radians([0, 0, 30, 60, 90])
    u = np.column_stack([np.cos(yaw), np.sin(yaw)]) * 1.5
    raw = np.column_stack([centres - u, centres + u])
    assert np.asarray(m.motion_feasible(raw[:-1], raw[1:])).all()
    assert 0.1 < max_deviation(raw, 3.0) < 0.11
    blended = blend_corners(m, raw, max_deviation=0.0)
    assert blended.blending["corners"] == 3 and blended.blending["blended"] == 3 and blended.blending["raw"] == 0
    dense = curve_configs(blended)
    assert np.abs(np.hypot(dense[..., 2] - dense[..., 0], dense[..., 3] - dense[..., 1]) - 3.0).max() < 1e-12
    sampled = plan_trajectory(m, raw)
    assert_checked(m, sampled, raw)
    assert np.abs(sampled.trajectory.distance() - 3.0).max() < 1e-12
    assert slowdowns(sampled.trajectory, 1.0) == 0
    # a pure rotation in place in three chords is one straight motion in body coordinates: no corner at all
    yaw = np.radians([0, 30, 60, 90])
    rot = np.column_stack(
        [20 - 1.5 * np.cos(yaw), 10 - 1.5 * np.sin(yaw), 20 + 1.5 * np.cos(yaw), 10 + 1.5 * np.sin(yaw)]
    )
    turn = blend_corners(m, rot)
    assert turn.blending["corners"] == 0 and slowdowns(time_optimal(turn, m.flight).trajectory, 1.0) == 0
    assert_checked(m, plan_trajectory(m, rot), rot)


def test_a_segment_grazing_an_obstacle_is_split_on_its_straight_motion():
    # UAV1 turns about a pole so closely that the body motion (d = 3 throughout) hits it while the chord (d dips
    # to 2.96, UAV1 moving straight) passes: the segment is flown on points of its chord
    m0 = open_room()
    a = np.array([20 - 1.5, 10.0, 20 + 1.5, 10.0])
    yaw = np.radians(40)
    b = np.array([21 - 1.5 * np.cos(yaw), 10 - 1.5 * np.sin(yaw), 21 + 1.5 * np.cos(yaw), 10 + 1.5 * np.sin(yaw)])
    mid_chord = (a + b) / 2
    from dualcarry.trajectories import body as bd

    arc = bd.body_configs(bd.bodies(np.array([a, b])).mean(axis=0, keepdims=True))[0]
    # a pole 1 cm clear of UAV1's disc beside the middle of its straight trace, on the side where the body
    # motion's UAV1 bulges out (8.5 cm); on a map without a clearance margin (SPEC §1's world)
    along = b[:2] - a[:2]
    normal = np.array([-along[1], along[0]]) / np.hypot(*along)
    normal *= np.sign(normal @ (arc[:2] - mid_chord[:2]))
    pole = mid_chord[:2] + normal * (0.5 + 0.2 + 0.01)
    m = open_room(f"  - circle: {{center: [{pole[0]}, {pole[1]}], radius: 0.2}}\n", margin=0)
    raw = np.array([a, b, b + [6, 0, 6, 0]])
    assert np.asarray(m.motion_feasible(raw[:-1], raw[1:])).all()
    assert not m.body_motion_feasible(*bd.straight(bd.bodies(raw[:2])[:1], bd.bodies(raw[:2])[1:])[0][:, None, :])[0]
    curve = bd.curve_of_path(m, raw)
    nodes = curve.nodes
    assert len(nodes) > len(raw) and np.array_equal(nodes[[0, -1]], raw[[0, -1]])
    assert curve.segments_split == len(nodes) - len(raw)
    # the added nodes lie on the straight 4-D motion of the split segment
    added = nodes[1:-2]
    lam = (added[:, 0] - a[0]) / (b[0] - a[0])
    assert np.allclose(added, a + lam[:, None] * (b - a), atol=1e-12) and ((lam > 0) & (lam < 1)).all()
    sampled = plan_trajectory(m, raw)
    assert sampled.path.blending["segments_split"] > 0
    assert_checked(m, sampled, raw)
    assert blend_corners(m0, raw).blending["segments_split"] == 0


@pytest.mark.parametrize("name", ["narrow-passage-1", "passage-two-corners"])
def test_a_wobbly_formation_path_is_smoothed_blended_and_flown_at_the_ideal_distance(name):
    # what a formation-keeping planner makes: every node at d = l, the heading turning a little at every node;
    # its straight 4-D edges dip below l by the chord effect, the body motions do not
    m = dc.load_map(MAPS / f"{name}.yaml")
    ideal = m.formation.ideal_distance
    raw = formation_path(m, POSES[name], seed=3)
    assert np.abs(np.hypot(raw[:, 2] - raw[:, 0], raw[:, 3] - raw[:, 1]) - ideal).max() < 1e-12
    assert max_deviation(raw, ideal) > 1e-4
    smooth = smooth_path(m, raw, seed=1)
    assert smooth.stats["max_deviation_after"] < 1e-12 and smooth.stats["nodes_after"] < len(raw) / 4
    sampled = plan_trajectory(m, smooth.path)
    assert_checked(m, sampled, raw)
    stats = sampled.path.blending
    assert stats["corners"] > 0 and stats["raw"] == 0, stats
    dense = curve_configs(sampled.path)
    assert np.abs(np.hypot(dense[..., 2] - dense[..., 0], dense[..., 3] - dense[..., 1]) - ideal).max() < 1e-12
    fl = m.flight
    fig = trajectory_figures(
        m,
        sampled.trajectory,
        max_speed=fl.max_speed,
        max_acceleration=fl.max_acceleration,
        blended=sampled.path,
        raw_path=raw,
    )
    assert fig["slowdowns"] <= 1 and fig["lower_bound_ratio"] <= 1.2, fig
    # the samples themselves keep d = l; the flown figure counts the straight lines between them too, whose
    # chords of the pair's turn dip below l (by l(1 − cos(Δθ/2)) for a turn of Δθ between two samples)
    q = configs(sampled.trajectory)
    assert np.abs(np.hypot(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]) - ideal).max() < 1e-12
    turn = np.abs(np.diff(np.arctan2(q[:, 3] - q[:, 1], q[:, 2] - q[:, 0]))).max()
    assert 0 < fig["max_deviation"]["samples"] <= ideal * (1 - np.cos(turn / 2)) + 1e-12
    assert fig["max_deviation"]["raw_path"] < 1e-12
    print(f"{name}: {fig['flight_time']:.1f} s, {fig['lower_bound_ratio']:.3f}x the bound, {stats}")


def test_jerk_limit_holds_on_the_samples():
    m = open_room()
    raw = along((6, 10), (20, 10), (20, 16), (34, 16))
    free = plan_trajectory(m, raw).trajectory
    limited = plan_trajectory(m, raw, max_jerk=1.0).trajectory
    for uav in (limited.uav1, limited.uav2):
        p = np.vstack([uav[:1, :2]] * 2 + [uav[:, :2]] + [uav[-1:, :2]] * 2)
        jerk = np.hypot(*(p[3:] - 3 * p[2:-1] + 3 * p[1:-2] - p[:-3]).T) / limited.dt**3
        assert jerk.max() <= 1.0 * (1 + 1e-9)
    assert limited.t[-1] > free.t[-1]
    with pytest.raises(InputError, match="max_jerk"):
        plan_trajectory(m, raw, max_jerk=0.0)


@pytest.fixture(scope="module", params=GENERATED)
def generated(request):
    m = random_map(request.param)
    result = dc.plan(m, algorithm="trrt-path", seed=1)
    assert result.success, result.reason
    return m, smooth_path(m, result.path, seed=1).path


def test_generated_maps_blended_trajectories_are_checked(generated):
    m, path = generated
    sampled = plan_trajectory(m, path)
    assert_checked(m, sampled, path)
    fig = trajectory_figures(m, sampled.trajectory, max_speed=1.0, max_acceleration=1.0, blended=sampled.path)
    assert fig["lower_bound"] <= fig["flight_time"]
    print(f"{m.name}: {fig['flight_time']:.1f} s, {fig['lower_bound_ratio']:.3f}x the bound, {sampled.path.blending}")


def test_random_map_is_deterministic():
    a, b = random_map(3), random_map(3)
    assert a.sha256 == b.sha256 and a.sha256 != random_map(4).sha256
    assert np.asarray(a.feasible(np.array([a.start_config, a.goal_config]))).all()


def test_bezier_checks_refuse_bad_shapes():
    m = dc.load_map(MAPS / "without-obstacles.yaml")
    q = np.array([m.start_config])
    with pytest.raises(ValueError, match="shape"):
        m.bezier_motion_feasible(q, q, np.zeros((1, 3)))
    with pytest.raises(ValueError, match="rows"):
        m.bezier_distance_range(q, q, np.vstack([q, q]))
    assert m.pair_distance(q)[0] > 0
