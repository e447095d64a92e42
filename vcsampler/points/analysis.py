"""Measures of point sets and images: relative radius, periodogram, RAPS, anisotropy and friends.

Conventions
-----------
* Points are ``(n, 2)`` arrays ``(x, y)`` in the unit torus ``[0, 1)^2``; distances are toroidal
  unless ``torus=False``.
* A periodogram is a square array ``P[iy, ix]`` over integer frequency vectors
  ``k = (ix - size // 2, iy - size // 2)``: the zero frequency sits at ``[size // 2, size // 2]``
  (numpy's ``fftshift`` layout).  Frequencies are in cycles per unit length; divide by
  ``sqrt(n) / 2`` (the Nyquist frequency of a regular grid of ``n`` points) for the usual
  normalised axis, or by the image side for cycles per pixel.
* RAPS and anisotropy use rings of unit width centred on integer radii ``r`` (the frequency vectors
  with ``round(|k|) = r``), as in Ulichney (1987) and the PSA tool (Heck, Schloemer and Deussen 2013).

References: Lagae and Dutre 2008 (relative radius), Ulichney 1987 (RAPS, anisotropy), Heck et al.
2013 and the PSA tool (periodogram normalisation, effective Nyquist frequency, oscillations),
Zinterhof 1976 / Hellekalek (diaphony).
"""
from __future__ import annotations

import math

import numpy as np

from ..validation import check_int, check_points

__all__ = ["relative_radius", "max_spacing", "periodogram", "image_periodogram", "raps", "anisotropy",
           "radial_stats", "effective_nyquist", "oscillation", "diaphony", "diaphony_sq", "frequency_unit"]


# --------------------------------------------------------------------------------------------------
# helpers

def _as_instances(points, name: str = "points") -> list[np.ndarray]:
    """One point set (n, 2) or several: a (K, n, 2) array or a list of (n_i, 2) arrays."""
    if isinstance(points, (list, tuple)) and points and np.ndim(points[0]) == 2:
        sets = [check_points(p, name) for p in points]
    else:
        arr = np.asarray(points, dtype=np.float64)
        if arr.ndim == 3:
            sets = [check_points(p, name) for p in arr]
        else:
            sets = [check_points(arr, name)]
    if not sets or any(s.shape[0] == 0 for s in sets):
        raise ValueError(f"{name}: every point set needs at least one point")
    return sets


def max_spacing(n: int) -> float:
    """``d_max = sqrt(2 / (sqrt(3) n))``: the spacing of a hexagonal lattice of n points in unit area
    (``n`` an integer >= 1)."""
    return math.sqrt(2.0 / (math.sqrt(3.0) * check_int(n, "n", 1)))


def frequency_unit(n: int) -> float:
    """``sqrt(n) / 2``: the Nyquist frequency of a regular grid of ``n`` points (PSA's axis unit; ``n`` an
    integer >= 1)."""
    return math.sqrt(check_int(n, "n", 1)) / 2.0


# --------------------------------------------------------------------------------------------------
# spatial measures

def relative_radius(points, kind: str = "min", *, torus: bool = True) -> float:
    """Relative radius ``rho = d / d_max`` (Lagae and Dutre 2008).

    ``d`` is the smallest nearest-neighbour distance (``kind="min"``, the ``rho`` of Table 1) or the
    mean nearest-neighbour distance (``kind="mean"``, PSA's second measure); ``d_max =
    sqrt(2 / (sqrt(3) n))`` (:func:`max_spacing`).  A hexagonal lattice has ``rho = 1``, a square
    grid ``sqrt(sqrt(3) / 2) = 0.9306``; Lagae and Dutre call ``0.65 <= rho <= 0.85`` good.
    Distances are toroidal (period 1) unless ``torus=False``.  Uses a k-d tree (scipy ``cKDTree``
    with ``boxsize=1``).
    """
    if kind not in ("min", "mean"):
        raise ValueError(f"kind must be 'min' or 'mean', got {kind!r}")
    p = check_points(points, torus=torus)
    n = p.shape[0]
    if n < 2:
        raise ValueError(f"points: relative_radius needs at least 2 points, got {n}")
    from scipy.spatial import cKDTree
    tree = cKDTree(p, boxsize=1.0 if torus else None)
    d, _ = tree.query(p, k=2, workers=-1)
    nn = d[:, 1]
    value = float(nn.min() if kind == "min" else nn.mean())
    return value / max_spacing(n)


# --------------------------------------------------------------------------------------------------
# periodograms

def _direct_power(p: np.ndarray, freqs: np.ndarray, chunk: int = 2048) -> np.ndarray:
    """|sum_j exp(-2 pi i (kx x_j + ky y_j))|^2 on the grid freqs x freqs, by separable matrix products."""
    s = freqs.size
    acc = np.zeros((s, s), dtype=np.complex128)
    for start in range(0, p.shape[0], chunk):
        q = p[start:start + chunk]
        ex = np.exp(-2j * np.pi * np.outer(q[:, 0], freqs))  # (c, s) over kx
        ey = np.exp(-2j * np.pi * np.outer(q[:, 1], freqs))  # (c, s) over ky
        acc += ey.T @ ex                                    # [ky, kx]
    return acc.real ** 2 + acc.imag ** 2


def _grid_power(p: np.ndarray, grid: int, freqs: np.ndarray) -> np.ndarray:
    """The same sum for points on the grid (i / grid, j / grid), by one FFT of the count image."""
    cells = np.rint(p * grid).astype(np.int64)
    if not np.allclose(cells / grid, p, rtol=0, atol=1e-9):
        raise ValueError(f"points are not on the {grid} x {grid} grid (multiples of 1/{grid}); "
                         "pass grid=None for the exact continuous periodogram")
    cells %= grid
    img = np.zeros((grid, grid))
    np.add.at(img, (cells[:, 1], cells[:, 0]), 1.0)
    spec = np.fft.fft2(img)  # sum_j exp(-2 pi i (kx x + ky y)) at k mod grid: exact for grid points
    power = spec.real ** 2 + spec.imag ** 2
    idx = freqs % grid
    return power[idx[:, None], idx[None, :]]


def periodogram(points, size: int, *, grid: int | None = None) -> np.ndarray:
    """Periodogram ``P(k) = |sum_j exp(-2 pi i k . x_j)|^2 / n`` on integer frequencies (PSA).

    Parameters
    ----------
    points : (n, 2) array, or several point sets ((K, n, 2) array or list of (n_i, 2) arrays)
        Several sets give the average of their periodograms (fewer fluctuations, Ulichney 1987).
    size : int >= 2
        The result is ``size x size``: ``k`` from ``-size // 2`` to ``(size - 1) // 2`` per axis,
        the zero frequency at ``[size // 2, size // 2]`` (row = ``ky``, column = ``kx``).
    grid : int, optional
        When the points lie on the ``grid x grid`` lattice (multiples of ``1/grid``, e.g. from
        :func:`vcsampler.threshold` of a square mask), the sum is one FFT of the binary image --
        exact, since ``exp(-2 pi i k x)`` is then ``grid``-periodic in ``k``.  Otherwise (``None``)
        the sum is evaluated directly (exact, ``O(n size^2)``: fine up to ~4K points at 256^2).

    White noise has ``E[P(k)] = 1`` for ``k != 0``; ``P(0) = n``.
    """
    size = check_int(size, "size", 2)
    sets = _as_instances(points)
    if grid is not None:
        grid = check_int(grid, "grid", 1)
    freqs = np.arange(size) - size // 2
    total = np.zeros((size, size))
    for p in sets:
        power = _grid_power(p, grid, freqs) if grid is not None else _direct_power(p, freqs)
        total += power / p.shape[0]
    return total / len(sets)


def image_periodogram(image, *, subtract_mean: bool = True, normalize: str = "pixels") -> np.ndarray:
    """Power spectrum of one image or the mean over a stack ``(K, H, W)``, ``fftshift``-ed.

    ``normalize="pixels"``: ``|DFT(f - mean f)|^2 / (H W)``, so white noise of variance ``s^2`` has
    expected value ``s^2`` at every frequency (for error images; frequencies in cycles per pixel are
    ``(index - W // 2) / W``).  ``normalize="points"``: ``|DFT(f)|^2 / sum(f)`` for a binary dot
    image, which equals :func:`periodogram` of its dots (then keep ``subtract_mean=False``).
    """
    arr = np.asarray(image, dtype=np.float64)
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1] < 2 or arr.shape[2] < 2:
        raise ValueError(f"image must be a 2D array (or a stack of them) at least 2x2, got shape {np.shape(image)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("image must be finite (no NaN or infinity)")
    if normalize not in ("pixels", "points"):
        raise ValueError(f"normalize must be 'pixels' or 'points', got {normalize!r}")
    total = np.zeros(arr.shape[1:])
    for f in arr:
        g = f - f.mean() if subtract_mean else f
        spec = np.fft.fft2(g)
        power = spec.real ** 2 + spec.imag ** 2
        if normalize == "pixels":
            power /= f.size
        else:
            s = f.sum()
            if s <= 0:
                raise ValueError("image: normalize='points' needs a positive sum (dots)")
            power /= s
        total += np.fft.fftshift(power)
    return total / arr.shape[0]


# --------------------------------------------------------------------------------------------------
# radial statistics

def _as_spectrum(P) -> np.ndarray:
    a = np.asarray(P, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] < 2 or a.shape[1] < 2:
        raise ValueError(f"periodogram must be a 2D array at least 2x2, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("periodogram must be finite")
    return a


def radial_stats(P):
    """Ring statistics of a centred periodogram: ``(freq, mean, variance, count)`` per integer radius.

    Ring ``r`` holds the frequency vectors with ``round(|k|) = r`` (width 1); rings run from 1 to
    ``min(H, W) // 2 - 1`` (complete rings inside the array).  ``variance`` is the unbiased sample
    variance of ``P`` over the ring (``ddof=1``).  For a non-square array (an image), ``k`` is
    measured in cycles per pixel scaled to the shorter side, so rings stay circles.
    """
    a = _as_spectrum(P)
    h, w = a.shape
    side = min(h, w)
    ky = (np.arange(h) - h // 2) * (side / h)
    kx = (np.arange(w) - w // 2) * (side / w)
    rad = np.hypot(ky[:, None], kx[None, :])
    ring = np.floor(rad + 0.5).astype(np.int64).ravel()
    rmax = side // 2 - 1
    vals = a.ravel()
    keep = (ring >= 1) & (ring <= rmax)
    ring, vals = ring[keep], vals[keep]
    count = np.bincount(ring, minlength=rmax + 1)[1:]
    s1 = np.bincount(ring, weights=vals, minlength=rmax + 1)[1:]
    s2 = np.bincount(ring, weights=vals * vals, minlength=rmax + 1)[1:]
    mean = s1 / count
    var = np.maximum(s2 - count * mean * mean, 0.0) / np.maximum(count - 1, 1)
    freq = np.arange(1, rmax + 1, dtype=np.float64)
    return freq, mean, var, count


def raps(P):
    """Radially averaged power spectrum (Ulichney 1987): ``(freq, P_r)`` over unit-width rings.

    ``P`` is a centred periodogram from :func:`periodogram` or :func:`image_periodogram`; ``freq``
    are the integer ring radii in cycles per unit (per image side for images).
    """
    freq, mean, _, _ = radial_stats(P)
    return freq, mean


def anisotropy(P):
    """Anisotropy in dB (Ulichney 1987): ``(freq, 10 log10(s^2(f) / P_r(f)^2))`` per ring.

    ``s^2`` is the unbiased variance of the periodogram over the ring, ``P_r`` its mean.  One
    white-noise periodogram gives about 0 dB (its values are exponentially distributed); averaging K
    independent periodograms lowers that floor by ``10 log10(K)`` dB.
    """
    freq, mean, var, _ = radial_stats(P)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = 10.0 * np.log10(var / (mean * mean))
    return freq, a


def _check_spectrum(freq, power, n):
    """``freq`` and ``power`` as float64 1D arrays of one length >= 2, ``n`` an integer >= 1."""
    f = np.asarray(freq, dtype=np.float64)
    p = np.asarray(power, dtype=np.float64)
    if f.ndim != 1 or f.shape != p.shape or f.size < 2:
        raise ValueError("freq and power must be 1D arrays of the same length >= 2")
    check_int(n, "n", 1)
    return f, p


def effective_nyquist(freq, power, n: int) -> float:
    """Effective Nyquist frequency of a RAPS, as the PSA tool computes it (Heck et al. 2013).

    Cumulative power ``C(f) = (1 / f^2) sum_{nu <= f} 2 nu P(nu) dnu``; starting at ``f = sqrt(n)/2``,
    find the first ``f`` where ``C > 0.5`` and go back to the last ``f_0`` where ``C < 0.1``: the
    pattern has almost no power below ``f_0`` and so represents frequencies up to ``f_0 / 2``
    without aliasing.  Returns ``(f_0 / 2) / (sqrt(n) / 2)``, i.e. in units of a regular grid's
    Nyquist frequency; 0 when there is no such ``f_0`` (e.g. white noise).
    """
    f, p = _check_spectrum(freq, power, n)
    df = np.gradient(f)
    cum = np.cumsum(2.0 * f * p * df) / (f * f)
    start = int(np.searchsorted(f, math.sqrt(n) / 2.0))
    for i in range(start, f.size):
        if cum[i] > 0.5:
            for j in range(i, -1, -1):
                if cum[j] < 0.1:
                    return float(f[j] / 2.0 / frequency_unit(n))
            return 0.0
    return 0.0


def oscillation(freq, power, n: int, *, counts=None) -> float:
    """Oscillations of a RAPS about 1, as the PSA tool measures them (Heck et al. 2013).

    ``nu_0``: the frequency of the running maximum of ``P`` until it first reaches 0.98; then
    ``10 sqrt(mean((P - 1)^2))`` over the frequency area from ``nu_0`` to ``nu_0 + 10 sqrt(n)/2``
    (each ring weighted by its area ``~ nu``, or by ``counts`` from :func:`radial_stats`).  Low
    values mean a flat high-frequency spectrum; strong peaks (regular structure) give large values.
    """
    f, p = _check_spectrum(freq, power, n)
    maxp, nu0 = 0.0, f[0]
    for fi, pi in zip(f, p):
        if maxp >= 0.98:
            break
        if pi > maxp:
            maxp, nu0 = pi, fi
    x1 = nu0 + 10.0 * frequency_unit(n)
    sel = (f >= nu0) & (f <= x1)
    w = f[sel] if counts is None else np.asarray(counts, dtype=np.float64)[sel]
    if w.sum() <= 0:
        return 0.0
    return float(10.0 * math.sqrt(np.sum(w * (p[sel] - 1.0) ** 2) / w.sum()))


# --------------------------------------------------------------------------------------------------
# discrepancy

def diaphony_sq(points, *, dtype=np.float64, chunk: int = 1 << 22) -> np.ndarray:
    """Squared diaphony ``F^2`` of every point set in a batch ``(..., n, d)``; returns ``(...)`` float64.

    ``F^2 = sum_{i,j} [prod_k (1 + 2 pi^2 B2(|x_ik - x_jk|)) - 1] / (n^2 ((1 + pi^2/3)^d - 1))`` with
    ``B2(t) = t^2 - t + 1/6`` (Zinterhof 1976; ``B2({t}) = B2(|t|)`` for ``t`` in (-1, 1)), the closed
    form of :func:`diaphony`.  Invariant under toroidal shifts (Cranley-Patterson rotations).

    ``dtype``: precision of the pair terms (each in ``[1 - pi^2/6, 1 + pi^2/3]^d``); their sum is
    always accumulated in float64.  The test battery evaluates millions of small sets in float32
    (relative rounding ~1e-7, far below the differences it compares).  ``chunk`` bounds the pair
    terms held at once: sets are taken ``chunk // n^2`` at a time, and a set larger than that is
    summed in blocks of rows.
    """
    pts = np.asarray(points)
    if pts.ndim < 2:
        raise ValueError(f"points must be an (n, d) array or a batch (..., n, d), got shape {pts.shape}")
    lead = pts.shape[:-2]
    n, d = pts.shape[-2:]
    flat = pts.reshape(-1, n, d)
    out = np.empty(flat.shape[0])
    c2, sixth = dtype(2 * math.pi ** 2), dtype(1 / 6)
    step = max(1, chunk // (n * n))           # whole sets per block
    rows = max(1, min(n, chunk // max(n, 1)))  # rows per block of one set (all of them when it fits)
    norm = n * n * ((1 + math.pi ** 2 / 3) ** d - 1)
    for s in range(0, flat.shape[0], step):
        x = flat[s:s + step].astype(dtype)
        total = np.zeros(x.shape[0])
        for r0 in range(0, n, rows):
            prod = None
            for k in range(d):
                c = x[:, :, k]
                t = np.abs(c[:, r0:r0 + rows, None] - c[:, None, :])
                f = 1.0 + c2 * (t * t - t + sixth)
                prod = f if prod is None else prod * f
            total += prod.sum(axis=(1, 2), dtype=np.float64)
        out[s:s + x.shape[0]] = (total - n * n) / norm
    return out.reshape(lead)


def diaphony(points) -> float:
    """Diaphony (Zinterhof 1976), the shift-invariant toroidal L2 discrepancy, normalised to [0, 1]:

    ``F^2 = sum_{h != 0} r(h)^-2 |S(h) / n|^2 / ((1 + pi^2 / 3)^2 - 1)`` with
    ``r(h) = prod max(1, |h_d|)`` and ``S(h) = sum_j exp(2 pi i h . x_j)``, evaluated in closed form
    (:func:`diaphony_sq`).  ``O(n^2)``; white noise has ``E[F^2] = 1 / n``, one point gives 1.
    """
    p = check_points(points)
    if p.shape[0] < 1:
        raise ValueError("points: diaphony needs at least one point")
    return math.sqrt(max(float(diaphony_sq(p)), 0.0))
