"""The reference point sets the dither-array points are compared with.

* :func:`white_noise` -- uniform random points.
* :func:`poisson_disk` -- scipy's Poisson-disk sampler (Bridson's algorithm).
* :func:`bin_points` -- points snapped to an ``N x N`` grid (the "binned BC" of Table 1).
"""
from __future__ import annotations

import math

import numpy as np

from ..validation import check_int, check_points, check_seed
from .thresholding import _clip_open

__all__ = ["bin_points", "white_noise", "poisson_disk"]


def bin_points(points, N: int, *, return_cells: bool = False):
    """Snap points to the ``N x N`` grid: ``floor(p N) / N`` (the "binned BC" of Table 1).

    Points sharing a cell stay separate (they then have distance 0).  With ``return_cells`` also
    returns the ``(row, col)`` int64 cells.
    """
    p = check_points(points)
    N = check_int(N, "N", 1)
    cells_xy = np.minimum(np.floor(p * N).astype(np.int64), N - 1)
    out = cells_xy.astype(np.float64) / N
    if return_cells:
        return out, cells_xy[:, ::-1].copy()
    return out


def white_noise(n: int, seed: int = 0) -> np.ndarray:
    """``n`` independent uniform points in [0, 1)^2 (numpy's PCG64 seeded with ``seed``)."""
    n = check_int(n, "n", 0)
    return np.random.default_rng(check_seed(seed)).random((n, 2))


def poisson_disk(n: int, seed: int = 0, radius: float | None = None) -> np.ndarray:
    """Up to ``n`` points of :class:`scipy.stats.qmc.PoissonDisk` (Bridson's algorithm) in [0, 1)^2.

    Not toroidal (measure it with ``torus=False``).  ``radius`` defaults to ``0.75 d_max``, with
    ``d_max = sqrt(2 / (sqrt(3) n))`` the hexagonal-packing spacing, which reliably fits ``n``
    points; when the sampler cannot place ``n`` points it returns fewer (a ValueError is raised if
    fewer than 90 % fit).
    """
    n = check_int(n, "n", 0)
    seed = check_seed(seed)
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
