"""The passage check on held-out doors (issue #25 item 3): seeded generated maps
(`dualcarry.maps.generate.doorway_text`, seeds from 1000 on: tests/test_guide_passage.py uses 0-19) with one door,
the only way, of a width drawn uniformly in 0.45-0.65 m, for a pair that needs 0.60 m. The door's width is
recomputed from the map's own two wall polygons (numpy, not the core). Then, each as a whole process:

- `map check` must exit 2 naming the door's width for every door no wider than the pair needs, and exit 0 with
  nothing on stderr for every wider one;
- `plan` (the guided default and `-a rrt`) on each door too narrow must exit 1 with the same width, write no plan
  file, and end within 0.5 s (median wall time over the runs).

Beside them `dualcarry --version` (what starting the process costs). Prints the counts, the median wall time of
each command (and its CPU time, user + sys of the child, which a loaded machine inflates less) and the plan's own
passage check (its `prepare_time`); exits 1 on a wrong answer or a median at or above 0.5 s.

    python3 benches/passage_bench.py                 # 12 maps, 3 repeats each
    python3 benches/passage_bench.py --maps 30 --repeats 5 --first-seed 2000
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

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference_geometry import polygon_gap  # noqa: E402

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


def wall_gap(text: str) -> float:
    """The door's width: the smallest distance between the edges of the map's first two polygons (the wall's two
    pieces), from the map file's numbers (by the independent checker's numpy, not by the core)."""
    import yaml

    first, second = (np.asarray(o["polygon"], dtype=float) for o in yaml.safe_load(text)["obstacles"][:2])
    return polygon_gap(first, second)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--first-seed", type=int, default=1000, help="held out: the tests use seeds 0-19")
    args = ap.parse_args()
    needed = 0.60  # the doorway maps' pair: 2 x uav_radius 0.3 (object 0.2 m)
    rng = np.random.default_rng([args.first_seed, 25])
    widths = rng.uniform(0.45, 0.65, args.maps)
    times: dict[str, list[tuple[float, float]]] = {"--version": [], "map check": [], "plan": [], "plan -a rrt": []}
    checks: dict[str, list[float]] = {"plan": [], "plan -a rrt": []}  # the run's own prepare_time (s)
    wrong = []
    flagged = passed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for seed, drawn in zip(range(args.first_seed, args.first_seed + args.maps), widths):
            path = Path(tmp) / f"doorway-{seed}.yaml"
            text = doorway_text(seed, width=float(drawn))
            path.write_text(text)
            width = wall_gap(text)
            narrow = width <= needed
            flagged += narrow
            passed += not narrow
            out = str(Path(tmp) / "x.plan.json")
            runs = [("--version", ["--version"], 0), ("map check", ["map", "check", str(path)], 2 if narrow else 0)]
            if narrow:
                runs += [
                    ("plan", ["plan", str(path), "-o", out, "--json"], 1),
                    ("plan -a rrt", ["plan", str(path), "-a", "rrt", "-o", out, "--json"], 1),
                ]
            for _ in range(args.repeats):
                for name, cmd, status in runs:
                    wall, cpu, r = timed(cmd)
                    times[name].append((wall, cpu))
                    if name.startswith("plan") and r.stdout.strip():
                        checks[name].append(json.loads(r.stdout)["prepare_time"])
                    said = f"{width:.2f} m wide" in r.stderr and "cannot pass from start to goal" in r.stderr
                    ok = r.returncode == status and not os.path.exists(out)
                    if name != "--version":
                        ok = ok and (said if status else r.stderr == "")
                    if not ok:
                        wrong.append(f"{name} on {path.name} ({width:.4f} m): exit {r.returncode}, {r.stderr.strip()}")
    load = os.getloadavg()
    print(
        f"load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}; {args.maps} maps (seeds {args.first_seed}-"
        f"{args.first_seed + args.maps - 1}) x {args.repeats} repeats; doors {widths.min():.3f}-{widths.max():.3f} m, "
        f"{flagged} no wider than the {needed:.2f} m needed, {passed} wider"
    )
    print(f"{'command':14s} {'median wall (s)':>16s} {'median CPU (s)':>15s}")
    for name, rows in times.items():
        if rows:
            wall = statistics.median(w for w, _ in rows)
            print(f"{name:14s} {wall:16.3f} {statistics.median(c for _, c in rows):15.3f}")
    for name, values in checks.items():
        if values:
            print(f"{name}: the passage check inside (prepare_time), median {statistics.median(values) * 1e3:.1f} ms")
    slow = [n for n in ("plan", "plan -a rrt") if times[n] and statistics.median(w for w, _ in times[n]) >= TARGET]
    for line in wrong:
        print("WRONG:", line)
    if slow:
        print(f"SLOW: {', '.join(slow)}: median wall time at or above {TARGET} s")
    print("all answers right" if not wrong else f"{len(wrong)} wrong answers")
    return 1 if wrong or slow else 0


if __name__ == "__main__":
    sys.exit(main())
