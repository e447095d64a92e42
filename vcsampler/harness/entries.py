"""Sampler entries of the harness: ``"name"`` or ``"name:key=value,key=value"`` -> a Mitsuba sampler dict.

An entry names a sampler plugin and, optionally, plugin parameters, so that one plugin with several
option sets (``vcsampler:pattern=...``) gives several harness entries.  Values are parsed as int,
then float, then ``true``/``false``, else kept as strings.  :data:`BUILTIN` are Mitsuba's own
samplers and :data:`PEERS` the project's plugins (both from :mod:`vcsampler.samplers`);
:func:`default_entries` is what ``vcsampler eval`` runs without ``--samplers``.
"""
from __future__ import annotations

import re
from pathlib import Path

from ..samplers import BUILTIN, PLUGINS

PEERS = tuple(PLUGINS)
#: the ``vcsampler`` option sets evaluated beside its defaults (the other base-set pattern)
VCSAMPLER_OPTIONS = ("vcsampler:pattern=net",)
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


def code_tag(spec: str) -> str:
    """A short tag of the code that renders entry ``spec``, part of the render cache key, so that a
    changed plugin never reuses stale renders: ``mi<version>`` for Mitsuba's samplers, plus a hash
    of the sources of the sampler plugins, the mask generator and the point sets they use for the
    project's plugins."""
    import hashlib

    import mitsuba as mi
    tag = f"mi{mi.__version__}"
    if plugin_name(spec) in BUILTIN:
        return tag
    pkg = Path(__file__).resolve().parents[1]
    files = (sorted((pkg / "samplers").glob("*.py")) + sorted((pkg / "masks").glob("*.py"))
             + [pkg / "points" / "bestcandidate.py", pkg / "points" / "bestcandidate_kernel.py",
                pkg / "points" / "sobol.py"])
    h = hashlib.sha1()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return f"{tag}-{h.hexdigest()[:10]}"


def load_scene(d: dict):
    """Load a scene dict through :func:`vcsampler.samplers.load_dict` (binds the film to our samplers)."""
    from .. import samplers
    return samplers.load_dict(d)


def default_entries(available: set[str] | None = None) -> list[str]:
    """The entries that ``vcsampler eval`` runs without ``--samplers``: every available sampler,
    ``vcsampler`` with its defaults and with each option set of :data:`VCSAMPLER_OPTIONS`."""
    avail = available_plugins() if available is None else available
    out = [n for n in BUILTIN if n in avail]
    out += [n for n in ("bestcandidate", "zsobol") if n in avail]
    if "vcsampler" in avail:
        out += ["vcsampler", *VCSAMPLER_OPTIONS]
    return out
