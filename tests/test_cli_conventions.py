"""The conventions every command follows (docs/reference.md, "Command-line conventions"): `--json` is valid JSON
and nothing else on stdout for every command that has it, `-o` folders are made, choices are case-insensitive,
list options take repeats and comma lists alike, maps go by name, help texts point at the reference; and the
output rules: CSV number style, the bench table, `wrote` lines."""

import importlib.util
import json
import re
import shutil
import subprocess
import sys

import click
import numpy as np
import pytest
from click.testing import CliRunner
from conftest import DATA, ROOT, assert_one_line_error, run_cli
from ros_helpers import domain_id

import dualcarry as dc
from dualcarry.cli import main
from dualcarry.gripper import Emulator, record
from dualcarry.planfile import load_plan

FAST = ["--timeout", "0.05", "--retries", "3"]


def invoke(*args):
    """In-process run with stdout and stderr apart, as a pipe would see them."""
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def commands(group: click.Group = main, prefix: tuple[str, ...] = ()):
    for name, cmd in sorted(group.commands.items()):
        if isinstance(cmd, click.Group):
            yield from commands(cmd, (*prefix, name))
        else:
            yield (*prefix, name), cmd


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A plan of the open map, its MCAP export, and the files the gripper commands read."""
    tmp = tmp_path_factory.mktemp("conventions")
    r = dc.PlanSetup(dc.load_map("without-obstacles"), seed=1)
    plan = r.save(tmp / "wo.plan.json")
    (mcap,) = r.export(tmp / "exported", "mcap", stem="wo")
    (tmp / "image.bin").write_bytes(bytes(range(16)))
    with record.recording(tmp / "hall.mcap") as rec:
        for i in range(40):
            obj = i < 20
            hall = (230 if obj else 520) + i % 5
            rec.write({"gripper_on": True, "gripping_object": obj, "hall1": hall, "hall2": hall - i % 3})
    from dualcarry.analysis import synth
    from dualcarry.analysis.synth_bags import write_bag

    t, uav1, uav2 = synth.pair_flight(duration=2.0, rate=20.0)
    bag = write_bag(
        tmp / "flight.bag",
        synth.LogSpec([synth.Track("/uav1/odometry", t, uav1), synth.Track("/uav2/odometry", t, uav2)]),
    )
    return {"tmp": tmp, "plan": plan, "mcap": mcap, "bag": bag}


def recipes(work, port):
    tmp, dev = work["tmp"], ["--port", port, *FAST]
    return {
        ("map", "list"): [],
        ("map", "check"): ["forest", "narrow-passage-1"],
        ("map", "show"): ["narrow-wall", "-o", tmp / "shown" / "nw.png"],
        ("plan",): ["without-obstacles", "-o", tmp / "p" / "wo2.plan.json", "--plot", tmp / "p" / "wo2.png"],
        ("bench",): ["without-obstacles", "-a", "rrt-path", "--runs", "1", "--jobs", "1"],
        ("export",): [work["plan"], "-f", "csv,mrs", "-o", tmp / "new" / "dir"],
        ("analyze",): [work["mcap"], "--plan", work["plan"]],
        ("convert",): [work["bag"], "-o", tmp / "converted" / "flight.mcap"],
        ("map", "import"): [
            DATA / "occupancy" / "depot.yaml",
            *("--formation", "2", "1.6", "2.4", "0.3", "0.2", "--start", "3", "8", "0", "--goal", "24.95", "4.3", "90"),
            *("-o", tmp / "imported" / "depot.map.yaml"),
        ],
        ("simulate",): [work["plan"], "-o", tmp / "sim" / "wo.mcap", "--no-progress"],
        ("gripper", "ports"): [],
        ("gripper", "status"): dev,
        ("gripper", "on"): dev,
        ("gripper", "off"): dev,
        ("gripper", "joint"): ["free", *dev],
        ("gripper", "get-thresholds"): dev,
        ("gripper", "set-thresholds"): ["--on", "600", "--off", "850", "--relative", "150", *dev],
        ("gripper", "eeprom", "read"): ["0x10", "6", *dev],
        ("gripper", "eeprom", "write"): ["0x100", "dead", *dev],
        ("gripper", "dump"): [tmp / "dumps" / "e.bin", *dev],
        ("gripper", "flash"): [tmp / "image.bin", "--base", "0x200", *dev],
        ("gripper", "monitor"): ["--count", "2", *dev],
        ("gripper", "tune"): [tmp / "hall.mcap"],
        ("ros", "record"): ["-o", tmp / "rec" / "r.mcap", "--duration", "0.3", "/uav1/odometry"],
        ("sweep", "run"): [_sweep_file(tmp), "-o", tmp / "sw" / "r.parquet", "--workers", "1", "--no-progress"],
        ("sweep", "report"): [tmp / "sw" / "r.parquet", "--plot", tmp / "sw" / "r.png"],
    }


def _sweep_file(tmp):
    path = tmp / "sweep.yaml"
    path.write_text("maps: [without-obstacles]\nplanners: [{algorithm: rrt}]\nseeds: 2\n")
    return path


def test_json_is_the_only_stdout_of_every_command_that_has_it(work, monkeypatch, tmp_path):
    monkeypatch.setenv("DUALCARRY_GRIPPER_CONFIG", str(tmp_path / "gripper.json"))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # `ros record` sees this machine only
    with_json = {path for path, cmd in commands() if any(p.name == "as_json" for p in cmd.params)}
    with Emulator("thesis", seed=3) as emu, domain_id() as domain:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
        table = recipes(work, emu.port)
        if importlib.util.find_spec("rclpy") is None:  # without the extra: tests/test_ros_cli.py covers `ros`
            with_json.discard(("ros", "record"))
            del table[("ros", "record")]
        assert with_json == set(table), "every command with --json needs a recipe here"
        for path, args in table.items():
            result = invoke(*path, *args, "--json")
            assert result.exit_code == 0, (path, result.output, result.stderr)
            if path == ("gripper", "monitor"):  # a stream: one document per sample
                docs = [json.loads(line) for line in result.stdout.splitlines()]
                assert len(docs) == 2, path
            else:
                json.loads(result.stdout)  # one document, nothing else
    assert (work["tmp"] / "new" / "dir" / "wo.csv").is_file() and (work["tmp"] / "dumps" / "e.bin").is_file()


def test_json_results_name_what_was_written_and_human_text_goes_to_stderr(work):
    tmp = work["tmp"]
    out = invoke("export", work["plan"], "-f", "mrs", "-o", tmp / "a" / "b", "--json")
    written = json.loads(out.stdout)["files"]
    assert [p.rsplit("/", 1)[1] for p in written] == ["wo.uav1.txt", "wo.uav2.txt"]
    assert out.stderr.startswith("wrote ") and str(tmp / "a" / "b" / "wo.uav1.txt") in out.stderr
    plan = invoke("plan", "without-obstacles", "-o", tmp / "q.plan.json", "--plot", tmp / "q.png", "--json")
    doc = json.loads(plan.stdout)
    assert doc["plan"].endswith("q.plan.json") and doc["plot"].endswith("q.png")
    assert "wrote" in plan.stderr and "q.png" in plan.stderr
    text = invoke("plan", "without-obstacles", "-o", tmp / "r.plan.json", "--plot", tmp / "r.png")
    assert text.stdout.splitlines()[-1] == f"wrote {tmp / 'r.plan.json'}, {tmp / 'r.png'}"


def test_export_makes_the_output_folder(work, tmp_path):
    r = run_cli("export", work["plan"], "-o", tmp_path / "new" / "dir/")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "new" / "dir").iterdir()) == ["wo.uav1.txt", "wo.uav2.txt"]  # mrs


def test_choices_are_case_insensitive_and_lists_take_both_forms(work, tmp_path):
    r = invoke("plan", "without-obstacles", "-a", "RRT-Path", "--guide", "AStar", "-o", tmp_path / "x.plan.json")
    assert r.exit_code == 0, r.output
    assert load_plan(tmp_path / "x.plan.json").algorithm == "rrt-path"
    a = invoke("export", work["plan"], "-f", "MRS", "-f", "csv", "-o", tmp_path / "a")
    b = invoke("export", work["plan"], "-f", "mrs,CSV", "-o", tmp_path / "b")
    assert a.exit_code == b.exit_code == 0
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == sorted(p.name for p in (tmp_path / "b").iterdir())
    assert len(list((tmp_path / "a").iterdir())) == 3
    one = json.loads(
        invoke("bench", "without-obstacles", "-a", "rrt", "-a", "RRT-path", "--runs", "1", "--json").stdout
    )
    two = json.loads(invoke("bench", "without-obstacles", "-a", "rrt,rrt-path", "--runs", "1", "--json").stdout)
    assert [c["algorithm"] for c in one["cells"]] == [c["algorithm"] for c in two["cells"]] == ["rrt", "rrt-path"]
    assert_one_line_error(run_cli("bench", "-a", "dfs", "--runs", "1"), 2, "unknown algorithm 'dfs'")


def test_every_command_takes_a_shipped_map_by_name_and_says_what_the_names_are(tmp_path):
    r = run_cli("plan", "maps/forest.yaml", "-o", tmp_path / "f.plan.json")
    assert_one_line_error(r, 2, "maps/forest.yaml", "the shipped map is named 'forest'")
    assert_one_line_error(run_cli("map", "check", "no-such-map"), 2, "no-such-map", "narrow-passage-1")
    listed = json.loads(invoke("map", "list", "--json").stdout)
    assert {m["name"] for m in listed} >= {"narrow-passage-1", "forest", "two-corners", "without-obstacles"}
    assert all(set(m) >= {"name", "description", "width", "height", "formation", "file"} for m in listed)
    checked = json.loads(invoke("map", "check", *[m["name"] for m in listed], "--json").stdout)
    assert [c["name"] for c in checked] == [m["name"] for m in listed] and all(c["ok"] for c in checked)


def test_help_texts_point_at_the_reference_never_at_spec():
    for path, _ in [((), main), *commands()]:
        out = invoke(*path, "--help").stdout
        assert "SPEC" not in out and "maps/" not in out, path
    assert "docs/reference.md" in invoke("--help").stdout
    for path in (("plan",), ("export",), ("analyze",), ("map",), ("gripper",)):
        assert "docs/reference.md" in invoke(*path, "--help").stdout, path


def test_bench_table_is_aligned_and_free_of_internal_lines():
    r = run_cli("bench", "without-obstacles", "narrow-wall", "-a", "rrt-path,trrt-path", "--runs", "1")
    assert r.returncode == 0 and r.stderr == "", r.stderr  # no progress line when stderr is not a terminal
    assert "(goal" not in r.stdout and "NOT MET" not in r.stdout and "goals" not in r.stdout
    blocks = [b for b in r.stdout.split("\n\n") if "Total time" in b]
    assert len(blocks) == 2
    for block in blocks:
        lines = block.splitlines()[2:]  # the column heads, then the rows
        ends = [{m.end() for m in re.finditer(r"\S+(?: \S+)*", line)} for line in lines]
        heads = ends[0]
        for line, e in zip(lines[1:], ends[1:]):
            label_end = re.match(r"\s*\S+(?: \S+)*", line).end()
            assert e - {label_end} <= heads, (line, sorted(heads))


def test_csv_numbers_have_one_style(work, tmp_path):
    invoke("export", work["plan"], "-f", "csv", "-o", tmp_path)
    text = (tmp_path / "wo.csv").read_text()
    rows = [line.split(",") for line in text.splitlines()[1:]]
    dt = load_plan(work["plan"]).trajectory.dt
    assert [r[0] for r in rows] == [f"{i * dt:.1f}" for i in range(len(rows))]  # 0.0, 0.2, ... 0.6 exactly
    assert all(len(f.split(".")[1]) == 6 for r in rows for f in r[1:])  # 1 µm, 1 µrad
    assert not re.search(r"\d[eE][-+]?\d", text)  # no exponent anywhere


def test_analyze_uses_the_limits_of_an_exported_log_and_refuses_a_plan_of_another_map(work, tmp_path):
    report = json.loads(invoke("analyze", work["mcap"], "--json").stdout)
    assert report["limits"]["source"] == "log metadata"
    assert (report["limits"]["min_distance"], report["limits"]["max_distance"]) == (2.2, 3.4)
    assert report["distance"]["within_limits"] == 1.0 and not any("no distance limits" in n for n in report["notes"])
    other = dc.PlanSetup(dc.load_map("narrow-wall"), seed=1).save(tmp_path / "nw.plan.json")
    line = assert_one_line_error(run_cli("analyze", work["mcap"], "--plan", other), 2, "--force")
    assert "'narrow-wall'" in line and "'without-obstacles'" in line
    forced = invoke("analyze", work["mcap"], "--plan", other, "--force", "--json")
    assert forced.exit_code == 0 and "tracking" in json.loads(forced.stdout)


def test_the_plan_setup_gives_what_the_command_writes(tmp_path):
    m = dc.load_map("narrow-wall")
    r = dc.PlanSetup(m, seed=3)
    assert invoke("plan", "narrow-wall", "--seed", "3", "-o", tmp_path / "cli.plan.json").exit_code == 0
    cli = load_plan(tmp_path / "cli.plan.json")
    traj = r.trajectory()
    assert np.array_equal(traj.uav1, cli.trajectory.uav1) and np.array_equal(traj.uav2, cli.trajectory.uav2)
    assert np.array_equal(r.smoothed_path, cli.smoothed_path) and len(r.smoothed_path) < len(r.result.path)
    raw = r.trajectory(smooth=False)
    assert len(raw.t) > len(traj.t)  # the raw tree path takes longer to fly
    files = r.export(tmp_path / "x" / "y", "mrs,csv")
    assert [p.name for p in files] == ["narrow-wall.uav1.txt", "narrow-wall.uav2.txt", "narrow-wall.csv"]
    failed = dc.PlanSetup(m, max_nodes=3)
    assert not failed.solve().success
    with pytest.raises(dc.JobFailed, match="no path"):
        failed.trajectory()


def test_a_source_folder_without_the_core_says_how_to_fix_it(tmp_path):
    """`import dualcarry` in a checkout whose package folder has no compiled core (a non-editable install used
    from inside the checkout): one line naming the fix, not Python's circular-import message."""
    src = tmp_path / "checkout"
    shutil.copytree(ROOT / "dualcarry", src / "dualcarry", ignore=shutil.ignore_patterns("_core*", "__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", src)
    (src / "rust").mkdir()
    lib = subprocess.run([sys.executable, "-c", "import dualcarry"], cwd=src, capture_output=True, text=True)
    assert lib.returncode != 0 and "circular" not in lib.stderr
    last = lib.stderr.strip().splitlines()[-1]
    assert "source folder" in last and "run from another folder" in last and "pip install -e ." in last
    cli = subprocess.run([sys.executable, "-m", "dualcarry", "map", "list"], cwd=src, capture_output=True, text=True)
    assert cli.returncode == 1 and len(cli.stderr.strip().splitlines()) == 1 and "pip install -e ." in cli.stderr
