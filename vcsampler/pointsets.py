"""Point sets in the unit square: thresholded rank masks and the references they are compared with.

All functions take and return numpy arrays; points are ``(n, 2)`` ``float64`` arrays ``(x, y)`` in
``[0, 1)^2``.  For a rank mask ``ranks[row, col]`` of shape ``(M, N)`` the cell ``(row, col)`` is the
point ``(x, y) = (col / N, row / M)`` (the paper's ``(i / N, j / N)`` of Eqs. 3 and 5 with
``i`` the column and ``j`` the row), optionally jittered uniformly inside its cell.

* :func:`threshold` -- Eq. 5: the ``count`` lowest ranks, nested for growing counts.
* :func:`adaptive_threshold` -- Eq. 6: importance sampling by pointwise thresholding of the tiled
  mask.
* :func:`best_candidate` -- Mitchell's (1991) progressive best-candidate dart throwing on the torus.
* :func:`bin_points` -- points snapped to an ``N x N`` grid (the "binned BC" of Table 1).
* :func:`white_noise`, :func:`poisson_disk` -- uniform random points and scipy's Poisson-disk
  sampler, as extra references.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["threshold", "adaptive_threshold", "AdaptiveSamples", "best_candidate", "bin_points",
           "white_noise", "poisson_disk", "DEFAULT_CANDIDATES"]


# --------------------------------------------------------------------------------------------------
# argument checks

def _check_count(count, name: str, upper: int | None = None) -> int:
    if isinstance(count, (bool, np.bool_)) or not isinstance(count, numbers.Integral):
        raise ValueError(f"{name} must be an integer >= 0, got {count!r}")
    count = int(count)
    if count < 0 or (upper is not None and count > upper):
        rng = f"[0, {upper}]" if upper is not None else ">= 0"
        raise ValueError(f"{name} must be in {rng}, got {count}")
    return count


def _check_seed(seed) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def _as_ranks(ranks) -> np.ndarray:
    """A rank array from a :class:`~vcsampler.mask.RankMask` or an array; checks it is 2D integer."""
    r = getattr(ranks, "ranks", ranks)
    r = np.asarray(r)
    if r.ndim != 2 or r.size == 0:
        raise ValueError(f"ranks must be a non-empty 2D array (or a RankMask), got shape {r.shape}")
    if not np.issubdtype(r.dtype, np.integer):
        raise ValueError(f"ranks must hold integers 0..M*N-1, got dtype {r.dtype}")
    return r


def _jitter(rng_seed: int, count: int) -> np.ndarray:
    # one pair of uniforms per point, drawn in point order: the first k pairs do not depend on count
    return np.random.default_rng(rng_seed).random((count, 2))


# --------------------------------------------------------------------------------------------------
# Eq. 5 and Eq. 6

def threshold(ranks, count: int, *, jitter: bool = False, seed: int = 0) -> np.ndarray:
    """The ``count`` cells of lowest rank as points (paper Eq. 5 with ``T = count``; ranks here start
    at 0, so the paper's ``m(i, j) <= T`` with 1-based ranks is ``ranks < count``).

    Parameters
    ----------
    ranks : (M, N) integer array or RankMask
        A rank mask, ``ranks[row, col]`` in ``0..M*N-1`` (each once).
    count : int in [0, M*N]
        Number of points.
    jitter : bool
        Add a uniform offset in ``[0, 1/N) x [0, 1/M)`` to each point (a point anywhere in its cell).
    seed : int
        Seed of the jitter.

    Returns
    -------
    (count, 2) float64 array, in rank order: point ``r`` is the cell of rank ``r``, at
    ``(col / N, row / M)`` (+ jitter).  So ``threshold(m, k)`` is the first ``k`` rows of
    ``threshold(m, K)`` for every ``k <= K``, jittered or not (the stacking property, Section 3.2).
    """
    r = _as_ranks(ranks)
    m, n = r.shape
    count = _check_count(count, "count", m * n)
    seed = _check_seed(seed)
    flat = r.ravel()
    if count == m * n:
        cells = np.argsort(flat, kind="stable")
    else:
        sel = np.flatnonzero(flat < count)
        if sel.size != count:
            raise ValueError(f"ranks must be a permutation of 0..M*N-1: {sel.size} cells have rank < {count}")
        cells = sel[np.argsort(flat[sel], kind="stable")]
    row, col = np.divmod(cells, n)
    pts = np.empty((count, 2), dtype=np.float64)
    pts[:, 0] = col
    pts[:, 1] = row
    if jitter:
        pts += _jitter(seed, count)
    pts[:, 0] /= n
    pts[:, 1] /= m
    return _clip_open(pts)


def _clip_open(pts: np.ndarray) -> np.ndarray:
    """Keep points strictly below 1 (jitter + division can round up to 1.0)."""
    np.minimum(pts, np.nextafter(1.0, 0.0), out=pts)
    return pts


class AdaptiveSamples(tuple):
    """``(points, cells)`` returned by :func:`adaptive_threshold`.

    ``points`` (k, 2) float64 in [0, 1)^2; ``cells`` (k, 2) int64 ``(row, col)`` of the selected
    pixels of the importance image, in raster order.
    """

    __slots__ = ()

    def __new__(cls, points, cells):
        return super().__new__(cls, (points, cells))

    @property
    def points(self) -> np.ndarray:
        return self[0]

    @property
    def cells(self) -> np.ndarray:
        return self[1]


def _check_offset(offset) -> tuple[int, int]:
    try:
        oy, ox = offset if not isinstance(offset, (str, bytes)) else (None, None)
    except (TypeError, ValueError):
        raise ValueError(f"offset must be a pair of integers (oy, ox), got {offset!r}") from None
    for v in (oy, ox):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral):
            raise ValueError(f"offset must be a pair of integers (oy, ox), got {offset!r}")
    return int(oy), int(ox)


def adaptive_threshold(importance, ranks, scale: float = 1.0, offset=(0, 0), *, jitter: bool = False,
                       seed: int = 0) -> AdaptiveSamples:
    """Importance sampling by thresholding a tiled rank mask (paper Eq. 6).

    Pixel ``(y, x)`` of the importance image ``f`` (any size ``H x W``) is selected when
    ``scale * f[y, x] > m'[(y + oy) % M, (x + ox) % N]``, with ``m' = (rank + 0.5) / (M N)`` the
    normalised thresholds of the ``M x N`` mask (:func:`vcsampler.mask.thresholds`), tiled over the
    image and shifted toroidally by ``offset = (oy, ox)``.

    Importance is not clipped: ``m'`` lies in ``(0, 1)``, so values >= 1 are always selected and
    values <= 0 never.  Over any whole tile of constant ``v`` in [0, 1], exactly
    ``round(v M N)`` cells are selected (ties at .5 aside), so the expected count for an image is
    ``sum(min(scale * f, 1))`` -- exact per tile for piecewise-constant tiles, and within the
    variation of ``f`` across a tile otherwise.

    Parameters
    ----------
    importance : (H, W) array of finite values >= 0
        The importance image ``f`` (Section 6); NaN, infinite or negative values raise ValueError.
    ranks : (M, N) integer array or RankMask
    scale : float >= 0
        Constant factor applied to the importance (the paper's /32 and /64 of Figure 3).
    offset : (oy, ox) ints
        Toroidal shift of the mask (any integers; taken modulo the mask size).
    jitter, seed : as in :func:`threshold` (jitter is inside the image pixel).

    Returns
    -------
    :class:`AdaptiveSamples` ``(points, cells)``: points ``((x + u) / W, (y + v) / H)`` with
    ``u = v = 0`` unless jittered, and the ``(row, col)`` of each selected pixel, in raster order.
    """
    f = np.asarray(importance)
    if f.ndim != 2 or f.size == 0:
        raise ValueError(f"importance must be a non-empty 2D array, got shape {f.shape}")
    if not (np.issubdtype(f.dtype, np.floating) or np.issubdtype(f.dtype, np.integer)
            or f.dtype == np.bool_):
        raise ValueError(f"importance must be a real-valued array, got dtype {f.dtype}")
    f = f.astype(np.float64, copy=False)
    if not np.all(np.isfinite(f)):
        raise ValueError("importance must be finite: it holds NaN or infinite values")
    if np.any(f < 0):
        raise ValueError(f"importance must be >= 0, its minimum is {float(f.min())}")
    try:
        scale = float(scale)
    except (TypeError, ValueError):
        raise ValueError(f"scale must be a finite number >= 0, got {scale!r}") from None
    if not (math.isfinite(scale) and scale >= 0):
        raise ValueError(f"scale must be a finite number >= 0, got {scale!r}")
    oy, ox = _check_offset(offset)
    seed = _check_seed(seed)
    r = _as_ranks(ranks)
    m, n = r.shape
    h, w = f.shape
    thr = (r.astype(np.float64) + 0.5) / (m * n)
    rows = (np.arange(h) + oy) % m
    cols = (np.arange(w) + ox) % n
    tiled = thr[rows[:, None], cols[None, :]]
    sel = scale * f > tiled
    yy, xx = np.nonzero(sel)
    cells = np.stack([yy, xx], axis=1).astype(np.int64)
    pts = np.empty((cells.shape[0], 2), dtype=np.float64)
    pts[:, 0] = xx
    pts[:, 1] = yy
    if jitter:
        pts += _jitter(seed, cells.shape[0])
    pts[:, 0] /= w
    pts[:, 1] /= h
    return AdaptiveSamples(_clip_open(pts), cells)


# --------------------------------------------------------------------------------------------------
# best candidate

#: default candidate factor ``m`` of :func:`best_candidate` (``ceil(m k)`` candidates for point k+1)
DEFAULT_CANDIDATES = 3.0


def _seed32(seed: int) -> int:
    # numba's Mersenne Twister takes a 32-bit seed; hash the seed so nearby seeds are unrelated
    return int(np.random.SeedSequence(seed).generate_state(1, np.uint32)[0])


def best_candidate(n: int, seed: int = 0, candidates: float = DEFAULT_CANDIDATES, *,
                   min_candidates: int = 1, return_stats: bool = False):
    """Mitchell's progressive best-candidate points on the unit torus (Mitchell 1991).

    The first point is uniform.  With ``k`` points placed, ``c(k) = max(min_candidates,
    ceil(candidates * k))`` independent uniform candidates are drawn and the one farthest (in toroidal
    distance) from all placed points is kept.  Every prefix of the result is itself a best-candidate
    set, so one call of size ``n`` serves all smaller sizes.

    Candidate rule: Mitchell made ``c`` proportional to ``k`` so the quality does not fall as the
    set grows; pbrt-v2's pattern tool used ``500 k``.  Measured here (one run, prefixes of 1,035 ...
    52,429 points; eval/bench_pointsets.py) the relative radius ``rho`` is 0.70-0.73 for
    ``candidates=1``, 0.72-0.74 for the default 3 (the paper's Table 1 has 0.72-0.75) and 0.73-0.76
    for 10-100 (checked to 13K points); a constant count is weaker (``candidates=0,
    min_candidates=1000`` gives ~0.67).  Cost grows with ``m`` and faster than linearly in ``n``:
    see docs/pointsets.md for timings.

    While ``c(k) <= 1024`` the candidates are drawn one by one (nearest-neighbour queries on a grid);
    beyond, the kernel never draws the candidates that cannot win: candidates are spread over small square
    leaves by conditional binomials, leaves are visited in decreasing order of a tight upper bound of
    the nearest-point distance inside them, and the visit stops once no remaining leaf can beat the
    best candidate -- the result has exactly the distribution of ``c(k)`` candidates drawn one by one
    (see :mod:`vcsampler._bestcandidate`).  Random numbers come from numba's Mersenne Twister seeded
    from ``seed``: the same arguments give the same bits.

    Parameters
    ----------
    n : int >= 0
        Number of points.
    seed : int >= 0
    candidates : float >= 0
        Candidate factor ``m`` of ``c(k) = ceil(m k)``.
    min_candidates : int >= 1
        Lower bound of ``c(k)``.
    return_stats : bool
        Also return a dict of work counters (leaves visited, bounds tightened, candidates evaluated).

    Returns
    -------
    (n, 2) float64 array in [0, 1)^2, in insertion order.
    """
    n = _check_count(n, "n")
    seed = _check_seed(seed)
    try:
        mult = float(candidates)
    except (TypeError, ValueError):
        raise ValueError(f"candidates must be a finite number >= 0, got {candidates!r}") from None
    if not (math.isfinite(mult) and mult >= 0):
        raise ValueError(f"candidates must be a finite number >= 0, got {candidates!r}")
    cmin = _check_count(min_candidates, "min_candidates")
    if cmin < 1:
        raise ValueError(f"min_candidates must be >= 1, got {cmin}")
    if n and mult * max(n - 1, 1) > 2 ** 62:
        raise ValueError(f"candidates * n must stay below 2**62, got {mult} * {n}")
    out = np.empty((n, 2), dtype=np.float64)
    stats = np.zeros(4, dtype=np.int64)
    if n:
        from ._bestcandidate import best_candidate_kernel
        best_candidate_kernel(n, _seed32(seed), mult, cmin, 4.0, 0.005, 1024, out, stats)
    if return_stats:
        keys = ("leaves_visited", "bounds_tightened", "candidates_evaluated", "leaves_dirtied")
        return out, dict(zip(keys, (int(v) for v in stats)))
    return out


# --------------------------------------------------------------------------------------------------
# other references

def _as_points(points, name: str = "points") -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"{name} must be an (n, 2) array, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite")
    if p.size and (p.min() < 0 or p.max() >= 1):
        raise ValueError(f"{name} must lie in [0, 1)^2, got values in [{p.min()}, {p.max()}]")
    return p


def bin_points(points, N: int, *, return_cells: bool = False):
    """Snap points to the ``N x N`` grid: ``floor(p N) / N`` (the "binned BC" of Table 1).

    Points sharing a cell stay separate (they then have distance 0).  With ``return_cells`` also
    returns the ``(row, col)`` int64 cells.
    """
    p = _as_points(points)
    if isinstance(N, (bool, np.bool_)) or not isinstance(N, numbers.Integral) or N < 1:
        raise ValueError(f"N must be an integer >= 1, got {N!r}")
    N = int(N)
    cells_xy = np.minimum(np.floor(p * N).astype(np.int64), N - 1)
    out = cells_xy.astype(np.float64) / N
    if return_cells:
        return out, cells_xy[:, ::-1].copy()
    return out


def white_noise(n: int, seed: int = 0) -> np.ndarray:
    """``n`` independent uniform points in [0, 1)^2 (numpy's PCG64 seeded with ``seed``)."""
    n = _check_count(n, "n")
    return np.random.default_rng(_check_seed(seed)).random((n, 2))


def poisson_disk(n: int, seed: int = 0, radius: float | None = None) -> np.ndarray:
    """Up to ``n`` points of :class:`scipy.stats.qmc.PoissonDisk` (Bridson's algorithm) in [0, 1)^2.

    Not toroidal (measure it with ``torus=False``).  ``radius`` defaults to ``0.75 d_max``, with
    ``d_max = sqrt(2 / (sqrt(3) n))`` the hexagonal-packing spacing, which reliably fits ``n``
    points; when the sampler cannot place ``n`` points it returns fewer (a ValueError is raised if
    fewer than 90 % fit).
    """
    n = _check_count(n, "n")
    seed = _check_seed(seed)
    if n == 0:
        return np.empty((0, 2))
    from scipy.stats import qmc
    if radius is None:
        radius = 0.75 * math.sqrt(2.0 / (math.sqrt(3.0) * n))
    radius = float(radius)
    if not (math.isfinite(radius) and 0 < radius < 1):
        raise ValueError(f"radius must be in (0, 1), got {radius!r}")
    engine = qmc.PoissonDisk(d=2, radius=radius, seed=np.random.default_rng(seed))
    pts = engine.random(n)
    if pts.shape[0] < 0.9 * n:
        raise ValueError(f"radius {radius} too large: only {pts.shape[0]} of {n} points fit")
    return _clip_open(np.ascontiguousarray(pts, dtype=np.float64))
