"""The simulator's flight log: a rosbag2-style ROS 2 MCAP that the standard decoders read, that `dualcarry analyze`
reads without warnings and whose figures agree with the simulator's own summary; the CDR encoder behind it."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_one_line_error, run_cli
from sim_helpers import np1_plan, np1_plan_file

import dualcarry as dc
from dualcarry import rosmsgs
from dualcarry.analysis import analyze
from dualcarry.simulation import SimOptions
from dualcarry.simulation.log import write_log

UAV_TOPICS = (
    "odometry", "tracker/command", "tracker/setpoint_index", "tracker/sync", "gripper/status",
    "thrust_ratio", "string/force", "string/slack",
)  # fmt: skip
OBJECT_TOPICS = ("/object/odometry", "/object/swing")


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("simlogs")
    m, doc = np1_plan()
    plan_file = np1_plan_file(folder)
    runs = {
        "full": dc.simulate(doc, SimOptions(mission="full"), map=m),
        "late": dc.simulate(doc, SimOptions(sync=False, start_offset=(0.0, 0.6)), map=m),
        "synced": dc.simulate(doc, SimOptions(start_offset=(0.0, 0.6)), map=m),
    }
    return plan_file, {name: (r, write_log(r, folder / f"{name}.mcap")) for name, r in runs.items()}


def test_the_standard_ros2_decoders_read_every_message(logs):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    _, runs = logs
    r, path = runs["full"]
    with open(path, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        assert reader.get_header().library == "dualcarry simulate"
        assert reader.get_header().profile == "ros2"
        counts = Counter(channel.topic for _, channel, _, _ in reader.iter_decoded_messages())
        summary = reader.get_summary()
        assert all(s.encoding == "ros2msg" for s in summary.schemas.values())
        assert all("offered_qos_profiles" in c.metadata for c in summary.channels.values())
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    expected = {f"/{uav}/{t}" for uav in ("uav1", "uav2") for t in UAV_TOPICS} | {"/mission/state", *OBJECT_TOPICS}
    viewer = {"/distance", "/map", "/tf_static"} | {f"/distance_limits/{k}" for k in ("min", "max", "ideal")}
    assert set(counts) == expected | viewer  # viewer: what the Foxglove layout shows beside the flight
    assert counts["/uav1/odometry"] == counts["/uav2/odometry"] == counts["/distance"] == len(r.t)
    assert counts["/map"] == counts["/tf_static"] == 1 and counts["/distance_limits/max"] == 2
    assert counts["/uav1/gripper/status"] == len(r.grippers[0])
    assert "serialized_metadata" in meta["rosbag2"]
    assert meta["dualcarry"]["map_sha256"] == r.plan.map_sha256
    assert float(meta["dualcarry"]["max_distance"]) == r.map.formation.max_distance
    with AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as bag:
        independent = Counter()
        for connection, _, raw in bag.messages():
            message = bag.deserialize(raw, connection.msgtype)
            independent[connection.topic] += 1
            if connection.topic == "/uav2/odometry" and independent[connection.topic] == 100:
                assert message.pose.pose.position.x == pytest.approx(r.uav2[99, 0])
    assert independent == counts


def test_analyze_reads_it_without_warnings_and_agrees_with_the_summary(logs):
    plan_file, runs = logs
    for name, (r, path) in runs.items():
        # the plan's start as the simulator knows it (log time since the first pose): fitting it from positions
        # alone shifts it by the tracking errors, larger with the object swinging on the strings
        start = float(r.t[np.argmax(r.in_state("carry"))]) - r.tracker.control_period - float(r.t[0])
        a = analyze(path, plan=plan_file, plan_offset=start).to_dict()
        s = r.summary
        assert a["damage"]["warnings"] == [] and a["notes"] == [], (name, a["damage"], a["notes"])
        assert a["topics"] == {
            "uav1": "/uav1/odometry",
            "uav2": "/uav2/odometry",
            "gripper": ["/uav1/gripper/status", "/uav2/gripper/status"],
        }
        # analyze's "carrying" is what the grippers report, the pick-up on the ground included (the summary's
        # distances are over the plan flight alone): the same samples from the simulator's own record
        carried = a["distance_carrying"]
        d = r.distance[r.carrying]
        lo, hi = r.map.formation.min_distance, r.map.formation.max_distance
        assert carried["min"] == pytest.approx(d.min(), abs=1e-9)
        assert carried["max"] == pytest.approx(d.max(), abs=1e-9)
        assert carried["within_limits"] == pytest.approx(((d >= lo) & (d <= hi)).mean(), abs=0.01)
        if name != "full":  # carried from the start: the plan flight is all of it
            assert carried["min"] == pytest.approx(s["min_distance"], abs=1e-9)
        observed = s["sync"]["observed_lag"]
        assert a["sync_lag"]["mean"] == pytest.approx(observed["mean"], abs=0.03), name
        # the largest lag, read off positions at 100 Hz where the late UAV starts from rest, within 50 ms
        assert a["sync_lag"]["max"] == pytest.approx(observed["max"], abs=0.05), name
        # the trackers' own lag, seen through tracking errors of a few centimetres (up to 12 cm with the object
        # swinging on the strings: its pull is the trackers' disturbance)
        assert a["sync_lag"]["mean"] == pytest.approx(s["sync"]["lag_mean"], abs=0.1), name
    full = analyze(runs["full"][1], plan=plan_file).to_dict()
    events = [(e["topic"][:5], e["event"]) for e in full["gripper_events"]]
    assert events.count(("/uav1", "attach")) == 1 and events.count(("/uav2", "detach")) == 1


def test_analyze_compares_a_flight_with_its_simulation(logs, tmp_path):
    plan_file, runs = logs
    late, synced = runs["late"][1], runs["synced"][1]
    png = tmp_path / "cmp.png"
    out = run_cli("analyze", late, "--plan", plan_file, "--compare", synced, "--plot", png, "--json")
    assert out.returncode == 0, out.stderr
    compare = json.loads(out.stdout)["compare"]
    assert compare["file"] == str(synced) and compare["samples"] > 500
    # the unsynchronized flight strays from its synchronized simulation by about the 0.6 s lag at 1 m/s
    assert 0.4 < compare["distance_deviation"]["max"] < 0.8
    assert compare["simulation_vs_plan"]["max"] < compare["flight_vs_plan"]["max"]
    assert png.read_bytes()[:4] == b"\x89PNG"
    itself = run_cli("analyze", synced, "--plan", plan_file, "--compare", synced, "--json", "-q")
    assert json.loads(itself.stdout)["compare"]["distance_deviation"] == {"rms": 0.0, "max": 0.0}
    assert_one_line_error(run_cli("analyze", late, "--compare", synced), 2, "--compare needs --plan")


def test_the_logged_commands_stay_within_the_trackers_limits(logs):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    _, runs = logs
    r, path = runs["full"]
    tp = r.tracker
    speed = np.array([tp.horizontal_speed, tp.horizontal_speed, tp.vertical_speed])
    accel = np.array([tp.horizontal_acceleration, tp.horizontal_acceleration, tp.vertical_acceleration])
    rows = []
    with open(path, "rb") as handle:
        for _, _, _, msg in make_reader(handle, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
            topics=["/uav1/tracker/command", "/uav2/tracker/command"]
        ):
            v, a = msg.velocities[0].linear, msg.accelerations[0].linear
            rows.append([v.x, v.y, v.z, a.x, a.y, a.z])
    rows = np.abs(np.array(rows))
    assert len(rows) == 2 * len(r.t)
    assert np.all(rows[:, :3] <= speed) and np.all(rows[:, 3:] <= accel)
    assert rows[:, 2].max() > 0.2  # the vertical axis flew too (landing, take-offs)


def test_cdr_layout_writes_what_the_reference_encoder_writes():
    from mcap_ros2._dynamic import serialize_dynamic

    odometry = {
        "header": {"stamp": {"sec": 12, "nanosec": 345}, "frame_id": "uav1/world_origin"},
        "child_frame_id": "uav1/fcu",
        "pose": {
            "pose": {"position": {"x": 1.5, "y": -2.0, "z": 2.5}, "orientation": {"x": 0, "y": 0, "z": 0.6, "w": 0.8}},
            "covariance": [0.0] * 36,
        },
        "twist": {
            "twist": {"linear": {"x": 0.25, "y": 0.0, "z": -0.5}, "angular": {"x": 0, "y": 0, "z": 0}},
            "covariance": [float(i) for i in range(36)],
        },
    }
    reference = serialize_dynamic("nav_msgs/msg/Odometry", rosmsgs.definition("nav_msgs/Odometry"))
    layout = rosmsgs.CdrLayout(
        "nav_msgs/Odometry", strings={"header.frame_id": "uav1/world_origin", "child_frame_id": "uav1/fcu"}
    )
    ours = layout.encode(
        1,
        {
            "header.stamp.sec": 12,
            "header.stamp.nanosec": 345,
            "pose.pose.position.x": 1.5,
            "pose.pose.position.y": -2.0,
            "pose.pose.position.z": 2.5,
            "pose.pose.orientation.z": 0.6,
            "pose.pose.orientation.w": 0.8,
            "twist.twist.linear.x": 0.25,
            "twist.twist.linear.z": -0.5,
            "twist.covariance": np.arange(36.0),
        },
    )
    assert ours[0].tobytes() == reference["nav_msgs/msg/Odometry"](odometry)
    gripper = rosmsgs.CdrLayout("mrs_modules_msgs/GripperDiagnostics").encode(1, {"gripper_on": 1, "hall2_debug": -7})
    expected = serialize_dynamic(
        "mrs_modules_msgs/msg/GripperDiagnostics", rosmsgs.definition("mrs_modules_msgs/GripperDiagnostics")
    )["mrs_modules_msgs/msg/GripperDiagnostics"]
    fields = dict.fromkeys(
        ["gripper_on", "gripping_object", "has_hall", "has_ultrasonic", "has_proximity"], False
    ) | dict.fromkeys(
        ["hall1_debug", "ultrasonic1_debug", "ultrasonic2_debug", "proximity1_debug", "proximity2_debug"], 0
    )
    assert gripper[0].tobytes() == expected(
        {**fields, "stamp": {"sec": 0, "nanosec": 0}, "gripper_on": True, "hall2_debug": -7}
    )


def test_cdr_layout_refuses_what_it_cannot_lay_out():
    with pytest.raises(KeyError, match="frame_id"):
        rosmsgs.CdrLayout("nav_msgs/Odometry")  # its strings must be given
    with pytest.raises(KeyError, match="transforms"):
        rosmsgs.CdrLayout("trajectory_msgs/MultiDOFJointTrajectoryPoint")  # and its sequences' lengths
    layout = rosmsgs.CdrLayout("std_msgs/Int32")
    with pytest.raises(KeyError, match="nope"):
        layout.encode(1, {"nope": 1})
