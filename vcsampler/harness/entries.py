"""Sampler entries of the harness: ``"name"`` or ``"name:key=value,key=value"`` -> a Mitsuba sampler dict.

An entry names a sampler plugin and, optionally, plugin parameters, so that one plugin with several
option sets (``vcsampler:pattern=...``) gives several harness entries; the grammar is the one of every
verb (:mod:`vcsampler.samplers.spec`).  :data:`BUILTIN` are Mitsuba's own
samplers and :data:`PEERS` the project's plugins (both from :mod:`vcsampler.samplers`);
:func:`default_entries` is what ``vcsampler eval`` runs without ``--samplers``.
"""
from __future__ import annotations

import re
from pathlib import Path

from ..samplers import BUILTIN, PLUGINS
from ..samplers.spec import parse_sampler
from ..samplers.spec import sampler_dict as spec_sampler_dict

PEERS = tuple(PLUGINS)
#: the ``vcsampler`` option sets evaluated beside its defaults (the other base-set pattern)
VCSAMPLER_OPTIONS = ("vcsampler:rotations=mask", "vcsampler:pattern=net")
#: the sampler of the references.  Not ``ldsampler``: on ``dof_motion`` (64 px) it stops converging
#: (half the MSE between two seeds: 1.2e-4 at 256 spp, 7.4e-5 at 1024; ``multijitter``: 7.9e-6 at
#: 1024) -- it is biased (the harness's bias check, docs/harness.md) -- while ``multijitter`` matches
#: or beats it at 1024 spp on the other three scenes.
REFERENCE_SAMPLER = "multijitter"

def parse_entry(spec: str) -> tuple[str, dict]:
    """``"name:k=v,k2=v2"`` -> ``("name", {"k": v, "k2": v2})``; ValueError for a malformed spec.

    The grammar is the command line's (:func:`vcsampler.samplers.spec.parse_sampler`).
    """
    return parse_sampler(spec)


def sampler_dict(spec: str, spp: int) -> dict:
    """The Mitsuba sampler plugin dict of entry ``spec`` at ``spp`` samples per pixel."""
    return spec_sampler_dict(spec, spp)


def slug(spec: str) -> str:
    """A file-name-safe version of an entry (for cache paths)."""
    return re.sub(r"[^A-Za-z0-9_.=-]+", "_", spec.strip().replace(":", "__").replace(",", "_"))


def plugin_name(spec: str) -> str:
    return parse_entry(spec)[0]


def available_plugins() -> set[str]:
    """Sampler plugin names that load in the active variant (built-ins plus the project's plugins)."""
    import mitsuba as mi

    from .. import samplers
    samplers.register()
    ok = set()
    for name in BUILTIN + PEERS:
        try:
            mi.load_dict({"type": name, "sample_count": 4})
            ok.add(name)
        except Exception:
            pass
    return ok


def _package_closure(start: Path, pkg: Path) -> list[Path]:
    """The package's modules ``start`` imports, directly or not (module-level and function-local
    ``from .. import`` statements, read with ``ast``), ``start`` included; sorted."""
    import ast
    seen, todo = set(), [start.resolve()]
    while todo:
        f = todo.pop()
        if f in seen or not f.is_file():
            continue
        seen.add(f)
        tree = ast.parse(f.read_text())
        here = f.parent
        for node in ast.walk(tree):
            if not isinstance(node, ast.ImportFrom) or not node.level:
                continue
            base = here
            for _ in range(node.level - 1):
                base = base.parent
            parts = node.module.split(".") if node.module else []
            target = base.joinpath(*parts)
            cands = [target.with_suffix(".py"), target / "__init__.py"]
            cands += [target / f"{a.name}.py" for a in node.names]  # from . import module
            todo += [c for c in cands if c.is_file() and pkg in c.parents]
    return sorted(seen)


def code_tag(spec: str) -> str:
    """A short tag of the code that renders entry ``spec``, part of the render cache key, so that a
    changed plugin never reuses stale renders: ``mi<version>`` for Mitsuba's samplers; for the
    project's plugins, a hash of every package module the plugin's module imports (directly or not;
    their code, not their docstrings), of the shipped rotation masks when it reads them, and of the
    content of any file an option names (``rotation_masks=FILE``, ``mask=FILE``).  A change to one
    plugin leaves the others' renders valid."""
    import hashlib

    import mitsuba as mi
    tag = f"mi{mi.__version__}"
    name = plugin_name(spec)
    if name in BUILTIN:
        return tag
    pkg = Path(__file__).resolve().parents[1]
    files = _package_closure(pkg / "samplers" / f"{name}.py", pkg) + [pkg / "samplers" / "__init__.py"]
    if any(f.parent.name == "optimize" for f in files):
        files += sorted((pkg / "data").glob("*.npz"))
    files += [Path(v) for v in parse_entry(spec)[1].values() if isinstance(v, str) and Path(v).is_file()]
    h = hashlib.sha1()
    for f in files:
        h.update(str(f.relative_to(pkg) if pkg in f.parents else f.name).encode())
        h.update(_code_bytes(f))
    return f"{tag}-{h.hexdigest()[:10]}"


def _code_bytes(path: Path) -> bytes:
    """What of a file can change a render: a Python module's syntax tree without docstrings and
    comments (a documentation edit keeps the cache), any other file's bytes."""
    if path.suffix != ".py":
        return path.read_bytes()
    import ast
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str)):
            body[0] = ast.Pass()
    return ast.dump(tree).encode()


def load_scene(d: dict):
    """Load a scene dict through :func:`vcsampler.samplers.load_dict` (binds the film to our samplers).

    Serially (``parallel=False``): Mitsuba's parallel loading can order the emitters differently in
    every process, and with them the image rendered for a given seed."""
    from .. import samplers
    return samplers.load_dict(d, parallel=False)


def default_entries(available: set[str] | None = None) -> list[str]:
    """The entries that ``vcsampler eval`` runs without ``--samplers``: every available sampler,
    ``vcsampler`` with its defaults and with each option set of :data:`VCSAMPLER_OPTIONS`."""
    avail = available_plugins() if available is None else available
    out = [n for n in BUILTIN if n in avail]
    out += [n for n in ("bestcandidate", "zsobol") if n in avail]
    if "vcsampler" in avail:
        out += ["vcsampler", *VCSAMPLER_OPTIONS]
    return out
