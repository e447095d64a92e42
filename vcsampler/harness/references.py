"""Converged reference renders, cached as OpenEXR, each with an estimate of its own error.

A reference is the mean of ``batches`` independent renders of ``spp / batches`` samples per pixel
with :data:`~vcsampler.harness.entries.REFERENCE_SAMPLER` (``multijitter``) and seeds
``REFERENCE_SEED + b`` (far from the evaluation seeds 0, 1, ...).  The batches are independent
randomisations of the same estimator, so the variance of their mean, per pixel, is estimated
without bias by ``s_b^2 / batches`` (``s_b^2`` the sample variance of the batch luminances); its
mean over the pixels, :func:`batch_mse`, is the reference's expected MSE.  Every measured MSE is
inflated by that amount (``E|I - R|^2 = MSE(I) + MSE(R)`` for independent I, R), so the report
prints it beside the smallest MSE measured.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from ..io import read_rgb_exr, write_rgb_exr, write_text
from . import entries, metrics, scenes

REFERENCE_SEED = 1_000_003
DEFAULT_BATCHES = 4


def batch_mse(batches) -> tuple[float, float]:
    """``(mse, rel_mse)`` expected of the mean of ``batches`` (B, H, W, 3) independent renders."""
    b = np.asarray(batches, dtype=np.float64)
    if b.ndim != 4 or b.shape[0] < 2:
        raise ValueError(f"batches must be (B >= 2, H, W, 3), got shape {b.shape}")
    y = np.stack([metrics.luminance(x) for x in b])
    var_mean = y.var(axis=0, ddof=1) / b.shape[0]
    ref_y = y.mean(axis=0)
    return float(var_mean.mean()), float(np.mean(var_mean / (ref_y * ref_y + metrics.REL_EPS)))


def write_exr(path, img, meta: dict) -> Path:
    """Write an (H, W, 3) float32 image as RGB OpenEXR plus a ``.json`` sidecar, atomically."""
    path = Path(path)
    write_text(path.with_suffix(".json"), json.dumps(meta, indent=1))
    return write_rgb_exr(path, img)  # the EXR last: its presence means both are complete


def read_exr(path) -> tuple[np.ndarray, dict]:
    """``(image float32 (H, W, 3), metadata)`` of a file written by :func:`write_exr`."""
    path = Path(path)
    img = read_rgb_exr(path, "reference")
    side = path.with_suffix(".json")
    meta = json.loads(side.read_text()) if side.exists() else {}
    return img, meta


def render_reference(scene_name: str, size: int, spp: int, assets_dir, batches: int = DEFAULT_BATCHES):
    """Render a reference: ``(image (H, W, 3) float32, metadata dict)``.

    ``spp`` is the total; each batch gets ``spp // batches`` (rounded up by the sampler as it
    likes: the metadata records the count really used).
    """
    import mitsuba as mi
    if batches < 2:
        raise ValueError(f"reference batches must be >= 2 (to estimate the reference's error), got {batches}")
    per = max(1, int(spp) // batches)
    d = scenes.scene_dict(scene_name, size, entries.sampler_dict(entries.REFERENCE_SAMPLER, per), assets_dir)
    scene = entries.load_scene(d)
    used = int(scene.sensors()[0].sampler().sample_count())
    t0 = time.perf_counter()
    imgs = [np.array(mi.render(scene, spp=used, seed=REFERENCE_SEED + b), dtype=np.float32)[..., :3]
            for b in range(batches)]
    elapsed = time.perf_counter() - t0
    stack = np.stack(imgs)
    ref_mse, ref_rel = batch_mse(stack)
    meta = {"scene": scene_name, "scene_version": scenes.SCENE_VERSION, "size": size,
            "sampler": entries.REFERENCE_SAMPLER, "spp_per_batch": used, "batches": batches,
            "spp": used * batches, "seed": REFERENCE_SEED, "mse_estimate": ref_mse,
            "rel_mse_estimate": ref_rel, "render_s": elapsed}
    return stack.mean(axis=0).astype(np.float32), meta


def reference_path(cache, scene_name: str, size: int, spp: int) -> Path:
    """Where the reference of (scene, size, spp) is cached below the harness cache folder ``cache``."""
    return (Path(cache) / "references" /
            f"{scene_name}_v{scenes.SCENE_VERSION}_{size}px_{entries.REFERENCE_SAMPLER}{spp}spp.exr")


def cached_reference(cache, scene_name: str, size: int, spp: int, batches: int = DEFAULT_BATCHES):
    """The reference from the cache, rendered and stored first when missing: ``(image, meta)``."""
    path = reference_path(cache, scene_name, size, spp)
    if path.exists() and path.with_suffix(".json").exists():
        try:
            return read_exr(path)
        except Exception:
            pass  # unreadable: render it again
    img, meta = render_reference(scene_name, size, spp, Path(cache) / "assets", batches)
    write_exr(path, img, meta)
    return img, meta
