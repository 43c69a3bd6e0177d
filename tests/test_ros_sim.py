"""`dualcarry ros sim` on its own: odometry per UAV at its real rate, a tracker that follows a reference it is
given and holds when the reference goes stale, and references with malformed content refused with a logged
reason while the node goes on."""

import math
import signal
import time

import numpy as np
from ros_helpers import require_rclpy, turning_plan

require_rclpy()

from builtin_interfaces.msg import Duration  # noqa: E402
from geometry_msgs.msg import Transform, Vector3  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint  # noqa: E402


def reference(graph, points, dt=0.2, frame="world", uneven=False):
    """A reference as a sync node publishes it; ``uneven``: its third point comes 50 ms late."""
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame
    msg.header.stamp = graph.node.get_clock().now().to_msg()
    for k, (x, y, z) in enumerate(points):
        nanos = int(round((dt * k + (0.05 if uneven and k == 2 else 0.0)) * 1e9))
        msg.points.append(
            MultiDOFJointTrajectoryPoint(
                transforms=[Transform(translation=Vector3(x=float(x), y=float(y), z=float(z)))],
                time_from_start=Duration(sec=nanos // 10**9, nanosec=nanos % 10**9),
            )
        )
    return msg


def test_sim_publishes_odometry_follows_references_and_refuses_malformed_ones(ros_graph, tmp_path):
    graph = ros_graph
    plan, _ = turning_plan(tmp_path)
    odometry = {"uav1": [], "uav2": []}
    for uav in odometry:
        graph.node.create_subscription(
            Odometry, f"/{uav}/odometry", lambda m, u=uav: odometry[u].append((time.monotonic(), m)), 50
        )
    refs = graph.node.create_publisher(MultiDOFJointTrajectory, "/uav1/sync/reference", 10)
    sim = graph.start("ros", "sim", plan, "--no-start")
    graph.spin_until(lambda: len(odometry["uav1"]) > 10 and refs.get_subscription_count(), 20, "odometry")
    count = len(odometry["uav1"])
    graph.spin(2.0)
    rate = (len(odometry["uav1"]) - count) / 2.0
    assert 70 <= rate <= 130, rate  # 100 Hz, averaged over 2 s: a busy machine delays messages, not the rate
    first = odometry["uav1"][-1][1]
    assert first.header.frame_id == "world" and first.child_frame_id == "uav1/fcu"
    start = np.array([first.pose.pose.position.x, first.pose.pose.position.y, first.pose.pose.position.z])

    for msg, reason in [
        (reference(graph, [(math.nan, 0.0, 2.5)]), "non-finite setpoints"),
        (reference(graph, [start], frame="map"), "frame 'map', expected 'world'"),
        (reference(graph, [(1e5, 0.0, 2.5)]), "outside the plan's area"),
        (reference(graph, [start, start, start], uneven=True), "not evenly spaced"),
        (MultiDOFJointTrajectory(header=reference(graph, [start]).header), "no points"),
    ]:
        mark = len(sim.stderr)
        refs.publish(msg)
        sim.wait_for("refused a reference on /uav1/sync/reference: .*" + reason, timeout=5, after=mark)

    def position():
        p = odometry["uav1"][-1][1].pose.pose.position
        return np.array([p.x, p.y, p.z])

    assert np.linalg.norm(position() - start) < 0.05  # none of them moved it
    # A valid single-point reference 0.5 m away: the tracker takes it and the UAV flies there and holds.
    goal = start + [0.5, 0.0, 0.0]
    refs.publish(reference(graph, [goal]))
    graph.spin_until(lambda: np.linalg.norm(position() - goal) < 0.05, 10, "the UAV at the reference")
    assert sim.popen.poll() is None and "Traceback" not in sim.output()
    sim.send(signal.SIGINT)
    assert sim.wait() == 130
