"""Issue #25 item 6: the Python API takes the command line's names and forms, and `import dualcarry` inside a
checkout without a compiled core says what to do."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import dualcarry as dc
from dualcarry.simulation import SimOptions, Wind

ROOT = Path(__file__).resolve().parents[1]


def test_sim_options_take_the_command_lines_forms():
    pair = SimOptions(start_offset=(0.0, 0.6), gripper_faults=(None, "never-attach"), wind=Wind(2.0, 0.0, 0.5))
    assert SimOptions(start_offset={"uav2": 0.6}, gripper_faults={"uav2": "never-attach"}, wind="2,0,0.5") == pair
    assert SimOptions(start_offset=["uav2=0.6"], gripper_faults="uav2=never-attach", wind="2,0,0.5") == pair
    assert SimOptions(start_offset={"UAV2": 0.6, "1": 0.0}).start_offset == (0.0, 0.6)
    assert SimOptions(start_offset={"uav1": 1}).start_offset == (1.0, 0.0)
    for bad, words in [
        ({"uav3": 0.6}, "unknown UAV 'uav3'"),
        ({"uav2": -1.0}, "non-negative"),
        ({"uav2": "soon"}, "numbers of seconds"),
        ((0.6,), "two values"),
    ]:
        with pytest.raises(dc.InputError, match=words):
            SimOptions(start_offset=bad)
    with pytest.raises(dc.InputError, match="unknown gripper fault"):
        SimOptions(gripper_faults={"uav1": "late"})


def test_import_inside_a_checkout_without_the_core_names_the_fix(tmp_path):
    """A checkout installed elsewhere (pip install .): Python started in it imports its dualcarry/ folder, which
    has the stub _core.pyi but no compiled core. The message says to run elsewhere or install in place."""
    checkout = tmp_path / "checkout"
    shutil.copytree(
        ROOT / "dualcarry", checkout / "dualcarry", ignore=shutil.ignore_patterns("_core*.so", "__pycache__")
    )
    (checkout / "pyproject.toml").write_text((ROOT / "pyproject.toml").read_text())
    (checkout / "rust").mkdir()
    assert (checkout / "dualcarry" / "_core.pyi").is_file()
    r = subprocess.run([sys.executable, "-c", "import dualcarry"], cwd=checkout, capture_output=True, text=True)
    assert r.returncode == 1 and "is dualcarry's source folder, which has no compiled core" in r.stderr
    assert "run from another folder" in r.stderr and "--force-reinstall" not in r.stderr
    r = subprocess.run([sys.executable, "-m", "dualcarry", "--version"], cwd=checkout, capture_output=True, text=True)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(lines) == 1 and "run from another folder" in lines[0], r.stderr


def test_export_names_files_as_documented(tmp_path):
    """`PlanSetup.export(out_dir, formats, stem=None)`: out_dir/STEM.*, STEM the map's name by default, the names
    `dualcarry plan MAP --export` and `dualcarry export -o DIR --stem STEM` give."""
    from click.testing import CliRunner

    from dualcarry.cli import main

    setup = dc.PlanSetup(dc.load_map("without-obstacles"), seed=1)
    files = setup.export(tmp_path / "out", "mrs,csv", stem="np1")
    assert [f.relative_to(tmp_path).as_posix() for f in files] == [
        "out/np1.uav1.txt",
        "out/np1.uav2.txt",
        "out/np1.csv",
    ]
    default = setup.export(tmp_path / "d", "mrs")
    assert [f.name for f in default] == ["without-obstacles.uav1.txt", "without-obstacles.uav2.txt"]
    plan = setup.save(tmp_path / "np1.plan.json")
    r = CliRunner().invoke(
        main, ["export", str(plan), "-f", "mrs,csv", "-o", str(tmp_path / "cli")], catch_exceptions=False
    )
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (tmp_path / "cli").iterdir()) == sorted(f.name for f in files)
    for f in files:
        assert f.read_bytes() == (tmp_path / "cli" / f.name).read_bytes()
