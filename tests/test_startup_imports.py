"""Issue #25 item 7: the heavy libraries load only where they are used. Each check runs a fresh interpreter and
reads its own sys.modules (the figures, timed on whole processes, are benches/startup_bench.py's)."""

import json
import subprocess
import sys

HEAVY = ("matplotlib", "scipy", "dask", "distributed", "rosbags", "toppra", "pyarrow")

# Runs the command line in this interpreter as the `dualcarry` script does, then prints (whatever the exit
# status) its exit status and which heavy modules it loaded, as JSON on the last line of stdout.
PROBE = """
import json, sys
heavy = {heavy!r}
sys.argv = ["dualcarry", *sys.argv[1:]]
from dualcarry.cli import main
try:
    main(prog_name="dualcarry")
except SystemExit as end:
    status = end.code
print(json.dumps({{"status": status, "loaded": [m for m in heavy if m in sys.modules]}}))
"""


def probe(*args, cwd):
    r = subprocess.run(
        [sys.executable, "-c", PROBE.format(heavy=HEAVY), *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1])


def test_import_dualcarry_loads_no_heavy_library(tmp_path):
    code = f"import sys, dualcarry; print([m for m in {HEAVY!r} if m in sys.modules])"
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == "[]", (r.stdout, r.stderr)


def test_plan_without_plot_loads_no_heavy_library_and_with_plot_draws(tmp_path):
    r = probe("plan", "narrow-passage-1", "--export", "mrs,csv", cwd=tmp_path)
    assert r == {"status": 0, "loaded": []}
    assert (tmp_path / "narrow-passage-1.plan.json").is_file() and (tmp_path / "narrow-passage-1.csv").is_file()
    # the same check sees matplotlib when it is used: --plot loads it
    r = probe("plan", "narrow-passage-1", "--plot", tmp_path / "np1.png", cwd=tmp_path)
    assert r["status"] == 0 and "matplotlib" in r["loaded"] and (tmp_path / "np1.png").is_file()


def test_version_and_map_check_load_no_heavy_library(tmp_path):
    assert probe("--version", cwd=tmp_path) == {"status": 0, "loaded": []}
    assert probe("map", "check", "narrow-passage-1", cwd=tmp_path) == {"status": 0, "loaded": []}


def test_map_check_does_not_load_hashlib_and_a_plan_still_records_the_map_identity(tmp_path):
    """hashlib's OpenSSL takes milliseconds to load: the map's sha256 is worked out when something asks for it."""
    r = subprocess.run(
        [sys.executable, "-c", PROBE.format(heavy=("hashlib",)), "map", "check", "narrow-passage-1"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0 and json.loads(r.stdout.splitlines()[-1]) == {"status": 0, "loaded": []}, r.stderr
    from dualcarry.maps import load_map

    m = load_map("narrow-passage-1")
    assert m.sha256 == __import__("hashlib").sha256(m.file.read_bytes()).hexdigest()
