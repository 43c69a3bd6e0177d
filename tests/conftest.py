import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

from dualcarry.maps.shipped import SHIPPED_DIR

# Property tests draw the same examples at every run (issue #23: the suite run twice runs the same tests with the
# same seeds); a test's own @settings inherit this profile. No example database: nothing carries between runs.
settings.register_profile("dualcarry", derandomize=True, database=None)
settings.load_profile("dualcarry")

ROOT = Path(__file__).resolve().parents[1]
#: The shipped maps (package data); commands also take them by name (`dualcarry plan forest`).
MAPS = SHIPPED_DIR
#: Files the tests read, kept in the repository (tests/data/README.md names each file's source and licence).
DATA = ROOT / "tests" / "data"


def run_cli(*args, input=None, timeout=120):
    """Runs `dualcarry ARGS` in a fresh interpreter, as a user would; returns the CompletedProcess."""
    return subprocess.run(
        [sys.executable, "-m", "dualcarry", *map(str, args)],
        capture_output=True,
        text=True,
        input=input,
        timeout=timeout,
    )


def assert_one_line_error(result, status, *fragments):
    """A clean failure: the exit status, exactly one line on stderr with every fragment, no traceback."""
    assert result.returncode == status, (result.returncode, result.stdout, result.stderr)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


@pytest.fixture
def map_paths():
    return sorted(MAPS.glob("*.yaml"))


@pytest.fixture
def ros_graph():
    """A ROS 2 graph of the test's own (tests/ros_helpers.py); skips the test when the ROS 2 extra is missing."""
    from ros_helpers import open_graph

    with open_graph() as graph:
        yield graph


def pytest_collection_modifyitems(items):
    """The tests that fly a real ROS 2 graph in real time are marked `realtime`: `scripts/test` runs them on
    their own after the rest (which runs on every core, pytest-xdist), so no other test competes with their
    nodes for the cores."""
    for item in items:
        if item.path.name.startswith("test_ros_"):
            item.add_marker(pytest.mark.realtime)
