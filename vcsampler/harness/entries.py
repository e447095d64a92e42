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
#: 1024), while ``multijitter`` matches or beats it at 1024 spp on the other three scenes.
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


def code_tag(spec: str) -> str:
    """A short tag of the code that renders entry ``spec``, part of the render cache key, so that a
    changed plugin never reuses stale renders: ``mi<version>`` for Mitsuba's samplers, plus a hash
    of the sources of the sampler plugins, the mask generator, the point sets and the rotation masks
    they use (code and the shipped data) for the project's plugins, and of the content of any file an
    option names (``rotation_masks=FILE``, ``mask=FILE``)."""
    import hashlib

    import mitsuba as mi
    tag = f"mi{mi.__version__}"
    if plugin_name(spec) in BUILTIN:
        return tag
    pkg = Path(__file__).resolve().parents[1]
    files = (sorted((pkg / "samplers").glob("*.py")) + sorted((pkg / "masks").glob("*.py"))
             + sorted((pkg / "optimize").glob("*.py")) + sorted((pkg / "data").glob("*.npz"))
             + [pkg / "points" / "bestcandidate.py", pkg / "points" / "bestcandidate_kernel.py",
                pkg / "points" / "sobol.py", pkg / "points" / "lattice.py"])
    files += [Path(v) for v in parse_entry(spec)[1].values() if isinstance(v, str) and Path(v).is_file()]
    h = hashlib.sha1()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return f"{tag}-{h.hexdigest()[:10]}"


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
