"""The four planners of thesis chapter 6 (RRT, RRT-Path, T-RRT, T-RRT-Path) for the carrying pair.

The search runs in the Rust core (`rust/planning/`); this package prepares the guiding path, turns the core's
output into a `PlanResult`, a plan document, a plot and the Table 6.1 benchmark. `PlanParams` (declared in
`rust/planning/params.rs`) is every parameter of a run.
"""

from .._core import Algorithm, GuideMethod, PlanParams, TransitionKind
from ..planparams import ALGORITHMS, GUIDES, make_params
from .core import PlanResult, plan, to_document

__all__ = [
    "ALGORITHMS",
    "GUIDES",
    "Algorithm",
    "GuideMethod",
    "PlanParams",
    "PlanResult",
    "TransitionKind",
    "make_params",
    "plan",
    "to_document",
]
