"""Whole-process times of `map check` and of a `plan` that fails fast on a door too narrow for the pair (issue #25
item 3: well under 0.5 s), on seeded generated maps (`dualcarry.maps.generate.doorway_map`), beside
`dualcarry --version` measured in the same run (what starting the process costs).

    python3 benches/passage_bench.py                 # 6 maps, doors 0.45-0.59 m, 3 repeats each
    python3 benches/passage_bench.py --maps 10 --repeats 5

Prints the median wall time of each command (and its CPU time, user + sys of the child, which a loaded machine
inflates less) and the plan's own passage check (its `prepare_time`); exits 1 when a failing plan's median wall
time is 0.5 s or more, or when a command's answer is not the expected one (map check: exit 2 naming the door;
plan: exit 1 with the same width, no plan file).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from dualcarry.maps.generate import doorway_text

TARGET = 0.5  # s, wall time of a plan that fails on a door too narrow


def timed(args: list[str]) -> tuple[float, float, subprocess.CompletedProcess[str]]:
    """(wall s, child CPU s, result) of one process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    clock = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "dualcarry", *args], capture_output=True, text=True, timeout=120)
    wall = time.perf_counter() - clock
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", type=int, default=6)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    widths = np.random.default_rng(25).uniform(0.45, 0.59, args.maps)  # all narrower than the 0.60 m needed
    times: dict[str, list[tuple[float, float]]] = {"--version": [], "map check": [], "plan": [], "plan -a rrt": []}
    checks: dict[str, list[float]] = {"plan": [], "plan -a rrt": []}  # the run's own prepare_time (s)
    wrong = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed, width in enumerate(widths):
            path = Path(tmp) / f"doorway-{seed}.yaml"
            path.write_text(doorway_text(seed, width=float(width)))
            out = str(Path(tmp) / "x.plan.json")
            for _ in range(args.repeats):
                for name, cmd, status in [
                    ("--version", ["--version"], 0),
                    ("map check", ["map", "check", str(path)], 2),
                    ("plan", ["plan", str(path), "-o", out, "--json"], 1),
                    ("plan -a rrt", ["plan", str(path), "-a", "rrt", "-o", out, "--json"], 1),
                ]:
                    wall, cpu, r = timed(cmd)
                    times[name].append((wall, cpu))
                    if name.startswith("plan") and r.stdout.strip():
                        checks[name].append(json.loads(r.stdout)["prepare_time"])
                    said = f"{width:.2f} m wide" in r.stderr and "cannot pass from start to goal" in r.stderr
                    if r.returncode != status or (status and not said) or os.path.exists(out):
                        wrong.append(f"{name} on {path.name} ({width:.3f} m): exit {r.returncode}, {r.stderr.strip()}")
    load = os.getloadavg()
    print(f"load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}; {args.maps} maps x {args.repeats} repeats")
    print(f"{'command':14s} {'median wall (s)':>16s} {'median CPU (s)':>15s}")
    for name, rows in times.items():
        print(f"{name:14s} {statistics.median(w for w, _ in rows):16.3f} {statistics.median(c for _, c in rows):15.3f}")
    for name, values in checks.items():
        print(f"{name}: the passage check inside (prepare_time), median {statistics.median(values) * 1e3:.1f} ms")
    slow = [n for n in ("plan", "plan -a rrt") if statistics.median(w for w, _ in times[n]) >= TARGET]
    for line in wrong:
        print("WRONG:", line)
    if slow:
        print(f"SLOW: {', '.join(slow)}: median wall time at or above {TARGET} s")
    return 1 if wrong or slow else 0


if __name__ == "__main__":
    sys.exit(main())
