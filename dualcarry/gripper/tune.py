"""Suggest attach thresholds from a recorded log (`dualcarry gripper tune`).

Only samples with the gripper on count. Their sums S = hall1 + hall2 fall in groups: without the object (the
highest: the flux stays on the sensors' side), and one or more with it (the flux goes into it, the sensors read
less): both magnets on the object, one magnet only, ... The groups are found by splitting S again and again at
Otsu's threshold, keeping a split only when both sides have ``min_samples`` samples and their medians lie at
least ``SEPARATION`` robust spreads apart. The highest group is the free one; every lower group counts as with
the object (a magnet that sees the object holds it). With A the 99th percentile of S with the object and F the
1st percentile without, the gap F - A is cut in three: ``on = A + gap/3``, ``off = F - gap/3``, leaving gap/3 of
margin on each side and gap/3 of hysteresis. ``relative`` sits halfway between the largest deviation of a magnet
from its free median without the object (noise) and the smallest largest-magnet deviation with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import JobFailed
from .protocol import Thresholds
from .record import Record

#: Two groups of Hall sums are told apart when their medians are this many robust spreads apart.
SEPARATION = 6.0


@dataclass(frozen=True)
class Group:
    """One group of recorded Hall sums: its median, range and size."""

    median: float
    low: float
    high: float
    samples: int

    def as_dict(self) -> dict[str, Any]:
        return {"median": self.median, "low": self.low, "high": self.high, "samples": self.samples}


@dataclass
class Suggestion:
    thresholds: Thresholds
    samples_with: int
    samples_without: int
    sum_with_max: float  # A: 99th percentile of S with the object
    sum_without_min: float  # F: 1st percentile of S without it
    on_margin: float
    off_margin: float
    hysteresis: int
    noise: float
    attach_deviation: float
    relative_margin: float
    groups: list[Group]  # the Hall sums' groups, lowest first; the last is the free one

    def as_dict(self) -> dict[str, Any]:
        return {
            "thresholds": self.thresholds.as_dict(),
            "groups": [g.as_dict() for g in self.groups],
            "free_group": len(self.groups) - 1,
            "samples": {"with_object": self.samples_with, "without_object": self.samples_without},
            "sum": {"with_object_p99": self.sum_with_max, "without_object_p1": self.sum_without_min},
            "margins": {
                "on": self.on_margin,
                "off": self.off_margin,
                "hysteresis": self.hysteresis,
                "relative_below": self.relative_margin,
                "relative_above": self.relative_margin,
            },
            "noise": self.noise,
            "attach_deviation": self.attach_deviation,
        }


def _otsu(values: np.ndarray) -> float:
    v = np.sort(values.astype(float))
    best, cut = -1.0, v[0]
    for i in range(1, len(v)):
        if v[i] == v[i - 1]:
            continue
        w0, w1 = i / len(v), 1 - i / len(v)
        between = w0 * w1 * (v[:i].mean() - v[i:].mean()) ** 2
        if between > best:
            best, cut = between, (v[i - 1] + v[i]) / 2
    return float(cut)


def _spread(values: np.ndarray) -> float:
    """A robust standard deviation (1.4826 median absolute deviations), at least 1 count."""
    return max(1.4826 * float(np.median(np.abs(values - np.median(values)))), 1.0)


def describe_groups(groups: list[Group]) -> str:
    """One line naming the groups found and the ones the thresholds separate."""
    found = ", ".join(f"{g.median:.0f} ({g.samples} samples)" for g in groups)
    lower = "the lower one" if len(groups) == 2 else f"the {len(groups) - 1} lower ones"
    return (
        f"{len(groups)} groups of Hall sums (medians): {found}; used: the highest as without the object, "
        f"{lower} as with it"
    )


def sum_groups(sums: np.ndarray, min_samples: int = 5) -> list[np.ndarray]:
    """The groups of Hall sums (each a sorted array), lowest first: split at Otsu's threshold, each side split
    again the same way; the two groups that meet at a cut stay apart only when each has ``min_samples`` samples
    and their medians are ``SEPARATION`` robust spreads apart, else they are one group."""
    values = np.sort(np.asarray(sums, dtype=float))
    if len(values) < 2 * min_samples or values[0] == values[-1]:
        return [values]
    cut = _otsu(values)
    low, high = values[values <= cut], values[values > cut]
    lows = sum_groups(low, min_samples) if len(low) >= min_samples else [low]
    highs = sum_groups(high, min_samples) if len(high) >= min_samples else [high]
    a, b = lows[-1], highs[0]
    apart = min(len(a), len(b)) >= min_samples and np.median(b) - np.median(a) >= SEPARATION * max(
        _spread(a), _spread(b)
    )
    return [*lows, *highs] if apart else [*lows[:-1], np.concatenate([a, b]), *highs[1:]]


def suggest(records: list[Record], min_samples: int = 5) -> Suggestion:
    on = [r for r in records if r.gripper_on]
    if len(on) < 2 * min_samples:
        raise JobFailed(
            f"the log has {len(on)} samples with the gripper on; tuning needs at least "
            f"{2 * min_samples}, with and without the object"
        )
    h = np.array([(r.hall1, r.hall2) for r in on], dtype=float)
    s = h.sum(axis=1)
    if s.max() == s.min():
        raise JobFailed("every recorded Hall sum is the same: record with and without the object")
    groups = sum_groups(s, min_samples)
    if len(groups) < 2:
        raise JobFailed(
            "the recorded Hall values form one group, not two: record with and without the "
            "object (at least a few seconds of each)"
        )
    cut = (groups[-2][-1] + groups[-1][0]) / 2  # between the free group and the highest one with the object
    attached, free = h[s <= cut], h[s > cut]
    sa, sf = attached.sum(axis=1), free.sum(axis=1)
    a_hi = float(np.percentile(sa, 99))
    f_lo = float(np.percentile(sf, 1))
    gap = f_lo - a_hi
    if gap <= 2:
        raise JobFailed(
            f"the Hall sums with the object (up to {a_hi:.0f}) and without it (down to {f_lo:.0f}) "
            f"overlap: no thresholds separate them"
        )
    t_on = int(np.floor(a_hi + gap / 3))
    t_off = int(np.ceil(f_lo - gap / 3))
    if t_off <= t_on:
        t_off = t_on + 1
    base = np.median(free, axis=0)
    noise = float(np.abs(free - base).max())
    dev = float(np.percentile(np.abs(attached - base).max(axis=1), 1))
    relative = int(round((noise + dev) / 2))
    if not (0 <= t_on <= 0xFFFF and 0 <= t_off <= 0xFFFF and 0 <= relative <= 0xFFFF):
        raise JobFailed("the suggested thresholds fall outside u16 (the log's Hall sums are negative?)")
    return Suggestion(
        Thresholds(t_on, t_off, relative),
        len(attached),
        len(free),
        a_hi,
        f_lo,
        round(t_on - a_hi, 1),
        round(f_lo - t_off, 1),
        t_off - t_on,
        noise,
        dev,
        round((dev - noise) / 2, 1),
        [Group(float(np.median(g)), float(g[0]), float(g[-1]), len(g)) for g in groups],
    )
