"""The swap optimiser: a permutation of values over a torus of pixels minimising filtered squared error.

Setting (Heitz et al. 2019; Georgiev and Fajardo 2016 for the swap search).  An ``M x M`` torus of
pixels holds a permutation ``a`` of the values ``0 .. M^2 - 1``.  For integrand ``f`` of a training
family, value ``v`` has error ``T[v, f]`` (the error of the point set that value selects,
:func:`vcsampler.optimize.integrands.error_table`), so pixel ``p`` has error ``e_f(p) = T[a(p), f]``.
The energy is the expected squared error after the screen-space filter ``G`` (a normalised Gaussian of
standard deviation ``sigma`` pixels, the harness's "blurred MSE"):

    E(a) = sum_f || G * e_f ||^2 = sum_f sum_{p,q} K_f(p - q) e_f(p) e_f(q),     K = G^T G,

with ``K`` the autocorrelation of ``G`` (a Gaussian of standard deviation ``sigma sqrt(2)``, computed
here exactly as the convolution of two sampled, normalised Gaussians) restricted by the integrand's
*kernel kind*:

* :data:`AREA` -- the integrand is the same at every pixel (a shading dimension of neighbouring
  pixels): the full 2D ``K``;
* :data:`ROWS` -- the same along a pixel row only (a horizontal edge of the image, seen by the film
  position dimension): ``K(dx, dy) [dy = 0]``, and :data:`COLUMNS` likewise along columns;
* :data:`DIAGONALS` -- a diagonal image edge, the line ``x - y = C`` (:data:`ANTIDIAGONALS`:
  ``x + y = C``).  It crosses two neighbouring diagonals of pixels, ``d = x - y`` (``x + y``) equal to
  ``d0`` and ``d0 + 1``, and every pixel of one diagonal sees the same integrand: ``A`` on ``d0``,
  ``B`` on ``d0 + 1`` (pixels elsewhere are wholly on one side: no error).  Such an integrand takes two
  columns of the table, ``A`` then ``B``; scored, like the rows, on every diagonal at once,

      E_f = sum_{p, q: d(q) = d(p)} K(p - q) (A_p A_q + B_p B_q) + 2 sum_{p, q: d(q) = d(p) + 1} K(p - q) A_p B_q,

  with ``A_p = T[a(p), A]`` (likewise ``B``): the two diagonals' error images blurred together.

Swapping the values of pixels ``p`` and ``q`` changes ``e_f`` by ``d = T[a(q), f] - T[a(p), f]`` at ``p``
and ``-d`` at ``q``, so with ``B_f = K_f * e_f`` kept up to date

    dE = sum_f 2 d (B_f(p) - B_f(q)) + 2 d^2 (K_f(0) - K_f(p - q)),

and for a diagonal pair, with ``B`` the fields its columns see (``A``'s: ``A`` on its own diagonal and
``B`` on the next; ``B``'s: ``B`` on its own and ``A`` on the previous) and ``t = d(q) - d(p)``, the
quadratic term ``2 (dA^2 + dB^2) (K(0) - K(p - q) [t = 0]) - 2 dA dB K(p - q) [|t| = 1]``,

``O(F)`` per proposal and ``O(F R^2)`` per accepted swap.  Proposals pair a uniform pixel with one at
most ``radius`` pixels away; they are accepted by the Metropolis rule at a temperature decaying
geometrically from ``tau`` times the mean ``|dE|`` of random proposals (simulated annealing) to a
thousandth of it.  Swaps keep ``a`` a permutation: every value stays exactly once on the torus, which
is what keeps each sample of the sampler uniform (see :mod:`vcsampler.optimize.rotations`).

Deterministic: numba's generator seeded with ``seed``, sequential floating point; the same inputs
give the same permutation in every process.
"""
from __future__ import annotations

import numba as nb
import numpy as np

#: kernel kinds of an integrand (see the module docstring)
AREA, ROWS, COLUMNS, DIAGONALS, ANTIDIAGONALS = 0, 1, 2, 3, 4

__all__ = ["AREA", "ROWS", "COLUMNS", "DIAGONALS", "ANTIDIAGONALS", "filter_kernel", "energy", "swap_optimize"]


def filter_kernel(sigma: float, radius: int | None = None) -> np.ndarray:
    """``K = G^T G`` on offsets ``|dx|, |dy| <= radius`` for the normalised Gaussian ``G`` of ``sigma`` px.

    Separable: the 1D kernel is the autoconvolution of the sampled Gaussian (normalised to sum 1,
    truncated at ``3 sigma``), so ``sum K = 1`` up to the truncation.  Default ``radius``:
    ``ceil(3 sigma sqrt 2)``.
    """
    if not (sigma > 0 and np.isfinite(sigma)):
        raise ValueError(f"sigma must be a positive number of pixels, got {sigma!r}")
    r = int(np.ceil(3.0 * sigma * np.sqrt(2.0))) if radius is None else int(radius)
    h = int(np.ceil(3.0 * sigma))
    x = np.arange(-h, h + 1, dtype=np.float64)
    g = np.exp(-0.5 * (x / sigma) ** 2)
    g /= g.sum()
    k1 = np.convolve(g, g)  # length 4h + 1, centred at 2h; zero beyond
    k1 = np.pad(k1, max(0, r - 2 * h))
    c = len(k1) // 2
    k1 = k1[c - r:c + r + 1]
    return np.outer(k1, k1)


@nb.njit(cache=True)
def _spread(B, p, row, k, s, lo, hi):
    """Add source ``row`` (one pixel's errors) seen at diagonal offset ``s = d(receiver) - d(source)`` with
    weight ``k`` to the fields of receiver ``p``, for the diagonal pairs in columns ``lo .. hi``."""
    if s == 0:
        for f in range(lo, hi):
            B[p, f] += k * row[f]
    elif s == -1:  # the source is on the next diagonal: its B reaches the receiver's A
        for f in range(lo, hi, 2):
            B[p, f] += k * row[f + 1]
    elif s == 1:  # on the previous one: its A reaches the receiver's B
        for f in range(lo, hi, 2):
            B[p, f + 1] += k * row[f]


@nb.njit(cache=True)
def _filtered(T, a, M, K, R, f0, f1, f2, f3):
    """``B[p, f] = sum_q K_f(p - q) T[a(q), f]`` for every pixel and integrand (diagonal pairs: the fields
    of the module docstring)."""
    F = T.shape[1]
    B = np.zeros((M * M, F))
    for qy in range(M):
        for qx in range(M):
            row = T[a[qy * M + qx]]
            for dy in range(-R, R + 1):
                py = (qy + dy) % M
                for dx in range(-R, R + 1):
                    px = (qx + dx) % M
                    k = K[dy + R, dx + R]
                    p = py * M + px
                    for f in range(f0):
                        B[p, f] += k * row[f]
                    if dy == 0:
                        for f in range(f0, f1):
                            B[p, f] += k * row[f]
                    if dx == 0:
                        for f in range(f1, f2):
                            B[p, f] += k * row[f]
                    _spread(B, p, row, k, dx - dy, f2, f3)
                    _spread(B, p, row, k, dx + dy, f3, F)
    return B


@nb.njit(cache=True)
def _energy(T, a, B):
    e = 0.0
    for p in range(a.shape[0]):
        row = T[a[p]]
        for f in range(T.shape[1]):
            e += row[f] * B[p, f]
    return e


@nb.njit(cache=True)
def _pair_quadratic(rp, rq, lo, hi, k0, k, t):
    """The quadratic term of ``dE`` for the diagonal pairs in columns ``lo .. hi`` (module docstring)."""
    s = 0.0
    for f in range(lo, hi, 2):
        da, db = rq[f] - rp[f], rq[f + 1] - rp[f + 1]
        s += 2.0 * (da * da + db * db) * (k0 - (k if t == 0 else 0.0))
        if t == 1 or t == -1:
            s -= 2.0 * k * da * db
    return s


@nb.njit(cache=True)
def _delta(T, a, B, M, K, R, f0, f1, f2, f3, p, q, dx, dy):
    k0 = K[R, R]
    inside = abs(dx) <= R and abs(dy) <= R
    k_area = K[dy + R, dx + R] if inside else 0.0
    k_row = K[R, dx + R] if (dy == 0 and abs(dx) <= R) else 0.0
    k_col = K[dy + R, R] if (dx == 0 and abs(dy) <= R) else 0.0
    rp, rq = T[a[p]], T[a[q]]
    F = T.shape[1]
    de = 0.0
    # three loops in the order of one (the same sum, bit for bit), without a branch per integrand
    q_area, q_row, q_col = k0 - k_area, k0 - k_row, k0 - k_col
    for f in range(f0):
        d = rq[f] - rp[f]
        de += 2.0 * d * (B[p, f] - B[q, f]) + 2.0 * d * d * q_area
    for f in range(f0, f1):
        d = rq[f] - rp[f]
        de += 2.0 * d * (B[p, f] - B[q, f]) + 2.0 * d * d * q_row
    for f in range(f1, f2):
        d = rq[f] - rp[f]
        de += 2.0 * d * (B[p, f] - B[q, f]) + 2.0 * d * d * q_col
    for f in range(f2, F):
        d = rq[f] - rp[f]
        de += 2.0 * d * (B[p, f] - B[q, f])
    # q = p + (dx, dy): d(q) - d(p) = dx - dy on diagonals, dx + dy on antidiagonals
    de += _pair_quadratic(rp, rq, f2, f3, k0, k_area, dx - dy)
    de += _pair_quadratic(rp, rq, f3, F, k0, k_area, dx + dy)
    return de


@nb.njit(cache=True)
def _propose(M, radius):
    p = np.random.randint(M * M)
    while True:
        dy = np.random.randint(-radius, radius + 1)
        dx = np.random.randint(-radius, radius + 1)
        if dx != 0 or dy != 0:
            break
    q = ((p // M + dy) % M) * M + (p % M + dx) % M
    return p, q, dx, dy


@nb.njit(cache=True)
def _anneal(T, a, B, M, K, R, f0, f1, f2, f3, iters, radius, tau, seed):
    np.random.seed(seed)
    F = T.shape[1]
    # temperature scale: mean |dE| of random proposals
    probe = 4096
    s = 0.0
    for _ in range(probe):
        p, q, dx, dy = _propose(M, radius)
        s += abs(_delta(T, a, B, M, K, R, f0, f1, f2, f3, p, q, dx, dy))
    t0 = tau * s / probe
    t1 = t0 * 1e-3
    accepted = 0
    diff = np.empty(F, dtype=T.dtype)
    for it in range(iters):
        temp = t0 * (t1 / t0) ** (it / iters) if t0 > 0.0 else 0.0
        p, q, dx, dy = _propose(M, radius)
        de = _delta(T, a, B, M, K, R, f0, f1, f2, f3, p, q, dx, dy)
        if de < 0.0 or (temp > 0.0 and np.random.random() < np.exp(-de / temp)):
            accepted += 1
            ap, aq = a[p], a[q]
            rp, rq = T[ap], T[aq]
            a[p], a[q] = aq, ap
            for f in range(F):  # float32 differences, as the fields were always updated
                diff[f] = rq[f] - rp[f]
            for c in range(2):
                cp = p if c == 0 else q
                sgn = 1.0 if c == 0 else -1.0
                cy, cx = cp // M, cp % M
                for ddy in range(-R, R + 1):
                    yy = (cy + ddy) % M
                    for ddx in range(-R, R + 1):
                        xx = (cx + ddx) % M
                        k = sgn * K[ddy + R, ddx + R]
                        r = yy * M + xx
                        for f in range(f0):
                            B[r, f] += k * diff[f]
                        if ddy == 0:
                            for f in range(f0, f1):
                                B[r, f] += k * diff[f]
                        if ddx == 0:
                            for f in range(f1, f2):
                                B[r, f] += k * diff[f]
                        # receiver r = source + (ddx, ddy): d(r) - d(source) = ddx -+ ddy
                        _spread(B, r, diff, k, ddx - ddy, f2, f3)
                        _spread(B, r, diff, k, ddx + ddy, f3, F)
    return accepted


def _prepare(table, kinds, assignment, side):
    T = np.ascontiguousarray(table, dtype=np.float32)
    kinds = np.asarray(kinds, dtype=np.int64)
    if T.ndim != 2 or kinds.shape != (T.shape[1],):
        raise ValueError(f"table must be (V, F) with one kernel kind per column, got {T.shape} and {kinds.shape}")
    if np.any(np.diff(kinds) < 0) or np.any((kinds < AREA) | (kinds > ANTIDIAGONALS)):
        raise ValueError("kinds must be sorted: AREA columns first, then ROWS, COLUMNS, DIAGONALS, ANTIDIAGONALS")
    if (kinds == DIAGONALS).sum() % 2 or (kinds == ANTIDIAGONALS).sum() % 2:
        raise ValueError("DIAGONALS and ANTIDIAGONALS columns come in pairs (A, B): an even number of each")
    M = int(side)
    a = np.array(assignment, dtype=np.int64).ravel()
    if a.shape != (M * M,) or T.shape[0] != M * M or not np.array_equal(np.sort(a), np.arange(M * M)):
        raise ValueError(f"assignment must be a permutation of 0..{M * M - 1} and the table must have "
                         f"{M * M} rows (one per value), got {a.shape} values and {T.shape[0]} rows")
    f0 = int((kinds == AREA).sum())
    f1 = f0 + int((kinds == ROWS).sum())
    f2 = f1 + int((kinds == COLUMNS).sum())
    f3 = f2 + int((kinds == DIAGONALS).sum())
    return T, a, M, (f0, f1, f2, f3)


def energy(table, kinds, assignment, side: int, sigma: float = 1.0) -> float:
    """``E(a)`` of the module docstring for the permutation ``assignment`` (row-major ``side x side``)."""
    T, a, M, fs = _prepare(table, kinds, assignment, side)
    K = filter_kernel(sigma)
    R = K.shape[0] // 2
    return float(_energy(T, a, _filtered(T, a, M, K, R, *fs)))


def swap_optimize(table, kinds, assignment, side: int, *, sigma: float = 1.0, iterations: int = 3_000_000,
                  radius: int = 6, tau: float = 0.1, seed: int = 0):
    """Anneal the permutation ``assignment`` of ``side x side`` values; returns ``(a, E_before, E_after, accepted)``.

    ``table``: ``(side^2, F)`` errors of every value on every integrand, columns sorted by ``kinds``
    (:data:`AREA`, then :data:`ROWS`, :data:`COLUMNS`, :data:`DIAGONALS` and :data:`ANTIDIAGONALS`, the
    last two in column pairs ``A, B``); ``radius``: the largest pixel offset of
    a proposed swap; ``tau``: initial temperature over the mean ``|dE|`` (0: greedy descent).
    """
    T, a, M, fs = _prepare(table, kinds, assignment, side)
    if not isinstance(iterations, (int, np.integer)) or iterations < 0:
        raise ValueError(f"iterations must be an integer >= 0, got {iterations!r}")
    if not 1 <= int(radius) < M:
        raise ValueError(f"radius must be in [1, {M - 1}], got {radius!r}")
    K = filter_kernel(sigma)
    R = K.shape[0] // 2
    B = _filtered(T, a, M, K, R, *fs)
    e0 = float(_energy(T, a, B))
    acc = int(_anneal(T, a, B, M, K, R, *fs, int(iterations), int(radius), float(tau), int(seed)))
    e1 = float(_energy(T, a, _filtered(T, a, M, K, R, *fs)))
    return a, e0, e1, acc
