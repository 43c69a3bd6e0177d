"""Whole-process times of the commands a user types most (issue #25 item 7): `dualcarry --version` (target
0.15 s), `dualcarry plan narrow-passage-1` with its smoothing, timing and plan file (0.3 s), `dualcarry map check`
(0.2 s). Each command runs as the installed `dualcarry` script would run it, in a fresh process in an empty
folder, several times; the median wall time is compared with its target. The CPU time of the child (user +
sys), which a loaded machine inflates less than the wall time, and the load average are printed beside it.

    python3 benches/startup_bench.py              # 7 runs of each command
    python3 benches/startup_bench.py --runs 15 --json

Beside them, the floor on this machine now: a bare Python start, and one that imports numpy, yaml and click (what
every command but --version needs). Also printed: which heavy libraries each command imported (matplotlib,
scipy, dask, distributed, rosbags, toppra, pyarrow, mcap), from the child's own sys.modules; none of them is
needed by these commands.
Exits 1 when a median is above its target.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

#: command -> (arguments, target median wall time in s)
COMMANDS: dict[str, tuple[list[str], float]] = {
    "--version": (["--version"], 0.15),
    "plan narrow-passage-1": (["plan", "narrow-passage-1"], 0.30),
    "map check narrow-passage-1": (["map", "check", "narrow-passage-1"], 0.20),
}
HEAVY = ("matplotlib", "scipy", "dask", "distributed", "rosbags", "toppra", "pyarrow", "mcap")

# Runs the command line in this process as the console script does; when the process ends (whatever its exit
# status), writes the heavy modules it loaded into the file named by the first argument.
PROBE = """
import atexit, sys
out = sys.argv.pop(1)
atexit.register(lambda: open(out, "w").write(" ".join(m for m in {heavy!r} if m in sys.modules)))
sys.argv[0] = "dualcarry"
from dualcarry.cli import main
main(prog_name="dualcarry")
"""


def script() -> list[str]:
    """The installed `dualcarry` console script beside this Python, else `python -m dualcarry`."""
    found = shutil.which("dualcarry", path=os.path.dirname(sys.executable))
    return [found] if found else [sys.executable, "-m", "dualcarry"]


def timed(cmd: list[str], cwd: str) -> tuple[float, float, int]:
    """(wall s, child CPU s, exit status) of one process. Waited for with a blocking wait4, which returns the
    moment the child ends (subprocess's wait with a timeout polls, in sleeps of up to 50 ms, and rounded every
    time up to its next poll) and gives that child's own CPU time."""
    clock = time.perf_counter()
    child = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - clock
    child.returncode = os.waitstatus_to_exitcode(status)  # reaped here: tell Popen, so it does not wait again
    return wall, usage.ru_utime + usage.ru_stime, child.returncode


def heavy_imports(args: list[str], cwd: str) -> list[str]:
    """The heavy libraries a run of ``args`` imported."""
    out = os.path.join(cwd, ".imported")
    code = PROBE.format(heavy=HEAVY)
    subprocess.run([sys.executable, "-c", code, out, *args], cwd=cwd, capture_output=True, timeout=120)
    if not os.path.exists(out):  # the command did not get as far as its exit handler
        return ["(not run)"]
    with open(out) as fh:
        return fh.read().split()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args()
    base = script()
    rows = {}
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as empty:
        for name, (words, target) in COMMANDS.items():
            timed([*base, *words], empty)  # one warm-up: the page cache, the .pyc files
            runs = [timed([*base, *words], empty) for _ in range(args.runs)]
            failed = sorted({s for _, _, s in runs if s != 0})
            rows[name] = {
                "median_wall": statistics.median(w for w, _, _ in runs),
                "min_wall": min(w for w, _, _ in runs),
                "median_cpu": statistics.median(c for _, c, _ in runs),
                "target": target,
                "exit_status": failed or [0],
                "heavy_imports": heavy_imports(words, empty),
            }
    python = [sys.executable, "-c", "pass"]
    floor = [sys.executable, "-c", "import numpy, yaml, click"]  # what every command but --version imports
    with tempfile.TemporaryDirectory() as empty:
        bare = statistics.median(timed(python, empty)[0] for _ in range(args.runs))
        deps = statistics.median(timed(floor, empty)[0] for _ in range(args.runs))
    load = os.getloadavg()
    summary = {
        "command": base,
        "runs": args.runs,
        "load_average_before": load_before,
        "load_average_after": load,
        "cpus": os.cpu_count(),
        "python_startup": bare,
        "numpy_yaml_click_import": deps,
        "commands": rows,
    }
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        print(
            f"load average {load_before[0]:.1f} before, {load[0]:.1f} after, {os.cpu_count()} cores; "
            f"{args.runs} runs each; bare Python start {bare:.3f} s, with numpy, yaml and click imported "
            f"{deps:.3f} s; {' '.join(base)}"
        )
        print(
            f"{'command':28s} {'median wall':>11s} {'min wall':>9s} {'median CPU':>10s} {'target':>7s}  heavy imports"
        )
        for name, r in rows.items():
            mark = "ok" if r["median_wall"] <= r["target"] else "SLOW"
            if r["exit_status"] != [0]:
                mark = f"FAILED (exit status {r['exit_status']})"
            print(
                f"{name:28s} {r['median_wall']:11.3f} {r['min_wall']:9.3f} {r['median_cpu']:10.3f} "
                f"{r['target']:7.2f}  {' '.join(r['heavy_imports']) or '-'}  {mark}"
            )
    bad = [n for n, r in rows.items() if r["median_wall"] > r["target"] or r["exit_status"] != [0]]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
