"""The one definition of how dualcarry's plots mark things: colours from the Okabe–Ito palette (told apart with
every common colour-vision deficiency and in greyscale by lightness), the same for UAV1 and UAV2 in every plot,
and legends placed outside the map so they never hide it."""

from __future__ import annotations

from typing import Any

#: UAV1 dark blue, UAV2 orange (Okabe–Ito): different hue *and* lightness.
UAV1_COLOR = "#0072B2"
UAV2_COLOR = "#E69F00"
UAV_COLORS = {1: UAV1_COLOR, 2: UAV2_COLOR}
#: The pair at the start (bluish green) and at the goal (reddish purple).
START_COLOR = "#009E73"
GOAL_COLOR = "#CC79A7"
#: The carried object and the pair drawn along the path.
PAIR_COLOR = "0.25"
#: Guiding paths: black, dashed for the planner's, solid for `map show --guide`.
GUIDE_COLOR = "black"
#: Obstacles (light, so the pair drawings over them stay visible) and the border.
OBSTACLE_FACE = "0.8"
OBSTACLE_EDGE = "0.3"
#: Occupancy grids: the grey of an occupied cell (cells are thin: darker than a polygon's face) and of unknown ones.
OCCUPIED_SHADE = 0.35
UNKNOWN_COLOR = "#D4E4F1"
#: Distance-over-time panels: the measured or planned distance, the ideal one, the limits.
DISTANCE_COLOR = "black"
PLANNED_COLOR = "#56B4E9"
IDEAL_COLOR = "#009E73"
LIMIT_COLOR = "#D55E00"
#: The planned distance, the ideal one and the limits are drawn and named the same in every distance plot
#: (`export --plot`, `simulate --plot`, `analyze --plot`): the planned distance a wide pale sky-blue band under
#: the other lines, the ideal one a thin dashed green line on top, the limits dotted vermillion. A plan at the
#: ideal distance puts the two on the same height, and both stay visible: the dashes over the band.
PLANNED_STYLE: dict[str, Any] = {"color": PLANNED_COLOR, "ls": "-", "lw": 4.0, "alpha": 0.5, "zorder": 1.5}
IDEAL_STYLE: dict[str, Any] = {"color": IDEAL_COLOR, "ls": "--", "lw": 1.0, "zorder": 3}
LIMIT_STYLE: dict[str, Any] = {"color": LIMIT_COLOR, "ls": ":", "lw": 1.2, "zorder": 3}
PLANNED_LABEL = "planned distance"


def ideal_label(ideal: float) -> str:
    return f"ideal distance {ideal:g} m"


def limits_label(low: float, high: float) -> str:
    return f"limits {low:g}–{high:g} m"


#: Flight-log panels: carrying phases and gripper events.
CARRYING_COLOR = "#009E73"
EVENT_COLORS = {"attach": "#009E73", "detach": "#D55E00", "on": "0.4", "off": "0.4"}


def legend_outside(ax: Any, handles: list[Any] | None = None, **kwargs: Any) -> Any:
    """A legend to the right of ``ax``, outside the plotted area (save with ``bbox_inches="tight"``)."""
    options: dict[str, Any] = {
        "loc": "upper left",
        "bbox_to_anchor": (1.02, 1.0),
        "borderaxespad": 0.0,
        "fontsize": 8,
        "frameon": False,
    }
    options.update(kwargs)
    if handles is not None:
        return ax.legend(handles=handles, **options)
    return ax.legend(**options)


def pair_legend_handles(color: str = PAIR_COLOR) -> list[Any]:
    """Legend entries explaining a drawn pair: UAV1 a hollow disc, UAV2 a filled one, the object between."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    return [
        Line2D(
            [],
            [],
            marker="o",
            linestyle="",
            markersize=8,
            markerfacecolor="none",
            markeredgecolor=color,
            label="UAV1 (hollow disc)",
        ),
        Line2D([], [], marker="o", linestyle="", markersize=8, color=color, alpha=0.6, label="UAV2 (filled disc)"),
        Patch(facecolor=color, alpha=0.45, label="carried object"),
    ]
