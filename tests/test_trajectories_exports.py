"""Exports (SPEC §3) read back independently, and the `dualcarry export` command."""

import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import assert_one_line_error, run_cli
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from traj_helpers import MAPS, POSES, finite_differences, jittered_path, plan_doc

import dualcarry as dc
from dualcarry.cli import main
from dualcarry.planfile import load_plan, save_plan
from dualcarry.trajectories import configs, export, finish_plan, read_mrs, time_parameterize
from dualcarry.trajectories.exports import CSV_HEADER

HEADER = "t,uav1_x,uav1_y,uav1_z,uav1_heading,uav2_x,uav2_y,uav2_z,uav2_heading,distance"


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """A smoothed, sampled plan on narrow-passage-1 saved as JSON, and its exports in every format."""
    m = dc.load_map(MAPS / "narrow-passage-1.yaml")
    doc = finish_plan(m, plan_doc(m, jittered_path(m, POSES["narrow-passage-1"], seed=5)))
    out = tmp_path_factory.mktemp("exports")
    plan_file = save_plan(doc, out / "np1.plan.json")
    files = export(doc, "mrs,csv,json,mcap", out, "np1", m=m)
    return m, doc, plan_file, out, files


def _read_csv(path):
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array(rows[1:], dtype=np.float64)


def test_files_written(planned):
    _, _, _, out, files = planned
    assert sorted(p.name for p in files) == ["np1.csv", "np1.json", "np1.mcap", "np1.uav1.txt", "np1.uav2.txt"]
    assert not list(out.glob(".*.tmp")), "no temporary file left behind"


def test_mrs_files_four_numbers_per_line_equal_counts(planned):
    m, doc, _, out, _ = planned
    lines = [(out / f"np1.uav{i}.txt").read_text().splitlines() for i in (1, 2)]
    assert len(lines[0]) == len(lines[1]) == len(doc.trajectory.t)
    for line in lines[0] + lines[1]:
        parts = line.split(" ")
        assert len(parts) == 4 and all(np.isfinite(float(p)) for p in parts)
    uav1, uav2 = read_mrs(out / "np1.uav1.txt"), read_mrs(out / "np1.uav2.txt")
    q = np.column_stack([uav1[:, :2], uav2[:, :2]])
    assert np.asarray(m.feasible(q)).all(), "every exported sample is a feasible configuration"
    for uav in (uav1, uav2):
        speed, accel = finite_differences(uav[:, :2], doc.trajectory.dt)
        assert speed.max() <= m.flight.max_speed * (1 + 1e-9)
        assert accel.max() <= m.flight.max_acceleration * (1 + 1e-9)
        assert np.all(uav[:, 2] == m.flight.altitude) and np.ptp(uav[:, 3]) == 0.0


def test_csv_header_and_agreement_with_mrs(planned):
    m, doc, _, out, _ = planned
    assert CSV_HEADER == HEADER
    header, rows = _read_csv(out / "np1.csv")
    assert ",".join(header) == HEADER
    uav1, uav2 = read_mrs(out / "np1.uav1.txt"), read_mrs(out / "np1.uav2.txt")
    assert len(rows) == len(uav1)
    # the CSV rounds lengths to 1 µm and headings to 1 µrad; the MRS files keep every bit
    assert np.allclose(rows[:, 1:5], uav1, rtol=0, atol=5e-7) and np.allclose(rows[:, 5:9], uav2, rtol=0, atol=5e-7)
    assert np.array_equal(rows[:, 0], np.round(doc.trajectory.t, 1))  # dt 0.2: one decimal, exactly
    assert np.allclose(rows[:, 9], np.hypot(uav2[:, 0] - uav1[:, 0], uav2[:, 1] - uav1[:, 1]), rtol=0, atol=1e-6)
    f = m.formation
    assert np.all((rows[:, 9] >= f.min_distance) & (rows[:, 9] <= f.max_distance))


def test_json_round_trip_is_lossless(planned):
    _, doc, _, out, _ = planned
    back = load_plan(out / "np1.json")
    assert back.to_dict() == doc.to_dict()
    assert np.array_equal(back.trajectory.uav1, doc.trajectory.uav1)
    assert np.array_equal(back.smoothed_path, doc.smoothed_path)


def test_mcap_reads_back_with_topics_and_counts(planned):
    m, doc, _, out, _ = planned
    n = len(doc.trajectory.t)
    with open(out / "np1.mcap", "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        counts = {ch.topic: summary.statistics.channel_message_counts[cid] for cid, ch in summary.channels.items()}
        types = {ch.topic: summary.schemas[ch.schema_id].name for ch in summary.channels.values()}
        assert counts == {
            "/uav1/planned_path": 1,
            "/uav2/planned_path": 1,
            "/uav1/planned_pose": n,
            "/uav2/planned_pose": n,
            "/planned_distance": n,
            "/map": 1,
            "/distance_limits/min": 2,
            "/distance_limits/max": 2,
            "/distance_limits/ideal": 2,
        }
        assert types["/uav1/planned_path"] == "nav_msgs/msg/Path"
        assert types["/uav1/planned_pose"] == "geometry_msgs/msg/PoseStamped"
        assert types["/planned_distance"] == "std_msgs/msg/Float64"
        assert types["/map"] == "visualization_msgs/msg/MarkerArray"
        assert all(ch.message_encoding == "cdr" for ch in summary.channels.values())
        poses = {"/uav1/planned_pose": [], "/uav2/planned_pose": []}
        dist, paths, limits = [], {}, {}
        for _, channel, message, decoded in reader.iter_decoded_messages():
            if channel.topic in poses:
                p = decoded.pose.position
                stamp = decoded.header.stamp.sec + decoded.header.stamp.nanosec * 1e-9
                assert stamp == pytest.approx(message.log_time * 1e-9, abs=1e-9)
                poses[channel.topic].append([stamp, p.x, p.y, p.z])
            elif channel.topic == "/planned_distance":
                dist.append(decoded.data)
            elif channel.topic == "/map":
                markers = decoded.markers
            elif channel.topic.startswith("/distance_limits/"):
                limits.setdefault(channel.topic.rsplit("/", 1)[1], []).append((message.log_time, decoded.data))
            else:
                paths[channel.topic] = decoded.poses
        meta = {r.name: r.metadata for r in reader.iter_metadata()}
    p1, p2 = np.array(poses["/uav1/planned_pose"]), np.array(poses["/uav2/planned_pose"])
    assert np.allclose(p1[:, 0], doc.trajectory.t, atol=1e-9)
    assert np.array_equal(p1[:, 1:], doc.trajectory.uav1[:, :3]) and np.array_equal(
        p2[:, 1:], doc.trajectory.uav2[:, :3]
    )
    assert np.array_equal(np.array(dist), doc.trajectory.distance())
    assert len(paths["/uav2/planned_path"]) == n
    assert len(markers) == 1 + len(m.obstacles)
    border = np.array([[p.x, p.y] for p in markers[0].points])
    assert np.array_equal(border[:-1], m.border) and np.array_equal(border[-1], border[0])
    assert np.asarray(m.feasible(np.column_stack([p1[:, 1:3], p2[:, 1:3]]))).all()
    end = round(doc.trajectory.t[-1] * 1e9)  # each limit a line from the first sample to the last
    f = m.formation
    assert limits == {
        k: [(0, v), (end, v)]
        for k, v in [("min", f.min_distance), ("max", f.max_distance), ("ideal", f.ideal_distance)]
    }
    assert meta["dualcarry"]["ideal_distance"] == repr(m.formation.ideal_distance)
    assert meta["dualcarry"]["map_sha256"] == m.sha256


def _cli(*args):
    """In-process run of the command (same group, same error handling as the installed script)."""
    result = CliRunner().invoke(main, [str(a) for a in args])
    result.returncode = result.exit_code
    return result


def test_cli_as_a_process_reports_one_line_and_status_2(planned):
    _, _, plan_file, _, _ = planned
    line = assert_one_line_error(run_cli("export", plan_file, "--format", "kml"), 2)
    assert line == "Error: unknown export format 'kml' (choose from mrs, csv, json, mcap, all)"


def test_cli_export_resamples_at_another_dt_and_plots(planned, tmp_path):
    m, doc, plan_file, _, _ = planned
    png = tmp_path / "plan.png"
    out = _cli("export", plan_file, "--format", "mrs", "-f", "csv", "-o", tmp_path, "--dt", "0.1", "--plot", png)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "np1.uav1.txt").is_file() and (tmp_path / "np1.csv").is_file()
    uav1 = read_mrs(tmp_path / "np1.uav1.txt")
    assert len(uav1) > 1.8 * len(doc.trajectory.t)
    header, rows = _read_csv(tmp_path / "np1.csv")
    assert np.allclose(np.diff(rows[:, 0]), 0.1)
    q = np.column_stack([rows[:, 1:3], rows[:, 5:7]])
    assert np.asarray(m.feasible(q)).all()
    for cols in (slice(1, 3), slice(5, 7)):
        speed, accel = finite_differences(rows[:, cols], 0.1)
        assert speed.max() <= m.flight.max_speed * (1 + 1e-9) and accel.max() <= m.flight.max_acceleration * (1 + 1e-9)
    import matplotlib.image

    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert matplotlib.image.imread(png).shape[0] > 300


def test_cli_export_without_resampling_needs_no_map(planned, tmp_path):
    _, doc, plan_file, _, _ = planned
    moved = tmp_path / "moved.plan.json"
    d = load_plan(plan_file)
    d.map_file, d.map_name = "/nonexistent/map.yaml", "moved-away"  # not a shipped map's name either
    save_plan(d, moved)
    out = _cli("export", moved, "--format", "mrs,json,mcap", "-o", tmp_path)
    assert out.returncode == 0, out.stderr
    with open(tmp_path / "moved.mcap", "rb") as handle:
        reader = make_reader(handle)
        topics = {ch.topic for ch in reader.get_summary().channels.values()}
        meta = {r.name: r.metadata for r in reader.iter_metadata()}["dualcarry"]
    assert "/map" not in topics and "/uav1/planned_pose" in topics and "ideal_distance" not in meta
    assert len(read_mrs(tmp_path / "moved.uav2.txt")) == len(doc.trajectory.t)
    assert load_plan(tmp_path / "moved.json").to_dict() == d.to_dict()
    bad = _cli("export", moved, "--format", "csv", "-o", tmp_path, "--dt", "0.5")
    assert bad.returncode == 2 and "map file of the plan not found" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1 and "Traceback" not in bad.stderr


def test_cli_export_report_and_json(planned, tmp_path):
    m, doc, plan_file, _, _ = planned
    out = _cli("export", plan_file, "--format", "mrs", "-o", tmp_path, "--report")
    assert out.returncode == 0, out.stderr
    text = out.output
    assert str(tmp_path / "np1.uav1.txt") in text
    for fragment in ("flight time", "lower bound", "max speed UAV1", "max acceleration", "max |d - l|", "clearance"):
        assert fragment in text, text
    js = _cli("export", plan_file, "--format", "csv", "-o", tmp_path, "--json")
    assert js.returncode == 0, js.stderr
    report = json.loads(js.stdout)  # the JSON alone on stdout (the "wrote" line goes to stderr)
    assert report["files"] == [str(tmp_path / "np1.csv")]
    fig = report["trajectory"]
    assert fig["flight_time"] == pytest.approx(doc.trajectory.t[-1])
    assert fig["lower_bound"] <= fig["flight_time"] and fig["lower_bound_ratio"] >= 1
    for key in ("max_speed", "max_acceleration"):
        assert set(fig[key]) == {"uav1", "uav2"}
        assert max(fig[key].values()) <= 1.0 * (1 + 1e-9)
    assert fig["max_deviation"]["samples"] <= fig["max_deviation"]["raw_path"] + 1e-9
    assert fig["min_clearance"] > 0
    # independent: the figures agree with the exported samples (the MRS files of the --report run above hold
    # them exactly; the CSV rounds to 1 µm)
    uav1, uav2 = read_mrs(tmp_path / "np1.uav1.txt"), read_mrs(tmp_path / "np1.uav2.txt")
    speed1, _ = finite_differences(uav1[:, :2], 0.2)
    assert fig["max_speed"]["uav1"] == pytest.approx(speed1.max())
    distance = np.hypot(*(uav2[:, :2] - uav1[:, :2]).T)
    assert fig["max_deviation"]["samples"] == pytest.approx(np.abs(distance - 3.0).max())
    _, rows = _read_csv(tmp_path / "np1.csv")
    assert np.allclose(rows[:, 9], distance, rtol=0, atol=5e-7)


def test_cli_export_with_other_limits_resamples_within_them(planned, tmp_path):
    m, doc, plan_file, _, _ = planned
    out = _cli("export", plan_file, "--format", "csv", "-o", tmp_path, "--max-speed", "2", "--max-acceleration", "0.5")
    assert out.returncode == 0, out.stderr
    _, rows = _read_csv(tmp_path / "np1.csv")
    q = np.column_stack([rows[:, 1:3], rows[:, 5:7]])
    assert np.asarray(m.feasible(q)).all()
    for cols in (slice(1, 3), slice(5, 7)):
        speed, accel = finite_differences(rows[:, cols], 0.2)
        assert speed.max() <= 2 * (1 + 1e-9) and accel.max() <= 0.5 * (1 + 1e-9)
    assert speed.max() > 1.0, "the new speed limit is used"
    bad = _cli("export", plan_file, "--format", "csv", "-o", tmp_path, "--max-speed", "0")
    assert bad.returncode == 2 and "--max-speed" in bad.output


def test_cli_export_refuses_a_changed_map(planned, tmp_path):
    _, _, plan_file, _, _ = planned
    changed = tmp_path / "np1.yaml"
    changed.write_text((MAPS / "narrow-passage-1.yaml").read_text() + "\n# edited\n")
    out = _cli("export", plan_file, "--format", "csv", "-o", tmp_path, "--dt", "0.5", "--map", changed)
    assert out.returncode == 2 and "map changed since the plan was made" in out.stderr
    assert "Traceback" not in out.stderr and not (tmp_path / "np1.csv").exists()


@pytest.mark.parametrize(
    "args, status, message",
    [
        (["--format", "kml"], 2, "unknown export format 'kml'"),
        (["--format", "csv", "-o", "{plan}/dir"], 2, "is not a folder"),
        (["--format", "csv", "-o", "{plan}"], 2, "is a file, not a folder"),
    ],
)
def test_cli_bad_usage(planned, args, status, message):
    _, _, plan_file, _, _ = planned
    out = _cli("export", plan_file, *(a.format(plan=plan_file) for a in args))
    assert out.returncode == status and message in out.stderr and "Traceback" not in out.stderr


def test_cli_missing_or_failed_plan(planned, tmp_path):
    _, _, plan_file, _, _ = planned
    out = _cli("export", tmp_path / "nope.json", "--format", "csv")
    assert out.returncode == 2 and "cannot read plan" in out.stderr
    d = load_plan(plan_file)
    d.success, d.reason, d.trajectory = False, "max_nodes reached", None
    failed = save_plan(d, tmp_path / "failed.plan.json")
    out = _cli("export", failed, "--format", "csv")
    assert out.returncode == 1 and "the plan failed (max_nodes reached)" in out.stderr


def test_export_refuses_a_plan_without_trajectory(planned, tmp_path):
    _, doc, _, _, _ = planned
    d = load_plan(planned[2])
    d.trajectory = None
    with pytest.raises(dc.InputError, match="no sampled trajectory"):
        export(d, "csv", tmp_path, "x")


def test_interrupted_write_leaves_nothing(tmp_path, monkeypatch):
    traj = time_parameterize(
        np.array([[0.0, 0, 3, 0], [4, 0, 7, 0]]), max_speed=1, max_acceleration=1, dt=0.2, altitude=2
    )
    from dualcarry.trajectories import exports

    calls = {"n": 0}
    real = exports.fixed

    def interrupt(x, decimals):
        calls["n"] += 1
        if calls["n"] > 50:
            raise KeyboardInterrupt
        return real(x, decimals)

    monkeypatch.setattr(exports, "fixed", interrupt)
    with pytest.raises(KeyboardInterrupt):
        exports.write_csv(traj, tmp_path / "t.csv")
    assert list(tmp_path.iterdir()) == []
    assert configs(traj).shape == (len(traj.t), 4)


def test_mcap_export_reads_back_through_dualcarry_analyze(planned):
    """SPEC §5: the exported MCAP is a flight log `dualcarry analyze` understands; flown exactly as planned,
    it tracks the plan and the two UAVs are in sync."""
    import json

    _, _, plan_file, out, _ = planned
    result = _cli(
        "analyze", out / "np1.mcap", "--map", MAPS / "narrow-passage-1.yaml", "--plan", plan_file, "--json", "-q"
    )
    assert result.returncode == 0, result.output
    report = json.loads(result.stdout)
    assert report["topics"]["uav1"] == "/uav1/planned_pose" and report["topics"]["uav2"] == "/uav2/planned_pose"
    assert report["distance"]["within_limits"] == 1.0
    assert report["tracking"]["uav1"]["rms"] < 1e-3 and report["tracking"]["uav2"]["max"] < 1e-3
    assert report["sync_lag"]["max"] < 1e-6
