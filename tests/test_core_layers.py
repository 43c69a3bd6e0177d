"""The Rust core's modules form layers that only look down (rust/lib.rs, docs/ARCHITECTURE.md): every `crate::`
path in a module's files names a module of a lower layer, directly or through one of lib.rs's re-exports. Rust's
visibility keeps each module's insides private; this test keeps the direction."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUST = ROOT / "rust"

#: Lowest first; a module may use the modules of the layers before its own, never its own layer's others.
LAYERS = [
    {"error"},
    {"params"},
    {"choice"},
    {"polygon", "edt"},
    {"world"},
    {"grid"},
    {"planning"},
    {"trajectory", "simulation", "flightlog"},
    {"bindings"},
]
RANK = {module: rank for rank, layer in enumerate(LAYERS) for module in layer}

_IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def _code(text: str) -> str:
    """The text without its comments (doc comments name paths they do not use)."""
    return "\n".join(line.split("//", 1)[0] for line in text.splitlines())


def _group(text: str, start: int) -> str:
    """The text of the `{...}` group opening at `start`, nested groups included."""
    depth = 0
    for i in range(start, len(text)):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            return text[start + 1 : i]
    raise AssertionError("unbalanced use group")


def _top_names(group: str) -> list[str]:
    """The first path segment of each item of a use group: `a::b, c as d, e::{f}` -> a, c, e."""
    names, depth, item = [], 0, ""
    for ch in group + ",":
        if ch == "," and depth == 0:
            match = re.match(rf"\s*({_IDENT})", item)
            if match:
                names.append(match.group(1))
            item = ""
            continue
        depth += {"{": 1, "}": -1}.get(ch, 0)
        item += ch
    return names


def _reexports() -> dict[str, str]:
    """Each name lib.rs re-exports -> the module it comes from."""
    out: dict[str, str] = {}
    code = _code((RUST / "lib.rs").read_text(encoding="utf-8"))
    for match in re.finditer(rf"pub use ({_IDENT})((?:::{_IDENT})*)::(\{{|{_IDENT})", code):
        module = match.group(1)
        if match.group(3) == "{":
            group = _group(code, match.start(3))
            for item in group.split(","):
                parts = item.split(" as ")
                name = parts[-1].strip()
                if name:
                    out[name] = module
        else:
            out[match.group(3)] = module
    return out


def _module_of(path: Path) -> str:
    rel = path.relative_to(RUST)
    return rel.parts[0].removesuffix(".rs")


def used_modules(text: str, reexports: dict[str, str]) -> set[str]:
    """The core modules that a file's `crate::` and `$crate::` paths reach."""
    code = _code(text)
    used: set[str] = set()
    for match in re.finditer(rf"\$?crate::(\{{|{_IDENT})", code):
        names = _top_names(_group(code, match.start(1))) if match.group(1) == "{" else [match.group(1)]
        for name in names:
            if name in RANK:
                used.add(name)
            else:
                assert name in reexports, f"crate::{name} is neither a module nor re-exported by rust/lib.rs"
                used.add(reexports[name])
    return used


def violations(files: dict[Path, str]) -> list[str]:
    """`file: module uses module` for every use of a module that is not in a lower layer."""
    reexports = _reexports()
    out = []
    for path, text in sorted(files.items()):
        module = _module_of(path)
        assert module in RANK, f"{path}: module {module} is in no layer of this test (add it to LAYERS)"
        for used in sorted(used_modules(text, reexports) - {module}):
            if RANK[used] >= RANK[module]:
                out.append(f"{path.relative_to(ROOT)}: {module} uses {used}")
    return out


def _sources() -> dict[Path, str]:
    return {p: p.read_text(encoding="utf-8") for p in RUST.rglob("*.rs") if p.name != "lib.rs"}


def test_every_core_module_uses_only_lower_layers():
    assert violations(_sources()) == []


def test_an_upward_use_is_caught():
    files = _sources()
    world = RUST / "world.rs"
    files[world] += "\nuse crate::grid::OccupancyGrid;\n"
    edt = RUST / "edt.rs"
    files[edt] += "\nfn f() -> crate::Config { [0.0; 4] }\n"  # through a re-export: world's Config
    simulation = RUST / "simulation" / "mod.rs"
    files[simulation] += "\nuse crate::{flightlog::Pose, CoreError};\n"  # a layer's neighbour
    assert violations(files) == [
        "rust/edt.rs: edt uses world",
        "rust/simulation/mod.rs: simulation uses flightlog",
        "rust/world.rs: world uses grid",
    ]


def test_the_layers_name_every_module():
    declared = set(re.findall(rf"^mod ({_IDENT});", (RUST / "lib.rs").read_text(encoding="utf-8"), re.M))
    assert declared == set(RANK)
