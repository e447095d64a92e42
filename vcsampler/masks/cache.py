"""The on-disk mask cache: :func:`cached_mask` keys masks by their parameters.

Masks live in :func:`vcsampler.io.cache_dir` (``$VCSAMPLER_CACHE``, default ``~/.cache/vcsampler``),
one ``.npy`` (+ ``.json``) per (shape, sigma, seed, initial_density, algorithm version); a bad cache
entry is regenerated.
"""
from __future__ import annotations

from pathlib import Path

from ..io import cache_dir
from ..validation import check_seed
from .generate import ALGORITHM_VERSION, check_initial_density, check_sigma, normalize_shape
from .rankmask import MaskFileError, RankMask, load_mask, save_mask


def cache_path(shape, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1) -> Path:
    """Where :func:`cached_mask` keeps the mask of these parameters."""
    m, n = normalize_shape(shape)
    s, d, sd = check_sigma(sigma), check_initial_density(initial_density), check_seed(seed)
    return cache_dir() / f"vc{ALGORITHM_VERSION}_{m}x{n}_sigma{s!r}_seed{sd}_d{d!r}.npy"


def cached_mask(shape=128, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1, *,
                progress: bool = False) -> RankMask:
    """The mask for these parameters from the on-disk cache, generated (and stored) on first use.

    A cache entry that cannot be read, is not a permutation or carries other parameters is
    regenerated, never returned.
    """
    path = cache_path(shape, sigma, seed, initial_density)
    m, n = normalize_shape(shape)
    want = (check_sigma(sigma), check_seed(seed), check_initial_density(initial_density))
    if path.exists():
        try:
            mask = load_mask(path)
            if mask.shape == (m, n) and (mask.sigma, mask.seed, mask.initial_density) == want:
                return mask
        except (MaskFileError, OSError):
            pass
    mask = RankMask.generate((m, n), *want, progress=progress)
    try:
        save_mask(mask, path)
    except OSError:  # a read-only cache is not an error
        pass
    return mask
