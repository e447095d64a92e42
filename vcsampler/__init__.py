"""vcsampler: blue-noise sampling from a void-and-cluster rank mask (a stochastic dither array).

Public API (lazily imported, so ``import vcsampler`` stays cheap):

* rank masks -- :func:`void_and_cluster`, :class:`RankMask`, :func:`cached_mask`, :func:`load_mask`,
  :func:`save_mask`, :func:`thresholds` (:mod:`vcsampler.masks`)
* point sets and their analysis -- :func:`threshold`, :func:`adaptive_threshold`, :func:`best_candidate`,
  :func:`relative_radius`, :func:`periodogram`, ... (:mod:`vcsampler.points`)
* Mitsuba plugins ``vcsampler``, ``bestcandidate`` and ``zsobol`` -- :func:`register`, :func:`bind`,
  :func:`load_file`, :func:`load_dict` (:mod:`vcsampler.samplers`)
* environment lighting -- :func:`env_lights` (:mod:`vcsampler.envlight`)
* the Mitsuba variant that cannot crash on an old libLLVM -- :func:`variant`
* the cache folder -- :func:`cache_dir` (:mod:`vcsampler.io`)

Subpackages: ``masks``, ``points``, ``samplers``, ``envlight``, ``check`` (the test battery),
``harness`` (the evaluation), ``paper`` (the reproduction), ``cli`` (the verbs), plus the modules
``io``, ``validation`` and ``variants``.  No public name is also the name of a submodule, so
``vcsampler.void_and_cluster`` stays the function whatever has been imported.

The module paths of version 0.1.0 still import, as aliases of their new homes (:data:`MOVED`):
``vcsampler.mask`` is ``vcsampler.masks``, ``vcsampler.pointsets`` is ``vcsampler.points``, and so on.

Importing the package registers the sampler plugins with Mitsuba when a Mitsuba variant is already
active, and has Mitsuba register them in every variant set later (``mi.set_variant``, whether
``mitsuba`` is imported before or after ``vcsampler``); ``vcsampler.register()`` does it by hand.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys

from .variants import prefer_new_llvm as _prefer_new_llvm

_prefer_new_llvm()  # before Dr.Jit initialises its LLVM backend

from .variants import llvm_ok, variant  # noqa: E402

__version__ = "0.1.0"

# name -> module that defines it (imported on first use)
_LAZY = {
    # rank masks
    "void_and_cluster": "masks", "RankMask": "masks", "cached_mask": "masks", "load_mask": "masks",
    "save_mask": "masks", "thresholds": "masks",
    # files
    "cache_dir": "io",
    # point sets
    "threshold": "points", "adaptive_threshold": "points", "best_candidate": "points",
    "bin_points": "points", "white_noise": "points", "poisson_disk": "points",
    # analysis
    "relative_radius": "points", "periodogram": "points", "raps": "points",
    "anisotropy": "points", "effective_nyquist": "points", "oscillation": "points",
    "diaphony": "points",
    # Mitsuba glue
    "register": "samplers", "bind": "samplers", "load_file": "samplers", "load_dict": "samplers",
    # environment lighting
    "env_lights": "envlight",
}

#: module paths of version 0.1.0 -> their home now (``import vcsampler.mask`` gives ``vcsampler.masks``)
MOVED = {
    "vcsampler.mask": "vcsampler.masks",
    "vcsampler.pointsets": "vcsampler.points",
    "vcsampler.analysis": "vcsampler.points.analysis",
    "vcsampler.envmap": "vcsampler.envlight.envmap",
    "vcsampler.envlight_eval": "vcsampler.envlight.measure",
    "vcsampler.check_draw": "vcsampler.check.draw",
}

__all__ = ["variant", "llvm_ok", "__version__", *_LAZY]


class _MovedModuleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports a :data:`MOVED` path as the module it moved to (the same module object)."""

    def find_spec(self, fullname, path=None, target=None):
        return importlib.util.spec_from_loader(fullname, self) if fullname in MOVED else None

    def create_module(self, spec):
        return None

    def exec_module(self, module):
        # the import system returns what sys.modules holds under the name once this returns
        sys.modules[module.__name__] = importlib.import_module(MOVED[module.__name__])


if not any(isinstance(f, _MovedModuleFinder) for f in sys.meta_path):
    sys.meta_path.append(_MovedModuleFinder())


def __getattr__(name: str):
    mod = _LAZY.get(name)
    if mod is not None:
        value = getattr(importlib.import_module(f".{mod}", __name__), name)
        globals()[name] = value
        return value
    if f"{__name__}.{name}" in MOVED:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module 'vcsampler' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


def _variant_changed(old, new) -> None:
    """Mitsuba's variant callback: register the sampler plugins in the variant just set."""
    if new is not None:
        importlib.import_module(".samplers", __name__)._on_variant_change(old, new)


def _hook_mitsuba(mi) -> None:
    """Ask Mitsuba to call :func:`_variant_changed` after every ``mi.set_variant`` (idempotent)."""
    try:
        mi.detail.add_variant_callback(_variant_changed)
    except Exception:  # pragma: no cover - a Mitsuba without variant callbacks: register() by hand
        pass


class _MitsubaImportHook(importlib.abc.MetaPathFinder):
    """Installs :func:`_hook_mitsuba` right after ``mitsuba`` is first imported (then removes itself)."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname != "mitsuba":
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        run = spec.loader.exec_module

        def exec_module(module):
            run(module)
            _hook_mitsuba(module)
        spec.loader.exec_module = exec_module
        return spec


def _register_if_active() -> None:
    mi = sys.modules.get("mitsuba")
    if mi is None:
        if not any(isinstance(f, _MitsubaImportHook) for f in sys.meta_path):
            sys.meta_path.insert(0, _MitsubaImportHook())
        return
    _hook_mitsuba(mi)
    try:
        active = mi.variant()
    except Exception:
        return
    if active is not None:
        importlib.import_module(".samplers", __name__).register()


_register_if_active()
