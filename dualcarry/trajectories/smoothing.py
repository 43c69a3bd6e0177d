"""Shortcutting of the pair's path in body coordinates (cx, cy, θ, d; see `body`).

The path's segments are flown as straight body motions (`body.curve_of_path` checks each, splitting on the
straight 4-D motion the few that graze an obstacle). A shortcut replaces the piece of the path between two points
of it (anywhere on its segments, or at its nodes) by the straight body motion between them: centre, heading and
UAV distance interpolated linearly, so a pair at the ideal distance at both ends stays exactly at it while it
turns. It is kept only when

- the motion is feasible (``m.body_motion_feasible``, checked continuously; its ends lie on segments already
  checked, so they are feasible configurations), batched over many candidates at once;
- it turns by at most `body.MAX_TURN` (headings are unwrapped along the path, each turn taken the short way);
- it shortens the summed UAV path length (along the curves, Gauss–Legendre);
- it does not raise the path's integrated cost and does not raise the path's largest deviation from the ideal
  distance above the planner's path's: d is linear along a body motion, so its deviation is its ends', which lie
  on the path.

Cost of a path whose node count changes: the sum of node costs (the planner's ``path_cost``, Table 6.1) is not
comparable between paths with different node counts, so the path's cost here is the plan's configuration cost
(``PlanParams.cost``: eq. 6.1 by default) integrated along the path, ``∫ c(q(σ)) dσ``, with σ the mean of the two
UAVs' travelled distances (a pure translation by D metres at d = l + e costs c·D), along each straight body
motion by the core's `planning::quality::straight_body_integrals` (`body.straight_integrals`), the integral of
the plan's raw and smoothed figures too. Before and after are the same measure: the planner's path as the
trajectory layer flies it (its segments as straight body motions) and the shortcut path.

`planning.quality`'s `uav_lengths`, `summed_length` and `max_deviation` measure a polyline of straight motions in
(x1, y1, x2, y2) (a tracker's straight lines between two samples, a map-less path).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from ..planning.paths import as_path, drop_repeats
from ..planning.quality import CostLike
from . import body as bd

if TYPE_CHECKING:
    from ..maps import Map


#: Metres of summed UAV length a round must save to count as progress, else it counts towards ``patience``: a path
#: pulled taut along the clearance margin creeps on by fractions of a millimetre a round, far below what a tracker
#: follows, and kept the shortcutting to its 200 rounds (narrow-passage-1: 200 rounds, 0.23 s, for 9 mm of 56 m).
MIN_ROUND_GAIN = 0.01


def _body_deviation(b: np.ndarray, ideal: float) -> float:
    """Largest |d − l| along the straight body motions between body nodes ``b`` (the core's exact range)."""
    motions = bd.straight(b[:-1], b[1:]) if len(b) > 1 else bd.straight(b, b)
    d = bd.distance_range(motions)
    return float(max(d[:, 1].max() - ideal, ideal - d[:, 0].min()))


@dataclass
class SmoothResult:
    """The shortcut path and figures before (the planner's path flown as straight body motions) and after (lengths
    in m, summed over both UAVs; costs along the path, each zero up to rounding as 0)."""

    path: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)


def smooth_path(
    m: Map,
    path: ArrayLike,
    *,
    seed: int = 0,
    rounds: int = 200,
    batch: int = 48,
    patience: int = 25,
    min_gain: float = MIN_ROUND_GAIN,
    cost: CostLike = None,
) -> SmoothResult:
    """Shortcut ``path`` on map ``m`` in body coordinates (module docstring) without raising its integrated
    ``cost`` (the plan's `CostKind`; default eq. 6.1). Deterministic for a given ``seed``; start and goal are kept
    exactly, and so is every node that is not shortcut away. Stops after ``rounds`` rounds of ``batch``
    candidates, or ``patience`` rounds in a row that save less than ``min_gain`` metres of summed UAV length."""
    raw = drop_repeats(as_path(path).copy())
    ideal = float(m.formation.ideal_distance)
    rng = np.random.default_rng(seed)
    curve = bd.curve_of_path(m, raw)  # every body motion feasible
    q, b = np.asarray(curve.nodes), np.asarray(curve.bodies)  # the nodes (K, 4) and their body coordinates
    splits = int(curve.segments_split)
    dev0 = _body_deviation(b, ideal)
    # per segment: both UAVs' lengths and the integrated cost; a shortcut only recomputes its new segments
    seg_len, seg_cost = bd.straight_integrals(b[:-1], b[1:], ideal, cost)
    body_cost0 = best = float(seg_cost.sum())
    length = body_len0 = float(seg_len.sum())
    accepted, idle, done = 0, 0, 0
    for done in range(1, rounds + 1):
        if len(b) < 3 or idle >= patience:
            done -= 1
            break
        length_at_round = length
        delta = np.diff(b, axis=0)
        seg_w = seg_len.mean(axis=1)
        sig = np.concatenate([[0.0], np.cumsum(seg_w)])
        total = sig[-1]
        u = np.sort(rng.uniform(0.0, total, size=(batch, 2)), axis=1)
        snap = rng.uniform(size=(batch, 2)) < 0.35  # node-to-node shortcuts remove nodes
        nearest = np.abs(u[..., None] - sig[None, None, :]).argmin(axis=2)
        u = np.where(snap, sig[nearest], u)
        k = np.clip(np.searchsorted(sig, u, side="right") - 1, 0, len(seg_w) - 1)
        lam = np.clip((u - sig[k]) / np.where(seg_w[k] > 0, seg_w[k], 1.0), 0.0, 1.0)
        p = b[k] + lam[..., None] * delta[k]  # points of the body path (lam of a straight body motion)
        ka, kb = k[:, 0], k[:, 1]
        # an end at a node's position belongs to the segment after the node for qa, before it for qb
        kb = np.where((lam[:, 1] == 0.0) & (kb > 0), kb - 1, kb)
        lam_b = np.where((lam[:, 1] == 0.0) & (k[:, 1] > 0), 1.0, lam[:, 1])
        new_w = bd.motion_lengths(bd.straight(p[:, 0], p[:, 1])).mean(axis=1)
        gain = (u[:, 1] - u[:, 0]) - new_w
        cand = np.flatnonzero((kb > ka) & (gain > 1e-9 * max(1.0, total)))
        # the cheap tests first (d is linear along a body motion: its deviation is its ends'), then the world
        ends_dev = np.maximum(np.abs(p[cand, 0, 3] - ideal), np.abs(p[cand, 1, 3] - ideal))
        cand = cand[(ends_dev <= dev0 + 1e-12) & (np.abs(p[cand, 1, 2] - p[cand, 0, 2]) <= bd.MAX_TURN)]
        if len(cand):
            cand = cand[bd.feasible(m, bd.straight(p[cand, 0], p[cand, 1]))]
        # apply disjoint shortcuts, largest gain first, from the goal end backwards so indices stay valid
        chosen: list[int] = []
        for i in cand[np.argsort(-gain[cand], kind="stable")]:
            if all(kb[i] < ka[j] or kb[j] < ka[i] for j in chosen):
                chosen.append(int(i))
        for i in sorted(chosen, key=lambda j: -ka[j]):
            mid = [p[i, 0]] if lam[i, 0] > 0.0 else []
            mid += [p[i, 1]] if lam_b[i] < 1.0 else []
            mid_b = np.array(mid).reshape(-1, 4)
            trial_b = np.vstack([b[: ka[i] + 1], mid_b, b[kb[i] + 1 :]])
            trial_q = np.vstack([q[: ka[i] + 1], bd.body_configs(mid_b) if len(mid_b) else mid_b, q[kb[i] + 1 :]])
            keep = _moves(trial_q)
            if keep.all():
                n = len(mid_b) + 1  # the new segments, from node ka to the first node of the tail
                new_len, new_cost = bd.straight_integrals(
                    trial_b[ka[i] : ka[i] + n], trial_b[ka[i] + 1 : ka[i] + n + 1], ideal, cost
                )
                t_len = np.concatenate([seg_len[: ka[i]], new_len, seg_len[kb[i] + 1 :]])
                t_cost = np.concatenate([seg_cost[: ka[i]], new_cost, seg_cost[kb[i] + 1 :]])
            else:  # a repeated node was dropped: recompute every segment
                trial_b, trial_q = trial_b[keep], trial_q[keep]
                t_len, t_cost = bd.straight_integrals(trial_b[:-1], trial_b[1:], ideal, cost)
            trial_cost, trial_len = float(t_cost.sum()), float(t_len.sum())
            if trial_cost <= best and trial_len < length:
                b, q, best, length = trial_b, trial_q, trial_cost, trial_len
                seg_len, seg_cost = t_len, t_cost
                accepted += 1
        idle = 0 if length_at_round - length > min_gain else idle + 1  # every accepted shortcut shortens
    zero_length, zero_cost = _core.rounding_limits(ideal, np.ascontiguousarray(q), cost)
    stats = {
        "seed": seed,
        "rounds": done,
        "shortcuts": accepted,
        "nodes_before": len(raw),
        "nodes_after": len(q),
        "segments_split": splits,
        "length_before": body_len0,
        "length_after": length,
        "length_reduction": body_len0 - length,
        "integrated_cost_before": _core.zero_if_rounding(body_cost0, zero_cost * body_len0 / 2),
        "integrated_cost_after": _core.zero_if_rounding(best, zero_cost * length / 2),
        # the same measure as the *_before figures (kept for readers of earlier plan files)
        "integrated_cost_body_before": _core.zero_if_rounding(body_cost0, zero_cost * body_len0 / 2),
        "length_body_before": body_len0,
        "max_deviation_before": _core.zero_if_rounding(dev0, zero_length),
        "max_deviation_after": _core.zero_if_rounding(_body_deviation(b, ideal), zero_length),
    }
    return SmoothResult(path=q, stats=stats)


def _moves(q: np.ndarray) -> np.ndarray:
    """Which nodes to keep so that no node repeats the one before (`drop_repeats`'s rule), the goal kept."""
    keep = np.ones(len(q), dtype=bool)
    if len(q) > 1:
        step = np.maximum(np.hypot(*(q[1:, 0:2] - q[:-1, 0:2]).T), np.hypot(*(q[1:, 2:4] - q[:-1, 2:4]).T))
        keep[1:] = step > 1e-12
        if not keep[-1]:  # the goal repeats the node before it: drop that node instead
            keep[-1] = True
            keep[np.flatnonzero(keep[:-1])[-1]] = False
            keep[0] = True
    return keep
