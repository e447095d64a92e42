"""Sampler entries of the harness: ``"name"`` or ``"name:key=value,key=value"`` -> a Mitsuba sampler dict.

An entry names a sampler plugin and, optionally, plugin parameters, so that one plugin with several
option sets (``vcsampler:pattern=...``) gives several harness entries.  Values are parsed as int,
then float, then ``true``/``false``, else kept as strings.  :data:`BUILTIN` are Mitsuba's own
samplers; :data:`PEERS` the project's plugins (``vcsampler.samplers``), used when registered.
"""
from __future__ import annotations

import re

BUILTIN = ("independent", "stratified", "multijitter", "orthogonal", "ldsampler")
PEERS = ("bestcandidate", "zsobol", "vcsampler")
#: the sampler of the references.  Not ``ldsampler``: on ``dof_motion`` (64 px) it stops converging
#: (half the MSE between two seeds: 1.2e-4 at 256 spp, 7.4e-5 at 1024; ``multijitter``: 7.9e-6 at
#: 1024), while ``multijitter`` matches or beats it at 1024 spp on the other three scenes.
REFERENCE_SAMPLER = "multijitter"

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _value(text: str):
    t = text.strip()
    for conv in (int, float):
        try:
            return conv(t)
        except ValueError:
            pass
    if t.lower() in ("true", "false"):
        return t.lower() == "true"
    return t


def parse_entry(spec: str) -> tuple[str, dict]:
    """``"name:k=v,k2=v2"`` -> ``("name", {"k": v, "k2": v2})``; ValueError for a malformed spec."""
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"sampler entry must be a non-empty string 'name' or 'name:key=value,...', got {spec!r}")
    name, _, rest = spec.strip().partition(":")
    if not _NAME.match(name):
        raise ValueError(f"sampler entry {spec!r}: {name!r} is not a plugin name")
    opts = {}
    if rest:
        for item in rest.split(","):
            key, eq, val = item.partition("=")
            key = key.strip()
            if not eq or not _NAME.match(key) or not val.strip():
                raise ValueError(f"sampler entry {spec!r}: option {item!r} is not key=value")
            if key == "sample_count":
                raise ValueError(f"sampler entry {spec!r}: sample_count is set by the harness (--spp)")
            opts[key] = _value(val)
    return name, opts


def sampler_dict(spec: str, spp: int) -> dict:
    """The Mitsuba sampler plugin dict of entry ``spec`` at ``spp`` samples per pixel."""
    name, opts = parse_entry(spec)
    return {"type": name, "sample_count": int(spp), **opts}


def slug(spec: str) -> str:
    """A file-name-safe version of an entry (for cache paths)."""
    return re.sub(r"[^A-Za-z0-9_.=-]+", "_", spec.strip().replace(":", "__").replace(",", "_"))


def plugin_name(spec: str) -> str:
    return parse_entry(spec)[0]


def available_plugins() -> set[str]:
    """Sampler plugin names that load in the active variant (built-ins plus registered peers)."""
    import mitsuba as mi
    _register_project_samplers()
    ok = set()
    for name in BUILTIN + PEERS:
        try:
            mi.load_dict({"type": name, "sample_count": 4})
            ok.add(name)
        except Exception:
            pass
    return ok


def _register_project_samplers() -> bool:
    """Register ``vcsampler.samplers`` with the active variant when that module exists."""
    import importlib
    import importlib.util
    if importlib.util.find_spec("vcsampler.samplers") is None:
        return False
    try:
        mod = importlib.import_module("vcsampler.samplers")
    except ImportError:
        return False
    if not (callable(getattr(mod, "register", None)) and callable(getattr(mod, "load_dict", None))):
        return False  # the plugin package is still being written
    mod.register()
    return True


def code_tag(spec: str) -> str:
    """A short tag of the code that renders entry ``spec``, part of the render cache key, so that a
    changed plugin never reuses stale renders: ``mi<version>`` for Mitsuba's samplers, plus a hash
    of the sources of ``vcsampler.samplers`` and the mask generator for the project's plugins."""
    import hashlib
    from pathlib import Path

    import mitsuba as mi
    tag = f"mi{mi.__version__}"
    if plugin_name(spec) in BUILTIN:
        return tag
    pkg = Path(__file__).resolve().parents[1]
    h = hashlib.sha1()
    files = sorted((pkg / "samplers").glob("*.py")) + [pkg / "mask.py", pkg / "void_and_cluster.py"]
    for f in files:
        if f.exists():
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return f"{tag}-{h.hexdigest()[:10]}"


def load_scene(d: dict):
    """Load a scene dict through ``vcsampler.load_dict`` (binds the film to our samplers) when it exists."""
    import mitsuba as mi
    if _register_project_samplers():
        import vcsampler
        return vcsampler.load_dict(d)
    return mi.load_dict(d)


def default_entries(available: set[str] | None = None, extra_vcsampler: tuple[str, ...] = ()) -> list[str]:
    """The entries that ``vcsampler eval`` runs without ``--samplers``: every available sampler,
    ``vcsampler`` with its defaults plus ``extra_vcsampler`` option sets."""
    avail = available_plugins() if available is None else available
    out = [n for n in BUILTIN if n in avail]
    for n in ("bestcandidate", "zsobol"):
        if n in avail:
            out.append(n)
    if "vcsampler" in avail:
        out.append("vcsampler")
        out.extend(extra_vcsampler)
    return out
