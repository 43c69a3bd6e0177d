"""The package's own import graph, read from its source: every import statement counts, at the top of a module,
deferred inside a function or under ``TYPE_CHECKING``. No two modules import each other, directly or around a
cycle; no module takes a private name (``_name``) of another module; no module of the package imports the root
facade (`dualcarry/__init__.py`), only the modules below it. import-linter checks the layer order on top of this
(pyproject's ``[tool.importlinter]``, tests/test_import_layers.py)."""

from __future__ import annotations

import ast
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "dualcarry"


@dataclass(frozen=True)
class Import:
    importer: str
    line: int
    target: str  # the module imported
    name: str | None  # the name taken from it (``from target import name``), None for a module import


def module_name(path: Path, package: Path) -> str:
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def known_modules(package: Path) -> set[str]:
    """Every module of the package: its Python files and the compiled core (typed by its stub)."""
    names = {module_name(p, package) for p in package.rglob("*.py")}
    names |= {module_name(p, package) for p in package.rglob("*.pyi")}
    return names


def imports_of_node(node: ast.Import | ast.ImportFrom, path: Path, package: Path, modules: set[str]) -> list[Import]:
    """The imports of modules of the package that one import statement of the file at ``path`` makes."""
    importer = module_name(path, package)
    out: list[Import] = []
    if isinstance(node, ast.Import):
        for alias in node.names:
            if alias.name.split(".")[0] == package.name:
                out.append(Import(importer, node.lineno, alias.name, None))
        return out
    if node.level:
        base = importer.split(".") if path.name == "__init__.py" else importer.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        source = ".".join(base + ([node.module] if node.module else []))
    else:
        source = node.module or ""
    if source.split(".")[0] != package.name:
        return out
    for alias in node.names:
        sub = f"{source}.{alias.name}"
        if sub in modules:
            out.append(Import(importer, node.lineno, sub, None))
        else:
            out.append(Import(importer, node.lineno, source, alias.name))
    return out


def imports_of(path: Path, package: Path, modules: set[str]) -> list[Import]:
    """Every import of a module of the package that the file at ``path`` makes, wherever it stands in the file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    return [
        imp
        for node in ast.walk(tree)
        if isinstance(node, (ast.Import, ast.ImportFrom))
        for imp in imports_of_node(node, path, package, modules)
    ]


def package_imports(package: Path = PACKAGE) -> list[Import]:
    modules = known_modules(package)
    return [imp for path in sorted(package.rglob("*.py")) for imp in imports_of(path, package, modules)]


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_imports(imports: list[Import]) -> list[Import]:
    """Imports of a private name from another module, or of a private module from outside its parent package
    (`dualcarry._core`, the compiled core, is private to the package and used all through it)."""
    bad = []
    for imp in imports:
        if imp.name is not None and is_private(imp.name):
            bad.append(imp)
            continue
        private = [i for i, part in enumerate(imp.target.split(".")) if is_private(part)]
        if private:
            parent = ".".join(imp.target.split(".")[: private[0]])
            if imp.importer != parent and not imp.importer.startswith(parent + "."):
                bad.append(imp)
    return bad


def private_attributes(path: Path, package: Path, modules: set[str]) -> list[tuple[int, str, str]]:
    """(line, module, name) for each ``module._name`` the file reads off a module of the package it imported."""
    bound: dict[str, str] = {}
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            for alias in node.names:
                if isinstance(node, ast.Import) and alias.asname is None:
                    continue  # `import pkg.a.b` binds pkg: its attributes are the package's
                name = alias.asname or alias.name
                for imp in imports_of_node(node, path, package, modules):
                    if imp.name is None and imp.target.endswith("." + alias.name.split(".")[-1]):
                        bound[name] = imp.target
    return [
        (node.lineno, bound[node.value.id], node.attr)
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and isinstance(node.value, ast.Name)
        and node.value.id in bound
        and is_private(node.attr)
    ]


def edges_of(imports: list[Import]) -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {}
    for imp in imports:
        if imp.target != imp.importer:
            edges.setdefault(imp.importer, set()).add(imp.target)
    return edges


def test_the_walk_sees_every_kind_of_import(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .sub import a\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "a.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from . import b\n")
    (pkg / "sub" / "b.py").write_text("def f():\n    from .a import _hidden\n")
    (pkg / "c.py").write_text(
        "import pkg.sub.a\nfrom . import sub\nfrom .sub.b import f\nfrom .sub import a as m\nm._g()\n"
    )
    imports = {(i.importer, i.target, i.name) for i in package_imports(pkg)}
    assert imports == {
        ("pkg", "pkg.sub.a", None),
        ("pkg.sub.a", "pkg.sub.b", None),
        ("pkg.sub.b", "pkg.sub.a", "_hidden"),
        ("pkg.c", "pkg.sub.a", None),
        ("pkg.c", "pkg.sub", None),
        ("pkg.c", "pkg.sub.b", "f"),
        ("pkg.c", "pkg.sub.a", None),
    }
    all_imports = package_imports(pkg)
    assert cycles(edges_of(all_imports)) == [["pkg.sub.a", "pkg.sub.b"]]
    assert [(i.importer, i.name) for i in private_imports(all_imports)] == [("pkg.sub.b", "_hidden")]
    modules = known_modules(pkg)
    assert private_attributes(pkg / "c.py", pkg, modules) == [(5, "pkg.sub.a", "_g")]
    assert private_attributes(pkg / "sub" / "b.py", pkg, modules) == []


def test_no_import_cycles_among_the_modules():
    found = cycles(edges_of(package_imports()))
    assert found == [], "modules that import each other (directly or around a cycle): " + "; ".join(
        " <-> ".join(c) for c in found
    )


def test_no_module_takes_another_modules_private_names():
    bad = [
        f"{i.importer}:{i.line} imports {i.name or i.target} from {i.target}"
        for i in private_imports(package_imports())
    ]
    modules = known_modules(PACKAGE)
    for path in sorted(PACKAGE.rglob("*.py")):
        bad += [
            f"{path.relative_to(ROOT)}:{line} reads {name} off {module}"
            for line, module, name in private_attributes(path, PACKAGE, modules)
        ]
    assert bad == [], "\n".join(bad)


def test_no_module_imports_the_root_facade():
    bad = [i for i in package_imports() if i.target == PACKAGE.name]
    assert bad == [], "\n".join(f"{i.importer}:{i.line} imports {i.name} from the facade" for i in bad)


def test_importing_the_facade_loads_no_capability(tmp_path):
    code = "import sys, dualcarry; print(sorted(m for m in sys.modules if m.split('.')[0] == 'dualcarry'))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path)
    assert r.stdout.strip() == "['dualcarry', 'dualcarry._core', 'dualcarry.errors']"
