"""Reading flight logs: the fast path against the reference decoders on every message, an independent writer
(rosbags), damaged logs (truncated at many offsets, a corrupted chunk) and the real files in tests/data/mcap/."""

import os
import shutil

import numpy as np
import pytest
from conftest import DATA, assert_one_line_error, run_cli

from dualcarry.analysis import analyze, read_log, scan_log, synth
from dualcarry.errors import InputError, JobFailed


def _reference(path):
    """Every pose message decoded by mcap-ros2-support / mcap-ros1-support: {topic: (stamp_ns, xyz)}."""
    from mcap.reader import make_reader
    from mcap_ros1.decoder import DecoderFactory as Ros1
    from mcap_ros2.decoder import DecoderFactory as Ros2

    out = {}
    with open(path, "rb") as f:
        for _s, channel, _m, msg in make_reader(f, decoder_factories=[Ros2(), Ros1()]).iter_decoded_messages(
            log_time_order=False
        ):
            if not hasattr(msg, "pose"):
                continue
            pose = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
            st = msg.header.stamp
            ns = getattr(st, "sec", getattr(st, "secs", 0)) * 10**9 + getattr(st, "nanosec", getattr(st, "nsecs", 0))
            out.setdefault(channel.topic, []).append((ns, pose.position.x, pose.position.y, pose.position.z))
    return out


def _assert_fast_path_agrees(path, expect_topics):
    ref = _reference(path)
    scan = scan_log(path, time="header")
    assert sorted(tr.topic for tr in scan.poses.values()) == sorted(expect_topics)
    for tr in scan.poses.values():
        want = np.array(ref[tr.topic], dtype=object)
        assert len(tr) == len(want)
        # every message, field for field, bit for bit (the reference's stamps are never zero here)
        assert np.array_equal(tr.t_ns, np.array([w[0] for w in want], dtype=np.int64))
        assert np.array_equal(tr.xyz, np.array([w[1:] for w in want], dtype=np.float64))


@pytest.mark.parametrize("encoding", ["ros2", "ros1"])
@pytest.mark.parametrize("pose_type", ["odometry", "pose_stamped"])
def test_fast_path_agrees_with_reference_decoder_on_every_message(tmp_path, encoding, pose_type):
    rng = np.random.default_rng(7)
    tracks = []
    for n in range(10):  # frame_id lengths 0..9 move the position against the 8-byte CDR alignment
        t = np.sort(rng.uniform(0, 5, 40))
        xyz = rng.normal(0, 1e3, (40, 3)) * rng.choice([1e-9, 1.0, 1e6], (40, 3))
        tracks.append(
            synth.Track(f"/t{n}", t, xyz, frame_id="f" * n, child_frame_id="c" * (9 - n), stamp_offset=-1e6 * n)
        )
    for compression in ("zstd", "lz4", "none"):
        path = synth.write_flight_log(
            tmp_path / f"{compression}.mcap",
            synth.LogSpec(tracks, encoding=encoding, pose_type=pose_type, compression=compression, chunk_size=4096),
        )
        _assert_fast_path_agrees(path, [tr.topic for tr in tracks])
    unchunked = _rewrite(path, tmp_path / "unchunked.mcap", use_chunking=False)
    _assert_fast_path_agrees(unchunked, [tr.topic for tr in tracks])


def _rewrite(src, dst, **writer_options):
    """Copies every message of ``src`` into a new file written with other `mcap.writer.Writer` options."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    with open(src, "rb") as f, open(dst, "wb") as g:
        w = Writer(g, **writer_options)
        w.start()
        ids = {}
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.id not in ids:
                sid = w.register_schema(schema.name, schema.encoding, schema.data)
                ids[channel.id] = w.register_channel(channel.topic, channel.message_encoding, sid)
            w.add_message(ids[channel.id], message.log_time, message.data, message.publish_time)
        w.finish()
    return dst


def test_unchunked_log_cut_short(tmp_path):
    path, t, u1, u2 = _flight(tmp_path)
    plain = _rewrite(path, tmp_path / "plain.mcap", use_chunking=False)
    assert scan_log(plain).damage.warnings == []
    data = plain.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    scan = scan_log(cut)
    assert scan.damage.truncated
    n = 0
    for tr, truth in zip(sorted(scan.poses.values(), key=lambda tr: tr.topic), (u1, u2)):
        assert np.array_equal(tr.xyz, truth[: len(tr)])
        n += len(tr)
    assert abs(n - len(t)) <= 2  # half the file: half the messages, up to the one the cut went through


def _rosbags_bag(tmp_path, n=300, zstd=False):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    rng = np.random.default_rng(3)
    truth = {}
    bag = tmp_path / "bag"
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    if zstd:  # zstd chunks written by rosbags' own MCAP writer
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    conns = {
        "/uav1/odometry": writer.add_connection("/uav1/odometry", "nav_msgs/msg/Odometry", typestore=ts),
        "/uav2/odometry": writer.add_connection("/uav2/odometry", "geometry_msgs/msg/PoseStamped", typestore=ts),
    }
    zero3 = dict(x=0.0, y=0.0, z=0.0)
    for i in range(n):
        for topic, conn in conns.items():
            x, y, z = (float(v) for v in rng.normal(0, 10, 3))
            sec, nsec = 1_700_000_000 + i // 10, (i % 10) * 100_000_000 + 17
            header = T["std_msgs/msg/Header"](
                stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec),
                frame_id=f"{topic[1:5]}/gps_origin"[: 3 + i % 7],
            )
            pose = T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=x, y=y, z=z),
                orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            )
            if conn.msgtype == "nav_msgs/msg/Odometry":
                twist = T["geometry_msgs/msg/Twist"](
                    linear=T["geometry_msgs/msg/Vector3"](**zero3), angular=T["geometry_msgs/msg/Vector3"](**zero3)
                )
                msg = T["nav_msgs/msg/Odometry"](
                    header=header,
                    child_frame_id="fcu"[: i % 4],
                    pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
                    twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)),
                )
            else:
                msg = T["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)
            writer.write(conn, sec * 10**9 + nsec + 5_000, ts.serialize_cdr(msg, conn.msgtype))
            truth.setdefault(topic, []).append((sec * 10**9 + nsec, x, y, z))
    writer.close()
    return next(bag.glob("*.mcap")), truth


@pytest.mark.parametrize("zstd", [False, True])
def test_rosbags_written_bag_is_read_exactly(tmp_path, zstd):
    path, truth = _rosbags_bag(tmp_path, zstd=zstd)
    _assert_fast_path_agrees(path, list(truth))
    log = read_log(path)
    for tr in (log.uav1, log.uav2):
        want = truth[tr.topic]
        assert np.array_equal(tr.t_ns, np.array([w[0] for w in want], dtype=np.int64))
        assert np.array_equal(tr.xyz, np.array([w[1:] for w in want]))


def _flight(tmp_path, chunk_size=8192, compression="zstd"):
    t, u1, u2 = synth.pair_flight(duration=30.0, rate=50.0)
    path = synth.write_flight_log(
        tmp_path / f"f_{compression}.mcap",
        synth.LogSpec(
            [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t, u2)],
            compression=compression,
            chunk_size=chunk_size,
        ),
    )
    return path, t, u1, u2


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_truncated_logs_are_read_up_to_the_cut(tmp_path, compression):
    from mcap.reader import make_reader

    path, t, u1, u2 = _flight(tmp_path, compression=compression)
    with open(path, "rb") as f:
        last = make_reader(f).get_summary().chunk_indexes[-1]
    data_end = last.chunk_start_offset + last.chunk_length  # the cuts fall among the chunks
    data = path.read_bytes()
    counts = []
    for frac in (0.12, 0.31, 0.5, 0.637, 0.77, 0.9, 0.995):
        cut = tmp_path / "cut.mcap"
        cut.write_bytes(data[: int(data_end * frac)])
        scan = scan_log(cut)
        dmg = scan.damage
        assert dmg.truncated and dmg.warnings, frac
        n = []
        for tr, truth in zip(sorted(scan.poses.values(), key=lambda tr: tr.topic), (u1, u2)):
            assert np.array_equal(tr.xyz, truth[: len(tr)]), frac  # a clean prefix, nothing invented
            n.append(len(tr))
        counts.append(sum(n))
        assert dmg.messages_read == sum(n)
        a = analyze(cut, limits=(2.0, 3.2))
        assert a.to_dict()["damage"]["truncated"] is True
    assert counts == sorted(counts) and counts[0] > 0 and counts[-1] < 2 * len(t)
    # a chunk cut in its middle: the whole records of its readable part are kept
    with open(path, "rb") as f:
        ci = make_reader(f).get_summary().chunk_indexes[10]
    cut.write_bytes(data[: ci.chunk_start_offset + ci.chunk_length // 2])
    scan = scan_log(cut)
    assert any("is cut by the end of the file" in w for w in scan.damage.warnings)
    before = 2 * int(np.sum(t * 1e9 + synth.EPOCH_NS < ci.message_start_time))
    got = sum(len(tr) for tr in scan.poses.values())
    if compression == "none":
        assert got > before  # some of the cut chunk's messages were recovered
    else:
        assert got >= before


def test_log_cut_in_its_summary_loses_no_message(tmp_path):
    from mcap.reader import make_reader

    path, t, u1, u2 = _flight(tmp_path)
    with open(path, "rb") as f:
        last = make_reader(f).get_summary().chunk_indexes[-1]
    data = path.read_bytes()
    # The premise: 30 bytes off the end cut the summary, after the last chunk.
    assert len(data) - 30 > last.chunk_start_offset + last.chunk_length
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[:-30])
    scan = scan_log(cut)
    assert scan.damage.truncated and sum(len(tr) for tr in scan.poses.values()) == 2 * len(t)
    assert scan.damage.messages_lost == 0 and scan.damage.bytes_lost == 0
    assert any("every message was before it" in w for w in scan.damage.warnings)
    # Every message as it was written: the same stamps and positions, not only as many.
    tracks = sorted(scan.poses.values(), key=lambda tr: tr.topic)
    assert [tr.topic for tr in tracks] == ["/uav1/odometry", "/uav2/odometry"]
    for tr, truth in zip(tracks, (u1, u2)):
        np.testing.assert_array_equal(tr.t_ns, np.round(t * 1e9).astype(np.int64) + synth.EPOCH_NS)
        np.testing.assert_array_equal(tr.xyz, truth)


def test_tiny_cuts(tmp_path):
    path, *_ = _flight(tmp_path)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[:5])
    with pytest.raises(InputError, match="not an MCAP"):
        scan_log(cut)
    cut.write_bytes(data[:40])
    with pytest.raises(JobFailed, match="no UAV pose topic"):
        read_log(cut)
    assert_one_line_error(run_cli("analyze", cut), 1, "no UAV pose topic")


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_corrupted_chunk_is_skipped_with_its_loss_reported(tmp_path, compression):
    from mcap.reader import make_reader

    path, t, u1, u2 = _flight(tmp_path, compression=compression)
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    ci = summary.chunk_indexes[len(summary.chunk_indexes) // 2]
    data = bytearray(path.read_bytes())
    mid = ci.chunk_start_offset + ci.chunk_length // 2
    data[mid : mid + 64] = bytes((b * 7 + 13) % 256 for b in range(64))
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    scan = scan_log(bad)
    dmg = scan.damage
    assert dmg.chunks_lost == 1 and not dmg.truncated
    assert any(f"chunk at byte {ci.chunk_start_offset}" in w for w in dmg.warnings)
    lost_t = ((ci.message_start_time - synth.EPOCH_NS) / 1e9, (ci.message_end_time - synth.EPOCH_NS) / 1e9)
    got = sum(len(tr) for tr in scan.poses.values())
    assert dmg.messages_lost == 2 * len(t) - got > 0
    want_ns = synth.EPOCH_NS + np.round(t * 1e9).astype(np.int64)
    for tr, truth in zip(sorted(scan.poses.values(), key=lambda tr: tr.topic), (u1, u2)):
        read = np.isin(want_ns, tr.t_ns)
        assert np.array_equal(tr.xyz, truth[read])  # what was read is exact
        missing = t[~read]  # and only the lost chunk's span is missing
        assert np.all((missing >= lost_t[0] - 1e-9) & (missing <= lost_t[1] + 1e-9))
    r = analyze(bad, limits=(2.0, 3.2)).to_dict()
    assert r["gaps"] and r["gaps"][0]["start"] <= lost_t[0] + 0.03 and r["gaps"][0]["end"] >= lost_t[1] - 0.03
    res = run_cli("analyze", bad, "--limits", "2", "3.2")
    assert res.returncode == 0 and "skipped" in res.stdout


def test_undecodable_pose_channel_is_skipped_with_a_warning(tmp_path):
    path, *_ = _flight(tmp_path)
    from mcap.reader import make_reader
    from mcap.writer import Writer

    out = tmp_path / "broken_schema.mcap"
    with open(path, "rb") as f, open(out, "wb") as g:
        reader = make_reader(f)
        w = Writer(g)
        w.start()
        ids = {}
        for schema, channel, message in reader.iter_messages():
            if channel.topic not in ids:
                text = schema.data if channel.topic == "/uav1/odometry" else b"this is --- not a schema"
                sid = w.register_schema(schema.name, schema.encoding, text)
                ids[channel.topic] = w.register_channel(channel.topic, channel.message_encoding, sid)
            w.add_message(ids[channel.topic], message.log_time, message.data, message.publish_time)
        w.finish()
    scan = scan_log(out)
    assert [tr.topic for tr in scan.poses.values()] == ["/uav1/odometry"]
    assert any("/uav2/odometry" in w and "schema cannot be decoded" in w for w in scan.damage.warnings)
    assert_one_line_error(run_cli("analyze", out), 1, "/uav2/odometry")


def test_every_shared_mcap_file_reads_without_a_crash(tmp_path):
    folder = DATA / "mcap"
    files = sorted(folder.glob("*.mcap"))
    assert len(files) == 5, files  # tests/data/README.md
    for path in files:
        scan = scan_log(path)
        assert scan.damage.messages_read > 0 and not scan.damage.truncated, path.name
        assert scan.damage.messages_read == scan.damage.messages_expected
        assert sum(c.messages for c in scan.channels.values()) == scan.damage.messages_read
        with pytest.raises(JobFailed, match="no UAV pose topic"):
            read_log(path)
    services = scan_log(folder / "rosbag2__topics_and_services.mcap")
    skipped = sorted(c.topic for c in services.channels.values() if c.role == "skipped")
    assert skipped == ["/add_two_ints/_service_event", "/add_two_ints2/_service_event"]
    assert sum("schema cannot be decoded" in w for w in services.damage.warnings) == 2
    # the CLI on a real file without poses: exit 1 and the topics it has
    local = tmp_path / "talker.mcap"
    shutil.copy(folder / "rosbag2__talker.mcap", local)
    assert_one_line_error(run_cli("analyze", local), 1, "/rosout", "/topic")
    # every shared file cut in half is read up to the cut without a crash
    for path in files:
        cut = tmp_path / "half.mcap"
        cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
        assert scan_log(cut).damage.truncated, path.name


def test_progress_is_reported_on_large_logs(tmp_path, monkeypatch):
    from dualcarry.analysis import mcapscan

    path, *_ = _flight(tmp_path)
    calls = []
    scan_log(path, progress=lambda done, total: calls.append((done, total)))
    assert calls == []  # a small log: no progress
    monkeypatch.setattr(mcapscan, "PROGRESS_MIN_BYTES", 0)
    monkeypatch.setattr(mcapscan, "PROGRESS_STEP", 4096)
    scan_log(path, progress=lambda done, total: calls.append((done, total)))
    size = path.stat().st_size
    assert len(calls) > 3 and calls[-1] == (size, size)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)


def test_cli_progress_bar_on_a_terminal(tmp_path):
    import pty
    import subprocess
    import sys

    path, *_ = _flight(tmp_path)
    master, slave = pty.openpty()
    env = dict(os.environ, DUALCARRY_PROGRESS_MIN_BYTES="0")
    proc = subprocess.run(
        [sys.executable, "-m", "dualcarry", "analyze", str(path), "-q"],
        stderr=slave,
        stdout=subprocess.PIPE,
        env=env,
        timeout=120,
    )
    os.close(slave)
    out = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        out += chunk
    os.close(master)
    assert proc.returncode == 0
    assert b"reading log" in out and b"100%" in out


def test_random_damage_never_crashes(tmp_path):
    from dualcarry.errors import DualcarryError

    path, *_ = _flight(tmp_path, chunk_size=2048)
    data = path.read_bytes()
    rng = np.random.default_rng(11)
    bad = tmp_path / "bad.mcap"
    for _ in range(40):
        mutated = bytearray(data)
        for pos in rng.integers(0, len(data), rng.integers(1, 6)):
            mutated[pos] = int(rng.integers(0, 256))
        if rng.random() < 0.3:
            mutated = mutated[: int(rng.integers(9, len(mutated)))]
        bad.write_bytes(bytes(mutated))
        try:
            analyze(bad, limits=(2.0, 3.2))
        except DualcarryError:
            pass  # a clean, reported failure (too little left, magic destroyed) is fine; anything else is not
