"""Error after a real denoiser: Intel Open Image Denoise (OIDN) through the optional ``pyoidn`` package.

Blurred MSE (:mod:`.metrics`) is a proxy for a denoiser; this is the denoiser.  For every render the
runner also renders the albedo and the shading normal with Mitsuba's ``aov`` integrator
(:data:`AOVS`), with the same scene, sampler, sample count and seed as the colour, and records

``mse_oidn``
    the luminance MSE (against the reference) of OIDN's output on the colour alone;
``mse_oidn_aux``
    the same with the albedo and normal images as OIDN's auxiliary inputs.

OIDN runs with its ``RT`` filter, ``hdr=True`` (the renders are linear HDR radiance), quality
``high``, and ``clean_aux=False``: the AOVs are rendered at the same low sample count as the colour,
so they are noisy too (antialiasing, depth of field, motion) and OIDN prefilters them.  Its CPU device
is deterministic: the same inputs give the same bits (tested).  Without ``pyoidn`` the harness
leaves the two columns out and the report says how to install it (:data:`INSTALL_HINT`).
"""
from __future__ import annotations

import numpy as np

from .. import interrupt
from ..io import as_rgb
from . import metrics

#: the AOVs rendered for the denoiser: albedo and shading normal (world space, in [-1, 1])
AOVS = "albedo:albedo,nn:sh_normal"
MEASURES = ("mse_oidn", "mse_oidn_aux")
LABELS = {"mse_oidn": "MSE after OIDN", "mse_oidn_aux": "MSE after OIDN + albedo/normal"}
INSTALL_HINT = "pip install -e '.[denoise]' (the pyoidn package, Intel Open Image Denoise)"


def version() -> str | None:
    """The OIDN version of the installed ``pyoidn``, or None when it is missing or does not load."""
    try:
        import pyoidn
        from pyoidn.version import oidn_version
    except Exception:  # missing, or its shared library does not load on this machine
        return None
    return str(getattr(pyoidn, "oidn_version", oidn_version))


def available() -> bool:
    return version() is not None


def tag() -> str:
    """Part of the render cache key when the denoiser measures are recorded: ``oidn<version>``."""
    v = version()
    if v is None:
        raise RuntimeError(f"the denoiser measures need pyoidn: {INSTALL_HINT}")
    return f"oidn{v}"


_AOV_INTEGRATORS: dict = {}


def aov_integrator():
    """The ``aov`` integrator of :data:`AOVS` for the active variant (made once per process)."""
    import mitsuba as mi
    v = mi.variant()
    if v not in _AOV_INTEGRATORS:
        _AOV_INTEGRATORS[v] = mi.load_dict({"type": "aov", "aovs": AOVS})
    return _AOV_INTEGRATORS[v]


def render_aovs(scene, spp: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``(albedo, normal)``, each ``(H, W, 3)`` float32, of ``scene`` at ``spp`` and ``seed``."""
    from .. import samplers
    aovs = aov_integrator()
    with samplers.bound_for(scene, aovs):  # a per-pixel integrator, whatever the scene's own
        a = np.array(interrupt.render(scene, integrator=aovs, spp=int(spp), seed=int(seed)), dtype=np.float32)
    return a[..., 0:3], a[..., 3:6]


def denoised(color, albedo=None, normal=None) -> np.ndarray:
    """OIDN's ``RT`` filter (HDR, quality high, auxiliary images prefiltered) on an ``(H, W, 3)`` image
    (an ``(H, W, 1)`` one, from a monochrome variant, is denoised as grey RGB).

    Non-finite values become 0 and negative colour or albedo values are clipped to 0 (OIDN wants
    non-negative HDR colour and albedo in [0, 1], normals in [-1, 1]).
    """
    import pyoidn

    def prep(x, lo, hi):
        x = np.nan_to_num(as_rgb(x), nan=0.0, posinf=0.0, neginf=0.0)  # a monochrome film as grey RGB
        return np.ascontiguousarray(np.clip(x, lo, hi))
    c = prep(color, 0.0, None)
    aux = {} if albedo is None else {"albedo": prep(albedo, 0.0, 1.0), "normal": prep(normal, -1.0, 1.0)}
    return pyoidn.denoise(c, aux.get("albedo"), aux.get("normal"), hdr=True, clean_aux=False, quality="high")


def measure(color, albedo, normal, reference) -> dict:
    """``{"mse_oidn": ..., "mse_oidn_aux": ...}`` of one render against its reference."""
    return {"mse_oidn": metrics.mse(metrics.error_image(denoised(color), reference)),
            "mse_oidn_aux": metrics.mse(metrics.error_image(denoised(color, albedo, normal), reference))}
