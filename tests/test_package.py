import json
import subprocess
import sys
import tomllib
from importlib.metadata import version
from pathlib import Path

import dualcarry

ROOT = Path(__file__).resolve().parents[1]


def test_the_version_is_written_once_in_cargo_toml():
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text())["package"]["version"]
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert "version" not in project and "version" in project["dynamic"]
    assert dualcarry.__version__ == cargo == version("dualcarry")


def test_cli_version():
    out = subprocess.run([sys.executable, "-m", "dualcarry", "--version"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert dualcarry.__version__ in out.stdout


def test_the_shipped_maps_have_one_source_the_top_level_maps_folder():
    from dualcarry.maps.shipped import SHIPPED_DIR, shipped_names

    assert SHIPPED_DIR.resolve() == (ROOT / "maps").resolve()
    assert shipped_names() == sorted(p.stem for p in (ROOT / "maps").glob("*.yaml")) and shipped_names()
    link = ROOT / "dualcarry" / "data" / "maps"
    assert link.is_symlink() and link.readlink() == Path("..", "..", "maps"), "dualcarry/data/maps -> ../../maps"
    inside = [p for p in (ROOT / "dualcarry").rglob("*.yaml") if not p.is_relative_to(link)]
    assert not inside, f"a map file inside the package: maps/ is the one source: {inside}"


def test_the_build_carries_the_maps_inside_the_package_and_the_folder_into_the_sdist():
    """The wheel takes the maps through the package's link (scripts/check-wheel runs `map list` from an installed
    wheel and finds no top-level `maps` folder in site-packages); the sdist keeps maps/ itself."""
    maturin = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["maturin"]
    include = {entry["path"]: entry["format"] for entry in maturin.get("include", []) if isinstance(entry, dict)}
    assert include.get("dualcarry/data/maps/*.yaml") == "wheel" and include.get("maps/*.yaml") == "sdist"
    assert not [path for path, format in include.items() if path.startswith("maps/") and "wheel" in format]


def test_map_list_names_every_shipped_map_from_any_folder(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "dualcarry", "map", "list", "--json"], cwd=tmp_path, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    listed = json.loads(out.stdout)
    assert [m["name"] for m in listed] == sorted(p.stem for p in (ROOT / "maps").glob("*.yaml"))
