"""Layers point down: no module imports from a package above its own.

The layer order is written once, here, lowest first. Every module's imports are read with
``ast``, at module level and inside functions alike; an import from a higher layer fails
with the module, what it imports and both layers. Within one layer anything goes.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import cnnum

PACKAGE = Path(cnnum.__file__).resolve().parent

# Lowest first. A name is a top-level module or package of cnnum; "cnnum" is the package
# itself (its __init__ re-exports the Python API; `from .. import __version__` reads it).
LAYERS = (
    ("errors", "yamlio", "data", "dtypes", "fileio", "fixedpoint", "images", "parallel",
     "result", "progress", "argtypes", "remembered"),
    ("kernels", "warmup"),     # warmup: compiling kernels in a second process
    ("template", "boundary", "network", "tinynet", "stability", "signals", "library"),
    ("chips", "profiles", "chipspec"),     # the last two re-export cnnum.chips for old importers
    ("backends",),
    ("isa", "api", "cnnum", "accuracy", "frames", "design"),
    ("machine",),
    ("robot",),
    ("compile",),
    ("export", "evolve", "tune", "sweep", "transfer"),
    ("demo",),
    ("cli", "__main__"),
)
LAYER = {name: level for level, names in enumerate(LAYERS) for name in names}

# (importer, imported): lazy, function-level imports upward that exist for a reason.
# An exception that no longer happens fails the test too, so this list only shrinks.
EXCEPTIONS: set = set()


def module_name(path: Path) -> str:
    parts = ("cnnum",) + path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_module(name: str) -> bool:
    rel = Path(*name.split(".")[1:])
    return (PACKAGE / rel).with_suffix(".py").is_file() or (PACKAGE / rel / "__init__.py").is_file()


def imports(path: Path):
    """(imported cnnum module, line, inside a function) for every import in ``path``."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    lazy = {id(node) for fn in ast.walk(tree) if isinstance(fn, (ast.FunctionDef,
                                                                   ast.AsyncFunctionDef))
            for node in ast.walk(fn)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            # `from pkg import sub` imports the submodule; `from mod import name` the module
            targets = [f"{base}.{a.name}" if is_module(f"{base}.{a.name}") else base
                       for a in node.names]
        else:
            continue
        for target in targets:
            if target == "cnnum" or target.startswith("cnnum."):
                yield target, node.lineno, id(node) in lazy


def layer_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "cnnum"


def describe(name: str) -> str:
    level = LAYER[name]
    return f"layer {level} ({'/'.join(LAYERS[level])})"


MODULES = sorted(PACKAGE.rglob("*.py"))


def test_every_module_has_a_layer():
    missing = sorted({layer_of(module_name(p)) for p in MODULES} - set(LAYER))
    assert not missing, f"add these to LAYERS in tests/test_layers.py: {', '.join(missing)}"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: module_name(p))
def test_imports_point_down(path):
    importer = module_name(path)
    mine = layer_of(importer)
    wrong = []
    for target, line, lazy in imports(path):
        theirs = layer_of(target)
        if LAYER[theirs] <= LAYER[mine]:
            continue
        if lazy and (importer, target) in EXCEPTIONS:
            continue
        wrong.append(f"{importer} ({describe(mine)}) imports {target} ({describe(theirs)}) "
                     f"at line {line}{' inside a function' if lazy else ''}")
    assert not wrong, "imports from a higher layer:\n" + "\n".join(wrong)


def test_exceptions_are_still_needed():
    found = {(module_name(p), target) for p in MODULES for target, _, lazy in imports(p)
             if lazy}
    stale = sorted(EXCEPTIONS - found)
    assert not stale, f"remove these from EXCEPTIONS, they no longer happen: {stale}"
