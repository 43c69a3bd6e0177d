"""Recordings that survive a kill (issue #23, item 3): every MCAP written while something runs closes a chunk at
least every half second of log time, sits at NAME.partial until a clean close renames it, and a SIGKILL leaves a
.partial that `analyze` reads (a partial report) and `dualcarry recover` makes complete.

Checked here: the chunk rule of `dualcarry.recording` (by log time, and by the wall clock for a live recording),
the file rule (partial, final, a partial never overwritten), `gripper monitor --record` and `simulate -o` killed
at seeded random moments (the ROS recorder: tests/test_ros_record.py), and the recovered files read by the `mcap`
library's indexed reader, summary and footer included."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from conftest import MAPS, assert_one_line_error, run_cli

from dualcarry.errors import InputError
from dualcarry.recording import CHUNK_PERIOD_NS, ChunkedWriter, partial_path, recording_file

#: The seed of the kill moments; printed by every test that draws from it, so a failure says how to reproduce it.
KILL_SEED = 23


def read_linear(path):
    """(channel topic, log time, data) of every message the linear reader gets to, and the error that stopped it
    (None when it reached the end): what is readable in a file that did not close."""
    from mcap.reader import NonSeekingReader

    out, error = [], None
    with open(path, "rb") as fh:
        try:
            for _, channel, message in NonSeekingReader(fh).iter_messages(log_time_order=False):
                out.append((channel.topic, message.log_time, bytes(message.data)))
        except Exception as err:  # noqa: BLE001 - a file cut short ends here
            error = err
    return out, error


def check_complete(path):
    """`mcap doctor`-style: the indexed reader reads the summary, footer and every message; the statistics count
    what the chunks hold, and every chunk index points at a chunk. Returns the messages."""
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None, f"{path}: no summary"
        messages = [(c.topic, m.log_time, bytes(m.data)) for _, c, m in reader.iter_messages(log_time_order=False)]
        assert summary.statistics.message_count == len(messages)
        assert sum(ci.message_index_length >= 0 for ci in summary.chunk_indexes) == len(summary.chunk_indexes)
        fh.seek(-8, os.SEEK_END)
        assert fh.read(8) == b"\x89MCAP0\r\n"
    return messages


def chunk_spans(path):
    """(start, end) log time of every chunk of a complete file."""
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        summary = make_reader(fh).get_summary()
    return [(c.message_start_time, c.message_end_time) for c in summary.chunk_indexes]


# ---------------------------------------------------------------------------------------------------------------
# The rules


def test_chunks_close_every_half_second_of_log_time(tmp_path):
    from mcap.writer import Writer

    times = np.cumsum(np.random.default_rng(7).uniform(0.001, 0.3, 400)) * 1e9  # irregular gaps, up to 0.3 s
    with recording_file(tmp_path / "log.mcap") as file:
        raw = Writer(file.handle)
        raw.start()
        writer = ChunkedWriter(raw)
        channel = writer.register_channel("/t", "json", writer.register_schema("s", "jsonschema", b"{}"))
        for i, t in enumerate(times.astype(np.int64)):
            writer.add_message(channel, int(t), b"{}", int(t), sequence=i)
        writer.finish()
    spans = chunk_spans(tmp_path / "log.mcap")
    assert len(spans) > 20
    assert all(end - start < CHUNK_PERIOD_NS for start, end in spans)
    # Each chunk is closed by the first message half a second after its own first: no chunk ends early.
    starts = [s for s, _ in spans]
    assert all(b - a >= CHUNK_PERIOD_NS for a, b in zip(starts, starts[1:]))
    assert len(check_complete(tmp_path / "log.mcap")) == len(times)


def test_a_live_recording_closes_its_chunk_on_the_wall_clock(tmp_path):
    """No message follows the first: the wall-clock thread closes its chunk within the period, so it is on the
    disk (the file that a kill would leave holds it)."""
    from mcap.writer import Writer

    with recording_file(tmp_path / "live.mcap") as file:
        raw = Writer(file.handle)
        raw.start()
        writer = ChunkedWriter(raw, wall_clock=True, on_chunk=file.sync)
        channel = writer.register_channel("/t", "json", writer.register_schema("s", "jsonschema", b"{}"))
        now = time.time_ns()
        writer.add_message(channel, now, b'{"k": 1}', now)
        assert read_linear(file.partial)[0] == []  # still in the open chunk
        deadline = time.monotonic() + 5.0
        while writer.chunks_closed == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert writer.chunks_closed == 1
        assert time.time_ns() - now >= CHUNK_PERIOD_NS
        messages, error = read_linear(file.partial)
        assert [m[2] for m in messages] == [b'{"k": 1}'] and error is not None  # no footer yet
        writer.finish()
    assert not partial_path(tmp_path / "live.mcap").exists()
    assert len(check_complete(tmp_path / "live.mcap")) == 1


def test_a_recording_is_partial_until_it_closes_and_never_overwrites_a_partial(tmp_path):
    target = tmp_path / "sub" / "log.mcap"
    with recording_file(target) as file:
        assert file.partial == tmp_path / "sub" / "log.mcap.partial" and file.partial.exists()
        assert not target.exists()
        file.handle.write(b"data")
    assert target.read_bytes() == b"data" and not file.partial.exists()

    with pytest.raises(KeyboardInterrupt), recording_file(target) as file:  # an error: nothing is left
        file.handle.write(b"half")
        raise KeyboardInterrupt
    assert target.read_bytes() == b"data" and not file.partial.exists()

    partial_path(target).write_bytes(b"a killed recording")
    with pytest.raises(InputError, match=r"log\.mcap\.partial exists.*dualcarry recover"):
        with recording_file(target):
            pass
    assert partial_path(target).read_bytes() == b"a killed recording"


# ---------------------------------------------------------------------------------------------------------------
# Killed writers


def _env():
    return {**os.environ, "PYTHONUNBUFFERED": "1"}


def test_gripper_monitor_killed_keeps_every_sample_older_than_a_second(tmp_path):
    from dualcarry.analysis.reading import scan_log
    from dualcarry.gripper import Emulator

    rng = random.Random(KILL_SEED)
    out = tmp_path / "hall.mcap"
    for attempt in range(2):
        kill_after = rng.uniform(2.0, 5.0)
        print(f"KILL_SEED={KILL_SEED}: attempt {attempt} kills the monitor {kill_after:.3f} s after its first sample")
        with Emulator() as emu:
            proc = subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "dualcarry",
                    "gripper",
                    "monitor",
                    "--port",
                    emu.port,
                    "--json",
                    "--record",
                    out,
                ],
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
                env=_env(),
            )
            printed: list[tuple[float, dict]] = []  # (wall time it arrived, sample)

            def collect(stream, into):
                for line in stream:
                    into.append((time.time(), json.loads(line)))

            reader = threading.Thread(target=collect, args=(proc.stdout, printed), daemon=True)
            reader.start()
            deadline = time.monotonic() + 60
            while not printed and time.monotonic() < deadline:
                time.sleep(0.01)
            assert printed, proc.stderr.read()
            time.sleep(max(0.0, printed[0][0] + kill_after - time.time()))
            killed_at = time.time()
            proc.send_signal(signal.SIGKILL)
            proc.wait(10)
            reader.join(5)
        partial = partial_path(out)
        assert not out.exists() and partial.exists()
        old = [sample for arrived, sample in printed if arrived < killed_at - 1.0]
        assert len(old) >= 5
        # The reader `analyze` uses: every sample printed more than a second before the kill is there, in order.
        scan = scan_log(partial)
        track = next(iter(scan.grippers.values()))
        assert scan.damage.truncated
        got = list(zip(track.hall1.tolist(), track.hall2.tolist()))
        assert got[: len(old)] == [(s["hall1"], s["hall2"]) for s in old]
        assert (time.time_ns() - track.t_ns[0]) / 1e9 < 120  # log time is the wall clock
        # Recovered: complete, the same messages.
        salvaged, _ = read_linear(partial)
        result = run_cli("recover", partial, "--json")
        assert result.returncode == 0, result.stderr
        assert json.loads(result.stdout)["removed_source"] is True and not partial.exists()
        assert check_complete(out) == salvaged
        out.unlink()


@pytest.fixture(scope="module")
def np1_plan(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plan")
    plan = folder / "np1.plan.json"
    result = run_cli("plan", MAPS / "narrow-passage-1.yaml", "--seed", "1", "-o", plan)
    assert result.returncode == 0, result.stderr
    return plan


def test_simulate_log_on_disk_trails_the_simulation_by_at_most_half_a_second(np1_plan, tmp_path):
    """At each progress call (about every simulated second) the run stands still: what is on the disk then is
    what a kill at that moment would leave. It must hold every message older than half a second (a batch), and
    be a prefix of the finished log."""
    import dualcarry as dc
    from dualcarry.simulation import SimOptions

    out = tmp_path / "sim.mcap"
    seen: list[tuple[float, list]] = []

    def look(done: float, _limit: float) -> None:
        seen.append((done, read_linear(partial_path(out))[0]))

    result = dc.simulate(np1_plan, SimOptions(start_offset=(0.0, 0.6)), progress=look, log=out)
    assert result.ok and len(seen) > 20
    final = check_complete(out)
    times = sorted({t for _, t, _ in final})
    for done, on_disk in seen:
        assert on_disk == final[: len(on_disk)]  # a prefix of the log, message for message
        old = [m for m in final if m[1] <= (done - 0.5) * 1e9 - 1]
        assert set(on_disk) >= set(old), f"at {done} s simulated, {len(old) - len(on_disk)} older messages missing"
    assert times[-1] / 1e9 == pytest.approx(result.t[-1])
    assert all(end - start < CHUNK_PERIOD_NS for start, end in chunk_spans(out))


def test_simulate_killed_leaves_a_partial_that_analyze_reads_and_recover_completes(np1_plan, tmp_path):
    rng = random.Random(KILL_SEED + 1)
    reference = tmp_path / "ref.mcap"
    assert run_cli("simulate", np1_plan, "-o", reference, "--no-progress", "--json").returncode == 0
    full = check_complete(reference)
    out = tmp_path / "sim.mcap"
    start = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-m", "dualcarry", "simulate", np1_plan, "-o", out, "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=_env(),
    )
    partial = partial_path(out)
    while not partial.exists() and proc.poll() is None:
        time.sleep(0.005)
    wait = rng.uniform(0.05, 0.3)
    print(f"KILL_SEED={KILL_SEED + 1}: simulate killed {wait:.3f} s after its log appeared")
    time.sleep(wait)
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    assert proc.returncode == -signal.SIGKILL, f"the run ended before the kill ({time.monotonic() - start:.2f} s)"
    salvaged, _ = read_linear(partial)
    assert 0 < len(salvaged) < len(full) and salvaged == full[: len(salvaged)]

    result = run_cli("analyze", partial, "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["damage"]["truncated"] is True and report["limits"]["source"] == "log metadata"
    assert any("without its summary and footer" in w for w in report["damage"]["warnings"])

    gone = run_cli("analyze", out)
    assert_one_line_error(gone, 2, "sim.mcap.partial is a recording that did not finish", "dualcarry recover")
    again = run_cli("simulate", np1_plan, "-o", out, "--no-progress")
    assert_one_line_error(again, 2, "sim.mcap.partial exists")

    result = run_cli("recover", partial, "-o", tmp_path / "whole.mcap")
    assert result.returncode == 0, result.stderr
    assert partial.exists()  # -o: the source is kept
    assert check_complete(tmp_path / "whole.mcap") == salvaged
    result = run_cli("analyze", tmp_path / "whole.mcap", "--json")
    assert result.returncode == 0 and json.loads(result.stdout)["damage"]["truncated"] is False


def test_recover_refuses_what_it_cannot_use_in_one_line(tmp_path):
    (tmp_path / "notes.txt").write_text("not a log\n")
    assert_one_line_error(run_cli("recover", tmp_path / "notes.txt"), 2, "not an MCAP file")
    assert_one_line_error(run_cli("recover", tmp_path / "none.mcap"), 2, "none.mcap: no such file")
    (tmp_path / "empty.mcap").write_bytes(b"\x89MCAP0\r\n")
    assert_one_line_error(run_cli("recover", tmp_path / "empty.mcap"), 1, "nothing recoverable")
    assert not (tmp_path / "empty.recovered.mcap").exists()
