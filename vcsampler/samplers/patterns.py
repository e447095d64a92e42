"""Per-pixel base point sets of the samplers, in 32-bit fixed point (numpy, no Mitsuba).

A coordinate ``x`` in ``[0, 1)`` is stored as ``floor(x * 2**32)`` in a ``uint32``: a Cranley-Patterson
rotation ``x + u mod 1`` is then exactly the wrapping add of two ``uint32`` values, and the sampler
returns the top 24 bits as a float32.

Base sets (``n`` = samples per pixel):

* :func:`lattice_1d` -- ``k / n``: after any rotation exactly one point in each of the ``n`` strata
  ``[i/n, (i+1)/n)`` (1D dimensions).
* :func:`rank1_lattice` -- the Korobov rank-1 lattice with the largest minimum distance and its
  reduced basis (``vcsampler`` pattern ``lattice``).
* :func:`best_candidate_sets` -- progressive Mitchell best-candidate point sets
  (:func:`vcsampler.points.best_candidate`, cached on disk), for the ``bestcandidate`` plugin.

The (0,2)-sequence of pattern ``net`` is :func:`vcsampler.points.sobol.sobol_02`.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..points.bestcandidate import cached_best_candidate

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


# ---- rank-1 lattice -----------------------------------------------------------------------------

def min_distance2(n: int, g: int) -> int:
    """Squared minimum distance (in units of 1/n) of the rank-1 lattice {(k, k g mod n)} on the n-torus."""
    k = np.arange(1, n, dtype=np.int64)
    dx = np.minimum(k, n - k)
    y = (k * g) % n
    dy = np.minimum(y, n - y)
    return int((dx * dx + dy * dy).min())


@lru_cache(maxsize=64)
def korobov_generator(n: int) -> int:
    """Generator ``g`` of the rank-1 lattice ``(k/n, {k g / n})`` with the largest minimum distance.

    ``g`` coprime to ``n``, so that both coordinates take all ``n`` values ``i / n``.  Exhaustive
    search over ``g < n`` for ``n <= 4096`` (O(n^2)), else over 4096 evenly spread odd candidates;
    ties go to the smallest ``g``.  (Korobov lattices; for Fibonacci ``n`` this finds the
    Fibonacci lattice.)
    """
    if n <= 2:
        return 1
    cands = range(1, n) if n <= 4096 else sorted({(i * (n // 4096)) | 1 for i in range(4096)} - {n})
    best, best_g = -1, 1
    for g in cands:
        if math.gcd(g, n) != 1:  # both 1D projections stay perfectly stratified (n distinct values)
            continue
        d = min_distance2(n, g)
        if d > best:
            best, best_g = d, g
    return best_g


def reduced_basis(n: int, g: int) -> tuple[tuple[int, int], tuple[int, int]]:
    """Lagrange-Gauss reduced basis (integer vectors, in units of 1/n) of the lattice {(k, k g) + n Z^2}.

    The parallelogram it spans is a fundamental cell of area ``1/n``: shifting the lattice by
    ``(u1 B1 + u2 B2) / n`` for ``(u1, u2)`` in ``[0, 1)^2`` visits every shift exactly once.
    """
    b1, b2 = np.array([1, g % n], dtype=np.int64), np.array([0, n], dtype=np.int64)
    while True:
        if b2 @ b2 < b1 @ b1:
            b1, b2 = b2, b1
        mu = int(np.rint((b1 @ b2) / (b1 @ b1)))
        if mu == 0:
            break
        b2 = b2 - mu * b1
    return (int(b1[0]), int(b1[1])), (int(b2[0]), int(b2[1]))


def rank1_lattice(n: int):
    """``(points, basis)``: the Korobov rank-1 lattice of ``n`` points as ``(n, 2)`` uint32 fixed point,
    and its reduced basis (see :func:`reduced_basis`)."""
    g = korobov_generator(n)
    k = np.arange(n, dtype=np.uint64)
    y = (k * np.uint64(g)) % np.uint64(n)
    pts = np.stack([(k << np.uint64(32)) // np.uint64(n), (y << np.uint64(32)) // np.uint64(n)], 1)
    return pts.astype(np.uint32), reduced_basis(n, g)
