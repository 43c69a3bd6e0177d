"""`dualcarry ros sync` on a real ROS 2 graph, two nodes in their own processes with a perfect tracker per UAV in
the test process: the handshake holds the early UAV for the late one, holds both when one node dies and lets
them finish once it is restarted, and refuses malformed input with a logged reason without crashing."""

import json
import math
import signal
import time

import numpy as np
from ros_helpers import Announcements, PerfectTracker, line_plan, require_rclpy

require_rclpy()

from nav_msgs.msg import Odometry  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from dualcarry.planfile import load_plan  # noqa: E402


def sync_node(graph, plan, uav, peer, *extra):
    return graph.start("ros", "sync", "--uav", uav, "--peer", peer, "--trajectory", plan, *extra)


def test_the_early_uav_waits_for_the_late_one_and_both_exit_0_at_the_end(ros_graph, tmp_path):
    graph = ros_graph
    plan = line_plan(tmp_path / "plan.json", seconds=3.0)
    traj = load_plan(plan).trajectory
    trackers = [PerfectTracker(graph, "uav1", traj.uav1[0]), PerfectTracker(graph, "uav2", traj.uav2[0])]
    heard = Announcements(graph)
    nodes = [sync_node(graph, plan, "uav1", "uav2"), sync_node(graph, plan, "uav2", "uav1")]
    for node in nodes:
        node.wait_for("ready: 16 setpoints")
    graph.spin_until(lambda: all(t.odometry.get_subscription_count() for t in trackers), what="odometry matched")
    graph.spin(0.2)
    start = [graph.node.create_client(Trigger, f"/{u}/sync/start") for u in ("uav1", "uav2")]
    graph.spin_until(lambda: heard.last("uav1") is not None and heard.last("uav2") is not None, what="heartbeats")
    answer = graph.call(start[0], Trigger.Request())
    assert answer.success, answer.message
    graph.spin_until(lambda: heard.last("uav1")["trajectory"] == 1, what="uav1 on its trajectory")
    graph.spin(0.6)  # UAV 2 starts 0.6 s late: UAV 1 must hold setpoint 0 meanwhile
    assert heard.index("uav1") == 0 and heard.last("uav1")["state"] in ("waiting", "hold")
    assert heard.index("uav2") == -1
    assert graph.call(start[1], Trigger.Request()).success
    graph.spin_until(lambda: all(n.popen.poll() is not None for n in nodes), 20, "both nodes to finish")
    assert [n.wait() for n in nodes] == [0, 0], [n.output() for n in nodes]
    # Throughout, neither was ever more than one setpoint ahead of the other as it last heard it.
    for uav in ("uav1", "uav2"):
        for _, a in heard.by_uav[uav]:
            if a["trajectory"] == 1:
                assert a["index"] <= a["peer_index"] + 1, a
    assert heard.last("uav1")["state"] == heard.last("uav2")["state"] == "done"
    assert np.allclose(trackers[0].position, traj.uav1[-1, :3]) and np.allclose(trackers[1].position, traj.uav2[-1, :3])
    assert "reached the last setpoint (15)" in nodes[0].output()


def test_a_killed_node_holds_its_peer_within_one_timeout_and_rejoins_when_restarted(ros_graph, tmp_path):
    graph = ros_graph
    plan = line_plan(tmp_path / "plan.json", seconds=4.0)
    traj = load_plan(plan).trajectory
    PerfectTracker(graph, "uav1", traj.uav1[0])
    second = PerfectTracker(graph, "uav2", traj.uav2[0])
    heard = Announcements(graph)
    first = sync_node(graph, plan, "uav1", "uav2", "--autostart")
    victim = sync_node(graph, plan, "uav2", "uav1", "--autostart")
    graph.spin_until(lambda: (heard.index("uav2") or 0) >= 6, 20, "uav2 at setpoint 6")
    victim.send(signal.SIGKILL)  # no goodbye: the peer only notices the silence
    killed_at = time.monotonic()
    victim.wait()
    first.wait_for(r"peer uav2 silent for more than 1 s: holding setpoint \d+", timeout=5)
    graph.spin(1.0)
    moves = [t for t, a in heard.by_uav["uav1"] if t > killed_at]
    indices = [a["index"] for t, a in heard.by_uav["uav1"] if t > killed_at]
    last_change = max((moves[k] for k in range(1, len(indices)) if indices[k] != indices[k - 1]), default=killed_at)
    assert last_change - killed_at <= 1.0 + 0.1, "uav1 went on advancing after the timeout"
    assert heard.last("uav1")["state"] == "hold"
    held = heard.index("uav1")
    assert held < len(traj.t) - 1

    restarted = sync_node(graph, plan, "uav2", "uav1")  # no start call, no --autostart: it rejoins by itself
    restarted.wait_for(r"rejoined at setpoint \d+")
    graph.spin_until(lambda: first.popen.poll() is not None and restarted.popen.poll() is not None, 20, "the end")
    assert first.wait() == 0 and restarted.wait() == 0, (first.output(), restarted.output())
    assert "heard again" in first.output()
    assert np.allclose(second.position, traj.uav2[-1, :3])


def test_malformed_announcements_and_odometry_are_refused_with_a_reason_and_nothing_crashes(ros_graph, tmp_path):
    graph = ros_graph
    plan = line_plan(tmp_path / "plan.json", seconds=2.0)
    traj = load_plan(plan).trajectory
    PerfectTracker(graph, "uav1", traj.uav1[0])
    node = sync_node(graph, plan, "uav1", "uav2", "--autostart")
    node.wait_for("started: 11 setpoints")
    forged = graph.node.create_publisher(String, "/uav2/sync/announce", 10)
    odometry = graph.node.create_publisher(Odometry, "/uav1/odometry", 10)
    graph.spin_until(lambda: forged.get_subscription_count() >= 1, what="the node to subscribe")

    heard = Announcements(graph, ("uav1",))
    valid = json.loads(json.dumps({"uav": "uav2", "trajectory": 1, "state": "running", "peer_index": 0, "length": 11}))
    from dualcarry.ros.flight import Flight

    valid["plan"] = Flight.load(plan, 2).digest

    def announce(**changes):
        forged.publish(String(data=json.dumps({**valid, **changes})))
        graph.spin(0.1)

    announce(index=3)  # a valid peer at setpoint 3: uav1 may go up to 4
    graph.spin_until(lambda: heard.index("uav1") == 4, 5, "uav1 at setpoint 4")
    cases = [
        (lambda: forged.publish(String(data="{not json")), "not JSON"),
        (lambda: announce(index=1), "index jumped backwards from 3 to 1"),
        (lambda: announce(index=99), "index 99 is outside the trajectory"),
        (lambda: announce(index=5, uav="uav7"), "it comes from 'uav7'"),
        (lambda: announce(index=5, plan="somethingelse"), "the peer flies another plan"),
        (lambda: announce(index="5"), "'index' missing or not int"),
    ]
    for send, reason in cases:
        mark = len(node.stderr)
        send()
        node.wait_for(reason, timeout=5, after=mark)
    graph.spin(0.3)
    assert heard.index("uav1") == 4  # none of them released a setpoint

    def odom(x=0.0, frame="world"):
        msg = Odometry()
        msg.header.frame_id = frame
        msg.pose.pose.position.x, msg.pose.pose.position.z = x, 2.5
        odometry.publish(msg)

    for send, reason in [
        (lambda: odom(x=math.nan), "non-finite pose"),
        (lambda: odom(frame="map"), "frame 'map', expected 'world'"),
        (lambda: odom(x=1e6), "outside the plan's area"),
    ]:
        mark = len(node.stderr)
        send()
        node.wait_for("refused odometry on /uav1/odometry: .*" + reason, timeout=5, after=mark)
    # A well-formed peer at the end, heard ten times a second: uav1 finishes.
    graph.node.create_timer(0.1, lambda: forged.publish(String(data=json.dumps({**valid, "index": 10}))))
    graph.spin_until(lambda: node.popen.poll() is not None, 10, "uav1 to finish")
    assert node.wait() == 0, node.output()
    assert "Traceback" not in node.output()


def test_sigint_and_sigterm_stop_a_node_mid_flight_with_a_hold_reference(ros_graph, tmp_path):
    """SIGINT ends a node with 130, SIGTERM with 143; either way the last reference it published holds one point."""
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    graph = ros_graph
    plan = line_plan(tmp_path / "plan.json", seconds=4.0)
    traj = load_plan(plan).trajectory
    for uav, side in (("uav1", traj.uav1), ("uav2", traj.uav2)):
        PerfectTracker(graph, uav, side[0])
    sizes = {"uav1": [], "uav2": []}  # points of each reference, in order
    for uav in sizes:
        graph.node.create_subscription(
            MultiDOFJointTrajectory, f"/{uav}/sync/reference", lambda m, u=uav: sizes[u].append(len(m.points)), 50
        )
    heard = Announcements(graph)
    nodes = [
        sync_node(graph, plan, "uav1", "uav2", "--autostart"),
        sync_node(graph, plan, "uav2", "uav1", "--autostart"),
    ]
    graph.spin_until(lambda: (heard.index("uav1") or 0) >= 3 and (heard.index("uav2") or 0) >= 3, 20, "the flight")
    assert max(sizes["uav1"]) == max(sizes["uav2"]) == 40  # flying: the whole horizon (one point while held)
    nodes[0].send(signal.SIGINT)
    nodes[1].send(signal.SIGTERM)
    assert [nodes[0].wait(), nodes[1].wait()] == [130, 143]
    # the last reference of each (delivered late on a busy machine): hover where they were
    graph.spin_until(lambda: sizes["uav1"][-1] == sizes["uav2"][-1] == 1, 5, "the hold references")
    assert "Traceback" not in nodes[0].output() + nodes[1].output()
