"""Reading flight logs (SPEC §5): UAV poses and gripper states out of an MCAP file (`mcapscan`), a ROS 1 bag or a
rosbag2 log (`bags`), tolerant of damage, then the UAV and gripper topics chosen by SPEC §5's rules. The data
model and the decoding both readers share are `channels`'.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import InputError, JobFailed
from ..logtopics import OBJECT_ODOMETRY_TOPIC, POSE_TOPIC_RULES, gripper_topic_rank
from .bags import log_kind, scan_bag
from .channels import PROGRESS_MIN_BYTES, FlightLog, GripperTrack, LogScan, PoseTrack
from .mcapscan import scan_mcap


def scan_log(path: str | Path, *, time: str = "header", progress: Callable[[int, int], None] | None = None) -> LogScan:
    """One pass over ``path`` (an MCAP file, a ROS 1 bag, a rosbag2 folder or ``.db3`` file): every pose and
    gripper channel it holds, decoded, with the damage found."""
    path = Path(path)
    if time not in ("header", "log"):
        raise InputError(f"time must be 'header' or 'log', not {time!r}")
    try:
        size = path.stat().st_size
    except OSError as err:
        from ..recording import unfinished_hint

        hint = unfinished_hint(path)
        raise InputError(f"{path}: cannot read log: {err.strerror or err}" + (f"; {hint}" if hint else "")) from None
    kind = log_kind(path)
    if kind is not None:
        if kind == "rosbag2":
            size = sum(f.stat().st_size for f in path.iterdir() if f.is_file())
        return scan_bag(path, kind, time=time, progress=progress if size >= PROGRESS_MIN_BYTES else None)
    return scan_mcap(path, time=time, progress=progress)


# --------------------------------------------------------------------------------------------------------------
# Choosing the topics


def shown(name: str) -> str:
    """A topic or type name from a log as an error message shows it: a character that is not printable (a line
    break in a damaged log's topic, found by fuzzing) escaped, so that the message stays one line."""
    return name if name.isprintable() else "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in name)


def _topic_list(scan: LogScan) -> str:
    items = [
        f"{shown(c.topic)} ({shown(c.type)}, {c.messages} msgs{', skipped' if c.role == 'skipped' else ''})"
        for c in sorted(scan.channels.values(), key=lambda c: c.topic)
    ]
    return ", ".join(items) if items else "none"


def _by_topic(scan: LogScan, topic: str, role: str) -> Any:
    table = scan.poses if role == "pose" else scan.grippers
    for track in table.values():
        if track.topic == topic:
            return track
    known = [c for c in scan.channels.values() if c.topic == topic]
    if known:
        c = known[0]
        why = c.note or (
            f"it is a {c.type} topic, not a {role} type" if c.role != role else "it holds no readable message"
        )
        raise JobFailed(f"topic {topic} cannot be used as a {role} topic: {why}")
    raise JobFailed(f"topic {topic} is not in the log; it has: {_topic_list(scan)}")


class NoPoses(JobFailed):
    """The log has fewer than two UAV pose topics; ``scan`` is what it has (`analyze_log` analyses its gripper
    status alone when that is all there is)."""

    def __init__(self, message: str, scan: LogScan):
        super().__init__(message)
        self.scan = scan


def select_poses(
    scan: LogScan, uav1_topic: str | None = None, uav2_topic: str | None = None
) -> tuple[PoseTrack, PoseTrack, list[str]]:
    """Chooses the two UAV tracks per SPEC §5: overrides first, then by type and name."""
    notes: list[str] = []
    fixed = {
        1: _by_topic(scan, uav1_topic, "pose") if uav1_topic else None,
        2: _by_topic(scan, uav2_topic, "pose") if uav2_topic else None,
    }
    if fixed[1] is not None and fixed[2] is not None:
        if fixed[1].topic == fixed[2].topic:
            raise InputError("--uav1-topic and --uav2-topic name the same topic")
        return fixed[1], fixed[2], notes
    taken = {t.topic for t in fixed.values() if t is not None}
    # A simulated log's object pose is not a UAV's.
    candidates = sorted(
        (t for t in scan.poses.values() if t.topic not in taken and t.topic != OBJECT_ODOMETRY_TOPIC),
        key=lambda t: t.topic,
    )
    if not candidates or len(candidates) + len(taken) < 2:
        have = [shown(t.topic) for t in scan.poses.values()]
        raise NoPoses(
            f"{scan.path}: the log has {'only ' + ', '.join(have) if have else 'no'} UAV pose topic "
            f"(Odometry, PoseStamped or JSON x/y/z); it has: {_topic_list(scan)}",
            scan,
        )
    pair: tuple[Any, Any] | None = None
    for rule in POSE_TOPIC_RULES:
        matched: dict[int, PoseTrack] = {}
        for t in candidates:
            m = re.fullmatch(rule, t.topic)
            if m:
                matched.setdefault(int(m.group(1)), t)
        if fixed[1] is None and fixed[2] is None:
            if 1 in matched and 2 in matched:
                pair = (matched[1], matched[2])
            elif len(matched) == 2:
                a, b = sorted(matched)
                pair = (matched[a], matched[b])
            elif len(matched) > 2:
                raise InputError(
                    "more than two UAV pose topics match "
                    + rule.replace(r"(\d+)", "N")
                    + ": "
                    + ", ".join(t.topic for t in matched.values())
                    + "; choose with --uav1-topic and --uav2-topic"
                )
        else:
            want = 2 if fixed[1] is not None else 1
            if want in matched:
                pair = (fixed[1], matched[want]) if want == 2 else (matched[want], fixed[2])
            elif len(matched) == 1:
                only = next(iter(matched.values()))
                pair = (fixed[1], only) if want == 2 else (only, fixed[2])
        if pair is not None:
            break
    if pair is None:
        if len(candidates) + len(taken) == 2:
            if fixed[1] is not None:
                pair = (fixed[1], candidates[0])
            elif fixed[2] is not None:
                pair = (candidates[0], fixed[2])
            else:
                pair = (candidates[0], candidates[1])
            notes.append(f"UAV topics chosen by type alone: uav1 = {pair[0].topic}, uav2 = {pair[1].topic}")
        else:
            raise InputError(
                "more than two candidate UAV pose topics: "
                + ", ".join(t.topic for t in candidates)
                + "; choose with --uav1-topic and --uav2-topic"
            )
    others = [t.topic for t in candidates if t.topic not in (pair[0].topic, pair[1].topic)]
    if others:
        notes.append("other pose topics not used: " + ", ".join(others))
    return pair[0], pair[1], notes


def select_grippers(scan: LogScan, topics: list[str] | tuple[str, ...] | None = None) -> list[GripperTrack]:
    """The gripper topics: the ones given, else every gripper-typed topic, SPEC §5 names first."""
    if topics:
        return [_by_topic(scan, t, "gripper") for t in topics]

    return sorted(scan.grippers.values(), key=lambda track: (gripper_topic_rank(track.topic), track.topic))


def read_log(
    path: str | Path,
    *,
    uav1_topic: str | None = None,
    uav2_topic: str | None = None,
    gripper_topics: list[str] | tuple[str, ...] | None = None,
    time: str = "header",
    progress: Callable[[int, int], None] | None = None,
) -> FlightLog:
    """Reads a flight log and chooses its UAV and gripper topics (SPEC §5).

    Raises `JobFailed` when the log lacks the needed topics (the message lists the topics it has) and
    `InputError` for a file that is not MCAP or an ambiguous choice of topics.
    """
    scan = scan_log(path, time=time, progress=progress)
    try:
        uav1, uav2, notes = select_poses(scan, uav1_topic, uav2_topic)
    except JobFailed as err:
        if not scan.damage.truncated or not scan.damage.warnings:
            raise
        damaged = f"{err}; the log is damaged: {scan.damage.warnings[-1]}"
        raise (NoPoses(damaged, scan) if isinstance(err, NoPoses) else JobFailed(damaged)) from None
    grippers = select_grippers(scan, gripper_topics)
    object_pose = next((t for t in scan.poses.values() if t.topic == OBJECT_ODOMETRY_TOPIC), None)
    return FlightLog(
        Path(path),
        uav1,
        uav2,
        grippers,
        sorted(scan.channels.values(), key=lambda c: c.topic),
        scan.damage,
        time,
        notes,
        scan.metadata,
        scan.series,
        object_pose,
    )
