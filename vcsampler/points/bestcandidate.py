"""Mitchell's progressive best-candidate point sets on the unit torus, and their on-disk cache.

:func:`best_candidate` validates the arguments and documents the candidate rule; the numba kernel
that draws only the candidates that can win is :mod:`vcsampler.points.bestcandidate_kernel`.
:func:`cached_best_candidate` keeps the sets in the cache folder: a longer set serves every shorter
request, since the sets are progressive (each prefix is the set of that size, bit for bit).
"""
from __future__ import annotations

import numpy as np

from ..interrupt import run_in_thread
from ..io import cache_dir, write_npy
from ..validation import check_int, check_number, check_seed

__all__ = ["best_candidate", "cached_best_candidate", "DEFAULT_CANDIDATES"]

#: version of the cached best-candidate point sets (bump when best_candidate's output changes)
CACHE_VERSION = 2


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
    (see :mod:`vcsampler.points.bestcandidate_kernel`).  Random numbers come from numba's Mersenne Twister seeded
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
    n = check_int(n, "n", 0)
    seed = check_seed(seed)
    mult = check_number(candidates, "candidates", 0)
    cmin = check_int(min_candidates, "min_candidates", 1)
    if n and mult * max(n - 1, 1) > 2 ** 62:
        raise ValueError(f"candidates * n must stay below 2**62, got {mult} * {n}")
    out = np.empty((n, 2), dtype=np.float64)
    stats = np.zeros(4, dtype=np.int64)
    if n:
        from .bestcandidate_kernel import best_candidate_kernel  # numba: imported on first use
        # in a helper thread (the kernel releases the GIL): a Ctrl-C stops the call at once
        run_in_thread(best_candidate_kernel, n, _seed32(seed), mult, cmin, 4.0, 0.005, 1024, out, stats)
    if return_stats:
        keys = ("leaves_visited", "bounds_tightened", "candidates_evaluated", "leaves_dirtied")
        return out, dict(zip(keys, (int(v) for v in stats)))
    return out


def cached_best_candidate(n: int, seed: int = 0, candidates: float = DEFAULT_CANDIDATES) -> np.ndarray:
    """:func:`best_candidate` with an on-disk cache (``cache_dir() / "pointsets"``).

    A longer cached set serves shorter requests: best candidate is progressive, and the first ``n``
    points of a longer run are bit for bit the run of ``n`` points.  A file that cannot be read is
    ignored (and the set generated again); a read-only cache is not an error.
    """
    n = check_int(n, "n", 0)
    seed = check_seed(seed)
    folder = cache_dir() / "pointsets"
    stem = f"bc{CACHE_VERSION}_seed{seed}_m{float(candidates)!r}_n"
    if folder.is_dir():
        for path in sorted(folder.glob(stem + "*.npy")):
            try:
                have = int(path.stem[len(stem):])
            except ValueError:
                continue
            if have >= n:
                try:
                    pts = np.load(path, allow_pickle=False)
                except Exception:
                    continue
                if pts.ndim == 2 and pts.shape == (have, 2) and pts.dtype == np.float64:
                    return pts[:n].copy()
    pts = best_candidate(n, seed=seed, candidates=candidates)
    try:
        write_npy(folder / f"{stem}{n}.npy", pts)
    except OSError:
        pass
    return pts
