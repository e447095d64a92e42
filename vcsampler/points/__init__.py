"""Point sets in the unit square and the measures the literature uses on them.

* :mod:`.thresholding` -- :func:`threshold` (Eq. 5) and :func:`adaptive_threshold` (Eq. 6) of a rank mask.
* :mod:`.bestcandidate` -- Mitchell's progressive :func:`best_candidate` (numba kernel in
  :mod:`.bestcandidate_kernel`) and its on-disk cache :func:`cached_best_candidate`.
* :mod:`.baselines` -- :func:`white_noise`, :func:`poisson_disk`, :func:`bin_points`.
* :mod:`.sobol` -- the (0,2)-sequence (first two Sobol' dimensions) in fixed point.
* :mod:`.analysis` -- relative radius, periodograms, RAPS, anisotropy, effective Nyquist frequency,
  oscillation, diaphony.

All functions take and return numpy arrays; points are ``(n, 2)`` ``float64`` arrays ``(x, y)`` in
``[0, 1)^2``.
"""
from .analysis import (
                       anisotropy,
                       diaphony,
                       diaphony_sq,
                       effective_nyquist,
                       frequency_unit,
                       image_periodogram,
                       max_spacing,
                       oscillation,
                       periodogram,
                       radial_stats,
                       raps,
                       relative_radius,
)
from .baselines import bin_points, poisson_disk, white_noise
from .bestcandidate import DEFAULT_CANDIDATES, best_candidate, cached_best_candidate
from .sobol import sobol_02
from .thresholding import AdaptiveSamples, adaptive_threshold, threshold

__all__ = ["AdaptiveSamples", "DEFAULT_CANDIDATES", "adaptive_threshold", "anisotropy", "best_candidate",
           "bin_points", "cached_best_candidate", "diaphony", "diaphony_sq", "effective_nyquist", "frequency_unit",
           "image_periodogram", "max_spacing", "oscillation", "periodogram", "poisson_disk", "radial_stats", "raps",
           "relative_radius", "sobol_02", "threshold", "white_noise"]
