#!/usr/bin/env python3
"""Reading poses out of ROS 1 bags and rosbag2 SQLite logs: dualcarry against rosbags' own deserialization.

    python3 benches/bag_bench.py [--messages 200000] [--repeat 3]

Writes, with rosbags, a two-UAV nav_msgs/Odometry flight (100 Hz each) as a ROS 1 bag and as a rosbag2 SQLite
folder, then measures on the same files in the same run:

- decoding: the Odometry payloads (read once, untimed) deserialized one by one by rosbags
  (`deserialize_ros1` / `deserialize_cdr`), against the same payloads handed to dualcarry's Rust scanner in
  batches (`FlightLogScanner.add_batch`, stamp and position of each);
- end to end: rosbags reading the log and deserializing every message, against `dualcarry.analysis.scan_log`
  (rosbags reads the index or the SQLite storage, the Rust scanner the chunks or the rows).

Issue #16's goal: decoding at least 10x rosbags' deserialization. Prints medians and the ratios.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from dualcarry import _core
from dualcarry.analysis import scan_log, synth
from dualcarry.analysis.channels import ROS1_ODOM, ROS2_ODOM
from dualcarry.analysis.synth_bags import write_bag


def flight(messages: int) -> synth.LogSpec:
    n = messages // 2
    t = np.arange(n) / 100.0
    rng = np.random.default_rng(1)
    tracks = [synth.Track(f"/uav{k}/odometry", t, rng.normal(0, 10, (n, 3))) for k in (1, 2)]
    return synth.LogSpec(tracks, chunk_size=1 << 20)


def payloads(path: Path, ros1: bool) -> list[bytes]:
    if ros1:
        from rosbags.rosbag1 import Reader
    else:
        from rosbags.rosbag2 import Reader
    with Reader(path) as r:
        return [bytes(raw) for _, _, raw in r.messages()]


def rosbags_end_to_end(path: Path, ros1: bool) -> float:
    from rosbags.typesys import Stores, get_typestore

    if ros1:
        from rosbags.rosbag1 import Reader

        store = get_typestore(Stores.ROS1_NOETIC)
        decode = store.deserialize_ros1
    else:
        from rosbags.rosbag2 import Reader

        store = get_typestore(Stores.ROS2_HUMBLE)
        decode = store.deserialize_cdr
    started = time.perf_counter()
    with Reader(path) as r:
        for conn, _, raw in r.messages():
            msg = decode(raw, conn.msgtype)
            _ = msg.pose.pose.position.x
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--messages", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} (2 cores)")
    with tempfile.TemporaryDirectory() as tmp:
        spec = flight(args.messages)
        logs = {
            "ROS 1 bag": (write_bag(Path(tmp) / "flight.bag", spec, "ros1"), True),
            "rosbag2 SQLite": (write_bag(Path(tmp) / "flight", spec, "sqlite3"), False),
        }
        print(f"{'log':16} {'':28} {'msg/s':>12} {'ratio':>8}")
        for name, (path, ros1) in logs.items():
            from rosbags.typesys import Stores, get_typestore

            raws = payloads(path, ros1)
            store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
            decode = store.deserialize_ros1 if ros1 else store.deserialize_cdr
            started = time.perf_counter()
            for raw in raws:
                decode(raw, "nav_msgs/msg/Odometry")
            theirs = time.perf_counter() - started
            ours_runs = []
            for _ in range(args.repeat):
                scanner = _core.FlightLogScanner()
                scanner.set_channel(1, ROS1_ODOM if ros1 else ROS2_ODOM)
                started = time.perf_counter()
                for i in range(0, len(raws), 8192):
                    batch = raws[i : i + 8192]
                    scanner.add_batch([1] * len(batch), list(range(len(batch))), batch)
                columns = scanner.take(1)
                ours_runs.append(time.perf_counter() - started)
                assert len(columns[0]) == len(raws) and columns[3] == 0
            ours = statistics.median(ours_runs)
            n = len(raws)
            print(f"{name:16} {'decode: rosbags':28} {n / theirs:12,.0f}")
            print(f"{'':16} {'decode: dualcarry (Rust)':28} {n / ours:12,.0f} {theirs / ours:7.1f}x")
            their_e2e = rosbags_end_to_end(path, ros1)
            our_e2e = statistics.median(
                [
                    (lambda s: (scan_log(path), time.perf_counter() - s)[1])(time.perf_counter())
                    for _ in range(args.repeat)
                ]
            )
            scan = scan_log(path)
            assert sum(len(t) for t in scan.poses.values()) == n
            print(f"{'':16} {'read + decode: rosbags':28} {n / their_e2e:12,.0f}")
            print(f"{'':16} {'read + decode: scan_log':28} {n / our_e2e:12,.0f} {their_e2e / our_e2e:7.1f}x")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
