#!/usr/bin/env python3
"""The clearance margin as a tracker flies it (issue #23 item 1), judged by the independent checker.

    python3 benches/clearance_bench.py [--seeds 10] [--first-seed 0] [--kinds corridor,...|forced|all]
        [--no-shipped] [--margin M] [--out rows.jsonl]

Every shipped map and every generated map (`dualcarry.maps.generate.generated_map`, the kinds asked for: all of
`KINDS` by default, `forced` for `FORCED_KINDS`; seeds first-seed .. first-seed + seeds − 1) is planned as
`dualcarry plan` does (seed 1, smoothing on), its CSV export written and read back, and the CSV's samples and the
straight lines between consecutive samples checked by tests/reference_geometry.py (plain numpy, no code shared
with the core): **contact** (a sample or a line touching an obstacle or leaving the border, margin 0) and
**short** (a sample or line nearer than the margin it must keep: the map's `clearance_margin`, except within a
reported narrowed place's reach, where the place's kept margin). A narrowed place is **unjustified** when the
reference measures more room there (the point's clearance less the pair's half width) than the margin plus the
chord allowance. `--margin` overrides every map's margin. Quote the machine load (`uptime`) with any time.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

os.environ.setdefault("RAYON_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import numpy as np  # noqa: E402
from reference_geometry import Geometry  # noqa: E402

import dualcarry as dc  # noqa: E402
from dualcarry.errors import DualcarryError  # noqa: E402
from dualcarry.maps.clearance import CHORD_ALLOWANCE  # noqa: E402
from dualcarry.maps.generate import FORCED_KINDS, KINDS, generated_map  # noqa: E402
from dualcarry.maps.shipped import shipped_names  # noqa: E402
from dualcarry.trajectories import write_csv  # noqa: E402

#: CSV lengths are written to 1 µm: a margin is judged to this much less.
CSV_ROUNDING = 2e-6
#: How fast the core's narrowed margin rises away from a place (`_core`'s `ZONE_SLOPE`, rust/world/margin.rs).
SLOPE = 0.5


def csv_configs(path: Path) -> np.ndarray:
    """The (N, 4) configurations x1, y1, x2, y2 of an exported CSV, as a tracker reads it."""
    rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return np.ascontiguousarray(rows[:, [1, 2, 5, 6]])


def segment_distance(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(N,) metres from point p to each configuration's UAV-to-UAV segment."""
    a, b = q[:, :2], q[:, 2:]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    return np.asarray(np.hypot(*(a + t[:, None] * d - p).T))


def required(q: np.ndarray, asked: float, places: list[dict[str, Any]], reach: float) -> np.ndarray:
    """The margin each sample (N,) must keep: the asked one, less within a narrowed place's reach."""
    need = np.full(len(q), asked)
    for p in places:
        near = segment_distance(np.array(p["place"], dtype=float), q) - reach
        need = np.minimum(need, p["margin"] + SLOPE * np.maximum(near, 0.0))
    return np.minimum(need, asked)


def judge(m: dc.maps.Map, label: str) -> dict[str, Any]:
    row: dict[str, Any] = {"map": label, "margin": m.flight.clearance_margin}
    clock = time.perf_counter()
    try:
        doc = dc.PlanSetup(m, seed=1).document()
    except DualcarryError as err:
        row.update(planned=False, why=str(err), seconds=round(time.perf_counter() - clock, 2))
        return row
    row["seconds"] = round(time.perf_counter() - clock, 2)
    if not doc.success or doc.trajectory is None:
        row.update(planned=False, why=str(doc.stats.get("stop")))
        return row
    with tempfile.TemporaryDirectory() as tmp:
        path = write_csv(doc.trajectory, Path(tmp) / "plan.csv")
        q = csv_configs(path)
    g = Geometry.from_map(m)
    report = doc.stats["clearance"]
    places = report["narrowed"]
    f = m.formation
    asked = m.flight.clearance_margin
    reach = f.uav_radius + asked + CHORD_ALLOWANCE
    ok0 = g.feasible(q)
    lines0 = g.motion_feasible(q[:-1], q[1:])
    need = required(q, asked, places, reach) if not report["relaxed"] else np.zeros(len(q))
    line_need = np.minimum(need[:-1], need[1:]) - CSV_ROUNDING
    clear = g.pair_clearance(q)
    lines = g.motion_feasible(q[:-1], q[1:], margin=np.maximum(line_need, 0.0))
    half = max(2 * f.uav_radius, f.object_width) / 2
    ends = [((a[0] + a[2]) / 2, (a[1] + a[3]) / 2) for a in (m.start_config, m.goal_config)]
    unjustified = 0
    for p in places if not report["relaxed"] else []:
        at_end = any(np.hypot(p["place"][0] - x, p["place"][1] - y) < 1e-3 for x, y in ends)
        room = float(g.point_clearance(np.array([p["place"]]))[0]) - half
        if not at_end and room >= asked + CHORD_ALLOWANCE + 1e-3:
            unjustified += 1
    row.update(
        planned=True,
        samples=len(q),
        relaxed=report["relaxed"],
        narrowed=len(places),
        narrowed_min=min((p["margin"] for p in places), default=None),
        contact=int((~ok0).sum() + (~lines0).sum()),
        short=int((clear < need - CSV_ROUNDING).sum() + (~lines).sum()),
        unjustified=unjustified,
        min_clearance=doc.stats["figures"]["flown"]["min_clearance"],
        # at margin 0: how the curve was made (docs/maps.md, "Without a margin")
        along=("unsmoothed" if report.get("unsmoothed") else "strict" if report.get("strict_shortcuts") else "kept")
        if report.get("allowance_along")
        else None,
    )
    return row


def maps(args: argparse.Namespace) -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    if not args.no_shipped:
        out += [(name, lambda name=name: dc.load_map(name)) for name in shipped_names()]
    kinds = {"all": KINDS, "forced": FORCED_KINDS}.get(args.kinds, tuple(args.kinds.split(",")))
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        out += [(f"{k}-{seed}", lambda k=k, seed=seed: generated_map(k, seed)) for k in kinds]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--kinds", default="all")
    ap.add_argument("--no-shipped", action="store_true")
    ap.add_argument("--margin", type=float, default=None)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    rows = []
    sink = args.out.open("w") if args.out else None
    for label, make in maps(args):
        m = make()
        if args.margin is not None:
            m = dc.maps.Map(**{**_fields(m), "flight": replace(m.flight, clearance_margin=args.margin)})
        row = judge(m, label)
        rows.append(row)
        print(json.dumps(row), flush=True)
        if sink:
            sink.write(json.dumps(row) + "\n")
            sink.flush()
    planned = [r for r in rows if r["planned"]]
    print(
        f"\n{len(rows)} maps, {len(planned)} planned ({sum(r['relaxed'] for r in planned)} relaxed, "
        f"{sum(r['narrowed'] > 0 for r in planned)} narrowed); contact: {sum(r['contact'] for r in planned)}; "
        f"short of the margin: {sum(r['short'] for r in planned)}; unjustified narrowings: "
        f"{sum(r['unjustified'] for r in planned)}; smallest flown clearance "
        f"{min((r['min_clearance'] for r in planned), default=float('nan')):.4f} m; "
        f"not planned: {[r['map'] for r in rows if not r['planned']]}"
    )


def _fields(m: dc.maps.Map) -> dict[str, Any]:
    keys = ("name", "description", "file", "sha256", "border", "obstacles", "formation", "start", "goal", "flight")
    return {k: getattr(m, k) for k in keys} | {"occupancy": m.occupancy, "object": m.object}


if __name__ == "__main__":
    main()
