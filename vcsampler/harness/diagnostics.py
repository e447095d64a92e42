"""What the diagnostic scripts of ``eval/`` share: their render options, the measured renders of a scene
and the paired ratio of two samplers' measures.

Those scripts (``swap_dimensions``, ``lattice_orientation``, ``detile``, ``film_diagonals``,
``jittered_strata``, ``pairing_masks``) render one scene with a few variants of a sampler on the same render seeds
``0 .. K-1`` and compare the harness's measures (:func:`.metrics.measure`) against the harness's cached
reference (:func:`.references.cached_reference`); the scene comes from :func:`.sources.scene_source`.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..validation import arg_int
from . import metrics

__all__ = ["add_render_options", "measure_renders", "paired_ratio", "paired_scene_ratios"]


def add_render_options(parser, *, cache: str, seeds: int = 64, size: int = 64, min_size: int = 8) -> None:
    """Add ``--seeds`` (render seeds ``0 .. K-1``, 2-4096), ``--size`` (film width, ``min_size``-1024),
    ``--cache`` (the reference cache folder, default ``cache``) and ``--ref-spp`` to ``parser``."""
    parser.add_argument("--seeds", type=arg_int(2, 4096), default=seeds, help=f"render seeds 0..K-1 (default {seeds})")
    parser.add_argument("--size", type=arg_int(min_size, 1024), default=size, help=f"film size (default {size})")
    parser.add_argument("--cache", default=cache, help="reference cache folder (the harness's layout)")
    parser.add_argument("--ref-spp", type=arg_int(16, 1 << 20), default=4096,
                        help="reference samples per pixel (default 4096)")


def measure_renders(source, sampler: dict, spp: int, seeds: int, reference, cache, sigmas=(1.0,),
                    periods=()) -> list[dict]:
    """:func:`.metrics.measure` of each render of ``source`` with the sampler dict ``sampler`` at ``spp``,
    render seeds ``0 .. seeds - 1``, against ``reference`` (its assets under ``cache``/assets)."""
    import mitsuba as mi
    scene = source.load(sampler, Path(cache) / "assets")
    out = []
    for seed in range(seeds):
        img = np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float32)[..., :3]
        out.append(metrics.measure(img, reference, sigmas, periods))
    return out


def paired_ratio(new, base) -> tuple[float, float, float]:
    """Ratio of the means of paired samples (``new[i]`` and ``base[i]`` from the same render seed) with its
    95 % interval (delta method)."""
    new, base = np.asarray(new, np.float64), np.asarray(base, np.float64)
    r = new.mean() / base.mean()
    d = new / new.mean() - base / base.mean()
    se = r * d.std(ddof=1) / math.sqrt(len(d))
    return float(r), float(r - 1.96 * se), float(r + 1.96 * se)


def paired_scene_ratios(scene_arg: str, entry: str, counts, seeds: int, size: int, cache, ref_spp: int,
                        ref_sampler: str = "multijitter", baseline: str = "vcsampler") -> dict:
    """``{spp: ((plain, lo, hi), (blurred, lo, hi))}``: :func:`paired_ratio` of sampler ``entry`` over
    ``baseline`` on the same render seeds, plain and blurred (1 px) MSE, in the active variant; ``scene_arg``
    a built-in scene name or a scene file, the reference cached under ``cache`` (``ref_sampler``, ``ref_spp``)."""
    import mitsuba as mi

    from . import references, sources
    source = sources.scene_source(scene_arg, size, mi.variant())
    ref, _ = references.cached_reference(cache, source, ref_spp, sampler=ref_sampler)

    def measure(name, spp):
        ms = measure_renders(source, {"type": name, "sample_count": spp}, spp, seeds, ref, cache)
        return np.array([(m["mse"], m["mse_blur1"]) for m in ms])

    out = {}
    for spp in counts:
        base, new = measure(baseline, spp), measure(entry, spp)
        out[spp] = tuple(paired_ratio(new[:, i], base[:, i]) for i in (0, 1))
    return out
