"""vcsampler: blue-noise sampling from a void-and-cluster rank mask (a stochastic dither array).

Public API (lazily imported, so ``import vcsampler`` stays cheap):

* rank masks -- :func:`void_and_cluster`, :class:`RankMask`, :func:`cached_mask`, :func:`load_mask`,
  :func:`save_mask`, :func:`thresholds` (``vcsampler.mask``)
* point sets and their analysis -- ``vcsampler.pointsets``, ``vcsampler.analysis``
* Mitsuba plugins ``vcsampler``, ``bestcandidate`` and ``zsobol`` -- ``vcsampler.samplers``
* environment lighting -- :func:`env_lights` (``vcsampler.envlight``, maps in ``vcsampler.envmap``)
* the Mitsuba variant that cannot crash on an old libLLVM -- :func:`variant`

Importing the package registers the sampler plugins with Mitsuba when a Mitsuba variant is already
active (``vcsampler.register()`` does it after a later ``mi.set_variant``).
"""
from __future__ import annotations

import importlib

from .variants import prefer_new_llvm as _prefer_new_llvm

_prefer_new_llvm()  # before Dr.Jit initialises its LLVM backend

from .variants import llvm_ok, variant  # noqa: E402

__version__ = "0.1.0"

# name -> module that defines it (imported on first use)
_LAZY = {
    # rank masks
    "void_and_cluster": "mask", "RankMask": "mask", "cached_mask": "mask", "load_mask": "mask",
    "save_mask": "mask", "thresholds": "mask", "cache_dir": "mask",
    # point sets
    "threshold": "pointsets", "adaptive_threshold": "pointsets", "best_candidate": "pointsets",
    "bin_points": "pointsets", "white_noise": "pointsets", "poisson_disk": "pointsets",
    # analysis
    "relative_radius": "analysis", "periodogram": "analysis", "raps": "analysis",
    "anisotropy": "analysis", "effective_nyquist": "analysis", "oscillation": "analysis",
    "diaphony": "analysis",
    # Mitsuba glue
    "register": "samplers", "bind": "samplers", "load_file": "samplers", "load_dict": "samplers",
    # environment lighting
    "env_lights": "envlight",
}

__all__ = ["variant", "llvm_ok", "__version__", *_LAZY]


def __getattr__(name: str):
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'vcsampler' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


def _register_if_active() -> None:
    import sys
    mi = sys.modules.get("mitsuba")
    if mi is None:
        return
    try:
        active = mi.variant()
    except Exception:
        return
    if active is not None and importlib.util.find_spec(f"{__name__}.samplers") is not None:
        importlib.import_module(".samplers", __name__).register()


import importlib.util  # noqa: E402

_register_if_active()
