#!/usr/bin/env python3
"""Writes the seed corpus of every fuzz target (`fuzz/corpus/TARGET/`) from the test data, the shipped maps and
small files made by dualcarry's own writers (and rosbags', for the bags). Run from anywhere:

    python3 fuzz/make_corpus.py

Deterministic (fixed seeds), so rerunning it changes nothing unless a writer changed. The inputs are small on
purpose (libFuzzer mutates small inputs fastest); each target's `max_len` (fuzz/targets.py) bounds what the
fuzzer grows them to.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import struct
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "fuzz"))

from targets import CORPUS, SEPARATOR  # noqa: E402

DATA = ROOT / "tests" / "data"
MAPS = ROOT / "maps"


def put(target: str, name: str, data: bytes) -> None:
    folder = CORPUS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_bytes(data)


def maps() -> None:
    for path in (
        sorted(MAPS.glob("*.yaml")) + [DATA / "door-0.5.yaml"] + sorted((ROOT / "benches" / "peer").glob("*.yaml"))
    ):
        put("map_yaml", path.name, path.read_bytes())


def grids() -> None:
    grid = (DATA / "occupancy" / "testmap.yaml").read_text()
    for image in ("testmap.pgm", "testmap.png"):
        text = grid.replace("testmap.png", image.replace("testmap", "map"))
        put("occupancy_grid", image, text.encode() + SEPARATOR + (DATA / "occupancy" / image).read_bytes())
    # A small PGM with every trinary value, negated, in scale mode.
    pgm = b"P5\n4 3\n255\n" + bytes([0, 100, 200, 255, 254, 205, 0, 0, 255, 255, 128, 64])
    text = "image: map.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 1\noccupied_thresh: 0.65\n"
    put("occupancy_grid", "scale.pgm", (text + "free_thresh: 0.2\nmode: scale\n").encode() + SEPARATOR + pgm)


def movingai() -> None:
    map_text = (DATA / "movingai" / "arena.map").read_text().splitlines()
    scen = (DATA / "movingai" / "arena.map.scen").read_text().splitlines()
    put("movingai", "arena", ("\n".join(map_text) + "\n").encode() + SEPARATOR + ("\n".join(scen[:6]) + "\n").encode())
    small = "type octile\nheight 4\nwidth 5\nmap\n.....\n.@@T.\n..S..\nG...W\n"
    put("movingai", "small", small.encode() + SEPARATOR + b"version 1\n0\tm.map\t5\t4\t0\t0\t4\t3\t7.24264069\n")


def params() -> None:
    put("params_file", "steps.yaml", b"step: 0.25\ngoal_bias: 0.1\nmax_nodes: 5000\n")
    put("params_file", "guide.json", json.dumps({"guide": "dijkstra", "guide_resolution": 0.2}).encode())


def sweeps() -> None:
    text = """name: passages
seed: 0
maps:
  - without-obstacles
  - {generator: random, seeds: [1]}
planners:
  - {algorithm: trrt-path}
  - {algorithm: rrt-path, guide: astar, step: [0.2, 0.3]}
seeds: 2
simulate:
  flights: 2
  mission: carry
  sync: true
  grippers: false
  start_offset: {uav2: {uniform: [0, 1.0]}}
  stall: {uav: {choice: [uav1, uav2]}, start: {uniform: [5, 20]}, duration: 1.0, probability: 0.3}
  wind: {mean_x: {normal: [0, 1.0]}, mean_y: 0, gust: {uniform: [0, 0.8]}}
batch_size: 4
"""
    put("sweep_file", "passages.yaml", text.encode())
    put("sweep_file", "minimal.yaml", b"maps: [narrow-passage-1]\nplanners: [{algorithm: rrt}]\nseeds: [1, 2]\n")


def plans(work: Path) -> None:
    import dualcarry as dc

    m = dc.load_map(MAPS / "without-obstacles.yaml")
    setup = dc.PlanSetup(m, algorithm="rrt", seed=1, max_nodes=2000)
    path = work / "p.plan.json"
    setup.save(path)
    full = json.loads(path.read_text())
    full["map"]["file"] = "without-obstacles.yaml"  # found as the shipped map of that name and sha256
    # Short: the trajectory cut to 12 samples and the stored figures dropped (export then computes them).
    short = json.loads(json.dumps(full))
    traj = short["trajectory"]
    for key in ("t", "uav1", "uav2"):
        traj[key] = traj[key][:12]
    short["extra"] = {}
    put("plan_json", "short.json", json.dumps(short).encode())
    failed = dict(short, success=False, reason="tree_nodes limit reached", trajectory=None, smoothed_path=None)
    put("plan_json", "failed.json", json.dumps(failed).encode())


def logs(work: Path) -> None:
    from dualcarry.analysis.synth import GripperStates, LogSpec, Track, write_flight_log
    from dualcarry.analysis.synth_bags import write_bag
    from dualcarry.gripper.record import recording

    # Half a second at 10 Hz: every kind of record and several chunks (chunk_size below), in files a few KiB small,
    # since each input of the log targets is read whole several times (a file twice the size, an input twice the
    # time).
    t = np.arange(0.0, 0.5, 0.1)
    uav1 = np.column_stack([t, np.zeros_like(t), np.full_like(t, 2.0)])
    uav2 = np.column_stack([t, np.full_like(t, 2.6), np.full_like(t, 2.0)])
    grip = GripperStates("/uav1/gripper/status", t, t > 0.15, t > 0.25, np.full(len(t), 500), np.full(len(t), 230))
    tracks = [Track("/uav1/odometry", t, uav1), Track("/uav2/odometry", t, uav2)]
    for encoding, pose, compression in (
        ("ros2", "odometry", "zstd"),
        ("ros2", "pose_stamped", "none"),
        ("ros1", "odometry", "lz4"),
        ("json", "odometry", "none"),
    ):
        spec = LogSpec(tracks, [grip], pose_type=pose, encoding=encoding, compression=compression, chunk_size=600)
        out = write_flight_log(work / f"{encoding}-{pose}.mcap", spec)
        put("mcap", out.name, out.read_bytes())
    for name in ("rosbag2__test_bag_for_seek_0.mcap", "rosbag2__talker.mcap"):
        put("mcap", name, (DATA / "mcap" / name).read_bytes())
    with recording(work / "gripper.mcap") as rec:
        for i in range(5):
            rec.write({"gripper_on": True, "gripping_object": i > 2, "hall1": 520 - 60 * i, "hall2": 515}, i * 10**8)
    put("mcap", "gripper.mcap", (work / "gripper.mcap").read_bytes())

    spec = LogSpec(tracks, [grip], chunk_size=700)
    for compression in ("none", "lz4", "bz2"):
        bag = write_bag(work / f"flight-{compression}.bag", spec, "ros1", compression)
        put("ros1_bag", bag.name, bag.read_bytes())
    folder = write_bag(work / "rosbag2", spec, "sqlite3")
    for db in sorted(folder.glob("*.db3")):
        put("rosbag2_sqlite", "flight.db3", db.read_bytes())
    folder = write_bag(work / "rosbag2-zstd", spec, "sqlite3", "zstd")
    for db in sorted(folder.glob("*.db3")):
        put("rosbag2_sqlite", "flight-zstd.db3", db.read_bytes())


def images() -> None:
    from dualcarry.gripper.image import to_intel_hex

    factory = bytes(range(16)) + struct.pack(">HHH", 600, 850, 150) + bytes(10)
    put("flash_image", "thresholds.hex", to_intel_hex(factory, base=0, width=16).encode())
    put("flash_image", "offset.hex", to_intel_hex(bytes(range(40)), base=0x300, width=8).encode())
    put("flash_image", "raw.bin", bytes(range(64)) + b"\xff" * 64)
    put("flash_image", "records.hex", b":020000040000FA\n:0400100002580352E5\n:00000001FF\n")


def _script(*pieces: bytes) -> bytes:
    """A scripted device answer: each piece is one read's bytes (b"": a read that times out)."""
    return b"".join(bytes([len(p)]) + p for p in pieces)


def frames() -> None:
    from dualcarry.gripper import protocol as p

    attached_on = p.encode(p.MSG_ATTACHED, bytes([0x08]), start=p.FROM_GRIPPER)
    attached_off = p.encode(p.MSG_ATTACHED, bytes([0x00]), start=p.FROM_GRIPPER)
    hall = p.encode(p.MSG_HALL, struct.pack(">hh", 520, 515), start=p.FROM_GRIPPER)
    thresholds = p.encode(p.MSG_THRESHOLDS, p.Thresholds(600, 850, 150).pack(), start=p.FROM_GRIPPER)
    set_thresholds = p.encode(p.MSG_THRESHOLDS, p.Thresholds(500, 800, 100).pack(), start=p.FROM_GRIPPER)

    def eeprom(addr: int, data: bytes) -> bytes:
        return p.encode(p.MSG_EEPROM, struct.pack(">H", addr) + data, start=p.FROM_GRIPPER)

    mrs = p.mrs_status_frame(p.MrsStatus(True, False, 520, 515))
    mrs_off = p.mrs_status_frame(p.MrsStatus(False, False, 40, 41))
    seeds = {
        "status": (0x01, 0, _script(thresholds, attached_off + hall, b"", hall)),
        "power": (0x01, 1, _script(attached_off, hall + attached_on, thresholds, attached_on, hall)),
        "joint": (0x01, 2, _script(attached_off, b"", attached_off, thresholds, attached_off + hall)),
        "get_thresholds": (0x00, 3, _script(hall, thresholds[:4], thresholds[4:])),
        "set_thresholds": (0x01, 4, _script(b"", thresholds, set_thresholds)),
        "eeprom_read": (0x00, 5, _script(eeprom(0x10, bytes(32)), eeprom(0x30, bytes(8)))),
        "eeprom_write": (
            0x00,
            6,
            _script(eeprom(0x100, bytes(range(32))), b"\x62\x03", eeprom(0x120, bytes(range(32, 40)))),
        ),
        "samples": (0x00, 7, _script(*(attached_on + hall for _ in range(4)), b"\x00garbage\x62", hall)),
        "read_eeprom": (0x00, 8, _script(eeprom(0, bytes(32)), eeprom(32, bytes(range(32))))),
        "flash": (0x00, 9, _script(eeprom(0x200, bytes(range(32))), eeprom(0x220, bytes(range(32, 48))))),
        "mrs_status": (0x80, 0, _script(mrs, mrs_off, mrs)),
        "mrs_power": (0x81, 1, _script(mrs_off, mrs, mrs, mrs)),
    }
    for name, (flags, command, script) in seeds.items():
        put("gripper_frames", name, bytes([flags, command]) + script)


def _message(kind: int, payload: bytes) -> bytes:
    return bytes([kind, len(payload)]) + payload


def _long_message(kind: int, payload: bytes) -> bytes:
    return bytes([kind]) + len(payload).to_bytes(2, "big") + payload


class _Cdr:
    """Little-endian CDR as a ROS 2 middleware writes it (the 4-byte encapsulation header, then each value aligned
    to its size from the start of the data)."""

    def __init__(self) -> None:
        self.data = bytearray()

    def _align(self, n: int) -> None:
        self.data += b"\0" * (-len(self.data) % n)

    def int32(self, *values: int) -> None:
        self._align(4)
        self.data += struct.pack(f"<{len(values)}i", *values)

    def float64(self, *values: float) -> None:
        self._align(8)
        self.data += struct.pack(f"<{len(values)}d", *values)

    def string(self, text: bytes) -> None:
        self.int32(len(text) + 1)
        self.data += text + b"\0"

    def message(self) -> bytes:
        return b"\x00\x01\x00\x00" + bytes(self.data)


def _string_cdr(text: bytes) -> bytes:
    """std_msgs/String."""
    c = _Cdr()
    c.string(text)
    return c.message()


def _odometry_cdr(x: float, y: float, z: float, frame: bytes = b"world") -> bytes:
    """nav_msgs/Odometry at rest at (x, y, z)."""
    c = _Cdr()
    c.int32(0, 0)  # header.stamp
    c.string(frame)
    c.string(b"")  # child_frame_id
    c.float64(x, y, z, 0.0, 0.0, 0.0, 1.0)  # pose.pose
    c.float64(*([0.0] * 36))  # pose.covariance
    c.float64(*([0.0] * 6))  # twist.twist
    c.float64(*([0.0] * 36))  # twist.covariance
    return c.message()


def ros() -> None:
    sys.path.insert(0, str(ROOT / "fuzz"))
    from targets import _sync_flight

    flight = _sync_flight()
    base = {"uav": "uav2", "trajectory": 1, "state": "running", "peer_index": 0, "length": 20, "plan": flight.digest}

    def announce(index: int, **changes: object) -> bytes:
        return _message(0, json.dumps({**base, "index": index, **changes}, separators=(",", ":")).encode())

    def odometry(x: float, y: float, frame: bytes = b"world") -> bytes:
        return _message(1, bytes([len(frame)]) + frame + struct.pack("<6d", x, y, 2.5, 0.0, 0.0, 0.0))

    put("ros_sync", "flight", odometry(1.0, 1.0) + _message(2, b"") + b"".join(announce(i) for i in range(5)))
    # the same flight with its messages as CDR, as rclpy deserializes them (kinds 3 and 4; a kind byte with its high
    # bit set takes a length of two bytes: 0x80 = 128, an announcement; 0x81 = 129, odometry)
    text = [json.dumps({**base, "index": i}, separators=(",", ":")).encode() for i in range(5)]
    put(
        "ros_sync",
        "flight-cdr",
        _long_message(0x81, _odometry_cdr(1.0, 1.0, 2.5))
        + _message(2, b"")
        + b"".join(_long_message(0x80, _string_cdr(t)) for t in text),
    )
    put(
        "ros_sync",
        "refusals",
        announce(3) + announce(1) + announce(2, uav="uav3") + odometry(1e6, 0) + odometry(1, 1, b"map"),
    )
    put(
        "ros_sync",
        "restart",
        announce(-1, trajectory=0, peer_index=-1) + odometry(1.0, 1.0) + announce(4, peer_index=2),
    )

    def param(name: int, kind: int, value: bytes) -> bytes:
        return bytes([name, kind]) + value.ljust(8, b"\0")

    # kind byte: 0 set one by one, 1 atomically, 2 power; names: on, off, relative, undeclared, use_sim_time
    put(
        "ros_gripper",
        "thresholds",
        _message(0, param(0, 0, (500).to_bytes(2, "big")))
        + _message(1, param(0, 0, (900).to_bytes(2, "big")) + param(1, 0, (1000).to_bytes(2, "big")))
        + _message(0, param(2, 0, (0).to_bytes(2, "big"))),
    )
    put("ros_gripper", "power", _message(2, b"\x01") + _message(2, b"\x00"))
    put("ros_gripper", "types", _message(0, param(0, 3, b"600") + param(3, 0, b"\x01") + param(1, 2, b"\x00" * 8)))


def main() -> None:
    if CORPUS.exists():
        shutil.rmtree(CORPUS)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        maps()
        grids()
        movingai()
        params()
        sweeps()
        plans(work)
        logs(work)
        images()
        frames()
        ros()
    for folder in sorted(CORPUS.iterdir()):
        files = sorted(folder.iterdir())
        digest = hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest()[:12]
        print(f"{folder.name:16s} {len(files):3d} inputs {sum(f.stat().st_size for f in files):8d} bytes  {digest}")


if __name__ == "__main__":
    main()
