"""Every `dualcarry gripper` command against the emulated firmware on a real pty (no mocked serial port),
with its unsolicited 10 Hz frames on, in both dialects where they apply."""

import json
import os
import random
import signal
import subprocess
import sys
import threading
import time

import pytest
from click.testing import CliRunner

from dualcarry.cli import main
from dualcarry.gripper import Emulator, Thresholds, record
from dualcarry.gripper.image import to_intel_hex

FAST = ["--timeout", "0.05", "--retries", "3"]


def random_image(seed, size=1024):
    """Random bytes with valid thresholds at 0x0010, as a settings image has (flash refuses invalid ones)."""
    rng = random.Random(seed)
    image = bytearray(rng.randrange(256) for _ in range(size))
    image[0x10:0x16] = Thresholds(600, 850, 150).pack()
    return bytes(image)


@pytest.fixture(autouse=True)
def _env(monkeypatch, tmp_path):
    monkeypatch.delenv("DUALCARRY_PORT", raising=False)
    monkeypatch.setenv("DUALCARRY_GRIPPER_CONFIG", str(tmp_path / "gripper.json"))


@pytest.fixture
def emu():
    with Emulator("thesis", seed=1) as e:
        yield e
    assert not e._thread  # stopped: thread joined, pty closed


@pytest.fixture
def mrs_emu():
    with Emulator("mrs", seed=2) as e:
        yield e


def run(*args, ok=True):
    result = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    if ok:
        assert result.exit_code == 0, result.output
    return result


def js(*args):
    return json.loads(run(*args, "--json").stdout)


def test_status_on_off_joint_thresholds(emu):
    port = ["--port", emu.port, *FAST]
    s = js("gripper", "status", *port)
    assert s["gripper_on"] is False and s["holding"] is False and s["joint_locked"] is False
    assert s["thresholds"] == {"on": 600, "off": 850, "relative": 150}
    assert js("gripper", "on", *port)["gripper_on"] is True
    emu.set_object(True, False)  # under magnet 1 only: the relative rule sees it
    time.sleep(0.25)
    s = js("gripper", "status", *port)
    assert s["holding"] and s["magnet1"] and not s["magnet2"]
    assert s["hall1"] < s["hall2"]
    assert js("gripper", "joint", "lock", *port)["joint_locked"] is True
    assert js("gripper", "joint", "free", *port)["joint_locked"] is False
    out = run("gripper", "set-thresholds", "--on", 500, "--off", 900, "--relative", 120, *port).output
    assert "confirmed" in out
    assert js("gripper", "get-thresholds", *port) == {"on": 500, "off": 900, "relative": 120}
    # the thresholds live in EEPROM at 0x0010, big-endian u16
    assert js("gripper", "eeprom", "read", "0x10", "6", *port)["data"] == "01f403840078"
    assert bytes(emu.eeprom[0x10:0x16]) == bytes.fromhex("01f403840078")
    off = js("gripper", "off", *port)
    assert off["gripper_on"] is False and off["holding"] is False
    text = run("gripper", "status", *port).output
    assert "gripper   off" in text and "on=500 off=900 relative=120" in text


def test_set_thresholds_validation(emu):
    r = run("gripper", "set-thresholds", "--on", 900, "--off", 900, "--relative", 1, "--port", emu.port, ok=False)
    assert r.exit_code == 2 and "on < off" in r.output
    r = run("gripper", "set-thresholds", "--on", 1, "--off", 70000, "--relative", 1, "--port", emu.port, ok=False)
    assert r.exit_code == 2 and "u16" in r.output


def test_eeprom_read_write_and_dump(emu, tmp_path):
    port = ["--port", emu.port, *FAST]
    data = bytes(range(70))
    run("gripper", "eeprom", "write", "0x0200", data.hex(), *port)
    assert js("gripper", "eeprom", "read", "0x0200", "70", *port)["data"] == data.hex()
    out = run("gripper", "eeprom", "read", "0x0200", "4", *port).output
    assert out.strip() == "0200  00 01 02 03"
    run("gripper", "dump", tmp_path / "e.bin", *port)
    assert (tmp_path / "e.bin").read_bytes() == bytes(emu.eeprom)
    run("gripper", "dump", tmp_path / "e.hex", *port)
    assert (tmp_path / "e.hex").read_text() == to_intel_hex(bytes(emu.eeprom))
    r = run("gripper", "eeprom", "read", "0x03FF", "2", *port, ok=False)
    assert r.exit_code == 2 and "outside" in r.output
    r = run("gripper", "eeprom", "write", "0", "xyz", *port, ok=False)
    assert r.exit_code == 2 and "hexadecimal" in r.output


def test_flash_raw_and_hex_then_verify_only(emu, tmp_path):
    port = ["--port", emu.port, *FAST]
    image = random_image(7)
    (tmp_path / "img.bin").write_bytes(image)
    rep = js("gripper", "flash", tmp_path / "img.bin", *port)
    assert rep["ok"] and rep["verified"] == [["0x0000", "0x03FF"]] and rep["unverified"] == []
    assert bytes(emu.eeprom) == image
    part = bytes(range(40))
    (tmp_path / "part.hex").write_text(to_intel_hex(part, base=0x0300))
    out = run("gripper", "flash", tmp_path / "part.hex", *port).output
    assert "0x0300-0x0327" in out
    assert bytes(emu.eeprom[0x300:0x328]) == part
    assert js("gripper", "flash", tmp_path / "part.hex", "--verify-only", *port)["ok"]
    emu.eeprom[0x310] ^= 0xFF  # the EEPROM changed behind our back: verify-only must say where
    r = run("gripper", "flash", tmp_path / "part.hex", "--verify-only", *port, ok=False)
    assert r.exit_code == 1 and "0x0310-0x0310" in r.output
    (tmp_path / "big.bin").write_bytes(b"\0" * 1025)
    r = run("gripper", "flash", tmp_path / "big.bin", *port, ok=False)
    assert r.exit_code == 2 and "does not fit" in r.output


def test_flash_with_five_percent_faults_never_claims_a_mismatch(tmp_path):
    image = random_image(11)
    (tmp_path / "img.bin").write_bytes(image)
    with Emulator("thesis", faults=0.05, seed=5) as emu:
        port = ["--port", emu.port, "--timeout", "0.015", "--retries", "3"]
        r = run("gripper", "flash", tmp_path / "img.bin", *port, "--json", ok=False)
        rep = json.loads(r.stdout.splitlines()[0])
        emu.control("faults 0")
        run("gripper", "dump", tmp_path / "dump.bin", "--port", emu.port, *FAST)
    dumped = (tmp_path / "dump.bin").read_bytes()
    print("fault flash:", r.exit_code, rep["attempts"], rep["failed_attempts"], rep["unverified"])
    if r.exit_code == 0:
        assert rep["ok"] and dumped == image
    else:
        assert r.exit_code == 1 and rep["unverified"]
    # whatever the outcome: every range called verified really holds the image, and no mismatching byte is
    # outside the ranges called unverified
    for a, b in rep["verified"]:
        a, b = int(a, 16), int(b, 16)
        assert dumped[a : b + 1] == image[a : b + 1]
    bad = {i for i in range(1024) if dumped[i] != image[i]}
    unverified = {i for a, b in rep["unverified"] for i in range(int(a, 16), int(b, 16) + 1)}
    assert bad <= unverified
    assert rep["failed_attempts"] > 0  # the faults were really there


def test_worn_eeprom_cell_is_a_wrong_answer_not_a_success(emu, tmp_path):
    port = ["--port", emu.port, *FAST]
    emu.stuck = {0x0123}
    r = run("gripper", "eeprom", "write", "0x0120", "01020304", *port, ok=False)
    assert r.exit_code == 1 and "0x0123 reads back 0xFF after writing 0x04" in r.output
    image = bytes(range(256)) * 2
    (tmp_path / "img.bin").write_bytes(image)
    t0 = time.monotonic()
    r = run("gripper", "flash", tmp_path / "img.bin", *port, ok=False)
    assert r.exit_code == 1 and "NOT verified: 0x0123-0x0123" in r.output
    assert "verified by reading: 0x0000-0x0122, 0x0124-0x01FF" in r.output
    assert time.monotonic() - t0 < 10  # a wrong answer ends an attempt at once, no timeout to sit out


def test_port_vanishing_mid_flash(tmp_path):
    (tmp_path / "img.bin").write_bytes(bytes(1024))
    with Emulator("thesis", seed=3) as emu:
        emu.vanish_after = 10  # the adapter is unplugged after ten frames
        r = run("gripper", "flash", tmp_path / "img.bin", "--port", emu.port, *FAST, "--force", ok=False)
    assert r.exit_code == 1
    assert "vanish" in r.output or "unplugged" in r.output
    assert "NOT verified: 0x" in r.output
    assert "Traceback" not in r.output


def test_monitor_record_and_tune(emu, tmp_path):
    port = ["--port", emu.port, *FAST]
    run("gripper", "on", *port)
    emu.set_object(True, True)
    timer = threading.Timer(1.0, emu.set_object, (False, False))
    timer.start()
    log = tmp_path / "hall.mcap"
    try:
        r = run("gripper", "monitor", "--record", log, "--duration", "2.0", *port, "--json")
    finally:
        timer.cancel()
    lines = [json.loads(line) for line in r.stdout.splitlines()]
    assert 14 <= len(lines) <= 24  # 10 Hz
    assert any(x["gripping_object"] for x in lines) and not lines[-1]["gripping_object"]
    recs = record.read_status(log)
    assert len(recs) == len(lines) and {r.topic for r in recs} == {"/gripper/status"}
    from mcap.reader import make_reader

    with open(log, "rb") as fh:
        msgs = list(make_reader(fh).iter_messages())
    assert set(json.loads(msgs[0][2].data)) == {"gripper_on", "gripping_object", "hall1", "hall2"}
    assert msgs[0][1].message_encoding == "json"
    sug = json.loads(run("gripper", "tune", log, "--json").stdout)
    t = sug["thresholds"]
    # object: sum ~460, free ~1040; the suggestion must separate them with margin, and relative must sit
    # between the noise (~10) and the change an object makes (~290)
    assert 460 < t["on"] < t["off"] < 1040
    assert sug["margins"]["on"] > 50 and sug["margins"]["off"] > 50
    assert 20 < t["relative"] < 280
    text = run("gripper", "tune", log).output
    assert f"--on {t['on']} --off {t['off']} --relative {t['relative']}" in text
    run("gripper", "set-thresholds", "--on", t["on"], "--off", t["off"], "--relative", t["relative"], *port)
    emu.set_object(True, True)
    time.sleep(0.3)
    assert js("gripper", "status", *port)["holding"] is True


def test_tune_on_three_groups_of_hall_sums(emu, tmp_path):
    """Issue #25: the object under both magnets, then under magnet 1 only (a single-magnet attach), then taken
    away, recorded by `monitor --record` from the emulator: three groups of Hall sums (about 460, 750 and 1040).
    tune names the three, takes the highest as free and both lower ones as with the object; the thresholds it
    suggests hold the object under either magnet alone and let go without it."""
    port = ["--port", emu.port, *FAST]
    run("gripper", "on", *port)
    emu.set_object(True, True)
    timers = [threading.Timer(1.0, emu.set_object, (True, False)), threading.Timer(2.0, emu.set_object, (False, False))]
    for timer in timers:
        timer.start()
    log = tmp_path / "three.mcap"
    try:
        run("gripper", "monitor", "--record", log, "--duration", "3.0", *port, "--json")
    finally:
        for timer in timers:
            timer.cancel()
    sug = json.loads(run("gripper", "tune", log, "--json").stdout)
    groups = sug["groups"]
    assert len(groups) == 3 and sug["free_group"] == 2, groups
    for group, centre in zip(groups, (460, 750, 1040)):  # 2 x 230, 230 + 520, 2 x 520, noise of a few counts
        assert abs(group["median"] - centre) < 30 and group["samples"] >= 5, groups
    assert sug["samples"]["with_object"] == groups[0]["samples"] + groups[1]["samples"]
    t = sug["thresholds"]
    assert groups[1]["high"] < t["on"] < t["off"] < groups[2]["low"], (t, groups)
    text = run("gripper", "tune", log).output
    assert "3 groups of Hall sums" in text and "the highest as without the object, the 2 lower ones as with it" in text
    run("gripper", "set-thresholds", "--on", t["on"], "--off", t["off"], "--relative", t["relative"], *port)
    for under, holding in (((False, True), True), ((False, False), False), ((True, False), True)):
        emu.set_object(*under)
        time.sleep(0.3)
        assert js("gripper", "status", *port)["holding"] is holding, under


def test_analyze_a_gripper_only_recording(emu, tmp_path):
    """Issue #25: `analyze` on what `monitor --record` wrote (the emulator behind a real pty): the gripper's events
    and Hall statistics, no UAV section; --csv and --plot write the gripper's series."""
    from conftest import assert_one_line_error, run_cli

    port = ["--port", emu.port, *FAST]
    run("gripper", "on", *port)
    timers = [threading.Timer(0.7, emu.set_object, (True, True)), threading.Timer(1.5, emu.set_object, (False, False))]
    for timer in timers:
        timer.start()
    log = tmp_path / "hall.mcap"
    try:
        run("gripper", "monitor", "--record", log, "--duration", "2.4", *port, "--json")
    finally:
        for timer in timers:
            timer.cancel()
    samples = len(record.read_status(log))
    csv, png = tmp_path / "hall.csv", tmp_path / "hall.png"
    r = run_cli("analyze", log, "--json", "--csv", csv, "--plot", png)
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["topics"] == {"uav1": None, "uav2": None, "gripper": ["/gripper/status"]}
    assert not {"distance", "tracking", "sync_lag"} & set(report)
    assert [e["event"] for e in report["gripper_events"]] == ["attach", "detach"]
    attach, detach = (e["t"] for e in report["gripper_events"])
    assert 0.4 < attach < 1.1 and 1.2 < detach < 1.9, report["gripper_events"]
    hall = report["hall"]["/gripper/status"]
    assert hall["samples"] == samples and hall["gripper_on_share"] == 1.0
    assert abs(hall["on_holding"]["sum"]["median"] - 460) < 30 and abs(hall["on_free"]["sum"]["median"] - 1040) < 30
    assert hall["on_holding"]["sum"]["samples"] + hall["on_free"]["sum"]["samples"] == samples
    assert report["damage"]["warnings"] == []
    lines = csv.read_text().splitlines()
    assert lines[0] == "t,topic,gripper_on,gripping_object,hall1,hall2,sum" and len(lines) == samples + 1
    assert png.stat().st_size > 0 and "wrote" in r.stderr
    text = run_cli("analyze", log)
    assert text.returncode == 0 and "gripper status only (no UAV poses)" in text.stdout
    assert "distance" not in text.stdout and "events    2: attach" in text.stdout
    # a flight's options on it: no flight to analyse, the usual one-line error
    assert_one_line_error(run_cli("analyze", log, "--limits", "2", "3"), 1, "no UAV pose topic", "/gripper/status")


def test_tune_rejects_logs_without_both_states(tmp_path):
    log = tmp_path / "free.mcap"
    with record.recording(log) as rec:
        for i in range(30):
            rec.write({"gripper_on": True, "gripping_object": False, "hall1": 520 + i % 3, "hall2": 519})
    r = run("gripper", "tune", log, ok=False)
    assert r.exit_code == 1 and "one group" in r.output
    empty = tmp_path / "none.mcap"
    with record.recording(empty):
        pass
    r = run("gripper", "tune", empty, ok=False)
    assert r.exit_code == 1 and "no gripper status" in r.output
    # a recording cut short still gives what it holds, with a warning
    good = tmp_path / "two.mcap"
    with record.recording(good) as rec:
        for i in range(40):
            obj = i < 20
            rec.write(
                {
                    "gripper_on": True,
                    "gripping_object": obj,
                    "hall1": (230 if obj else 520) + i % 5,
                    "hall2": (230 if obj else 520) - i % 4,
                }
            )
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(good.read_bytes()[:-300])
    r = run("gripper", "tune", cut, ok=False)
    assert r.exit_code == 0 and "warning" in r.output and "suggested thresholds" in r.stdout
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap")
    r = run("gripper", "tune", tmp_path / "junk.mcap", ok=False)
    assert r.exit_code == 2


def test_mrs_dialect_on_off_status_thresholds_monitor(mrs_emu, tmp_path):
    port = ["--port", mrs_emu.port, "--dialect", "mrs", *FAST]
    s = js("gripper", "status", *port)
    assert s["gripper_on"] is False and s["joint_locked"] is None and s["thresholds"] is None
    assert js("gripper", "on", *port)["gripper_on"] is True
    # the computer applies the thresholds: store them, then status decides from the Hall values
    run("gripper", "set-thresholds", "--on", 600, "--off", 850, "--relative", 150, *port)
    assert js("gripper", "get-thresholds", *port) == {"on": 600, "off": 850, "relative": 150}
    mrs_emu.set_object(True, False)
    time.sleep(0.25)
    s = js("gripper", "status", *port)
    assert s["holding"] and s["magnet1"] and not s["magnet2"]  # relative rule against the stored baseline
    lines = run("gripper", "monitor", "--count", "3", *port, "--json").stdout.splitlines()
    assert len(lines) == 3 and all(json.loads(x)["gripping_object"] for x in lines)
    assert js("gripper", "off", *port)["gripper_on"] is False
    for cmd in (["joint", "lock"], ["eeprom", "read", "0"], ["dump", tmp_path / "d.bin"]):
        r = run("gripper", *cmd, *port, ok=False)
        assert r.exit_code == 2 and "mrs dialect" in r.output


def test_pyserial_url_as_port():
    # loop:// echoes what is sent: nothing answers as a gripper would, so it times out cleanly (exit 1)
    r = run("gripper", "get-thresholds", "--port", "loop://", "--timeout", "0.02", "--retries", "1", ok=False)
    assert r.exit_code == 1 and "no confirmed answer" in r.output


def test_socket_url_as_port(emu):
    """socket:// to a TCP bridge in front of the emulator's pty: the same commands work over it."""
    import select
    import socket
    import tty

    server = socket.create_server(("127.0.0.1", 0))
    stop = threading.Event()

    def bridge():
        conn, _ = server.accept()
        fd = os.open(emu.port, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(fd)
        try:
            while not stop.is_set():
                ready, _, _ = select.select([conn, fd], [], [], 0.05)
                if conn in ready:
                    data = conn.recv(4096)
                    if not data:
                        return
                    os.write(fd, data)
                if fd in ready:
                    conn.sendall(os.read(fd, 4096))
        finally:
            os.close(fd)
            conn.close()

    t = threading.Thread(target=bridge, daemon=True)
    t.start()
    try:
        url = f"socket://127.0.0.1:{server.getsockname()[1]}"
        assert js("gripper", "on", "--port", url, *FAST)["gripper_on"] is True
    finally:
        stop.set()
        t.join(5)
        server.close()
    assert emu.gripper_on


def test_output_folders_are_made_and_impossible_ones_are_usage_errors(emu, tmp_path):
    run("gripper", "dump", tmp_path / "new" / "dir" / "e.bin", "--port", emu.port)
    assert (tmp_path / "new" / "dir" / "e.bin").stat().st_size == 1024
    (tmp_path / "file").write_text("not a folder")
    r = run("gripper", "dump", tmp_path / "file" / "e.bin", "--port", emu.port, ok=False)
    assert r.exit_code == 2 and "is not a folder" in r.output
    r = run("gripper", "monitor", "--record", tmp_path / "file" / "x.mcap", "--port", emu.port, ok=False)
    assert r.exit_code == 2 and "is not a folder" in r.output


def test_monitor_text_output(emu):
    out = run("gripper", "monitor", "--count", "2", "--port", emu.port, *FAST).stdout.splitlines()
    assert len(out) == 2 and all("hall" in line and "free" in line and "off" in line for line in out)


def test_ports_lists_candidates():
    out = json.loads(run("gripper", "ports", "--json").stdout)
    assert isinstance(out, list) and all({"device", "usb", "description"} <= set(p) for p in out)


# ---------------------------------------------------------------------------------------- real processes


def cli(*args, env=None, prefix=(), **kw):
    e = dict(os.environ)
    e.pop("DUALCARRY_PORT", None)
    e.update(env or {})
    return subprocess.run(
        [*prefix, sys.executable, "-m", "dualcarry", *map(str, args)],
        capture_output=True,
        text=True,
        env=e,
        timeout=60,
        **kw,
    )


def one_line_error(r, status, *words):
    assert r.returncode == status, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), r.stderr
    for w in words:
        assert w in lines[0]


def test_errors_no_port_wrong_path_silent_device_permission(tmp_path):
    usb = [p for p in json.loads(cli("gripper", "ports", "--json").stdout) if p["usb"]]
    if not usb:  # this machine has no USB serial adapter: auto-detection finds none
        one_line_error(cli("gripper", "status"), 2, "no USB serial adapter")
    else:
        r = cli("gripper", "status", "--timeout", "0.05")
        assert r.returncode in (0, 1) and "Traceback" not in r.stderr
    one_line_error(cli("gripper", "status", "--port", tmp_path / "ttyUSB9"), 2, "no serial port at")
    one_line_error(cli("gripper", "on", env={"DUALCARRY_PORT": str(tmp_path / "nope")}), 2, "nope")
    master, slave = os.openpty()  # a device that never answers
    try:
        one_line_error(
            cli("gripper", "status", "--port", os.ttyname(slave), "--timeout", "0.05", "--retries", "1"),
            1,
            "no confirmed answer",
        )
        one_line_error(
            cli("gripper", "monitor", "--port", os.ttyname(slave), "--timeout", "0.05", "--retries", "1"),
            1,
            "sends no status",
        )
    finally:
        os.close(master)
        os.close(slave)
    locked = tmp_path / "ttyLOCKED"
    locked.write_bytes(b"")
    locked.chmod(0)
    # root opens anything: take away the capabilities that let it (util-linux's setpriv)
    prefix = ("setpriv", "--bounding-set=-dac_override,-dac_read_search") if os.geteuid() == 0 else ()
    one_line_error(cli("gripper", "status", "--port", locked, prefix=prefix), 1, "permission denied")
    one_line_error(cli("gripper", "status", "--port", "bogus://x"), 2)
    one_line_error(cli("gripper", "flash", tmp_path / "missing.bin", "--port", locked), 2, "missing.bin")


def test_emulate_command_prints_port_takes_keys_and_persists_eeprom(tmp_path):
    ee = tmp_path / "g.eeprom"
    proc = subprocess.Popen(
        [sys.executable, "-m", "dualcarry", "gripper", "emulate", "--eeprom", str(ee)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        port = proc.stdout.readline().strip()
        assert port.startswith("/dev/")
        fast = ["--port", port, "--timeout", "0.1"]
        assert cli("gripper", "on", *fast).returncode == 0
        proc.stdin.write("attach\n")
        proc.stdin.flush()
        time.sleep(0.4)
        s = json.loads(cli("gripper", "status", *fast, "--json").stdout)
        assert s["holding"] is True and s["magnet1"] and s["magnet2"]
        assert cli("gripper", "eeprom", "write", "0x0040", "cafe", *fast).returncode == 0
        proc.stdin.write("quit\n")
        proc.stdin.flush()
        assert proc.wait(10) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    data = ee.read_bytes()
    assert len(data) == 1024 and data[0x40:0x42] == b"\xca\xfe" and data[0x10:0x16] == bytes.fromhex("025803520096")
    assert not os.path.exists(port)


def read_whole_mcap(path):
    """Every message through the indexed reader, which needs the summary and footer of a finished file, and
    the message count the summary's statistics give."""
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        messages = list(reader.iter_messages())
    assert len(messages) == summary.statistics.message_count
    return messages


@pytest.mark.parametrize(
    "signum,status,said", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")]
)
def test_monitor_ctrl_c_or_sigterm_keeps_a_complete_recording(emu, tmp_path, signum, status, said):
    log = tmp_path / "cut.mcap"
    proc = subprocess.Popen(
        [sys.executable, "-m", "dualcarry", "gripper", "monitor", "--port", emu.port, "--record", str(log), "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        for _ in range(3):  # a few samples arrived
            assert proc.stdout.readline()
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == status and "Traceback" not in err and said in err
    assert len(record.read_status(log)) >= 3
    assert len(read_whole_mcap(log)) >= 3
    assert [p.name for p in tmp_path.iterdir()] == ["cut.mcap"]  # no temporary file left


def test_monitor_record_into_a_pipe_that_closes(emu, tmp_path):
    """`monitor --record x.mcap --json | head -1`: one line out, exit 0, and a complete recording."""
    log = tmp_path / "x.mcap"
    monitor = f"{sys.executable} -m dualcarry gripper monitor --port {emu.port} --record {log} --json"
    r = subprocess.run(
        ["bash", "-c", f'{monitor} | head -1; echo "${{PIPESTATUS[0]}}"'], capture_output=True, text=True, timeout=60
    )
    first, status = r.stdout.splitlines()
    assert '"hall1"' in first and status == "0", r.stderr
    assert "Traceback" not in r.stderr and "Exception" not in r.stderr
    assert "recorded " in r.stderr and " samples to " in r.stderr
    assert len(read_whole_mcap(log)) >= 1
    assert [p.name for p in tmp_path.iterdir()] == ["x.mcap"]  # no temporary file left


def test_emulate_mrs_dialect_command():
    proc = subprocess.Popen(
        [sys.executable, "-m", "dualcarry", "gripper", "emulate", "--dialect", "mrs"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        port = proc.stdout.readline().strip()
        r = cli("gripper", "on", "--port", port, "--dialect", "mrs", "--timeout", "0.1", "--json")
        assert r.returncode == 0, r.stderr
        assert json.loads(r.stdout)["gripper_on"] is True
        proc.stdin.write("vanish\n")  # the port goes away: the emulator says so and exits 1
        proc.stdin.flush()
        assert proc.wait(10) == 1
        assert "closed" in proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


# --------------------------------------------------------------------- the threshold area and what flash takes
# Writes that would leave the thresholds at 0x0010 invalid are refused unless --force, `status` flags invalid
# stored thresholds, and a text file is not flashed as a raw image.


def invoke(*args):
    return run(*args, ok=False)


def one_line_refusal(r, *words):
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), r.output
    for w in words:
        assert w in lines[0], lines[0]


def test_eeprom_write_of_on_above_off_is_refused_unless_forced_and_status_flags_it(emu):
    port = ["--port", emu.port, *FAST]
    factory = bytes(emu.eeprom[0x10:0x16])
    bad = Thresholds(900, 100, 150).pack().hex()  # on > off
    one_line_refusal(
        invoke("gripper", "eeprom", "write", "0x10", bad, *port), "on=900 must be below off=100", "--force"
    )
    assert bytes(emu.eeprom[0x10:0x16]) == factory  # nothing written
    # a write covering only part of the area is judged against what the gripper holds: off 850 -> 0x0100 = 256
    one_line_refusal(invoke("gripper", "eeprom", "write", "0x12", "0100", *port), "on=600 must be below off=256")
    one_line_refusal(invoke("gripper", "eeprom", "write", "0x14", "0000", *port), "relative=0")
    assert bytes(emu.eeprom[0x10:0x16]) == factory
    assert invoke("gripper", "eeprom", "write", "0x12", "0400", *port).exit_code == 0  # off 1024: valid
    assert emu.thresholds() == Thresholds(600, 1024, 150)

    r = invoke("gripper", "eeprom", "write", "0x10", bad, *port, "--force")
    assert r.exit_code == 0, r.output
    assert emu.thresholds() == Thresholds(900, 100, 150)
    text = invoke("gripper", "status", *port)
    assert text.exit_code == 0
    assert "on=900 off=100 relative=150  INVALID: threshold on=900 must be below off=100" in text.stdout
    r = invoke("gripper", "status", *port, "--json")
    assert r.exit_code == 0
    s = json.loads(r.stdout)
    assert s["thresholds"] == {"on": 900, "off": 100, "relative": 150} and "below off" in s["thresholds_problem"]
    assert "warning: the thresholds in force are invalid" in r.stderr
    # valid ones are not flagged
    assert invoke("gripper", "set-thresholds", "--on", 600, "--off", 850, "--relative", 150, *port).exit_code == 0
    s = json.loads(invoke("gripper", "status", *port, "--json").stdout)
    assert s["thresholds_problem"] is None


def test_flash_of_an_image_with_invalid_thresholds_is_refused_unless_forced(emu, tmp_path):
    port = ["--port", emu.port, *FAST]
    image = bytearray(range(64))  # 0x10..0x15 = 10 11 12 13 14 15: valid (on 0x1011 < off 0x1213)
    image[0x12:0x14] = b"\x00\x01"  # off = 1 < on
    (tmp_path / "img.bin").write_bytes(bytes(image))
    before = bytes(emu.eeprom)
    one_line_refusal(invoke("gripper", "flash", tmp_path / "img.bin", *port), "must be below off=1")
    # an image covering the whole area is judged before the port is opened: no gripper needed to refuse it
    one_line_refusal(
        invoke("gripper", "flash", tmp_path / "img.bin", "--port", tmp_path / "no-such-port"), "must be below off=1"
    )
    # an Intel HEX image touching only part of the area is judged against what the gripper holds
    (tmp_path / "part.hex").write_text(to_intel_hex(b"\x00\x00", base=0x14))  # relative = 0
    one_line_refusal(invoke("gripper", "flash", tmp_path / "part.hex", *port), "relative=0")
    assert bytes(emu.eeprom) == before
    assert (
        invoke("gripper", "flash", tmp_path / "part.hex", *port, "--verify-only").exit_code == 1
    )  # no write: no check
    r = invoke("gripper", "flash", tmp_path / "img.bin", *port, "--force")
    assert r.exit_code == 0, r.output
    assert bytes(emu.eeprom[:64]) == bytes(image)


def test_flash_refuses_a_text_file_that_is_not_intel_hex(emu, tmp_path):
    room = tmp_path / "room.yaml"
    room.write_text("name: room\nborder: [[0, 0], [10, 0], [10, 8], [0, 8]]\nobstacles: []\n")
    one_line_refusal(
        invoke("gripper", "flash", room, "--port", emu.port, *FAST), "room.yaml: a YAML file", "neither Intel HEX"
    )
    notes = tmp_path / "notes"
    notes.write_text("flash me\nplease\n")
    one_line_refusal(invoke("gripper", "flash", notes, "--port", emu.port, *FAST), "a text file")
    # asked for explicitly, its bytes are flashed (the thresholds they make are still checked)
    r = invoke("gripper", "flash", notes, "--format", "RAW", "--base", "0x100", "--port", emu.port, *FAST)
    assert r.exit_code == 0, r.output
    assert bytes(emu.eeprom[0x100 : 0x100 + 16]) == b"flash me\nplease\n"
    # a binary file is still a raw image
    (tmp_path / "settings.bin").write_bytes(bytes([0xFF, 0x00, 0x7F, 0x80]) * 4)
    assert (
        invoke("gripper", "flash", tmp_path / "settings.bin", "--base", "0x200", "--port", emu.port, *FAST).exit_code
        == 0
    )
