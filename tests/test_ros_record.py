"""`dualcarry ros record` on a real ROS 2 graph: what it writes is a rosbag2-layout MCAP that the reference
decoders, rosbags and `dualcarry analyze` read, complete after SIGINT or SIGTERM; bad input is one line."""

import json
import signal

import pytest
from conftest import assert_one_line_error, run_cli
from ros_helpers import require_rclpy

require_rclpy()

from nav_msgs.msg import Odometry  # noqa: E402
from std_msgs.msg import String  # noqa: E402

TOPICS = ("/uav1/odometry", "/uav2/odometry", "/uav1/gripper/status")


def odometry(graph, k: int, uav: int) -> Odometry:
    msg = Odometry()
    msg.header.frame_id = "world"
    msg.header.stamp = graph.node.get_clock().now().to_msg()
    msg.child_frame_id = f"uav{uav}"
    msg.pose.pose.position.x = 0.05 * k
    msg.pose.pose.position.y = 3.0 * (uav - 1)  # 3 m apart
    msg.pose.pose.position.z = 2.5
    return msg


def read_back(path):
    """(topic, schema name, channel metadata, decoded message) of every record, by the reference decoder."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        out = [(c.topic, s.name, s.encoding, c.metadata, m) for s, c, _, m in reader.iter_decoded_messages()]
        metadata = {rec.name: rec.metadata for rec in reader.iter_metadata()}
    return header, out, metadata


def test_record_writes_a_rosbag2_mcap_that_analyze_reads_and_closes_it_on_a_signal(ros_graph, tmp_path):
    """SIGINT here; SIGTERM in tests/test_ros_flight.py, whose recordings `analyze` reads too."""
    graph = ros_graph
    pubs = [graph.node.create_publisher(Odometry, f"/uav{u}/odometry", 10) for u in (1, 2)]
    status = graph.node.create_publisher(String, "/uav1/gripper/status", 10)
    out = tmp_path / "flight.mcap"
    rec = graph.start("ros", "record", "-o", out, *TOPICS)
    for topic in TOPICS:
        rec.wait_for(f"recording {topic} ")
    graph.spin_until(lambda: all(p.get_subscription_count() >= 1 for p in (*pubs, status)), what="the recorder")
    sent = 40
    for k in range(sent):
        for u, pub in enumerate(pubs, start=1):
            pub.publish(odometry(graph, k, u))
        if k % 10 == 0:
            status.publish(String(data=json.dumps({"gripper_on": True, "gripping_object": k >= 20, "hall1": 230})))
        graph.spin(0.01)
    graph.spin(0.5)
    rec.send(signal.SIGINT)
    assert rec.wait() == 130, rec.output()
    assert [p.name for p in tmp_path.iterdir()] == ["flight.mcap"]  # complete at its path, no temporary left

    header, records, metadata = read_back(out)
    assert header.profile == "ros2"
    by_topic = {t: [r for r in records if r[0] == t] for t in TOPICS}
    for u in (1, 2):
        got = by_topic[f"/uav{u}/odometry"]
        assert [r[4].pose.pose.position.x for r in got] == [0.05 * k for k in range(sent)]  # every message, in order
        topic, schema, encoding, meta, msg = got[0]
        assert (schema, encoding, msg.child_frame_id) == ("nav_msgs/msg/Odometry", "ros2msg", f"uav{u}")
        assert meta["topic_type_hash"].startswith("RIHS01_")
        assert "reliability: reliable" in meta["offered_qos_profiles"]
    assert len(by_topic["/uav1/gripper/status"]) == 4
    assert json.loads(by_topic["/uav1/gripper/status"][2][4].data)["gripping_object"] is True
    bag = __import__("yaml").safe_load(metadata["rosbag2"]["serialized_metadata"])
    assert bag["version"] == 9 and bag["storage_identifier"] == "mcap" and bag["message_count"] == 2 * sent + 4

    # An independent reader of rosbag2 files reads it as a bag.
    from rosbags.highlevel import AnyReader

    with AnyReader([out]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts == {TOPICS[0]: sent, TOPICS[1]: sent, TOPICS[2]: 4}
        last = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages() if c.topic == TOPICS[1]][-1]
        assert last.pose.pose.position.y == 3.0

    result = run_cli("analyze", out, "--limits", "2.9", "3.1", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["topics"]["uav1"] == "/uav1/odometry" and report["topics"]["uav2"] == "/uav2/odometry"
    # 3 m apart at every send; the two topics' stamps differ by the publishing jitter, which the common time
    # base interpolates (5 mm of x at the 0.05 m per message pace adds 4 µm to the distance)
    assert report["distance"]["min"] == pytest.approx(3.0, abs=1e-4) and report["distance"]["within_limits"] == 1.0
    assert report["damage"]["warnings"] == [] and report["damage"]["messages_read"] == 2 * sent + 4
    # The gripper node's form, SPEC §5 JSON on std_msgs/String, is read as gripper status.
    assert report["topics"]["gripper"] == ["/uav1/gripper/status"]
    assert [e["event"] for e in report["gripper_events"]] == ["attach"]


def test_record_refuses_bad_input_in_one_line(tmp_path):
    require_rclpy()
    result = run_cli("ros", "record", "-o", tmp_path / "f.mcap", "/bad name")
    assert_one_line_error(result, 2, "/bad name", "not a valid ROS 2 topic name")
    (tmp_path / "a-file").write_text("")
    result = run_cli("ros", "record", "-o", tmp_path / "a-file" / "f.mcap", "/uav1/odometry")  # never writable
    assert_one_line_error(result, 2, "f.mcap")
    result = run_cli("ros", "record", "/uav1/odometry")
    assert result.returncode == 2 and "--output" in result.stderr


def test_record_killed_keeps_every_message_older_than_a_second(ros_graph, tmp_path):
    """SIGKILL at a seeded random moment: the .partial beside the target holds every message published more than
    a second before the kill (read by `analyze`'s reader), and `dualcarry recover` makes a complete bag of it."""
    import random
    import time

    from dualcarry.analysis.reading import scan_log
    from dualcarry.recording import partial_path

    graph = ros_graph
    seed = 2023
    kill_after = random.Random(seed).uniform(2.0, 4.0)
    print(f"seed {seed}: the recorder is killed {kill_after:.3f} s after the first message")
    pub = graph.node.create_publisher(Odometry, "/uav1/odometry", 10)
    out = tmp_path / "flight.mcap"
    rec = graph.start("ros", "record", "-o", out, "/uav1/odometry")
    rec.wait_for("recording /uav1/odometry ")
    graph.spin_until(lambda: pub.get_subscription_count() >= 1, what="the recorder")
    sent: list[float] = []  # wall time of message k
    first = time.time()
    while time.time() < first + kill_after:
        pub.publish(odometry(graph, len(sent), 1))
        sent.append(time.time())
        graph.spin(0.02)
    killed_at = time.time()
    rec.popen.send_signal(signal.SIGKILL)
    assert rec.wait() == -signal.SIGKILL
    partial = partial_path(out)
    assert not out.exists() and partial.exists()
    old = [k for k, t in enumerate(sent) if t < killed_at - 1.0]
    assert len(old) > 20
    scan = scan_log(partial)
    assert scan.damage.truncated
    track = next(t for t in scan.poses.values() if t.topic == "/uav1/odometry")
    got = {round(x / 0.05) for x in track.xyz[:, 0]}
    assert set(old) <= got, f"lost: {sorted(set(old) - got)}"

    result = run_cli("recover", partial, "--json")
    assert result.returncode == 0, result.stderr
    assert not partial.exists()
    header, records, _ = read_back(out)  # the indexed reader: summary and footer
    assert header.profile == "ros2" and len(records) == len(track)
    assert json.loads(result.stdout)["messages"] == len(track)
