#!/usr/bin/env python3
"""Behaviour unchanged, byte for byte: `plan --json` and every export on every shipped map, before and after a change.

    python3 scripts/compare_outputs.py record OUT [--python PY] [--pythonpath DIR]   # writes OUT/<map>/...
    python3 scripts/compare_outputs.py compare BEFORE AFTER                           # exit 1 on a difference

`record` runs, for each map `dualcarry map list` names: `plan MAP --json --export all` (plan file, MRS, CSV, JSON,
MCAP) and `export PLAN -f all --dt 0.1` (the re-sampled exports), with the given interpreter (default: this one)
and, with --pythonpath, another checkout's package first on the path (e.g. a `git archive` of the old commit with
its built `_core` copied in). `compare` compares every file of the two folders byte for byte; JSON files that
differ are compared again with the fields that cannot be equal masked: the wall-clock times (`prepare_time`,
`plan_time`, `total_time`, `best_cost_progress[].time`) and the map's `file` (the checkout's own path). PNGs are
not compared (matplotlib's metadata). It prints what differs.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

MASKED = {"prepare_time", "plan_time", "total_time", "time", "file"}


def record(out: Path, python: str, pythonpath: str | None) -> None:
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath

    def dualcarry(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
        return subprocess.run([python, "-m", "dualcarry", *args], cwd=cwd, env=env, capture_output=True, text=True)

    out.mkdir(parents=True, exist_ok=False)
    listed = dualcarry("map", "list", "--json", cwd=out)
    for name in (m["name"] for m in json.loads(listed.stdout)):
        here = out / name
        here.mkdir()
        plan = dualcarry("plan", name, "-o", f"{name}.plan.json", "--json", "--export", "all", cwd=here)
        (here / "plan.stdout.json").write_text(plan.stdout)
        (here / "plan.status").write_text(f"{plan.returncode}\n")
        again = dualcarry("export", f"{name}.plan.json", "-f", "all", "-o", "re", "--dt", "0.1", cwd=here)
        (here / "export.stdout").write_text(again.stdout)
        (here / "export.status").write_text(f"{again.returncode}\n")
        print(f"{name}: plan exit {plan.returncode}, export exit {again.returncode}")


def _mask(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: "<masked>" if k in MASKED else _mask(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_mask(v) for v in value]
    return value


def compare(before: Path, after: Path) -> int:
    a = {p.relative_to(before) for p in before.rglob("*") if p.is_file()}
    b = {p.relative_to(after) for p in after.rglob("*") if p.is_file()}
    bad = [f"only in one: {rel}" for rel in sorted(a ^ b)]
    compared = 0
    for rel in sorted(a & b):
        if rel.suffix == ".png":
            continue
        compared += 1
        x, y = (before / rel).read_bytes(), (after / rel).read_bytes()
        if x == y:
            continue
        if rel.suffix == ".json":
            try:
                if _mask(json.loads(x)) == _mask(json.loads(y)):
                    continue
            except ValueError:
                pass
        bad.append(f"differs: {rel}")
    for line in bad:
        print(line)
    print(f"{compared} files compared, {len(bad)} differ")
    return 1 if bad else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    rec = sub.add_parser("record")
    rec.add_argument("out", type=Path)
    rec.add_argument("--python", default=sys.executable)
    rec.add_argument("--pythonpath")
    cmp = sub.add_parser("compare")
    cmp.add_argument("before", type=Path)
    cmp.add_argument("after", type=Path)
    args = ap.parse_args()
    if args.what == "record":
        record(args.out.resolve(), args.python, args.pythonpath)
        return 0
    return compare(args.before, args.after)


if __name__ == "__main__":
    sys.exit(main())
