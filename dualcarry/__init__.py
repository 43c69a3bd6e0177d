"""dualcarry: two UAVs carrying one object together (planning, trajectories, gripper, flight logs).

The facade: the names most scripts need. Its heavier names (maps, planning, the pipeline, simulation) load on
first use, so `import dualcarry` and the command line start without them; no module of the package imports this
facade (docs/ARCHITECTURE.md, "Layers").
"""

from typing import TYPE_CHECKING, Any

from .errors import DualcarryError, InputError, JobFailed


def _core_missing(err: ImportError) -> str:
    """One line naming the fix when the compiled core cannot be imported."""
    from pathlib import Path

    here = Path(__file__).resolve().parent
    if (here.parent / "pyproject.toml").is_file() and (here.parent / "rust").is_dir() and not any(here.glob("_core*")):
        return (
            f"dualcarry: {here} is dualcarry's source folder, which has no compiled core (dualcarry._core) and hides "
            "an installed dualcarry when Python starts in the checkout: run from another folder, or install this "
            "checkout in place with `pip install -e .`"
        )
    return (
        f"dualcarry: the compiled core dualcarry._core cannot be loaded from {here} ({err}); reinstall dualcarry "
        "(`pip install --force-reinstall dualcarry`, or `pip install -e .` in its source folder)"
    )


try:
    from . import _core  # noqa: F401  (the Rust core; everything below needs it)
except ImportError as _err:
    import sys as _sys

    _message = _core_missing(_err)
    _argv0 = _sys.argv[0] if _sys.argv else ""
    if _argv0 == "-m" or _argv0.endswith("dualcarry"):
        # the command line (`python -m dualcarry`, the `dualcarry` script): one line, no traceback
        print(_message, file=_sys.stderr)
        raise SystemExit(1) from None
    raise ImportError(_message) from None

# The version is Cargo.toml's, the one place it is written: the compiled core carries it, and pyproject.toml
# takes it from there (`dynamic = ["version"]`), so the wheel's metadata says the same.
from ._core import Algorithm, CostKind, GuideMethod, PlanParams, TransitionKind, __version__  # noqa: E402

if TYPE_CHECKING:
    from .maps import Map, MapError, load_map
    from .pipeline import PlanSetup
    from .planning import PlanResult, plan
    from .simulation import simulate

__all__ = [
    "Algorithm",
    "CostKind",
    "DualcarryError",
    "GuideMethod",
    "InputError",
    "JobFailed",
    "Map",
    "MapError",
    "PlanParams",
    "PlanResult",
    "PlanSetup",
    "TransitionKind",
    "__version__",
    "load_map",
    "plan",
    "simulate",
]


def __getattr__(name: str) -> Any:
    """The facade's heavier names, imported on first use (PEP 562) and kept."""
    if name in ("Map", "MapError", "load_map"):
        from . import maps as source
    elif name in ("PlanResult", "plan"):
        from . import planning as source  # type: ignore[no-redef]
    elif name == "PlanSetup":
        from . import pipeline as source  # type: ignore[no-redef]
    elif name == "simulate":
        from . import simulation as source  # type: ignore[no-redef]
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(source, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
