"""A log with gripper status and no UAV poses (`dualcarry gripper monitor --record`, a bench test of the boards):
`dualcarry analyze` gives the gripper's events and Hall statistics and no UAV section.

    from dualcarry.analysis import analyze_log
    a = analyze_log("hall.mcap")  # a GripperAnalysis here, an Analysis for a flight
    a.to_dict()["hall"]["/gripper/status"]["sum"]["median"]

Times are seconds since the first gripper message. Per gripper topic: the samples, the share of them with the
gripper on and holding the object, and the statistics (min, median, mean, max, standard deviation) of hall1,
hall2 and their sum S, over every sample and over the samples with the gripper on, held and free apart (what
`gripper tune` separates).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..fileio import atomic_write
from ..numfmt import fixed, step_decimals
from .channels import ChannelInfo, Damage, GripperTrack
from .metrics import GripperEvent, gripper_events


def _stats(values: np.ndarray) -> dict[str, float | int | None]:
    v = np.asarray(values, dtype=float)
    if not len(v):
        return {"samples": 0, "min": None, "median": None, "mean": None, "max": None, "std": None}
    return {
        "samples": int(len(v)),
        "min": float(v.min()),
        "median": float(np.median(v)),
        "mean": float(v.mean()),
        "max": float(v.max()),
        "std": float(v.std()),
    }


def hall_statistics(g: GripperTrack) -> dict[str, Any]:
    """One gripper topic's figures (see the module's docstring)."""
    n = len(g.t_ns)
    total = np.asarray(g.hall1, dtype=np.int64) + np.asarray(g.hall2, dtype=np.int64)
    on = np.asarray(g.gripper_on, dtype=bool)
    held = on & np.asarray(g.gripping, dtype=bool)
    groups = {"all": np.ones(n, dtype=bool), "on_holding": held, "on_free": on & ~held}
    columns = {"hall1": np.asarray(g.hall1), "hall2": np.asarray(g.hall2), "sum": total}
    return {
        "samples": n,
        "gripper_on_share": float(on.mean()) if n else None,
        "holding_share": float(held.mean()) if n else None,
        **{name: {key: _stats(values[mask]) for key, values in columns.items()} for name, mask in groups.items()},
    }


@dataclass
class GripperAnalysis:
    path: Path
    grippers: list[GripperTrack]
    channels: list[ChannelInfo]
    damage: Damage
    notes: list[str] = field(default_factory=list)

    @property
    def t0_ns(self) -> int:
        return int(min(int(g.t_ns[0]) for g in self.grippers if len(g.t_ns)))

    @property
    def duration(self) -> float:
        return (max(int(g.t_ns[-1]) for g in self.grippers if len(g.t_ns)) - self.t0_ns) / 1e9

    @property
    def events(self) -> list[GripperEvent]:
        return gripper_events(self.grippers, self.t0_ns)

    def to_dict(self) -> dict[str, Any]:
        """The report: SPEC §5's keys that apply (``topics`` with no UAV, ``gripper_events``, ``damage``) and
        ``hall``; no distance, tracking or synchronization."""
        return {
            "kind": "gripper",
            "log": str(self.path),
            "duration": self.duration,
            "topics": {"uav1": None, "uav2": None, "gripper": [g.topic for g in self.grippers]},
            "gripper_events": [e.to_dict() for e in self.events],
            "hall": {g.topic: hall_statistics(g) for g in self.grippers},
            "damage": self.damage.to_dict(),
            "notes": list(self.notes),
        }

    def summary(self) -> str:
        lines = [f"log       {self.path}: gripper status only (no UAV poses), {self.duration:.1f} s"]
        for g in self.grippers:
            h = hall_statistics(g)
            lines.append(
                f"gripper   {g.topic}: {h['samples']} samples, on {h['gripper_on_share']:.0%}, "
                f"holding {h['holding_share']:.0%}"
            )
            for name, what in (("on_holding", "holding"), ("on_free", "on, free")):
                s = h[name]["sum"]
                if s["samples"]:
                    lines.append(
                        f"  hall1 + hall2 {what}: median {s['median']:.0f}, {s['min']:.0f}..{s['max']:.0f} "
                        f"(std {s['std']:.1f}, {s['samples']} samples)"
                    )
        events = self.events
        lines.append(
            f"events    {len(events)}: "
            + (", ".join(f"{e.event} {e.t:.2f} s" for e in events[:12]) + (" ..." if len(events) > 12 else ""))
            if events
            else "events    none"
        )
        for w in self.damage.warnings:
            lines.append(f"warning   {w}")
        for n in self.notes:
            lines.append(f"note      {n}")
        return "\n".join(lines)


CSV_HEADER = "t,topic,gripper_on,gripping_object,hall1,hall2,sum"


def write_json(a: GripperAnalysis, path: str | Path) -> None:
    with atomic_write(path, "w", encoding="utf-8") as h:
        json.dump(a.to_dict(), h, indent=2, allow_nan=False)
        h.write("\n")


def write_csv(a: GripperAnalysis, path: str | Path) -> None:
    """One row per gripper message, in time order: `CSV_HEADER`."""
    rows = []
    for g in a.grippers:
        t = (np.asarray(g.t_ns, dtype=np.int64) - a.t0_ns) / 1e9
        for i in range(len(t)):
            h1, h2 = int(g.hall1[i]), int(g.hall2[i])
            rows.append((t[i], g.topic, int(bool(g.gripper_on[i])), int(bool(g.gripping[i])), h1, h2, h1 + h2))
    rows.sort(key=lambda r: (r[0], r[1]))
    steps = np.diff(sorted({r[0] for r in rows}))
    decimals = step_decimals(float(np.min(steps))) if len(steps) else 0
    with atomic_write(path, "w", encoding="utf-8") as h:
        h.write(CSV_HEADER + "\n")
        for t, topic, on, held, h1, h2, total in rows:
            h.write(f"{fixed(t, decimals)},{topic},{on},{held},{h1},{h2},{total}\n")


def write_plot(a: GripperAnalysis, path: str | Path) -> None:
    """Hall values over time (hall1, hall2, their sum) per gripper topic, attach and detach marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..fileio import save_figure

    fig, axes = plt.subplots(len(a.grippers), 1, figsize=(10, 3.2 * len(a.grippers)), squeeze=False, sharex=True)
    events = a.events
    for ax, g in zip(axes[:, 0], a.grippers):
        t = (np.asarray(g.t_ns, dtype=np.int64) - a.t0_ns) / 1e9
        total = np.asarray(g.hall1, dtype=np.int64) + np.asarray(g.hall2, dtype=np.int64)
        ax.step(t, g.hall1, where="post", label="hall1")
        ax.step(t, g.hall2, where="post", label="hall2")
        ax.step(t, total, where="post", label="hall1 + hall2", color="black")
        for e in events:
            if e.topic == g.topic and e.event in ("attach", "detach"):
                ax.axvline(e.t, color="tab:green" if e.event == "attach" else "tab:red", linestyle=":", linewidth=1)
        ax.set_title(f"{g.topic}: Hall values (dotted: attach green, detach red)")
        ax.set_ylabel("counts")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1, 0].set_xlabel("time (s)")
    save_figure(fig, path)
