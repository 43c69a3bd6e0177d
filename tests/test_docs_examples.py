"""The examples in the README and the user reference run as printed, so they cannot rot: every `sh` block of the
README as one shell script in an empty folder (a real emulated gripper on a pty included), every `python` block
of README.md, docs/reference.md and docs/trajectories.md, and the reference's example map file."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

import dualcarry as dc

#: Lines of the README's shell blocks that a test cannot run: the CI.
NOT_RUN = ("scripts/test",)
#: The quick start installs and runs the main job in one line; the test runs the part after the install.
INSTALL_AND = "python3 -m pip install . && "


def blocks(path: Path, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", path.read_text(encoding="utf-8"), re.S | re.M)


def test_readme_shell_examples_run_in_an_empty_folder(tmp_path):
    lines = [line for block in blocks(ROOT / "README.md", "sh") for line in block.splitlines() if line.strip()]
    assert lines[0].startswith(INSTALL_AND), "the first command installs and runs the main job"
    lines[0] = lines[0].removeprefix(INSTALL_AND)
    skipped = [line for line in lines if line.strip() in NOT_RUN]
    assert sorted(skipped) == ["scripts/test"]  # nothing else is left out
    script = "set -euo pipefail\n" + "\n".join(line for line in lines if line.strip() not in NOT_RUN) + "\n"
    assert "dualcarry map list" in script and "dualcarry plan narrow-passage-1" in script
    assert "dualcarry bench --runs 2" in script
    # the `dualcarry` script of this interpreter's environment, first on PATH
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    done = subprocess.run(
        ["bash", "-c", script],
        cwd=tmp_path,
        env=env,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, (done.stdout[-3000:], done.stderr[-3000:])
    assert "Traceback" not in done.stderr
    for name in ("narrow-passage-1.plan.json", "narrow-passage-1.png", "complex.png", "forest.plan.json"):
        assert (tmp_path / name).is_file(), name
    assert (tmp_path / "forest.uav1.txt").is_file() and (tmp_path / "out" / "forest.mcap").is_file()
    assert '"gripper_on": true' in done.stdout  # the emulated gripper answered `status --json`


@pytest.mark.parametrize(
    "doc",
    ["README.md", "docs/reference.md", "docs/trajectories.md"],
)
def test_python_examples_run(doc, tmp_path):
    code = blocks(ROOT / doc, "python")
    assert code, f"{doc} has no python example"
    for i, block in enumerate(code):
        done = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, capture_output=True, text=True, timeout=180)
        assert done.returncode == 0, (doc, i, block, done.stderr[-3000:])


def test_reference_example_map_is_a_valid_map(tmp_path):
    (example,) = blocks(ROOT / "docs" / "reference.md", "yaml")
    path = tmp_path / "hall-b.yaml"
    path.write_text(example)
    m = dc.load_map(path)
    assert m.name == "hall-b" and len(m.obstacles) == 3
    # the reference's worked example of which UAV is which: yaw 90°, UAV1 behind (south), UAV2 ahead
    assert m.start_config == pytest.approx([5.0, 6.5, 5.0, 9.5], abs=1e-12)
