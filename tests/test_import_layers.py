"""import-linter's contracts (pyproject's ``[tool.importlinter]``, run by scripts/test as ``lint-imports``) hold on
the package, and break when an import against the layer order is added: a copy of the package with one extra
import, at the top of a module or deferred inside a function, fails them."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

LINT = "import sys; from importlinter.cli import lint_imports_command; sys.exit(lint_imports_command())"


def lint(root: Path) -> subprocess.CompletedProcess[str]:
    """``lint-imports`` in ``root``: the package found there, checked against the contracts of its pyproject.toml."""
    env = {**os.environ, "PYTHONPATH": str(root)}
    return subprocess.run(
        [sys.executable, "-c", LINT, "--no-cache", "--no-logo"],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
    )


@pytest.fixture(scope="module")
def copy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The package's Python sources and pyproject.toml in a folder of their own."""
    root = tmp_path_factory.mktemp("layers")
    shutil.copytree(ROOT / "dualcarry", root / "dualcarry", ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", root / "pyproject.toml")
    return root


def test_the_contracts_hold_on_the_package():
    r = lint(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert " 0 broken" in r.stdout, r.stdout


def test_the_unchanged_copy_keeps_them(copy):
    r = lint(copy)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.parametrize(
    ("module", "line", "broken"),
    [
        # maps reaching up into planning, deferred inside a function
        (
            "maps/model.py",
            "def _upward():\n    from ..planning import plan\n",
            "- dualcarry.maps.model -> dualcarry.planning (l.",
        ),
        # planning knowing trajectories (the pipeline above both owns that)
        (
            "planning/core.py",
            "from ..trajectories import timing\n",
            "- dualcarry.planning.core -> dualcarry.trajectories.timing (l.",
        ),
        # the flight-log analysis and the gripper beside each other
        (
            "analysis/metrics.py",
            "from ..gripper import protocol\n",
            "- dualcarry.analysis.metrics -> dualcarry.gripper.protocol (l.",
        ),
        # inside maps: the YAML node toolkit below the loader
        ("maps/yamlnodes.py", "from . import loader\n", "- dualcarry.maps.yamlnodes -> dualcarry.maps.loader (l."),
    ],
)
def test_an_import_against_the_order_breaks_them(copy, module, line, broken):
    path = copy / "dualcarry" / module
    original = path.read_text(encoding="utf-8")
    try:
        path.write_text(original + "\n\n" + line, encoding="utf-8")
        r = lint(copy)
    finally:
        path.write_text(original, encoding="utf-8")
    assert r.returncode == 1, r.stdout + r.stderr
    assert " 0 broken" not in r.stdout and broken in r.stdout, r.stdout
