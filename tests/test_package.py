"""The package's structure: every module imports, the import graph has no cycle, public names are not
shadowed by submodules, the 0.1.0 module paths still import, and the math core stays free of Mitsuba."""
import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import vcsampler

PKG = Path(vcsampler.__file__).resolve().parent


def _modules() -> dict[str, Path]:
    """Every module of the package: dotted name -> source file (``__init__.py`` for packages)."""
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = ("vcsampler", *path.relative_to(PKG).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()
PACKAGES = {name for name, path in MODULES.items() if path.name == "__init__.py"}


def _imports(name: str, path: Path) -> set[str]:
    """The package modules ``name`` imports anywhere in its source (functions included).

    ``from X import y`` counts as importing ``X.y`` when that is a module, else ``X``; relative imports
    are resolved against the module's package.
    """
    package = name if name in PACKAGES else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            for a in node.names:
                sub = f"{target}.{a.name}"
                found.add(sub if sub in MODULES else target)
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def test_every_module_imports():
    for name in MODULES:
        if name != "vcsampler.__main__":  # runs the command line
            importlib.import_module(name)
    assert {m.name for m in pkgutil.walk_packages(vcsampler.__path__, "vcsampler.")} <= set(MODULES)


def test_the_import_graph_has_no_cycle():
    """Depth-first search over the module-level and function-level imports between package modules."""
    state: dict[str, int] = {}   # 1 = on the stack, 2 = done
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(GRAPH[m]):
            if state.get(n) == 1:
                cycle = stack[stack.index(n):] + [n]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


def _public(package: str) -> dict[str, object]:
    mod = importlib.import_module(package)
    return {n: getattr(mod, n) for n in getattr(mod, "__all__", ())}


def test_no_public_name_is_a_submodule_name_and_names_survive_importing_everything():
    packages = sorted(PACKAGES)
    before = {p: _public(p) for p in packages}
    for p in packages:
        subs = {name.rpartition(".")[2] for name in MODULES if name.rpartition(".")[0] == p}
        clash = subs & set(before[p])
        assert not clash, f"{p}: public names that are also submodules: {sorted(clash)}"
    for name in MODULES:
        if name != "vcsampler.__main__":
            importlib.import_module(name)
    for p in packages:
        mod = importlib.import_module(p)
        for n, value in before[p].items():
            assert getattr(mod, n) is value, f"{p}.{n} changed after importing every module"
    for n, value in before["vcsampler"].items():
        assert n == "__version__" or callable(value), f"vcsampler.{n} is not callable"
    ranks = vcsampler.void_and_cluster(8, seed=1)   # the function, not the module of the same idea
    assert ranks.shape == (8, 8)


def test_old_module_paths_are_aliases_of_their_new_homes():
    for old, new in vcsampler.MOVED.items():
        assert importlib.import_module(old) is importlib.import_module(new)
    from vcsampler import mask, pointsets
    assert mask.void_and_cluster_reference is vcsampler.masks.void_and_cluster_reference
    assert pointsets.threshold is vcsampler.threshold


#: the math core: numpy / scipy / numba only (no Mitsuba, no sampler plugins, no harness)
CORE = ("vcsampler.io", "vcsampler.validation", "vcsampler.masks", "vcsampler.points", "vcsampler.check.battery",
        "vcsampler.envlight.envmap", "vcsampler.envlight.lights")


def test_the_math_core_never_imports_the_mitsuba_glue():
    """... nor Mitsuba, but for ``mi.Bitmap`` in the two functions of :mod:`vcsampler.io` that read and
    write the image formats OpenEXR cannot (Radiance HDR, PFM).  The core may use
    :mod:`vcsampler.interrupt` (signals, helper threads), which imports nothing of the package and
    Mitsuba only inside ``interrupt.render``."""
    tree = ast.parse(MODULES["vcsampler.interrupt"].read_text())
    top = {a.name.split(".")[0] for node in tree.body if isinstance(node, ast.Import) for a in node.names}
    top |= {node.module.split(".")[0] for node in tree.body if isinstance(node, ast.ImportFrom) and node.module}
    assert not top & {"mitsuba", "drjit", "vcsampler"} and not GRAPH["vcsampler.interrupt"], top
    core = {m for m in MODULES if m.startswith(CORE)}
    for m in sorted(core):
        reach, todo = set(), [m]
        while todo:
            for n in GRAPH[todo.pop()]:
                if n not in reach:
                    reach.add(n)
                    todo.append(n)
        outside = sorted(n for n in reach if n not in core and n not in ("vcsampler", "vcsampler.variants")
                         and n not in {"vcsampler.envlight", "vcsampler.check", "vcsampler.interrupt"})
        assert not outside, f"{m} reaches {outside}"
        tree = ast.parse(MODULES[m].read_text())
        if m == "vcsampler.io":  # mi.Bitmap reads and writes .hdr / .pfm: imported in those functions only
            tree = ast.Module(body=[n for n in tree.body if not isinstance(n, ast.FunctionDef)
                                    or n.name not in ("read_rgb_image", "write_rgb_image")], type_ignores=[])
        names = {a.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names}
        names |= {node.module.split(".")[0] for node in ast.walk(tree)
                  if isinstance(node, ast.ImportFrom) and node.module and not node.level}
        assert not names & {"mitsuba", "drjit"}, f"{m} imports Mitsuba"
