"""The whole loop on one machine, on a real ROS 2 graph: `dualcarry ros sim` (the simulator's trackers and plants),
two `dualcarry ros sync` nodes, a `dualcarry ros record` and a gripper node on the simulator's emulated board,
each in its own process. With UAV 2 started 0.6 s late, the handshake keeps the pair's distance within the map's
limits for the whole flight, as `dualcarry analyze` reads it off the recording; the same flight open loop (no sync
nodes, run side by side on a domain of its own) does not stay as close."""

import json
import signal

from conftest import run_cli
from ros_helpers import Proc, domain_id, require_rclpy, turning_plan

require_rclpy()

from std_msgs.msg import String  # noqa: E402
from std_srvs.srv import SetBool  # noqa: E402

from dualcarry.gripper.emulator import HALL_OBJECT  # noqa: E402


def analyze(log, plan):
    result = run_cli("analyze", log, "--plan", plan, "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["damage"]["warnings"] == [] and not report["damage"]["truncated"]
    d = report["distance"]
    return report, max(abs(d["min"] - 3.0), abs(d["max"] - 3.0))


def test_sim_and_two_sync_nodes_fly_within_the_limits_where_open_loop_does_not(ros_graph, tmp_path):
    graph = ros_graph
    plan, _ = turning_plan(tmp_path)
    boards = tmp_path / "boards"
    boards.mkdir()
    synced, open_loop = tmp_path / "flight.mcap", tmp_path / "open.mcap"
    record = graph.start("ros", "record", "-o", synced, "/uav1/odometry", "/uav2/odometry")
    sim = graph.start("ros", "sim", plan, "--start-offset", "uav2=0.6", "--grippers", boards)
    syncs = [
        graph.start("ros", "sync", "--uav", "uav1", "--peer", "uav2", "--trajectory", plan),
        graph.start("ros", "sync", "--uav", "uav2", "--peer", "uav1", "--trajectory", plan),
    ]
    with domain_id() as other:  # the open-loop flight at the same time, on a graph of its own
        env = {**graph.env, "ROS_DOMAIN_ID": str(other)}
        open_procs = [
            Proc(["ros", "record", "-o", open_loop, "/uav1/odometry", "/uav2/odometry"], env),
            Proc(["ros", "sim", plan, "--start-offset", "uav2=0.6", "--open-loop"], env),
        ]
        try:
            sim.wait_for("gripper board of uav1 on ")  # its link exists from then on
            gripper = graph.start("ros", "gripper", "--port", boards / "uav1", "--uav", "uav1")
            gripper.wait_for("connected; status on /uav1/gripper/status")
            status = []
            graph.node.create_subscription(
                String, "/uav1/gripper/status", lambda m: status.append(json.loads(m.data)), 10
            )
            power = graph.node.create_client(SetBool, "/uav1/gripper/set_power")
            assert graph.call(power, SetBool.Request(data=True)).success
            graph.spin_until(lambda: status and status[-1]["gripping_object"], 10, "the board to report the object")
            assert abs(status[-1]["hall1"] - HALL_OBJECT) < 20

            late = sim.wait_for(r"uav2 started at \+[\d.]+ s")
            assert float(late.split("+")[1].split()[0]) >= 0.6
            graph.spin_until(lambda: all(s.popen.poll() is not None for s in syncs), 40, "both sync nodes to finish")
            assert [s.wait() for s in syncs] == [0, 0], [s.output() for s in syncs]
            record.send(signal.SIGINT)
            assert record.wait() == 130
            sim.send(signal.SIGTERM)
            assert sim.wait() == 143

            open_procs[1].wait_for("both UAVs are at their last setpoint", timeout=40)
            open_procs[0].send(signal.SIGTERM)
            assert open_procs[0].wait() == 143
            open_procs[1].send(signal.SIGINT)
            assert open_procs[1].wait() == 130
        finally:
            for proc in open_procs:
                proc.stop()

    report, deviation = analyze(synced, plan)
    assert report["distance"]["within_limits"] == 1.0  # the map's [2.7, 3.3] m for the whole flight
    assert report["duration"] > 7.0 and report["plan"]["offset_source"]
    open_report, open_deviation = analyze(open_loop, plan)
    # the "without the sync nodes it does not stay as close": the worst moment of a real-time flight
    # varies from run to run (0.05-0.25 m synced, one late reference on a busy graph), so the margin is asked of
    # the whole flight's rms deviation, the worst moment only has to be worse
    rms = (report["distance"]["rms_deviation"], open_report["distance"]["rms_deviation"])
    print("synced / open-loop max deviation", deviation, open_deviation, "rms", rms)
    assert open_deviation > deviation, (deviation, open_deviation, rms)
    assert rms[1] > 2 * rms[0], (deviation, open_deviation, rms)
    assert open_report["sync_lag"]["mean"] > 0.4 > report["sync_lag"]["mean"]  # about the 0.6 s start offset
