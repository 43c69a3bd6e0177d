"""Flight-log analysis on logs written here with known ground truth: statistics, gaps, plan comparison,
gripper events, topic discovery, time rules and the CLI."""

import json

import numpy as np
import pytest
from conftest import MAPS, assert_one_line_error, run_cli

from dualcarry import PlanParams
from dualcarry.analysis import analyze, read_log, synth
from dualcarry.errors import InputError, JobFailed
from dualcarry.planfile import PlanDocument, Trajectory, save_plan


def _log(path, tracks, grippers=(), **kw):
    return synth.write_flight_log(path, synth.LogSpec(list(tracks), list(grippers), **kw))


def _pair(tmp_path, wobble=0.8, **kw):
    t, u1, u2 = synth.pair_flight(duration=20.0, rate=50.0, ideal=2.6, wobble=wobble)
    path = _log(tmp_path / "f.mcap", [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t, u2)], **kw)
    return path, t, u1, u2


def _truth(u1, u2, ideal, lo, hi):
    d = np.hypot(u2[:, 0] - u1[:, 0], u2[:, 1] - u1[:, 1])
    return {
        "mean": d.mean(),
        "rms_deviation": np.sqrt(np.mean((d - ideal) ** 2)),
        "min": d.min(),
        "max": d.max(),
        "within_limits": np.mean((d >= lo) & (d <= hi)),
    }


@pytest.mark.parametrize(
    "encoding,pose_type", [("ros2", "odometry"), ("ros2", "pose_stamped"), ("ros1", "odometry"), ("json", "odometry")]
)
def test_distance_statistics_equal_direct_computation(tmp_path, encoding, pose_type):
    path, t, u1, u2 = _pair(tmp_path, encoding=encoding, pose_type=pose_type)
    a = analyze(path, limits=(2.0, 3.2))
    truth = _truth(u1, u2, 2.6, 2.0, 3.2)
    got = a.to_dict()["distance"]
    for key, want in truth.items():
        assert got[key] == pytest.approx(want, rel=1e-9, abs=1e-12), key
    assert 0.2 < got["within_limits"] < 0.95  # the wobble leaves the limits part of the time
    assert a.to_dict()["duration"] == pytest.approx(t[-1])
    assert a.aligned.gaps == []


def test_gap_is_reported_and_not_bridged(tmp_path):
    t, u1, u2 = synth.pair_flight(duration=20.0, rate=50.0, wobble=0.8)
    keep = (t < 8.0) | (t > 10.0)
    path = _log(
        tmp_path / "g.mcap", [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t[keep], u2[keep])]
    )
    a = analyze(path, limits=(2.0, 3.2))
    gaps = a.to_dict()["gaps"]
    assert len(gaps) == 1 and gaps[0]["topic"] == "/uav2/odometry"
    assert gaps[0]["start"] == pytest.approx(t[keep][t[keep] < 8].max())
    assert gaps[0]["end"] == pytest.approx(t[keep][t[keep] > 10].min())
    # statistics over the samples outside the gap only
    outside = keep
    truth = _truth(u1[outside], u2[outside], 2.6, 2.0, 3.2)
    got = a.to_dict()["distance"]
    for key, want in truth.items():
        assert got[key] == pytest.approx(want, rel=1e-9), key
    assert not a.aligned.valid[(a.aligned.t > 8.01) & (a.aligned.t < 9.99)].any()


def _plan(tmp_path, T=20.0, dt=0.2, speed=0.5, map_file=""):
    t = np.round(np.arange(0.0, T + dt / 2, dt), 9)
    uav1 = np.column_stack([speed * t, np.zeros_like(t), np.full_like(t, 2.0), np.zeros_like(t)])
    uav2 = uav1 + [0.0, 2.6, 0.0, 0.0]
    doc = PlanDocument(
        map_name="test",
        map_sha256="0" * 64,
        map_file=map_file,
        algorithm="trrt-path",
        guide=None,
        seed=1,
        parameters=PlanParams(),
        success=True,
        reason="",
        stats={},
        path=uav1[:, [0, 1, 0, 1]],
        trajectory=Trajectory(dt=dt, t=t, uav1=uav1, uav2=uav2),
    )
    return save_plan(doc, tmp_path / "p.plan.json"), doc


def _flown(doc, offset, lag2, err1, rate=50.0, duration=26.0):
    tr = doc.trajectory
    t = np.arange(0.0, duration, 1.0 / rate)

    def at(path, tau):
        tau = np.clip(tau, tr.t[0], tr.t[-1])
        return np.column_stack([np.interp(tau, tr.t, path[:, k]) for k in range(3)])

    u1 = at(tr.uav1, t - offset) + [0.0, err1, 0.0]
    u2 = at(tr.uav2, t - offset - lag2)
    return t, u1, u2


def test_tracking_and_sync_lag_against_a_plan(tmp_path):
    plan_path, doc = _plan(tmp_path)
    t, u1, u2 = _flown(doc, offset=3.0, lag2=0.5, err1=0.1)
    path = _log(tmp_path / "f.mcap", [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t, u2)])
    a = analyze(path, plan=plan_path, plan_offset=3.0, limits=(2.0, 3.2))
    r = a.to_dict()
    assert r["tracking"]["uav1"]["rms"] == pytest.approx(0.1, abs=1e-9)
    assert r["tracking"]["uav1"]["max"] == pytest.approx(0.1, abs=1e-9)
    tau = a.aligned.t - 3.0
    win = (tau >= 0) & (tau <= 20)
    e2 = np.abs(0.5 * tau[win] - 0.5 * np.clip(tau[win] - 0.5, 0, 20))
    assert r["tracking"]["uav2"]["rms"] == pytest.approx(np.sqrt(np.mean(e2**2)), rel=1e-6)
    assert r["tracking"]["uav2"]["max"] == pytest.approx(0.25, abs=1e-6)
    assert r["sync_lag"]["max"] == pytest.approx(0.5, abs=1e-6)
    assert 0.45 < r["sync_lag"]["mean_signed"] <= 0.5 + 1e-9  # UAV1 ahead
    assert r["plan"]["offset_source"] == "given"


def test_plan_offset_is_fitted(tmp_path):
    plan_path, doc = _plan(tmp_path)
    t, u1, u2 = _flown(doc, offset=3.3, lag2=0.0, err1=0.0)
    path = _log(tmp_path / "f.mcap", [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t, u2)])
    r = analyze(path, plan=plan_path).to_dict()
    assert r["plan"]["offset"] == pytest.approx(3.3, abs=2e-3)
    assert r["tracking"]["uav1"]["max"] < 2e-3
    assert r["sync_lag"]["max"] < 5e-3
    assert r["plan"]["distance_vs_planned"]["max"] < 1e-6


def test_gripper_events_and_carrying_phase(tmp_path):
    t, u1, u2 = synth.pair_flight(duration=20.0, rate=50.0)
    k = np.arange(200)
    tg = k * 0.1 + 0.005  # between pose samples: no ties at the phase boundaries
    g1 = synth.GripperStates("/uav1/gripper/status", tg, k >= 20, (k >= 50) & (k < 150))
    g2 = synth.GripperStates("/uav2/mrs_gripper/gripper_diagnostics", tg, k >= 20, (k >= 60) & (k < 140))
    for enc in ("ros2", "ros1", "json"):
        path = _log(
            tmp_path / f"{enc}.mcap",
            [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t, u2)],
            [g1, g2],
            encoding=enc,
        )
        r = analyze(path, limits=(2.0, 3.2)).to_dict()
        assert r["topics"]["gripper"] == ["/uav1/gripper/status", "/uav2/mrs_gripper/gripper_diagnostics"]
        got = [
            (round(e["t"], 6), e["topic"], e["event"])
            for e in r["gripper_events"]
            if e["event"] in ("attach", "detach")
        ]
        assert got == [
            (5.005, g1.topic, "attach"),
            (6.005, g2.topic, "attach"),
            (14.005, g2.topic, "detach"),
            (15.005, g1.topic, "detach"),
        ], enc
        assert [(round(c["start"], 6), round(c["end"], 6)) for c in r["carrying"]] == [(6.005, 14.005)]
        on = [e for e in r["gripper_events"] if e["event"] == "on"]
        assert len(on) == 2 and all(e["t"] == pytest.approx(2.005) for e in on)
        sel = (t >= 6.005) & (t <= 14.005)
        d = np.hypot(u2[sel, 0] - u1[sel, 0], u2[sel, 1] - u1[sel, 1])
        assert r["distance_carrying"]["mean"] == pytest.approx(d.mean(), rel=1e-9)


def test_time_rules_header_stamp_zero_stamp_and_log_time(tmp_path):
    t, u1, u2 = synth.pair_flight(duration=5.0, rate=20.0)
    path = _log(
        tmp_path / "f.mcap",
        [
            synth.Track("/uav1/odometry", t, u1, stamp_offset=0.25),
            synth.Track("/uav2/odometry", t, u2, zero_stamps=True),
        ],
    )
    log = read_log(path)
    want_log = synth.EPOCH_NS + np.round(t * 1e9).astype(np.int64)
    assert np.array_equal(log.uav1.t_ns, want_log + 250_000_000)
    assert np.array_equal(log.uav2.t_ns, want_log)  # zero stamp: log time
    assert log.uav1.from_header == len(t) and log.uav2.from_header == 0
    log = read_log(path, time="log")
    assert np.array_equal(log.uav1.t_ns, want_log)


@pytest.mark.parametrize(
    "names,want",
    [
        (["/uav1/estimation_manager/odom_main", "/uav2/estimation_manager/odom_main"], None),
        (
            ["/uav5/odometry/odom_main", "/uav3/odometry/odom_main"],
            ["/uav3/odometry/odom_main", "/uav5/odometry/odom_main"],
        ),
        (
            [
                "/uav1/odometry",
                "/uav2/odometry",
                "/uav1/estimation_manager/odom_main",
                "/uav2/estimation_manager/odom_main",
            ],
            ["/uav1/odometry", "/uav2/odometry"],
        ),
        (["/a/pose", "/b/pose"], None),
    ],
)
def test_topics_found_by_type_then_name(tmp_path, names, want):
    t, u1, u2 = synth.pair_flight(duration=2.0, rate=20.0)
    tracks = [synth.Track(n, t, u1 if i % 2 == 0 else u2) for i, n in enumerate(names)]
    log = read_log(_log(tmp_path / "f.mcap", tracks))
    assert [log.uav1.topic, log.uav2.topic] == (want or names[:2])


def test_more_than_two_candidates_need_a_choice(tmp_path):
    t, u1, u2 = synth.pair_flight(duration=2.0, rate=20.0)
    path = _log(tmp_path / "f.mcap", [synth.Track(n, t, u) for n, u in (("/a", u1), ("/b", u2), ("/c", u1))])
    with pytest.raises(InputError, match="/a, /b, /c"):
        read_log(path)
    log = read_log(path, uav1_topic="/c", uav2_topic="/b")
    assert (log.uav1.topic, log.uav2.topic) == ("/c", "/b")
    err = assert_one_line_error(run_cli("analyze", path), 2, "--uav1-topic")
    assert "/a, /b, /c" in err
    with pytest.raises(JobFailed, match="not in the log"):
        read_log(path, uav1_topic="/nope", uav2_topic="/b")


def test_cli_outputs_json_csv_plot(tmp_path):
    path, t, u1, u2 = _pair(tmp_path)
    tg = np.arange(0.0, 20.0, 0.5)
    _log(
        path,
        [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t, u2)],
        [synth.GripperStates("/gripper/status", tg, tg > 1, (tg > 3) & (tg < 12))],
        encoding="json",
    )
    out_json, out_csv, out_png = tmp_path / "r.json", tmp_path / "s.csv", tmp_path / "d.png"
    res = run_cli("analyze", path, "--map", "forest", "-o", out_json, "--csv", out_csv, "--plot", out_png)
    assert res.returncode == 0, res.stderr
    assert "distance  mean" in res.stdout and "attach" in res.stdout
    r = json.loads(out_json.read_text())
    for key in ("duration", "topics", "distance", "gripper_events", "damage"):
        assert key in r
    assert set(r["distance"]) >= {"mean", "rms_deviation", "min", "max", "within_limits"}
    assert set(r["damage"]) >= {"truncated", "messages_read", "warnings"}
    assert r["limits"]["ideal_distance"] == 3.0 and r["limits"]["min_distance"] == 2.2  # forest.yaml's formation
    assert "tracking" not in r and "sync_lag" not in r
    truth = _truth(u1, u2, 3.0, 2.2, 3.4)
    assert r["distance"]["within_limits"] == pytest.approx(truth["within_limits"], rel=1e-9)
    lines = out_csv.read_text().splitlines()
    assert lines[0].startswith("t,uav1_x,uav1_y,uav1_z,uav2_x,uav2_y,uav2_z,distance,valid")
    assert len(lines) == 1 + len(t)
    rows = np.loadtxt(out_csv, delimiter=",", skiprows=1)
    # every dualcarry CSV: lengths to 1 µm, times to 1 µs here, flags as integers
    assert np.allclose(rows[:, 7], np.hypot(u2[:, 0] - u1[:, 0], u2[:, 1] - u1[:, 1]), rtol=0, atol=5e-7)
    assert np.allclose(rows[:, 1:4], u1, rtol=0, atol=5e-7) and np.all(rows[:, 8] == 1)
    first = lines[1].split(",")
    assert first[0] == "0.000000" and first[-2:] == ["1", "0"] and all(len(f.split(".")[1]) == 6 for f in first[1:8])
    import matplotlib.image

    with_map = matplotlib.image.imread(out_png)
    assert run_cli("analyze", path, "--plot", out_png, "-q").returncode == 0
    without_map = matplotlib.image.imread(out_png)
    assert with_map.shape[1] > 1.3 * without_map.shape[1]  # the XY panel beside the distance plot
    assert without_map.std() > 0.05  # something is drawn
    res = run_cli("analyze", path, "--limits", "2", "3", "--json", "-q")
    assert res.returncode == 0 and json.loads(res.stdout)["limits"]["source"] == "--limits"


def test_plan_with_its_map_gives_the_limits(tmp_path):
    plan_path, doc = _plan(tmp_path, map_file=str(MAPS / "forest.yaml"))
    t, u1, u2 = _flown(doc, offset=1.0, lag2=0.0, err1=0.0)
    path = _log(tmp_path / "f.mcap", [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t, u2)])
    res = run_cli("analyze", path, "--plan", plan_path, "-o", tmp_path / "r.json", "--plot", tmp_path / "p.png")
    assert res.returncode == 0, res.stderr
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["limits"]["max_distance"] == 3.4 and set(r["tracking"]) == {"uav1", "uav2"}
    assert set(r["sync_lag"]) >= {"mean", "max"}


def test_a_plan_whose_map_is_broken_now_says_so_where_the_limits_are_shown(tmp_path):
    from dualcarry.analysis import resolve_limits

    broken = tmp_path / "edited.yaml"
    broken.write_text((MAPS / "forest.yaml").read_text().replace("uav_radius: 0.5", "uav_radius: big"))
    plan_path, doc = _plan(tmp_path, map_file=str(broken))
    lim, m = resolve_limits(plan_doc=doc, plan_path=plan_path)
    assert m is None and lim.min is None
    assert lim.source.startswith(f"none: the plan's map {broken} cannot be read: ") and "uav_radius" in lim.source


def test_cli_bad_input(tmp_path):
    path, *_ = _pair(tmp_path)
    assert_one_line_error(run_cli("analyze", tmp_path / "missing.mcap"), 2, "missing.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is not an mcap file at all")
    assert_one_line_error(run_cli("analyze", junk), 2, "not an MCAP file")
    assert_one_line_error(run_cli("analyze", path, "--limits", "3", "2"), 2, "--limits")
    assert_one_line_error(run_cli("analyze", path, "--max-gap", "0"), 2, "--max-gap")
    assert_one_line_error(run_cli("analyze", path, "--uav1-topic", "/x"), 1, "/x", "/uav1/odometry")
    assert_one_line_error(run_cli("analyze", path, "--map", tmp_path / "nomap.yaml"), 2)
    assert_one_line_error(run_cli("analyze", path, "--plan", junk), 2, "junk.mcap")
    res = run_cli("analyze", path, "--time", "wall")  # click's own usage error
    assert res.returncode == 2 and "--time" in res.stderr and "Traceback" not in res.stderr


def test_no_pose_topics_gives_the_gripper_report_and_a_flight_option_exits_1_listing_topics(tmp_path):
    """Issue #25: gripper status and no poses is the gripper's report (tests/test_gripper_cli.py has a real
    recording); asked for a flight (--limits, --plan, ...) it is still the one-line exit 1 naming the topics."""
    tg = np.arange(0.0, 2.0, 0.5)
    path = _log(tmp_path / "g.mcap", [], [synth.GripperStates("/gripper/status", tg, tg > 0, tg > 1)])
    r = run_cli("analyze", path, "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["kind"] == "gripper", r.stderr
    assert_one_line_error(run_cli("analyze", path, "--limits", "2", "3"), 1, "/gripper/status")


def test_reads_the_gripper_monitor_recording(tmp_path):
    from dualcarry.analysis import scan_log
    from dualcarry.gripper.record import recording

    path = tmp_path / "monitor.mcap"
    with recording(path) as rec:
        for i in range(20):
            rec.write(
                {"gripper_on": i >= 2, "gripping_object": 5 <= i < 15, "hall1": 100 + i, "hall2": 200 - i},
                log_time_ns=synth.EPOCH_NS + i * 100_000_000,
            )
    scan = scan_log(path)
    (g,) = scan.grippers.values()
    assert g.topic == "/gripper/status"
    assert g.gripping.tolist() == [5 <= i < 15 for i in range(20)]
    assert g.hall1.tolist() == [100 + i for i in range(20)]
    assert np.array_equal(g.t_ns, synth.EPOCH_NS + np.arange(20) * 100_000_000)
