"""Point sets from a rank mask: thresholding (Eq. 5) and importance sampling (Eq. 6).

Points are ``(n, 2)`` ``float64`` arrays ``(x, y)`` in ``[0, 1)^2``.  For a rank mask ``ranks[row, col]``
of shape ``(M, N)`` the cell ``(row, col)`` is the point ``(x, y) = (col / N, row / M)`` (the paper's
``(i / N, j / N)`` of Eqs. 3 and 5 with ``i`` the column and ``j`` the row), optionally jittered
uniformly inside its cell.

* :func:`threshold` -- Eq. 5: the ``count`` lowest ranks, nested for growing counts.
* :func:`adaptive_threshold` -- Eq. 6: importance sampling by pointwise thresholding of the tiled
  mask.
"""
from __future__ import annotations

import numbers

import numpy as np

from ..validation import check_int, check_number, check_seed

__all__ = ["threshold", "adaptive_threshold", "AdaptiveSamples"]


# --------------------------------------------------------------------------------------------------
# argument checks

def _as_ranks(ranks) -> np.ndarray:
    """A rank array from a :class:`~vcsampler.masks.RankMask` or an array; checks it is 2D integer."""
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
    count = check_int(count, "count", 0, m * n)
    seed = check_seed(seed)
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
    normalised thresholds of the ``M x N`` mask (:func:`vcsampler.masks.thresholds`), tiled over the
    image and shifted toroidally by ``offset = (oy, ox)``.

    Importance is not clipped: ``m'`` lies in ``(0, 1)``, so values >= 1 are always selected and
    zeros never (negative values are refused).  Over any whole tile of constant ``v`` in [0, 1], exactly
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
    scale = check_number(scale, "scale", 0)
    oy, ox = _check_offset(offset)
    seed = check_seed(seed)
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
