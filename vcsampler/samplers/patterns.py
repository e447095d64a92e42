"""Per-pixel base point sets of the samplers, in 32-bit fixed point (numpy, no Mitsuba).

A coordinate ``x`` in ``[0, 1)`` is stored as ``floor(x * 2**32)`` in a ``uint32``: a Cranley-Patterson
rotation ``x + u mod 1`` is then exactly the wrapping add of two ``uint32`` values, and the sampler
returns the top 24 bits as a float32.

Base sets (``n`` = samples per pixel):

* :func:`lattice_1d` -- ``k / n``: after any rotation exactly one point in each of the ``n`` strata
  ``[i/n, (i+1)/n)`` (1D dimensions of every pattern).
* :func:`sobol_02` -- the first ``n`` points of the (0,2)-sequence ``(van der Corput(k), Sobol_2(k))``
  (Sobol 1967; the first two dimensions of pbrt-v4's ``SobolSampler``): for ``n = 2**m`` a (0,m,2)-net,
  one point in every elementary interval of area ``1/n``.
* :func:`mask_positions` -- the cells of ranks ``0..n-1`` of a void-and-cluster mask, at cell centres:
  the paper's progressive Poisson-disk-like point set (Eq. 5 with T = n, the stacking property of
  Section 3.2).
* :func:`best_candidate_sets` -- progressive Mitchell best-candidate point sets
  (:func:`vcsampler.pointsets.best_candidate`), cached on disk.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

TWO32 = 4294967296.0


def to_fixed(x) -> np.ndarray:
    """``floor(x * 2**32)`` as ``uint32`` for ``x`` in ``[0, 1)`` (values rounding up to 1 are clamped)."""
    a = np.floor(np.asarray(x, dtype=np.float64) * TWO32)
    return np.clip(a, 0, TWO32 - 1).astype(np.uint32)


def lattice_1d(n: int) -> np.ndarray:
    """``floor(k * 2**32 / n)`` for ``k < n`` (exact integer arithmetic)."""
    k = np.arange(n, dtype=np.uint64)
    return ((k << np.uint64(32)) // np.uint64(n)).astype(np.uint32)


def van_der_corput(k) -> np.ndarray:
    """Radical inverse in base 2 of ``k`` (32-bit reversal) as fixed point."""
    k = np.asarray(k, dtype=np.uint64)
    out = np.zeros(k.shape, dtype=np.uint64)
    for bit in range(32):
        out |= ((k >> np.uint64(bit)) & np.uint64(1)) << np.uint64(31 - bit)
    return out.astype(np.uint32)


def sobol_2(k) -> np.ndarray:
    """Second dimension of the Sobol sequence (generator matrix: Pascal's triangle mod 2) as fixed point."""
    k = np.asarray(k, dtype=np.uint64)
    out = np.zeros(k.shape, dtype=np.uint64)
    v = np.uint64(1 << 31)
    for bit in range(32):
        out ^= np.where((k >> np.uint64(bit)) & np.uint64(1), v, np.uint64(0))
        v = v ^ (v >> np.uint64(1))
    return out.astype(np.uint32)


def sobol_02(n: int) -> np.ndarray:
    """``(n, 2)`` uint32: the first ``n`` points of the (0,2)-sequence (van der Corput, Sobol_2)."""
    k = np.arange(n)
    return np.stack([van_der_corput(k), sobol_2(k)], axis=1)


def mask_positions(ranks: np.ndarray, n: int) -> np.ndarray:
    """``(n, 2)`` uint32: centres ``((x + 0.5) / N, (y + 0.5) / M)`` of the cells of ranks ``0..n-1``, by rank."""
    ranks = np.asarray(ranks)
    m, w = ranks.shape
    if not 1 <= n <= ranks.size:
        raise ValueError(f"pattern 'mask' needs sample_count <= the mask's {ranks.size} cells, got {n}")
    order = np.argsort(ranks.ravel(), kind="stable")[:n]
    y, x = np.divmod(order, w)
    return np.stack([to_fixed((x + 0.5) / w), to_fixed((y + 0.5) / m)], axis=1)


# ---- best candidate ------------------------------------------------------------------------------

def _best_candidate(n: int, seed: int) -> np.ndarray:
    """``(n, 2)`` progressive best-candidate points from :func:`vcsampler.pointsets.best_candidate`."""
    from ..pointsets import best_candidate
    return np.asarray(best_candidate(n, seed=seed), dtype=np.float64)


#: bump when the table layout or generator call changes (invalidates cached tables)
BC_TABLE_VERSION = 1


def best_candidate_sets(n: int, sets: int, seed: int = 0) -> np.ndarray:
    """``(sets, n, 2)`` uint32: ``sets`` progressive best-candidate sets of ``n`` points (seeds ``seed + t``).

    Cached as ``.npy`` under ``vcsampler.mask.cache_dir() / "bestcandidate"`` (written atomically; a
    bad entry is regenerated).
    """
    return _best_candidate_sets_cached(int(n), int(sets), int(seed)).copy()


@lru_cache(maxsize=16)
def _best_candidate_sets_cached(n: int, sets: int, seed: int) -> np.ndarray:
    from ..mask import _atomic_write, cache_dir
    path = cache_dir() / "bestcandidate" / f"bc{BC_TABLE_VERSION}_n{n}_sets{sets}_seed{seed}.npy"
    if path.exists():
        try:
            table = np.load(path, allow_pickle=False)
            if table.shape == (sets, n, 2) and table.dtype == np.uint32:
                table.setflags(write=False)
                return table
        except Exception:
            pass
    table = np.stack([to_fixed(_best_candidate(n, seed + t)) for t in range(sets)])

    def write(tmp):
        with open(tmp, "wb") as f:
            np.save(f, table)
    try:
        _atomic_write(path, write)
    except OSError:  # a read-only cache is not an error
        pass
    table.setflags(write=False)
    return table


# ---- rank-1 lattice -----------------------------------------------------------------------------

def _min_dist2(n: int, g: int) -> int:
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
        d = _min_dist2(n, g)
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
