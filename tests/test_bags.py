"""ROS 1 bags and rosbag2 logs (issue #16), written by rosbags: the same report as the MCAP of the same flight,
every pose exact, damage (truncation at 20 offsets, a broken chunk, a broken index) a partial report and a
warning, and the conversion to a rosbag2-layout MCAP that ROS 2 tools decode."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_one_line_error, run_cli

from dualcarry.analysis import analyze, read_log, synth
from dualcarry.analysis.synth_bags import write_bag
from dualcarry.errors import DualcarryError

LIMITS = (2.2, 3.0)


def flight_spec(pose_type: str = "odometry") -> synth.LogSpec:
    t, uav1, uav2 = synth.pair_flight(duration=20.0, rate=50.0, seed=3)
    gripper = synth.GripperStates(
        "/uav1/gripper/status",
        np.array([1.0, 5.0, 15.0, 18.0]),
        np.array([True, True, True, False]),
        np.array([False, True, False, False]),
        np.array([10, -300, 12, 0]),
        np.array([11, -280, 9, 0]),
    )
    tracks = [
        synth.Track("/uav1/odometry", t, uav1, frame_id="uav1/world"),
        synth.Track("/uav2/odometry", t, uav2, frame_id="w", child_frame_id="uav2/fcu_x"),
    ]
    return synth.LogSpec(tracks, [gripper], pose_type=pose_type, chunk_size=16 * 1024)


def report(path) -> dict:
    d = analyze(path, limits=LIMITS).to_dict()
    d.pop("file")
    return d


@pytest.mark.parametrize(
    "storage, compression, target",
    [
        ("ros1", "none", "flight.bag"),
        ("ros1", "lz4", "flight.bag"),
        ("ros1", "bz2", "flight.bag"),
        ("sqlite3", "none", "flight"),  # the rosbag2 folder
        ("sqlite3", "none", "flight/flight.db3"),  # the .db3 file alone
        ("sqlite3", "zstd", "flight"),  # messages compressed one by one
    ],
)
def test_a_bag_gives_the_same_report_as_the_mcap_of_the_same_flight(tmp_path, storage, compression, target):
    spec = flight_spec()
    mcap = synth.write_flight_log(tmp_path / "flight.mcap", spec)
    write_bag(tmp_path / ("flight.bag" if storage == "ros1" else "flight"), spec, storage, compression)
    want, got = report(mcap), report(tmp_path / target)
    assert got == want
    assert got["damage"]["warnings"] == [] and got["gripper_events"]
    # every pose, to the bit, and its header stamp
    log = read_log(tmp_path / target)
    for track, spec_track in ((log.uav1, spec.tracks[0]), (log.uav2, spec.tracks[1])):
        assert np.array_equal(track.xyz, spec_track.xyz)
        stamps = np.array([synth.header_stamp(float(t), spec_track) for t in spec_track.t], dtype=np.int64)
        assert np.array_equal(track.t_ns, stamps[:, 0] * 1_000_000_000 + stamps[:, 1])


def test_pose_stamped_in_a_ros1_bag_and_through_the_cli(tmp_path):
    spec = flight_spec("pose_stamped")
    synth.write_flight_log(tmp_path / "flight.mcap", spec)
    write_bag(tmp_path / "flight.bag", spec, "ros1")
    assert report(tmp_path / "flight.bag") == report(tmp_path / "flight.mcap")
    r = run_cli("analyze", tmp_path / "flight.bag", "--limits", *LIMITS, "--json")
    assert r.returncode == 0, r.stderr
    assert '"uav1": "/uav1/odometry"' in r.stdout


def _partial_or_clean_failure(path, full: dict) -> dict | None:
    """A truncated log: a report that says it is damaged and holds less than the whole, or a clean error."""
    try:
        got = analyze(path, limits=LIMITS).to_dict()
    except DualcarryError as err:
        assert "\n" not in str(err)
        return None
    damage = got["damage"]
    assert damage["truncated"] and damage["warnings"], damage
    assert damage["messages_read"] <= full["damage"]["messages_read"]
    assert got["duration"] <= full["duration"] + 1e-9
    return got


@pytest.mark.parametrize("storage", ["ros1", "ros1-lz4", "sqlite3"])
def test_truncated_at_20_offsets_gives_partial_reports_and_no_crash(tmp_path, storage):
    spec = flight_spec()
    kind, _, compression = storage.partition("-")
    source = write_bag(tmp_path / ("f.bag" if kind == "ros1" else "f"), spec, kind, compression or "none")
    original = source if kind == "ros1" else source / "f.db3"
    full = report(source)
    data = original.read_bytes()
    partial = []
    for k in range(1, 21):
        cut = tmp_path / f"cut{k}{original.suffix}"
        cut.write_bytes(data[: len(data) * k // 21])
        got = _partial_or_clean_failure(cut, full)
        if got is not None:
            partial.append(got["damage"]["messages_read"])
    # the cuts lose the end and keep the start: the reports hold more the later the cut
    assert len(partial) >= 18, partial
    assert partial == sorted(partial) and partial[-1] > 0.85 * full["damage"]["messages_read"]


def _ros1_chunk_positions(path: Path) -> list[int]:
    from rosbags.rosbag1 import Reader

    with Reader(path) as r:
        return sorted(c.pos for c in r.chunk_infos)


def test_broken_chunk_and_broken_index_of_a_ros1_bag(tmp_path):
    spec = flight_spec()
    bag = write_bag(tmp_path / "f.bag", spec, "ros1", "lz4")
    full = report(bag)
    total = full["damage"]["messages_read"]
    data = bytearray(bag.read_bytes())
    # a broken chunk: garbage in the middle of the fourth chunk's compressed data; with the index its loss is known
    pos = _ros1_chunk_positions(bag)[3]
    broken = bytearray(data)
    broken[pos + 200 : pos + 260] = bytes(range(60))
    (tmp_path / "chunk.bag").write_bytes(broken)
    got = analyze(tmp_path / "chunk.bag", limits=LIMITS).to_dict()["damage"]
    assert got["chunks_lost"] == 1 and not got["truncated"]
    assert got["messages_lost"] > 0 and got["messages_read"] + got["messages_lost"] == total
    assert any("cannot be decompressed" in w for w in got["warnings"])
    # a broken index (the bag header's index position points past the end): rosbags refuses the bag, the chunks
    # are walked one by one and every message is still there
    hlen = struct.unpack_from("<I", data, 13)[0]
    header = bytes(data[17 : 17 + hlen])
    at = header.index(b"index_pos=") + len(b"index_pos=")
    broken = bytearray(data)
    struct.pack_into("<Q", broken, 17 + at, len(data) * 3)
    (tmp_path / "index.bag").write_bytes(broken)
    got = analyze(tmp_path / "index.bag", limits=LIMITS).to_dict()
    assert got["damage"]["messages_read"] == total
    assert any("index cannot be read" in w for w in got["damage"]["warnings"])
    assert got["distance"] == full["distance"]


def test_converted_logs_are_rosbag2_mcap_that_ros2_decoders_read(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    spec = flight_spec()
    write_bag(tmp_path / "f.bag", spec, "ros1", "bz2")
    write_bag(tmp_path / "f2", spec, "sqlite3")
    for source, out, gripper in (
        (tmp_path / "f.bag", tmp_path / "a.mcap", "mrs_msgs/msg/GripperDiagnostics"),  # the ROS 1 name, ROS 2 form
        (tmp_path / "f2", tmp_path / "b.mcap", "mrs_modules_msgs/msg/GripperDiagnostics"),
    ):
        r = run_cli("convert", source, "-o", out)
        assert r.returncode == 0, r.stderr
        assert f"{len(spec.tracks[0].t) * 2 + len(spec.grippers[0].t)} messages on 3 topics" in r.stdout
        with open(out, "rb") as handle:
            reader = make_reader(handle, decoder_factories=[DecoderFactory()])
            assert reader.get_header().profile == "ros2"
            schemas = {s.name: s.encoding for s in reader.get_summary().schemas.values()}
            assert schemas == {"nav_msgs/msg/Odometry": "ros2msg", gripper: "ros2msg"}
            xs = [
                m.pose.pose.position.x for _, c, _, m in reader.iter_decoded_messages() if c.topic == "/uav2/odometry"
            ]
        assert np.array_equal(xs, spec.tracks[1].xyz[:, 0])
        assert report(out) == report(tmp_path / "f.bag")


def test_bad_bags_are_one_line_errors(tmp_path):
    (tmp_path / "old.bag").write_bytes(b"#ROSBAG V1.2\n" + bytes(100))
    assert_one_line_error(run_cli("analyze", tmp_path / "old.bag"), 2, "old.bag", "not a readable ROS 1 bag")
    (tmp_path / "empty").mkdir()
    assert_one_line_error(run_cli("analyze", tmp_path / "empty"), 2, "empty", "not a rosbag2 folder")
    (tmp_path / "x.db3").write_bytes(b"SQLite format 3\x00" + bytes(4000))
    assert_one_line_error(run_cli("analyze", tmp_path / "x.db3"), 2, "x.db3", "not a readable rosbag2 SQLite")
    assert_one_line_error(run_cli("convert", tmp_path / "old.bag", "-o", tmp_path / "o.mcap"), 2, "old.bag")
    assert not (tmp_path / "o.mcap").exists()


def _split(spec: synth.LogSpec, t_cut: float) -> tuple[synth.LogSpec, synth.LogSpec]:
    def part(keep):
        tracks = [
            synth.Track(t.topic, t.t[keep(t.t)], t.xyz[keep(t.t)], t.frame_id, t.child_frame_id) for t in spec.tracks
        ]
        grippers = [
            synth.GripperStates(
                g.topic,
                g.t[keep(g.t)],
                g.gripper_on[keep(g.t)],
                g.gripping[keep(g.t)],
                g.hall1[keep(g.t)],
                g.hall2[keep(g.t)],
            )
            for g in spec.grippers
        ]
        return synth.LogSpec(tracks, grippers, chunk_size=spec.chunk_size)

    return part(lambda t: t < t_cut), part(lambda t: t >= t_cut)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_split_rosbag2_folder_without_metadata_is_read_file_by_file(tmp_path, storage):
    spec = flight_spec()
    synth.write_flight_log(tmp_path / "whole.mcap", spec)
    folder = tmp_path / "split"
    folder.mkdir()
    for k, part in enumerate(_split(spec, 9.0)):
        written = write_bag(tmp_path / f"part{k}", part, storage)
        (written / f"part{k}.{'db3' if storage == 'sqlite3' else 'mcap'}").rename(folder / f"split_{k}.{written.name}")
    for f in folder.iterdir():
        f.rename(f.with_name(f.name.split(".")[0] + (".db3" if storage == "sqlite3" else ".mcap")))
    got, want = report(folder), report(tmp_path / "whole.mcap")
    assert any("rosbags cannot open the folder" in w for w in got["damage"].pop("warnings"))
    want["damage"].pop("warnings")
    assert got == want
