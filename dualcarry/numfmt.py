"""Numbers in the CSV files dualcarry writes, one style for all: fixed-point decimals chosen per kind of column
(times to the precision of their sampling step, lengths to 1 µm, angles to 1 µrad), no exponent, no ``-0``, and an
empty field for a missing value. The MRS trajectory files and the plan JSON keep every bit instead (exports.py).

Figures for people (`figure`): a path's deviation, cost, length and clearance as every summary, table and plot
title prints them. The core reports a figure that is zero up to rounding as exactly 0 (its one rule,
`planning::quality::ROUNDING`, applied where the figure is computed), and `figure` prints that as ``0``, any other
value with four significant digits: never ``0.0000`` for a small cost, never ``7.08e-54`` for rounding."""

from __future__ import annotations

import math

#: Decimals of metres (1 µm) and of radians (1 µrad) in CSV files.
LENGTH_DECIMALS = 6
ANGLE_DECIMALS = 6
#: Decimals of seconds when the sampling step is irregular or finer than this allows (1 µs).
TIME_DECIMALS = 6


def step_decimals(step: float, limit: int = TIME_DECIMALS) -> int:
    """The fewest decimals that write every multiple of ``step`` exactly (0.2 -> 1, 0.05 -> 2, 1/3 -> ``limit``)."""
    for decimals in range(limit + 1):
        if math.isclose(round(step, decimals), step, rel_tol=0, abs_tol=1e-12):
            return decimals
    return limit


def fixed(value: float, decimals: int) -> str:
    """``value`` with ``decimals`` decimals; '' for NaN or infinity; never ``-0.0``."""
    v = float(value)
    if not math.isfinite(v):
        return ""
    text = f"{v:.{decimals}f}"
    if text.startswith("-") and not text.strip("-0."):
        text = text[1:]
    return text


#: Significant digits of a printed figure.
FIGURE_DIGITS = 4


def figure(value: float | None, unit: str = "", digits: int = FIGURE_DIGITS) -> str:
    """``value`` for people: ``-`` for None, ``0`` for 0, else ``digits`` significant digits (``0.002673``,
    ``2.53e+04``, ``1.2e-06``), then `` unit`` when given."""
    if value is None:
        return "-"
    v = float(value)
    if not math.isfinite(v):
        return str(v)
    text = "0" if v == 0 else f"{v:.{digits}g}"
    return f"{text} {unit}" if unit else text
