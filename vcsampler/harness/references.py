"""Converged reference renders, cached as OpenEXR, each with an estimate of its own error.

A reference is the mean of ``batches`` independent renders of ``spp / batches`` samples per pixel
with a sampler entry (:data:`~vcsampler.harness.entries.REFERENCE_SAMPLER`, ``multijitter``, unless
the run names another) and seeds ``REFERENCE_SEED + b`` (far from the evaluation seeds 0, 1, ...).
Each batch is a task of its own (:func:`render_batch`, cached in ``references/<scene>_<key>/``), so
the batches of one reference spread over the workers; :func:`combine` averages them.  The batches are independent
randomisations of the same estimator, so the variance of their mean, per pixel, is estimated
without bias by ``s_b^2 / batches`` (``s_b^2`` the sample variance of the batch luminances); its
mean over the pixels, :func:`batch_mse`, is the reference's expected MSE.  Every measured MSE is
inflated by that amount (``E|I - R|^2 = MSE(I) + MSE(R)`` for independent I, R), so the report
prints it beside the smallest MSE measured.

A user's own reference of a scene file (:func:`user_reference`) is checked (size, channels, NaN) and
copied into the cache under the hash of its contents; its error is unknown (``mse_estimate`` None).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .. import interrupt
from ..io import read_rgb_exr, write_rgb_exr, write_text
from . import entries, metrics
from .sources import render_threads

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


def ref_key(sampler: str, spp: int, batches: int) -> str:
    """The part of the cache paths that names a rendered reference: sampler entry, total spp, batches."""
    return f"{entries.slug(sampler)}{int(spp)}x{int(batches)}"


def reference_path(cache, scene_key: str, key: str) -> Path:
    """Where the reference ``key`` (:func:`ref_key`, or ``user-<hash>``) of a scene is cached."""
    return Path(cache) / "references" / f"{scene_key}_{key}.exr"


def batch_path(cache, scene_key: str, key: str, b: int) -> Path:
    """Where batch ``b`` of a rendered reference is cached (the batches are tasks of their own)."""
    return Path(cache) / "references" / f"{scene_key}_{key}" / f"batch{int(b)}.exr"


def batch_spp(spp: int, batches: int) -> int:
    """The sample count each of ``batches`` reference batches asks for: ``spp // batches``, at least 1."""
    return max(1, int(spp) // int(batches))


def render_batch(source, sampler: str, spp: int, batches: int, b: int, assets_dir):
    """Batch ``b`` of the reference of scene source ``source``: ``(image (H, W, 3) float32, meta)``.

    Each batch renders ``spp // batches`` samples per pixel (rounded up by the sampler as it likes:
    ``meta["spp_per_batch"]`` is the count really used) with seed ``REFERENCE_SEED + b``.
    """
    if batches < 2:
        raise ValueError(f"reference batches must be >= 2 (to estimate the reference's error), got {batches}")
    per = batch_spp(spp, batches)
    scene = source.load(entries.sampler_dict(sampler, per), assets_dir)
    used = int(scene.sensors()[0].sampler().sample_count())
    t0 = time.perf_counter()
    with render_threads():
        img = np.array(interrupt.render(scene, spp=used, seed=REFERENCE_SEED + b), dtype=np.float32)[..., :3]
    return img, {"spp_per_batch": used, "render_s": time.perf_counter() - t0}


def combine(source, sampler: str, batch_images, batch_meta) -> tuple[np.ndarray, dict]:
    """The reference (mean of the batches) and its metadata, with the error estimate of :func:`batch_mse`."""
    stack = np.stack([np.asarray(i, dtype=np.float32) for i in batch_images])
    bad = int(np.count_nonzero((~np.isfinite(stack)).any(axis=(0, -1))))
    if bad:  # Mitsuba's multijitter, stratified and orthogonal can return exactly 1.0, which e.g. a
        raise ValueError(  # free-flight distance -log(1 - u) turns into inf
            f"the reference of scene {source.label!r} ({sampler}, {len(batch_images)} batches) has {bad} pixels "
            f"that are NaN or infinite: the scene's integrator returned invalid samples with that sampler "
            f"(Mitsuba's multijitter, stratified and orthogonal samplers can return exactly 1.0); render the "
            f"reference with --ref-sampler independent, or give --reference")
    ref_mse, ref_rel = batch_mse(stack)
    used = batch_meta[0]["spp_per_batch"]
    meta = {"scene": source.label, "scene_key": source.key, "size": list(source.resolution),
            "sampler": sampler, "spp_per_batch": used, "batches": len(batch_images),
            "spp": used * len(batch_images), "seed": REFERENCE_SEED, "mse_estimate": ref_mse,
            "rel_mse_estimate": ref_rel, "render_s": float(sum(m["render_s"] for m in batch_meta))}
    return stack.mean(axis=0).astype(np.float32), meta


def check_user_reference(source) -> np.ndarray:
    """The user's reference image of a scene file, checked: ValueError (one line) when it is not an
    RGB OpenEXR file of the rendered image's size or has NaN or infinite pixels."""
    src = Path(source.reference)
    img = read_rgb_exr(src, "--reference")
    w, h = source.resolution
    if img.shape[:2] != (h, w):
        raise ValueError(f"--reference {str(src)!r} is {img.shape[1]}x{img.shape[0]} px but scene "
                         f"{source.label!r} renders {w}x{h} px (film and crop)")
    bad = int(np.count_nonzero(~np.isfinite(img)))
    if bad:
        raise ValueError(f"--reference {str(src)!r} has {bad} NaN or infinite values")
    return img


def user_reference_key(source) -> str:
    """``user-<hash of the file's contents>``: the key of a user's reference in the cache paths."""
    import hashlib
    return "user-" + hashlib.sha256(Path(source.reference).read_bytes()).hexdigest()[:16]


def user_reference(cache, source) -> Path:
    """Check the user's reference of a scene file (:func:`check_user_reference`) and copy it into the
    cache under :func:`user_reference_key`; its error is unknown (``mse_estimate`` None)."""
    path = reference_path(cache, source.key, user_reference_key(source))
    if not path.exists():
        w, h = source.resolution
        write_exr(path, check_user_reference(source),
                  {"scene": source.label, "scene_key": source.key, "size": [w, h], "sampler": "user",
                   "file": str(source.reference), "spp": None, "mse_estimate": None, "rel_mse_estimate": None})
    return path


def cached_reference(cache, source, spp: int, batches: int = DEFAULT_BATCHES,
                     sampler: str = entries.REFERENCE_SAMPLER) -> tuple[np.ndarray, dict]:
    """The rendered reference of ``source`` from the cache, rendered in this process first when
    missing (batch by batch, each batch cached): ``(image, meta)``."""
    key = ref_key(sampler, spp, batches)
    path = reference_path(cache, source.key, key)
    if path.exists() and path.with_suffix(".json").exists():
        return read_exr(path)
    imgs, metas = [], []
    for b in range(batches):
        bp = batch_path(cache, source.key, key, b)
        if not (bp.exists() and bp.with_suffix(".json").exists()):
            write_exr(bp, *render_batch(source, sampler, spp, batches, b, Path(cache) / "assets"))
        img, meta = read_exr(bp)
        imgs.append(img)
        metas.append(meta)
    img, meta = combine(source, sampler, imgs, metas)
    write_exr(path, img, meta)
    return img, meta
