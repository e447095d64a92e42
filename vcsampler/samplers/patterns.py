"""Per-pixel base point sets of the samplers, in 32-bit fixed point (numpy, no Mitsuba).

A coordinate ``x`` in ``[0, 1)`` is stored as ``floor(x * 2**32)`` in a ``uint32``: a Cranley-Patterson
rotation ``x + u mod 1`` is then exactly the wrapping add of two ``uint32`` values, and the sampler
returns the top 24 bits as a float32.

Base sets (``n`` = samples per pixel):

* :func:`lattice_1d` -- ``k / n``: after any rotation exactly one point in each of the ``n`` strata
  ``[i/n, (i+1)/n)`` (1D dimensions).
* :func:`rank1_lattice` -- the Korobov rank-1 lattice with the largest minimum distance and its
  reduced basis (``vcsampler`` pattern ``lattice``; its home is :mod:`vcsampler.points.lattice`).
* :func:`best_candidate_sets` -- progressive Mitchell best-candidate point sets
  (:func:`vcsampler.points.best_candidate`, cached on disk), for the ``bestcandidate`` plugin.

The (0,2)-sequence of pattern ``net`` is :func:`vcsampler.points.sobol.sobol_02`.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..points.bestcandidate import cached_best_candidate
from ..points.lattice import korobov_generator, min_distance2, rank1_lattice, reduced_basis  # noqa: F401

TWO32 = 4294967296.0


def to_fixed(x) -> np.ndarray:
    """``floor(x * 2**32)`` as ``uint32`` for ``x`` in ``[0, 1)`` (values rounding up to 1 are clamped)."""
    a = np.floor(np.asarray(x, dtype=np.float64) * TWO32)
    return np.clip(a, 0, TWO32 - 1).astype(np.uint32)


def lattice_1d(n: int) -> np.ndarray:
    """``floor(k * 2**32 / n)`` for ``k < n`` (exact integer arithmetic)."""
    k = np.arange(n, dtype=np.uint64)
    return ((k << np.uint64(32)) // np.uint64(n)).astype(np.uint32)


# ---- best candidate ------------------------------------------------------------------------------

def best_candidate_sets(n: int, sets: int, seed: int = 0) -> np.ndarray:
    """``(sets, n, 2)`` uint32: ``sets`` progressive best-candidate sets of ``n`` points (seeds ``seed + t``).

    The sets come from :func:`vcsampler.points.cached_best_candidate` (on disk, shared with the paper
    reproduction) and are kept in memory per ``(n, sets, seed)``.
    """
    return _best_candidate_sets_cached(int(n), int(sets), int(seed)).copy()


@lru_cache(maxsize=16)
def _best_candidate_sets_cached(n: int, sets: int, seed: int) -> np.ndarray:
    table = np.stack([to_fixed(cached_best_candidate(n, seed + t)) for t in range(sets)])
    table.setflags(write=False)
    return table
