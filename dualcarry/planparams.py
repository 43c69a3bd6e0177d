"""The planner parameters as every layer takes them: `make_params` (one `PlanParams` from defaults, a given set
and changes, with the core's checks as `InputError`) and the names of the core's choices. A leaf: the grid
layer's guide search, the planners, the sweep and the command line all build their parameters here."""

from __future__ import annotations

from typing import Any

from ._core import Algorithm, CostKind, GuideMethod, PlanParams
from .errors import InputError

#: The planners', guide searches' and cost kinds' names, from the core's declarations.
ALGORITHMS = tuple(a.value for a in Algorithm.members())
GUIDES = tuple(g.value for g in GuideMethod.members())
COSTS = tuple(c.value for c in CostKind.members())


def make_params(params: PlanParams | None = None, /, **fields: Any) -> PlanParams:
    """A `PlanParams`: ``params`` (or, without it, the defaults of ``fields["algorithm"]``, trrt-path by
    default) with ``fields`` changed. A bad name, type or value is an `InputError` naming the field."""
    if params is not None and not isinstance(params, PlanParams):
        raise InputError(f"params must be a dualcarry.PlanParams, not {type(params).__name__}")
    try:
        if params is None:
            return PlanParams(**fields)
        return params.replace(**fields) if fields else params
    except (TypeError, ValueError) as err:  # the core's checks: unknown name or wrong type, value out of range
        raise InputError(str(err)) from None
