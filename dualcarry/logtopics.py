"""SPEC §5's flight-log names, defined once: the topics UAV poses and gripper states are found on, and the
message types a gripper status comes as. The flight-log reader (analysis) and the gripper's own status logs
(`monitor --record`, `tune`) both follow them; and the object's topics of a simulated flight log, which
`dualcarry simulate -o` writes and `dualcarry analyze` reads back."""

from __future__ import annotations

import re

# Topic rules in order of preference; `(\d+)` is the UAV number.
POSE_TOPIC_RULES = (
    r"/uav(\d+)/odometry",
    r"/uav(\d+)/estimation_manager/odom_main",
    r"/uav(\d+)/odometry/odom_main",
)
GRIPPER_TOPIC_RULES = (r"/uav(\d+)/gripper/status", r"/uav(\d+)/mrs_gripper/gripper_diagnostics", r"/gripper/status")
# Where a lone gripper (no UAV number) publishes its SPEC §5 JSON status.
GRIPPER_STATUS_TOPIC = "/gripper/status"
# The MRS UAV system's gripper status message (mrs_msgs in ROS 1, mrs_modules_msgs in ROS 2), as schema names.
GRIPPER_STATUS_TYPES = frozenset(
    {
        "mrs_msgs/GripperDiagnostics",
        "mrs_msgs/msg/GripperDiagnostics",
        "mrs_modules_msgs/msg/GripperDiagnostics",
        "mrs_modules_msgs/GripperDiagnostics",
    }
)


def is_gripper_topic(topic: str) -> bool:
    """Is `topic` one of SPEC §5's gripper status topics?"""
    return gripper_topic_rank(topic) < len(GRIPPER_TOPIC_RULES)


def gripper_topic_rank(topic: str) -> int:
    """The index of the first gripper topic rule `topic` matches (len(GRIPPER_TOPIC_RULES) when none does)."""
    for i, rule in enumerate(GRIPPER_TOPIC_RULES):
        if re.fullmatch(rule, topic):
            return i
    return len(GRIPPER_TOPIC_RULES)


def describe_gripper_topics() -> str:
    """The gripper topic rules for a message: `/uavN/gripper/status, ...`."""
    return ", ".join(rule.replace(r"(\d+)", "N") for rule in GRIPPER_TOPIC_RULES)


# The carried object in a simulated flight log (docs/reference.md, "Simulated flight log"): topic -> ROS 2 type.
OBJECT_ODOMETRY_TOPIC = "/object/odometry"  # nav_msgs: the object's centre, the bar's direction, its velocity
OBJECT_SWING_TOPIC = "/object/swing"  # degrees from hanging straight below the UAVs' midpoint
STRING_FORCE_TOPIC = "/{uav}/string/force"  # the string's force on the UAV (N, map frame), the period's mean
STRING_SLACK_TOPIC = "/{uav}/string/slack"  # on change: the holding gripper's string went slack in the period
THRUST_RATIO_TOPIC = "/{uav}/thrust_ratio"  # the UAV's thrust over its largest, the period's peak
OBJECT_SERIES_TYPES = {
    OBJECT_SWING_TOPIC: "std_msgs/msg/Float64",
    **{STRING_FORCE_TOPIC.format(uav=u): "geometry_msgs/msg/WrenchStamped" for u in ("uav1", "uav2")},
    **{STRING_SLACK_TOPIC.format(uav=u): "std_msgs/msg/Bool" for u in ("uav1", "uav2")},
    **{THRUST_RATIO_TOPIC.format(uav=u): "std_msgs/msg/Float64" for u in ("uav1", "uav2")},
}
