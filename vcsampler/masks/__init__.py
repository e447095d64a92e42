"""Void-and-cluster rank masks (stochastic dither arrays): generation, the mask object, files, cache.

* :mod:`.generate` -- argument checks, the initial pattern, :func:`void_and_cluster` and the exact
  reference :func:`void_and_cluster_reference`, :func:`thresholds` (Eq. 2's ``m'``).
* :mod:`.ranking` -- the fast, exact generator (numba kernels; how and why it is exact).
* :mod:`.rankmask` -- :class:`RankMask` and its ``.npy`` / ``.exr`` files (:func:`save_mask`,
  :func:`load_mask`, :class:`MaskFileError`).
* :mod:`.cache` -- :func:`cached_mask`: masks keyed by their parameters in the cache folder.
"""
from ..io import atomic_write as _atomic_write  # noqa: F401  (0.1.0's vcsampler.mask._atomic_write; one release)
from .cache import cache_path, cached_mask
from .generate import (
                       ALGORITHM_VERSION,
                       check_initial_density,
                       check_sigma,
                       initial_pattern,
                       is_permutation,
                       normalize_shape,
                       thresholds,
                       void_and_cluster,
                       void_and_cluster_reference,
)
from .rankmask import MaskFileError, RankMask, load_mask, save_mask

__all__ = ["ALGORITHM_VERSION", "MaskFileError", "RankMask", "cache_path", "cached_mask", "check_initial_density",
           "check_sigma", "initial_pattern", "is_permutation", "load_mask", "normalize_shape", "save_mask",
           "thresholds", "void_and_cluster", "void_and_cluster_reference"]
