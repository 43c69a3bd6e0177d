"""The object's physics in a held-out mission (issue #24): plans through seeded generated maps
(`dualcarry.maps.generate.random_map`, not the shipped maps), a heavier object on shorter strings than the
defaults, flown with and without the setpoint handshake under a 0.6 s start offset of UAV 2, a 1 s stall of UAV 1's
computer and wind. Reported per case, over the seeds whose plan succeeded: the object's largest swing, the least
and the largest string tension (against the hang at rest at the ideal distance), the least thrust margin, the slack
time, and the static check (the strings' vertical forces on the UAVs against the hanging weight at the end of the
plan flight).

    python benches/object_mission.py [--seeds 6] [--mass 3.0] [--string-length 0.5] [--json]

Tuning is done on other maps and another object (docs/simulation.md, "Time scaling"), e.g.
``--first-seed 11 --mass 2.5 --string-length 0.6 --sync-ramp 1.5``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import dualcarry as dc  # noqa: E402
from dualcarry.maps.generate import random_map  # noqa: E402
from dualcarry.pipeline import finish  # noqa: E402
from dualcarry.simulation import ObjectParams, SimOptions, Stall, Wind  # noqa: E402
from dualcarry.simulation.result import object_numbers  # noqa: E402

#: The disturbances, each flown with and without the handshake.
CASES: dict[str, dict[str, Any]] = {
    "offset 0.6 s": {"start_offset": (0.0, 0.6)},
    "stall 1 s": {"stalls": (Stall(0, 10.0, 1.0),)},
    "wind 2 m/s, gusts 0.5": {"wind": Wind(2.0, 0.0, 0.5), "start_offset": (0.0, 0.6)},
}


def figures(r: Any) -> dict[str, Any]:
    s = r.summary
    o = s["object"]
    tension = o["tension"] or {}
    one = object_numbers(s)  # the sweep's columns: one definition each
    return {
        "state": s["mission_state"],
        "swing_max_deg": one["max_swing"],
        "tension_max": one["peak_tension"],
        "tension_min": min((t["min"] for t in tension.values()), default=None),
        "nominal_tension": o["nominal_tension"],
        "thrust_margin": one["min_thrust_margin"],
        "slack_time": one["slack_time"],
        "static_error": (o["static_check"] or {}).get("relative_error"),
        "max_deviation": s["max_deviation"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--mass", type=float, default=3.0, help="the object's mass (kg; default 1.5)")
    ap.add_argument("--string-length", type=float, default=0.5, help="m (the default is derived: 0.69 m)")
    ap.add_argument("--first-seed", type=int, default=1, help="maps random_map(first-seed ...); default 1")
    ap.add_argument(
        "--sync-ramp", type=float, default=SimOptions.sync_ramp, help="the handshake's time scaling, s (the default)"
    )
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    obj = ObjectParams(mass=args.mass, string_length=args.string_length)
    rows: dict[str, dict[str, list[dict[str, Any]]]] = {c: {"sync": [], "no sync": []} for c in CASES}
    used = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        m = random_map(seed)
        result = dc.plan(m, algorithm="trrt-path", seed=1)
        if not result.success:
            continue
        used.append(seed)
        doc = finish(result)
        for case, kw in CASES.items():
            for label, sync in (("sync", True), ("no sync", False)):
                opts = SimOptions(sync=sync, sync_ramp=args.sync_ramp, object=obj, seed=seed, **kw)
                r = dc.simulate(doc, opts, map=m)
                rows[case][label].append(figures(r))
    report: dict[str, Any] = {"seeds": used, "object": {"mass": args.mass, "string_length": args.string_length}}
    report["sync_ramp"] = args.sync_ramp
    report["load_average"] = os.getloadavg()
    for case, by in rows.items():
        report[case] = {}
        for label, runs in by.items():
            col = {k: [run[k] for run in runs] for k in runs[0]} if runs else {}
            report[case][label] = {
                "done": sum(s == "done" for s in col.get("state", [])),
                "swing_max_deg": float(np.max(col["swing_max_deg"])) if runs else None,
                "swing_max_deg_median": float(np.median(col["swing_max_deg"])) if runs else None,
                "tension_max": float(np.max(col["tension_max"])) if runs else None,
                "tension_min": float(np.min(col["tension_min"])) if runs else None,
                "nominal_tension": col["nominal_tension"][0] if runs else None,
                "thrust_margin_min": float(np.min(col["thrust_margin"])) if runs else None,
                "slack_time_max": float(np.max(col["slack_time"])) if runs else None,
                "static_error_max": float(np.nanmax([e for e in col["static_error"] if e is not None] or [np.nan])),
                "max_deviation_max": float(np.max(col["max_deviation"])) if runs else None,
                "runs": runs,
            }
    if args.json:
        print(json.dumps(report, indent=1))
        return
    nominal = report[next(iter(CASES))]["sync"]["nominal_tension"]
    print(
        f"seeds {used}; object {args.mass:g} kg on {args.string_length:g} m strings; at rest {nominal:.1f} N; "
        f"sync ramp {args.sync_ramp:g} s"
    )
    print(
        f"{'case':24} {'':8} {'done':>5} {'swing max':>10} {'median':>7} {'tension min-max':>16} {'margin':>7} "
        f"{'slack':>6} "
        f"{'static':>8} {'|d-l|':>6}"
    )
    for case in CASES:
        for label in ("sync", "no sync"):
            f = report[case][label]
            print(
                f"{case:24} {label:8} {f['done']:>5} {f['swing_max_deg']:>9.1f}° {f['swing_max_deg_median']:>6.1f}° "
                f"{f['tension_min']:>6.1f}-{f['tension_max']:>5.1f} N {100 * f['thrust_margin_min']:>6.0f}% "
                f"{f['slack_time_max']:>5.2f}s "
                f"{100 * f['static_error_max']:>7.3f}% {f['max_deviation_max']:>6.3f}"
            )


if __name__ == "__main__":
    main()
