"""The sweep engine on real Dask clusters: results independent of the worker count, a killed sweep resumed without
redoing finished runs, a killed worker survived, the embedded cluster on loopback only, `analyze --table`."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pyarrow.parquet as pq
import pytest

from dualcarry.sweep import EngineOptions, expand, load_spec, run_sweep
from dualcarry.sweep.runs import TIMING_COLUMNS, execute_batch

SMALL = """\
maps: [two-corners, {generator: random, seeds: [4]}]
planners: [{algorithm: rrt-path, guide: astar}, {algorithm: trrt-path, step: [0.25, 0.35]}]
seeds: 5
seed: 3
"""

#: Plans of some 30 ms of CPU each: a sweep of 40 still runs when the test has seen its first parts and acts.
SLOW = "maps: [narrow-passage-1]\nplanners: [{algorithm: rrt}]\nseeds: 40\n"


def _rows(path):
    table = pq.read_table(path)
    return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in table.to_pylist()]


def _sweep_cli(spec, out, *args, env=None):
    return subprocess.Popen(
        [sys.executable, "-m", "dualcarry", "sweep", str(spec), "-o", str(out), "--no-progress", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, **(env or {})},
    )


def _wait_for_parts(parts, count, proc, timeout=60):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if parts.is_dir() and len(list(parts.glob("part-*.parquet"))) >= count:
            return
        if proc.poll() is not None:
            raise AssertionError(f"the sweep ended before {count} parts: {proc.communicate()}")
        time.sleep(0.02)
    raise AssertionError("no parts written")


def _family(pid):
    try:
        proc = psutil.Process(pid)
        return [proc, *proc.children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def _reap(procs):
    for p in procs:  # the embedded cluster's workers, should a test end before they do
        try:
            p.kill()
        except psutil.NoSuchProcess:
            pass


def test_one_worker_and_four_workers_give_the_same_rows(tmp_path):
    spec_file = tmp_path / "sweep.yaml"
    spec_file.write_text(SMALL)
    one = run_sweep(spec_file, tmp_path / "one.parquet", EngineOptions(workers=1, batch_size=2, progress=False))
    four = run_sweep(spec_file, tmp_path / "four.parquet", EngineOptions(workers=4, batch_size=2, progress=False))
    assert (one.workers, four.workers, one.total, one.computed) == (1, 4, 30, 30)
    rows = _rows(tmp_path / "one.parquet")
    assert rows == _rows(tmp_path / "four.parquet")
    assert [r["run"] for r in rows] == list(range(30))
    assert any(r["success"] for r in rows) and all(r["error"] is None for r in rows)
    # ... and the same as running every run in this process, without Dask
    serial = execute_batch(expand(load_spec(spec_file)))
    assert rows == [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in _normalize(serial, rows)]
    table = pq.read_table(tmp_path / "four.parquet")
    assert {"map", "algorithm", "seed", "success", "path_cost", "total_time"} <= set(table.column_names)
    assert not (tmp_path / ".four.parquet.parts").exists()
    # run again: every run is already done, nothing is recomputed
    again = run_sweep(spec_file, tmp_path / "four.parquet", EngineOptions(workers=4, progress=False))
    assert (again.computed, again.skipped) == (0, 30)


def _normalize(serial, rows):
    """The serial rows with every column the table has (the table fills the absent ones with null)."""
    keys = list(rows[0])
    return [{k: r.get(k) for k in keys} for r in serial]


def test_a_killed_sweep_resumes_without_running_a_finished_run_again(tmp_path):
    spec_file = tmp_path / "sweep.yaml"
    spec_file.write_text(SLOW)
    out = tmp_path / "r.parquet"
    parts = tmp_path / ".r.parquet.parts"
    first_log, second_log = tmp_path / "runs1.log", tmp_path / "runs2.log"
    proc = _sweep_cli(
        spec_file, out, "--workers", 2, "--batch-size", 2, env={"DUALCARRY_SWEEP_RUN_LOG": str(first_log)}
    )
    try:
        _wait_for_parts(parts, 2, proc)
        family = _family(proc.pid)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        _reap(_family(proc.pid))
    assert proc.returncode == 143, err
    assert not out.exists()  # no half-written results
    done = {r for p in parts.glob("part-*.parquet") for r in pq.read_table(p).column("run").to_pylist()}
    assert 0 < len(done) < 40
    time.sleep(0.5)
    assert not any(p.is_running() and p.status() != psutil.STATUS_ZOMBIE for p in family)  # cluster gone too

    # SIGKILL this time: nothing gets to clean up, the parts still hold what finished
    proc = _sweep_cli(
        spec_file, out, "--workers", 2, "--batch-size", 2, env={"DUALCARRY_SWEEP_RUN_LOG": str(second_log)}
    )
    try:
        _wait_for_parts(parts, len(list(parts.glob("part-*.parquet"))) + 2, proc)
        family = _family(proc.pid)
        proc.kill()
        proc.communicate(timeout=30)
    finally:
        _reap(family)
    done2 = {r for p in parts.glob("part-*.parquet") for r in pq.read_table(p).column("run").to_pylist()}
    ran_second = [int(x) for x in second_log.read_text().split()]
    assert not done & set(ran_second)  # no run finished before was run again

    third_log = tmp_path / "runs3.log"
    proc = _sweep_cli(spec_file, out, "--workers", 2, "--json", env={"DUALCARRY_SWEEP_RUN_LOG": str(third_log)})
    stdout, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    summary = json.loads(stdout)
    ran_third = [int(x) for x in third_log.read_text().split()]
    assert summary["skipped"] == len(done2) and summary["computed"] == 40 - len(done2) == len(ran_third)
    assert not done2 & set(ran_third)
    assert [r["run"] for r in _rows(out)] == list(range(40))
    assert not parts.exists()


def test_a_killed_worker_does_not_lose_runs_and_nothing_listens_beyond_loopback(tmp_path):
    spec_file = tmp_path / "sweep.yaml"
    spec_file.write_text(SLOW)
    out = tmp_path / "r.parquet"
    proc = _sweep_cli(spec_file, out, "--workers", 2, "--batch-size", 1)
    killed = None
    listening = []
    try:
        _wait_for_parts(tmp_path / ".r.parquet.parts", 2, proc)
        family = _family(proc.pid)
        for p in family:
            try:
                listening += [c.laddr for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]
            except psutil.NoSuchProcess:
                pass
        # the workers: forked by the forkserver (or spawned), they are the processes that run the tasks' code
        servers = [p for p in family[1:] if "forkserver" in " ".join(p.cmdline())]
        workers = [c for s in servers for c in s.children()] or [
            p for p in family[1:] if "spawn_main" in " ".join(p.cmdline())
        ]
        assert len(workers) >= 2, [p.cmdline() for p in family]
        killed = workers[0]
        killed.kill()
        assert proc.poll() is None  # killed while the sweep had work left
        stdout, err = proc.communicate(timeout=120)
    finally:
        _reap(_family(proc.pid))
    # the scheduler, the nannies and the workers listen, and only on loopback
    assert len(listening) >= 3, listening
    assert {addr.ip for addr in listening} <= {"127.0.0.1", "::1"}, listening
    assert proc.returncode == 0, err
    assert not killed.is_running() or killed.status() == psutil.STATUS_ZOMBIE
    assert [r["run"] for r in _rows(out)] == list(range(40))


def test_analyze_many_logs_into_a_table(tmp_path):
    from dualcarry.analysis import analyze, synth

    logs = []
    for i, wobble in enumerate((0.2, 0.8)):  # 2.6 m +- wobble: inside [2.0, 3.2], then leaving it
        t, u1, u2 = synth.pair_flight(duration=20.0, rate=50.0, ideal=2.6, wobble=wobble)
        tracks = [synth.Track("/uav1/odometry", t, u1), synth.Track("/uav2/odometry", t, u2)]
        logs.append(synth.write_flight_log(tmp_path / f"flight{i}.mcap", synth.LogSpec(tracks)))
    logs.append(tmp_path / "missing.mcap")
    table = tmp_path / "fleet.parquet"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "dualcarry",
            "analyze",
            *map(str, logs),
            "--limits",
            "2.0",
            "3.2",
            "--table",
            str(table),
            "--workers",
            "1",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    rows = pq.read_table(table).to_pylist()
    assert [Path(r["file"]).name for r in rows] == ["flight0.mcap", "flight1.mcap", "missing.mcap"]
    for row, log in zip(rows, logs[:2]):
        report = analyze(log, limits=(2.0, 3.2)).to_dict()
        assert row["success"] and row["distance_max"] == report["distance"]["max"]
        assert row["within_limits"] == report["distance"]["within_limits"]
    assert rows[0]["left_limits"] is False and rows[1]["left_limits"] is True
    assert not rows[2]["success"] and "missing.mcap" in rows[2]["error"]


def test_several_logs_without_a_table_is_a_usage_error(tmp_path):
    from conftest import assert_one_line_error, run_cli

    assert_one_line_error(run_cli("analyze", "a.mcap", "b.mcap"), 2, "--table")


@pytest.mark.parametrize("args", [["--tls-cert", "c.pem"], ["--scheduler", "tcp://127.0.0.1:1", "--workers", "2"]])
def test_engine_options_are_checked_before_any_work(tmp_path, args):
    from conftest import assert_one_line_error, run_cli

    spec_file = tmp_path / "sweep.yaml"
    spec_file.write_text(SMALL)
    assert_one_line_error(run_cli("sweep", spec_file, "-o", tmp_path / "r.parquet", *args), 2)
    assert not (tmp_path / ".r.parquet.parts").exists()


def _certificates(folder):
    """A throwaway CA and one certificate it signed (for the scheduler, the worker and the client alike)."""
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    run = lambda *args: subprocess.run(["openssl", *args], cwd=folder, check=True, capture_output=True)  # noqa: E731
    run("req", "-x509", *ec, "-keyout", "ca.key", "-out", "ca.pem", "-subj", "/CN=sweep-test-ca", "-days", "1")
    run("req", *ec, "-keyout", "node.key", "-out", "node.csr", "-subj", "/CN=127.0.0.1")
    run(
        "x509",
        "-req",
        "-in",
        "node.csr",
        "-CA",
        "ca.pem",
        "-CAkey",
        "ca.key",
        "-CAcreateserial",
        "-out",
        "node.pem",
        "-days",
        "1",
    )
    return folder / "ca.pem", folder / "node.pem", folder / "node.key"


@pytest.mark.skipif(shutil.which("openssl") is None, reason="needs the openssl command to make certificates")
def test_a_tls_scheduler_is_reached_with_the_users_certificates(tmp_path):
    from distributed import LocalCluster
    from distributed.security import Security

    ca, cert, key = _certificates(tmp_path)
    security = Security(
        tls_ca_file=str(ca),
        tls_scheduler_cert=str(cert),
        tls_scheduler_key=str(key),
        tls_worker_cert=str(cert),
        tls_worker_key=str(key),
        tls_client_cert=str(cert),
        tls_client_key=str(key),
        require_encryption=True,
    )
    spec_file = tmp_path / "sweep.yaml"
    spec_file.write_text("maps: [two-corners]\nplanners: [{algorithm: rrt-path}]\nseeds: 4\n")
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=False,
        protocol="tls",
        host="127.0.0.1",
        security=security,
        dashboard_address=None,
    ) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        out = tmp_path / "r.parquet"
        tls = ["--tls-ca-file", ca, "--tls-cert", cert, "--tls-key", key]
        proc = _sweep_cli(spec_file, out, "--scheduler", address, *tls, "--json")
        stdout, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        assert json.loads(stdout)["computed"] == 4 and len(_rows(out)) == 4
        # the same address without the certificates: refused, one line, nothing run
        proc = _sweep_cli(
            spec_file,
            tmp_path / "plain.parquet",
            "--scheduler",
            address.replace("tls://", "tcp://"),
            env={"DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "2s"},
        )
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 2 and "cannot connect" in err, err
