"""Generating void-and-cluster rank masks: argument checks, the initial pattern, the generator.

A rank mask orders all ``M x N`` cells of a toroidal array: thresholding it at ``T`` gives the ``T``
cells of lowest rank, a blue-noise dot profile of density ``T / (M N)`` (paper, Eqs. 2, 3 and 5), and
the profiles are nested (the stacking property, Section 3.2).  The ranks come from Ulichney's
void-and-cluster algorithm (Ulichney 1993; paper Section 3.3 and Eq. 4): :func:`void_and_cluster` runs
the fast, exact generator of :mod:`vcsampler.masks.ranking`, :func:`void_and_cluster_reference` an
exact, slow reference for tests.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

from ..validation import check_number, check_seed

#: bump when the generator's output for given parameters changes (invalidates cached masks)
ALGORITHM_VERSION = 2

# --------------------------------------------------------------------------------------------------
# argument checks (shared by the generator, the CLI and the samplers)

def normalize_shape(shape) -> tuple[int, int]:
    """``shape`` as ``(M, N)``: an int gives a square; both sides must be integers >= 2."""
    if isinstance(shape, (bool, np.bool_)):
        raise ValueError(f"shape must be an int >= 2 or a pair (M, N) of ints >= 2, got {shape!r}")
    if isinstance(shape, numbers.Integral):
        shape = (shape, shape)
    try:
        dims = tuple(shape)
    except TypeError:
        raise ValueError(f"shape must be an int >= 2 or a pair (M, N) of ints >= 2, got {shape!r}") from None
    if len(dims) != 2 or not all(isinstance(d, numbers.Integral) and not isinstance(d, (bool, np.bool_))
                                 for d in dims):
        raise ValueError(f"shape must be an int >= 2 or a pair (M, N) of ints >= 2, got {shape!r}")
    m, n = int(dims[0]), int(dims[1])
    if m < 2 or n < 2:
        raise ValueError(f"shape: each side must be >= 2, got {(m, n)}")
    if m * n > 2 ** 31:
        raise ValueError(f"shape: at most 2**31 cells, got {m}x{n}")
    return m, n


def check_sigma(sigma) -> float:
    """The filter width of Eq. 4: a finite number > 0."""
    return check_number(sigma, "sigma", 0, open_low=True)


def check_initial_density(initial_density) -> float:
    """The density of the initial pattern: in the open interval (0, 0.5)."""
    return check_number(initial_density, "initial_density", 0, 0.5, open_low=True, open_high=True)


def initial_pattern(shape, seed: int = 0, initial_density: float = 0.1) -> np.ndarray:
    """The random white-noise binary pattern phase 0 starts from: ``floor(d M N)`` ones (at least 1)."""
    m, n = normalize_shape(shape)
    d = check_initial_density(initial_density)
    seed = check_seed(seed)
    count = max(1, int(math.floor(d * m * n)))
    rng = np.random.default_rng(seed)
    cells = rng.choice(m * n, size=count, replace=False)
    pattern = np.zeros(m * n, dtype=bool)
    pattern[cells] = True
    return pattern.reshape(m, n)


def _check_initial(initial, m: int, n: int) -> np.ndarray:
    arr = np.asarray(initial)
    if arr.shape != (m, n):
        raise ValueError(f"initial must be a boolean array of shape {(m, n)}, got shape {arr.shape}")
    arr = arr.astype(bool)
    ones = int(arr.sum())
    if not 0 < ones < m * n / 2:
        raise ValueError(f"initial must have between 1 and M*N/2 - 1 ones, got {ones}")
    return arr


# --------------------------------------------------------------------------------------------------
# generation

def void_and_cluster(shape, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1, *,
                     initial=None, progress: bool = False) -> np.ndarray:
    """Rank mask of Ulichney's void-and-cluster algorithm: ``uint32`` array holding ``0..M*N-1`` once each.

    Parameters
    ----------
    shape : int or (M, N)
        Array size (the torus); each side >= 2.  Non-square is allowed.
    sigma : float
        Standard deviation (in cells) of the Gaussian filter ``exp(-r^2 / (2 sigma^2))`` of Eq. 4.
        1.5 is Ulichney's value; larger values cluster the dots (paper Section 5.1, Figure 2).
    seed : int
        Seed of the random initial pattern.
    initial_density : float in (0, 0.5)
        Density of the initial binary pattern (the paper used 0.2, Ulichney 0.1).
    initial : bool array (M, N), optional
        An explicit initial pattern instead of the random one (``seed`` and ``initial_density`` are
        then ignored).  The algorithm is shift invariant: rolling ``initial`` rolls the result.
    progress : bool
        Show a tqdm progress bar.

    See :mod:`vcsampler.masks.ranking` for the algorithm, how the filter is evaluated and why the
    result equals the exact-energy algorithm on all but near-tied choices.
    """
    m, n = normalize_shape(shape)
    sigma = check_sigma(sigma)
    if initial is None:
        pattern = initial_pattern((m, n), seed, initial_density)
    else:
        pattern = _check_initial(initial, m, n)
    from .ranking import rank_cells  # numba: imported on first use
    return rank_cells(pattern, sigma, progress=progress)


def _toroidal_kernel(m: int, n: int, sigma: float) -> np.ndarray:
    """K[dy, dx] = exp(-(dy'^2 + dx'^2) / (2 sigma^2)) with minimum-image offsets (Eq. 4 on a torus)."""
    dy = np.minimum(np.arange(m), m - np.arange(m)).astype(np.float64)
    dx = np.minimum(np.arange(n), n - np.arange(n)).astype(np.float64)
    return np.exp(-(dy[:, None] ** 2 + dx[None, :] ** 2) / (2.0 * sigma * sigma))


def void_and_cluster_reference(shape, sigma: float = 1.5, seed: int = 0, initial_density: float = 0.1, *,
                               initial=None) -> np.ndarray:
    """Exact, slow void-and-cluster (for tests on small masks): every energy is a direct float64 sum.

    The energy of cell c is the sum over the *minority* cells m != c of ``exp(-r^2 / (2 sigma^2))``,
    r the toroidal (minimum-image) distance, recomputed from scratch at every step; no truncation, no
    FFT, no self term (Ulichney 1993).  Ties go to the lowest raster index.
      phase 0: swap the tightest cluster (max energy among 1s) and the largest void (min among 0s)
               until the cluster just removed is the void just found;
      phase 1: from that pattern remove tightest clusters, ranking n0-1 down to 0;
      phase 2: from that pattern add largest voids, ranking n0 up to M*N/2 - 1;
      phase 3: with the 0s now the minority, take the tightest cluster of 0s (max energy from other
               0s), ranking up to M*N - 1.
    Cost O((M N)^2) per step: use only for M*N up to ~2,000.
    """
    m, n = normalize_shape(shape)
    sigma = check_sigma(sigma)
    pattern = initial_pattern((m, n), seed, initial_density) if initial is None else _check_initial(initial, m, n)
    size = m * n
    k = _toroidal_kernel(m, n, sigma)
    yy, xx = np.divmod(np.arange(size), n)
    pair = k[(yy[:, None] - yy[None, :]) % m, (xx[:, None] - xx[None, :]) % n]
    np.fill_diagonal(pair, 0.0)  # no self term

    def energy(sources: np.ndarray) -> np.ndarray:
        return pair[sources].sum(axis=0)

    ones = pattern.ravel().copy()
    for _ in range(4 * size + 10):  # phase 0
        e = energy(ones)
        cluster = int(np.argmax(np.where(ones, e, -np.inf)))
        ones[cluster] = False
        e = energy(ones)
        void = int(np.argmin(np.where(ones, np.inf, e)))
        ones[void] = True
        if void == cluster:
            break
    start = ones.copy()
    n0 = int(start.sum())
    ranks = np.full(size, -1, dtype=np.int64)

    cur = start.copy()  # phase 1
    for r in range(n0 - 1, -1, -1):
        e = energy(cur)
        c = int(np.argmax(np.where(cur, e, -np.inf)))
        ranks[c] = r
        cur[c] = False

    cur = start.copy()  # phases 2 and 3
    for r in range(n0, size):
        if r < size // 2:
            e = energy(cur)
            c = int(np.argmin(np.where(cur, np.inf, e)))
        else:
            e = energy(~cur)
            c = int(np.argmax(np.where(cur, -np.inf, e)))
        ranks[c] = r
        cur[c] = True
    return ranks.reshape(m, n).astype(np.uint32)


def thresholds(ranks) -> np.ndarray:
    """Normalised thresholds ``(rank + 0.5) / (M N)`` in (0, 1): the array m' of Eq. 2.

    Parameters
    ----------
    ranks : array_like of int, or RankMask
        A rank mask: a permutation of ``0 .. M N - 1`` (a :class:`~vcsampler.masks.RankMask` is read
        through its ``ranks``).

    Returns
    -------
    ndarray of float64, the shape of ``ranks``

    Raises
    ------
    ValueError
        When ``ranks`` is not a permutation of ``0 .. M N - 1``.
    """
    r = np.asarray(getattr(ranks, "ranks", ranks))
    if not is_permutation(r):
        raise ValueError("ranks must be a permutation of 0 .. M N - 1 (a rank mask)")
    return (r.astype(np.float64) + 0.5) / r.size


def is_permutation(ranks) -> bool:
    r = np.asarray(ranks).ravel()
    if r.size == 0 or not np.issubdtype(r.dtype, np.integer):
        return False
    if r.min() < 0 or r.max() >= r.size:
        return False
    return bool(np.all(np.bincount(r.astype(np.int64), minlength=r.size) == 1))
