"""Rank-1 lattices on the unit torus: the Korobov generator with the largest minimum distance, the
reduced basis of the lattice, and its points in 32-bit fixed point (numpy only).

The lattice of ``n`` points with generator ``g`` is ``{(k/n, {k g / n}) : k = 0..n-1}`` (Korobov
1959; Sloan and Joe 1994, "Lattice Methods for Multiple Integration").  With ``gcd(g, n) = 1`` both
coordinates take every value ``i / n`` once: each 1D projection is perfectly stratified.  Shifting
the lattice by a vector of its fundamental cell gives every Cranley-Patterson rotation of it exactly
once, which is what the samplers' rotation masks parametrise.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np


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
