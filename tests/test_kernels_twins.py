"""Kernels and twins by rule.

1. All jitted code of the package lives in ``cnnum/kernels/``, and only
   ``kernels/config.py`` imports numba's compilers (``njit``, ``jit``, ...): every other
   kernel takes its settings from there.
2. A kernels module's public kernels are its ``__all__``: exactly the names the rest of
   the package uses from it (a short allow-list below names the constants that are not
   kernels).
3. Every public kernel ``X`` has a numpy twin ``naive.X`` (tests/naive.py), and some test
   file compares the two: it uses ``naive.X`` and the kernel ``X`` itself.
4. Tests choose a kernel's tiling plan by argument, never by replacing a kernel module's
   globals.

The uses are found by reading the source (imports and attribute reads of the kernels
modules), so a use hidden behind a computed name is not seen.
"""

from __future__ import annotations

import ast
import functools
import importlib
import pathlib
import pkgutil

import naive
import numba.core.dispatcher

import cnnum

PACKAGE = pathlib.Path(cnnum.__file__).parent
KERNELS = PACKAGE / "kernels"
TESTS = pathlib.Path(__file__).parent
MODULES = sorted(p.stem for p in KERNELS.glob("*.py") if p.stem not in ("__init__", "config"))

# Names the package may use from a kernels module without declaring them: constants that
# belong with a kernel's arguments but are no numerics (nothing to twin).
ALLOWED = {
    ("analog", "NOISE_SD"): "each noise generator's normaliser: callers pass "
                            "noise * sqrt(dt) / it",
    ("banding", "MIN_PARALLEL_CELLS"): "the picture size from which the kernels split a "
                                       "picture among threads (the ideal backend's input "
                                       "term follows it)",
    ("layered", "EULER"): "the method code layered.run takes",
    ("layered", "RK4"): "the method code layered.run takes",
}

# numba's compilers: only kernels/config.py may import them.
COMPILERS = {"njit", "jit", "vectorize", "guvectorize", "cfunc", "stencil", "generated_jit",
             "jit_module"}
# config's decorators: only kernels/ may use them.
DECORATORS = {"jit", "pjit", "twin"}


def kernels_module(stem):
    return importlib.import_module(f"cnnum.kernels.{stem}")


def public(stem) -> tuple:
    return tuple(getattr(kernels_module(stem), "__all__", ()))


def _dotted(node):
    """['a', 'b', 'c'] for the expression a.b.c, else None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        return [node.id, *reversed(parts)]
    return None


def _module_of(path: pathlib.Path) -> tuple[str, bool]:
    """(dotted module name, whether it is a package) of a file of the package."""
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        return ".".join(parts[:-1]), True
    return ".".join(parts), False


@functools.cache
def source(path: pathlib.Path) -> Source:
    return Source(path)


class Source:
    """What one file imports and reads from the kernels modules."""

    def __init__(self, path: pathlib.Path):
        self.path = path
        self.tree = ast.parse(path.read_text(), str(path))
        inside = path.is_relative_to(PACKAGE)
        self.module, self.is_package = _module_of(path) if inside else (path.stem, False)
        self.aliases = {}     # local name -> kernels module stem ('' for cnnum.kernels itself)
        self.uses = set()     # (stem, name)
        self.imports = []     # (absolute module, imported name or None, line)
        self.naive = set()    # names read from the twins' module
        self._scan()

    def absolute(self, node: ast.ImportFrom) -> str:
        if not node.level:
            return node.module or ""
        parts = self.module.split(".")
        base = parts if self.is_package else parts[:-1]
        base = base[:len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))

    def _scan(self):
        self.chains = []      # (a.b.c as a list, line) of every attribute read
        self.setters = []     # setattr-like calls (monkeypatch's too)
        for node in ast.walk(self.tree):
            if isinstance(node, ast.ImportFrom):
                base = self.absolute(node)
                for a in node.names:
                    self.imports.append((base, a.name, node.lineno))
                    local = a.asname or a.name
                    if base == "naive":
                        self.naive.add(a.name)
                    elif base == "cnnum.kernels":
                        self.aliases[local] = a.name
                    elif base.startswith("cnnum.kernels."):
                        self.uses.add((base.split(".")[2], a.name))
                    elif base == "cnnum" and a.name == "kernels":
                        self.aliases[local] = ""
            elif isinstance(node, ast.Import):
                for a in node.names:
                    self.imports.append((a.name, None, node.lineno))
                    parts = a.name.split(".")
                    if a.asname and parts[:2] == ["cnnum", "kernels"]:
                        self.aliases[a.asname] = parts[2] if len(parts) > 2 else ""
            elif isinstance(node, ast.Attribute):
                chain = _dotted(node)
                if chain:
                    self.chains.append((chain, node.lineno))
            elif isinstance(node, ast.Call) and node.args:
                func = node.func
                called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
                if called in ("setattr", "delattr", "setitem", "delitem"):
                    self.setters.append(node)
                if (called in ("getattr", "hasattr") and len(node.args) >= 2
                        and isinstance(node.args[1], ast.Constant)):
                    head = _dotted(node.args[0])
                    if head:
                        self.chains.append(([*head, str(node.args[1].value)], node.lineno))
        for chain, _ in self.chains:
            if chain[0] == "naive" and len(chain) > 1:
                self.naive.add(chain[1])
            else:
                self._use(chain)

    def target(self, chain):
        """(stem, rest of the chain) when ``chain`` starts at a kernels module, else None."""
        if chain[:2] == ["cnnum", "kernels"]:
            chain = ["", *chain[2:]]
        elif chain[0] in self.aliases:
            chain = [self.aliases[chain[0]], *chain[1:]]
        else:
            return None
        if chain[0] == "":            # the kernels package: the next name is a module
            return (chain[1], chain[2:]) if len(chain) > 1 else None
        return chain[0], chain[1:]

    def _use(self, chain):
        hit = self.target(chain)
        if hit and hit[1]:
            self.uses.add((hit[0], hit[1][0]))


def package_files(inside_kernels: bool):
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.is_relative_to(KERNELS) == inside_kernels:
            yield path


def _test_files():
    own = {pathlib.Path(__file__).name, "naive.py"}
    return [p for p in sorted(TESTS.glob("*.py")) if p.name not in own]


@functools.cache
def package_uses():
    """{(stem, name): [files]} of every use of a kernels module outside cnnum/kernels/."""
    uses = {}
    for path in package_files(inside_kernels=False):
        for stem, name in source(path).uses:
            if stem != "config":
                uses.setdefault((stem, name), []).append(str(path.relative_to(PACKAGE)))
    return uses


def test_every_kernels_module_declares_its_public_kernels():
    assert MODULES, KERNELS
    for stem in MODULES:
        declared = getattr(kernels_module(stem), "__all__", None)
        assert isinstance(declared, list), f"cnnum/kernels/{stem}.py has no __all__"
        for name in declared:
            assert callable(getattr(kernels_module(stem), name, None)), f"{stem}.{name}"


def test_the_package_uses_only_declared_kernels():
    undeclared = [f"{stem}.{name} (used by {', '.join(files)})"
                  for (stem, name), files in sorted(package_uses().items())
                  if name not in public(stem) and (stem, name) not in ALLOWED]
    assert not undeclared, ("names used outside cnnum/kernels/ but missing from their "
                            f"module's __all__: {undeclared}")


def test_every_declared_kernel_is_used_by_the_package():
    """__all__ is no wish list: each name is used outside cnnum/kernels/ (under any module
    that offers the same object, as planar re-exports padding's frame filler)."""
    used = {id(getattr(kernels_module(stem), name)) for stem, name in package_uses()}
    unused = [f"{stem}.{name}" for stem in MODULES for name in public(stem)
              if id(getattr(kernels_module(stem), name)) not in used]
    assert not unused, f"declared public but unused by the package: {unused}"
    stale = [key for key in ALLOWED if key not in package_uses() or key[1] in public(key[0])]
    assert not stale, f"allow-list entries no longer needed: {stale}"


def test_every_public_kernel_has_a_twin():
    missing, wrong = [], []
    seen = {}
    for stem in MODULES:
        for name in public(stem):
            kernel = getattr(kernels_module(stem), name)
            # One twin per name: a name public in two modules must be one kernel.
            assert seen.setdefault(name, kernel) is kernel, f"two kernels named {name}"
            twin = getattr(naive, name, None)
            if not callable(twin):
                missing.append(f"{stem}.{name}")
            elif getattr(twin, "__module__", None) != naive.__name__:
                wrong.append(f"naive.{name} is not defined in tests/naive.py")
    assert not missing, f"public kernels without a twin naive.<name>: {missing}"
    assert not wrong, wrong


def _compares(src: Source, name: str) -> bool:
    """Whether a test file uses both naive.<name> and the kernel <name>."""
    return name in src.naive and any(n == name and stem in MODULES and name in public(stem)
                                     for stem, n in src.uses)


def test_every_twin_is_compared_with_its_kernel():
    sources = [source(p) for p in _test_files()]
    names = sorted({name for stem in MODULES for name in public(stem)})
    unchecked = [name for name in names if not any(_compares(s, name) for s in sources)]
    assert not unchecked, ("twins that no test compares with their kernel (a test file "
                           f"using both naive.<name> and the kernel): {unchecked}")


def test_jitted_code_lives_in_kernels_with_settings_from_config():
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        src = source(path)
        rel = path.relative_to(PACKAGE)
        inside = path.is_relative_to(KERNELS)
        if path == KERNELS / "config.py":
            continue
        for base, name, line in src.imports:
            where = f"{rel}:{line}"
            if base.split(".")[0] == "numba" and (name in COMPILERS or (
                    name is None and base.split(".")[-1] in COMPILERS)):
                bad.append(f"{where} imports numba's {name or base}")
            elif not inside and base.startswith(("numba.extending", "numba.experimental")):
                bad.append(f"{where} imports {base}.{name}")
            elif (not inside and base == "cnnum.kernels.config" and name in DECORATORS):
                bad.append(f"{where} imports the kernel decorator {name}")
        for chain, line in src.chains:
            if chain[0] == "numba" and len(chain) > 1 and chain[-1] in COMPILERS:
                bad.append(f"{rel}:{line} uses {'.'.join(chain)}")
    assert not bad, bad


def test_no_compiled_function_outside_kernels():
    """Every module of the package imported: no numba dispatcher defined outside kernels."""
    found = []
    for info in pkgutil.walk_packages(cnnum.__path__, "cnnum."):
        if info.name.endswith("__main__") or info.name.startswith("cnnum.kernels"):
            continue
        module = importlib.import_module(info.name)
        values = list(vars(module).values())
        values += [v for c in values if isinstance(c, type) and c.__module__ == info.name
                   for v in vars(c).values()]
        for v in values:
            v = getattr(v, "__func__", v)        # staticmethod / classmethod
            if isinstance(v, numba.core.dispatcher.Dispatcher):
                origin = v.py_func.__module__
                if not origin.startswith("cnnum.kernels."):
                    found.append(f"{info.name}: {v.py_func.__qualname__} ({origin})")
    assert not found, f"compiled functions defined outside cnnum/kernels/: {found}"


def test_tests_choose_plans_by_argument():
    """No test replaces a global of a kernels module (monkeypatch.setattr, setattr)."""
    bad = []
    for path in _test_files():
        src = source(path)
        for node in src.setters:
            obj = node.args[0]
            if isinstance(obj, ast.Constant) and str(obj.value).startswith("cnnum.kernels"):
                bad.append(f"{path.name}:{node.lineno}")
                continue
            chain = _dotted(obj.value if isinstance(obj, ast.Attribute)
                            and obj.attr == "__dict__" else obj)
            hit = chain and src.target(chain)
            if hit and not hit[1]:
                bad.append(f"{path.name}:{node.lineno}")
    assert not bad, f"tests replacing kernels' globals (pass a plan argument instead): {bad}"
