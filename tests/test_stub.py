"""dualcarry/_core.pyi is complete and current: the same names as the compiled module, class by class, and its
generated parts (PlanParams' fields, the enums' members) as the core declares them today."""

import ast
import subprocess
import sys
from pathlib import Path

from dualcarry import _core

ROOT = Path(__file__).resolve().parents[1]
STUB = ROOT / "dualcarry" / "_core.pyi"


def _public(names):
    return {n for n in names if not n.startswith("_")}


def _stub_names():
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    classes = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}

    def members(cls):
        names = set()
        for node in cls.body:
            if isinstance(node, ast.FunctionDef):
                names.add(node.name)
            elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                names.add(node.target.id)
        for base in cls.bases:
            if isinstance(base, ast.Name) and base.id in classes:
                names |= members(classes[base.id])
        return names

    top = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
    return top, {name: members(node) for name, node in classes.items()}


def test_the_stub_names_what_the_module_exports():
    top, classes = _stub_names()
    assert _public(top) == _public(dir(_core)) and "__version__" in top
    for name in _public(dir(_core)):
        obj = getattr(_core, name)
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            runtime = _public(n for n in dir(obj) if n not in dir(object))
            if obj is _core.PlanParams:  # its fields are attributes of instances (the core's list)
                runtime |= set(_core.PlanParams.field_names())
            assert _public(classes[name]) == runtime, name


def test_the_generated_parts_are_current():
    r = subprocess.run([sys.executable, ROOT / "scripts" / "update_stub.py", "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_import_dualcarry_loads_no_matplotlib():
    code = (
        "import sys, dualcarry, dualcarry.cli, dualcarry.grid, dualcarry.planning, dualcarry.trajectories, "
        "dualcarry.analysis, dualcarry.gripper\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib'))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[]"


def test_the_package_is_typed():
    assert (ROOT / "dualcarry" / "py.typed").exists()


#: The most positional arguments a call into the core may take; anything longer travels as one object or by name.
MAX_POSITIONAL = 5


def test_no_call_into_the_core_takes_more_than_a_handful_of_positional_arguments():
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    too_long = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef):
            positional = [a.arg for a in node.args.posonlyargs + node.args.args if a.arg not in ("self", "cls")]
            if len(positional) > MAX_POSITIONAL:
                too_long.append(f"{node.name}({', '.join(positional)})")
    assert not too_long, too_long
    # and the stub matches the compiled signatures where Python can see them: a keyword-only parameter refuses
    # a positional value
    import numpy as np

    blocked = np.zeros((2, 2), dtype=bool)
    try:
        _core.World.from_grid(blocked, 1.0, (0.0, 0.0, 0.0), [], [], (2.0, 1.5, 2.5, 0.3, 0.2))
    except TypeError:
        pass
    else:
        raise AssertionError("World.from_grid took its polygons, circles and formation by position")
