"""`dualcarry simulate` as a user runs it: options, outputs, exit statuses and one-line errors."""

from __future__ import annotations

import json
import math
import re

import pytest
from conftest import assert_one_line_error, run_cli
from sim_helpers import np1_plan, np1_plan_file

from dualcarry.errors import InputError
from dualcarry.planfile import save_plan
from dualcarry.simulation import SimOptions, Stall, Wind
from dualcarry.simulation.params import parse_gripper_faults, parse_stalls, parse_start_offsets, parse_wind


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    return np1_plan_file(tmp_path_factory.mktemp("simcli"))


def test_simulate_writes_the_log_and_figure_5_3_and_prints_json_alone(plan_file, tmp_path):
    log, png = tmp_path / "new" / "dir" / "sim.mcap", tmp_path / "fig" / "distance.png"
    out = run_cli("simulate", plan_file, "-o", log, "--start-offset", "UAV2=0.6", "--plot", png, "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)  # stdout holds the JSON alone
    assert report["mission_state"] == "done" and report["within_limits"] is True
    assert report["comparison"]["sync"] is False
    assert report["max_deviation"] <= report["comparison"]["max_deviation"] / 3
    assert (report["log"], report["plot"]) == (str(log), str(png))
    assert log.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # stderr: the files written, after at most a progress line every 2 s (off a terminal; none when it is quick)
    *progress, wrote = out.stderr.splitlines()
    assert wrote == f"wrote {log}, {png}"
    assert all(re.fullmatch(r"simulating: \d+ s simulated", line) for line in progress), progress


def test_a_gripper_that_never_attaches_exits_1_naming_the_state(plan_file):
    out = run_cli(
        "simulate", plan_file, "--mission", "Full", "--gripper-fault", "uav2=never-attach", "--json", "--no-progress"
    )
    assert_one_line_error(out, 1, "attach_failed", "uav2")
    report = json.loads(out.stdout)
    assert report["mission_state"] == "attach_failed" and report["mission_ok"] is False
    assert "takeoff" not in [p["state"] for p in report["phases"]]


@pytest.mark.parametrize(
    "parse, spec, fragment",
    [
        (parse_start_offsets, ["uav3=1"], "unknown UAV 'uav3'"),
        (parse_start_offsets, ["uav2"], "expected UAV=SECONDS"),
        (parse_start_offsets, ["uav2=-1"], "cannot be negative"),
        (parse_start_offsets, ["uav2=nan"], "not a finite number"),
        (parse_stalls, ["uav1=12"], "expected UAV=T:S"),
        (parse_stalls, ["uav1=12:0"], "duration must be positive"),
        (parse_wind, "2", "expected VX,VY"),
        (parse_wind, "2,x", "'x' is not a number"),
        (parse_wind, "1,1,-1", "gust cannot be negative"),
        (parse_gripper_faults, ["uav1=explode"], "unknown fault 'explode'"),
    ],
)
def test_bad_option_values_are_refused(parse, spec, fragment):
    with pytest.raises(InputError, match=re.escape(fragment)):
        parse(spec)


def test_option_values_are_read_case_insensitively():
    assert parse_start_offsets(["UAV2=0.6", "1=0.1"]) == (0.1, 0.6)
    assert parse_stalls(["uav1=12:1"]) == (Stall(0, 12.0, 1.0),)
    assert parse_wind("2,-1,0.5") == Wind(2.0, -1.0, 0.5)
    assert parse_gripper_faults(["Uav2=NEVER-ATTACH"]) == (None, "never-attach")


@pytest.mark.parametrize("args, fragment", [(["--stall", "uav1=12"], "expected UAV=T:S"), (["--wind", "2,x"], "'x'")])
def test_bad_options_are_one_line_usage_errors(plan_file, args, fragment):
    assert_one_line_error(run_cli("simulate", plan_file, *args), 2, fragment)


def test_click_refuses_what_it_parses_itself(plan_file, tmp_path):
    out = run_cli("simulate", plan_file, "--mission", "fly")
    assert out.returncode == 2 and "'fly' is not one of" in out.stderr
    assert_one_line_error(run_cli("simulate", plan_file, "-o", tmp_path), 2, "it is a folder")


def test_bad_plans_are_refused(tmp_path, plan_file):
    assert_one_line_error(run_cli("simulate", tmp_path / "missing.json"), 2, "missing.json")
    broken = tmp_path / "broken.json"
    broken.write_text("{", encoding="utf-8")
    assert_one_line_error(run_cli("simulate", broken), 2, "not valid JSON")
    m, doc = np1_plan()
    no_trajectory = save_plan(doc.__class__(**{**doc.__dict__, "trajectory": None}), tmp_path / "bare.json")
    assert_one_line_error(run_cli("simulate", no_trajectory), 2, "no sampled trajectory")
    failed = save_plan(doc.__class__(**{**doc.__dict__, "success": False, "reason": "node limit"}), tmp_path / "f.json")
    assert_one_line_error(run_cli("simulate", failed), 1, "the plan failed")


@pytest.mark.parametrize("ramp", [-1.0, math.nan, math.inf])
def test_a_bad_sync_ramp_is_refused(ramp):
    with pytest.raises(InputError, match="the sync ramp must be a non-negative number of seconds"):
        SimOptions(sync_ramp=ramp)


def test_a_bad_sync_ramp_on_the_command_line_is_a_one_line_usage_error(plan_file):
    out = run_cli("simulate", plan_file, "--sync-ramp", "-1", "--no-progress")
    assert_one_line_error(out, 2, "sync ramp")
