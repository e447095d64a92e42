"""Error measures of a rendered image against its reference (pure numpy, no Mitsuba).

All measures work on the *luminance* error image ``e = Y(render) - Y(reference)`` with Rec. 709
weights (:data:`LUMINANCE`): one scalar field per render, so that its spectrum is well defined and
every measure is about the same quantity.  Relative MSE divides by ``Y(reference)^2 + 0.01``
(the epsilon keeps black pixels from dominating, as in the usual relMSE of rendering papers).

Measures:

* :func:`mse`, :func:`rel_mse` -- plain and relative mean squared error.
* :func:`gaussian_kernel`, :func:`blur` -- a *toroidal* Gaussian low-pass filter (periodic
  boundary, the kernel built on the torus of the image size and normalised to sum 1), applied
  by FFT.  :func:`blurred_mse` is the MSE of the blurred error image; :func:`blur_gain` divides it
  by ``mse(e) * sum(k^2)``, the value a *white* error of the same power would give, so white
  noise scores 1, blue noise (power at high frequencies, removed by the blur) scores below 1.
* :func:`power_spectrum`, :func:`radial_spectrum` -- the error's periodogram
  ``|FFT(e)|^2 / (W H)`` (white noise of variance v has expectation v at every frequency) and its
  radial average on a cycles-per-pixel axis (rings of width 1/min(W, H)).
* :func:`low_frequency_fraction` -- the fraction of the error power at ``|f| < 0.25``
  cycles/pixel; white noise gives the area of that disc in the unit frequency square,
  ``pi / 16 = 0.196``.
* :func:`tiling_ratio` -- mean power on the frequency lattice of a spatial period ``p``
  (bins whose indices are multiples of ``W/p`` and ``H/p``, DC excluded) over the mean power off
  it: 1 for error without a ``p``-periodic component, > 1 when a tiled mask shows through.
* :func:`loglog_slope`, :func:`mean_ci` -- convergence slope and t-based confidence intervals;
  :func:`log_ratio`, :func:`ratio_ci` -- the ratio of two independent means with its variance and interval;
  :func:`welch_dof` -- Welch-Satterthwaite degrees of freedom.
"""
from __future__ import annotations

import math

import numpy as np

from ..validation import check_number

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
REL_EPS = 1e-2
LOW_FREQ_CUTOFF = 0.25  # cycles per pixel


def luminance(img) -> np.ndarray:
    """Rec. 709 luminance of an (H, W, 3) RGB image (an (H, W) or (H, W, 1) image is returned as float64)."""
    a = np.asarray(img, dtype=np.float64)
    if a.ndim == 2:
        return a
    if a.ndim == 3 and a.shape[2] == 1:  # a monochrome variant's film: already luminance
        return a[..., 0]
    if a.ndim != 3 or a.shape[2] < 3:
        raise ValueError(f"image must be (H, W) or (H, W, 3+), got shape {a.shape}")
    return a[..., :3] @ LUMINANCE


def error_image(render, reference) -> np.ndarray:
    """Luminance error ``Y(render) - Y(reference)`` as float64 (H, W)."""
    r, ref = luminance(render), luminance(reference)
    if r.shape != ref.shape:
        raise ValueError(f"render shape {r.shape} differs from reference shape {ref.shape}")
    return r - ref


def mse(err) -> float:
    """Mean of the squared error image."""
    e = np.asarray(err, dtype=np.float64)
    return float(np.mean(e * e))


def rel_mse(render, reference, eps: float = REL_EPS) -> float:
    """Mean of ``(Y - Y_ref)^2 / (Y_ref^2 + eps)``."""
    y = luminance(reference)
    e = error_image(render, reference)
    return float(np.mean(e * e / (y * y + eps)))


def gaussian_kernel(shape, sigma: float) -> np.ndarray:
    """Toroidal Gaussian ``exp(-r^2 / (2 sigma^2))`` on an (H, W) torus, centred on (0, 0), sum 1.

    ``r`` is the toroidal (wrap-around) distance to pixel (0, 0), so the kernel is ready for a
    circular convolution by FFT.
    """
    s = check_number(sigma, "sigma (pixels)", 0, open_low=True)
    h, w = int(shape[0]), int(shape[1])
    if h < 1 or w < 1:
        raise ValueError(f"shape must be two positive integers, got {shape!r}")
    dy = np.minimum(np.arange(h), h - np.arange(h)).astype(np.float64)
    dx = np.minimum(np.arange(w), w - np.arange(w)).astype(np.float64)
    k = np.exp(-(dy[:, None] ** 2 + dx[None, :] ** 2) / (2.0 * s * s))
    return k / k.sum()


def blur(err, sigma: float) -> np.ndarray:
    """Circular convolution of an (H, W) image with :func:`gaussian_kernel` (periodic boundary)."""
    e = np.asarray(err, dtype=np.float64)
    if e.ndim != 2:
        raise ValueError(f"error image must be 2D, got shape {e.shape}")
    k = gaussian_kernel(e.shape, sigma)
    return np.real(np.fft.ifft2(np.fft.fft2(e) * np.fft.fft2(k)))


def blurred_mse(err, sigma: float) -> float:
    """MSE of the error image after the toroidal Gaussian blur of ``sigma`` pixels."""
    return mse(blur(err, sigma))


def blur_gain(err, sigma: float) -> float:
    """``blurred_mse / (mse * sum(k^2))``: 1 for white error, < 1 for blue-noise error."""
    e = np.asarray(err, dtype=np.float64)
    m = mse(e)
    if m == 0.0:
        return float("nan")
    k = gaussian_kernel(e.shape, sigma)
    return blurred_mse(e, sigma) / (m * float(np.sum(k * k)))


def power_spectrum(err) -> np.ndarray:
    """Periodogram ``|FFT(e)|^2 / (H W)`` in numpy's FFT order (DC at [0, 0]).

    Its mean over all bins equals ``mse(e)`` (Parseval), and white noise of variance v has
    expectation v in every bin.
    """
    e = np.asarray(err, dtype=np.float64)
    if e.ndim != 2:
        raise ValueError(f"error image must be 2D, got shape {e.shape}")
    f = np.fft.fft2(e)
    return (f.real ** 2 + f.imag ** 2) / e.size


def _radius(shape) -> np.ndarray:
    fy = np.fft.fftfreq(shape[0])
    fx = np.fft.fftfreq(shape[1])
    return np.hypot(fy[:, None], fx[None, :])


def radial_spectrum(err, nbins: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Radially averaged power spectrum: ``(f, P)`` with ``f`` the ring centres in cycles/pixel.

    Rings have width ``1 / min(H, W)`` from 0 to 0.5 cycles/pixel (the corners beyond 0.5 are left
    out, as usual for RAPS); the DC bin is left out of the first ring.
    """
    p = power_spectrum(err)
    n = min(p.shape)
    nbins = n // 2 if nbins is None else int(nbins)
    if nbins < 1:
        raise ValueError(f"nbins must be >= 1, got {nbins}")
    r = _radius(p.shape)
    idx = np.floor(r * 2 * nbins).astype(np.int64)  # ring width 0.5 / nbins
    keep = (idx < nbins) & (r > 0)
    sums = np.bincount(idx[keep], weights=p[keep], minlength=nbins)
    counts = np.bincount(idx[keep], minlength=nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        prof = sums / counts
    f = (np.arange(nbins) + 0.5) * 0.5 / nbins
    return f, prof


def low_frequency_fraction(err, cutoff: float = LOW_FREQ_CUTOFF) -> float:
    """Fraction of the error's power at ``|f| < cutoff`` cycles/pixel (white noise: pi cutoff^2)."""
    p = power_spectrum(err)
    total = float(p.sum())
    if total == 0.0:
        return float("nan")
    return float(p[_radius(p.shape) < cutoff].sum()) / total


def tiling_ratio(err, period: int) -> float:
    """Mean power on the frequency lattice of spatial period ``period`` pixels over the mean off it.

    The lattice is the set of bins (ky, kx) with ky a multiple of H/period and kx of W/period, DC
    left out.  Returns NaN when ``period`` does not divide both sides or equals the image size
    (then a ``period``-periodic pattern cannot be told apart from the image itself).
    """
    e = np.asarray(err, dtype=np.float64)
    h, w = e.shape
    p = int(period)
    if p < 1 or h % p or w % p or (p >= h and p >= w):
        return float("nan")
    ps = power_spectrum(e)
    on = np.zeros_like(ps, dtype=bool)
    on[:: h // p, :: w // p] = True
    on[0, 0] = False
    off = ~on
    off[0, 0] = False
    m_off = float(ps[off].mean())
    return float(ps[on].mean()) / m_off if m_off > 0 else float("nan")


def loglog_slope(spp, values) -> float:
    """Least-squares slope of ``log(values)`` against ``log(spp)`` (MSE ~ spp^slope)."""
    x = np.log(np.asarray(spp, dtype=np.float64))
    y = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(x) & np.isfinite(y) & (y > 0)
    if ok.sum() < 2 or np.ptp(x[ok]) == 0:
        return float("nan")
    return float(np.polyfit(x[ok], np.log(y[ok]), 1)[0])


def mean_ci(values, level: float = 0.95) -> tuple[float, float]:
    """Mean and half-width of the two-sided Student-t confidence interval of the mean."""
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan")
    if v.size == 1:
        return float(v[0]), float("nan")
    from scipy import stats
    t = float(stats.t.ppf(0.5 + level / 2, v.size - 1))
    return float(v.mean()), t * float(v.std(ddof=1)) / math.sqrt(v.size)


def welch_dof(*terms):
    """Welch-Satterthwaite degrees of freedom of a sum of independent variance estimates, given as
    ``(variance, degrees of freedom)`` pairs (an infinite count: a variance known exactly):
    ``(sum v)^2 / sum(v^2 / dof)``; arrays broadcast; infinite where every variance with finite degrees
    of freedom is 0."""
    total = sum(np.asarray(v, dtype=np.float64) for v, _ in terms)
    den = sum(np.asarray(v, dtype=np.float64) ** 2 / d for v, d in terms if math.isfinite(d))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.asarray(den) > 0, total ** 2 / np.where(np.asarray(den) > 0, den, 1.0), math.inf)


def log_ratio(a, b) -> tuple[float, float, float]:
    """``(log(mean(a) / mean(b)), var, dof)``: the log ratio of the means of two independent samples, its
    variance by the delta method, ``s_a^2 / (n_a mean_a^2) + s_b^2 / (n_b mean_b^2)``, and
    :func:`welch_dof`.  NaN when either sample has fewer than two finite values or a mean that is not
    positive."""
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    if x.size < 2 or y.size < 2 or x.mean() <= 0 or y.mean() <= 0:
        return (float("nan"),) * 3
    va = x.var(ddof=1) / (x.size * x.mean() ** 2)
    vb = y.var(ddof=1) / (y.size * y.mean() ** 2)
    return math.log(x.mean() / y.mean()), float(va + vb), float(welch_dof((va, x.size - 1), (vb, y.size - 1)))


def log_ratio_interval(lr: float, var: float, dof: float, level: float = 0.95) -> tuple[float, float, float]:
    """``(ratio, low, high)`` of a :func:`log_ratio` result: Student's t interval on the log scale."""
    if not math.isfinite(lr):
        return (float("nan"),) * 3
    r = math.exp(lr)
    if var == 0:
        return r, r, r
    from scipy import stats
    half = float(stats.t.ppf(0.5 + level / 2, dof)) * math.sqrt(var)
    return r, r * math.exp(-half), r * math.exp(half)


def ratio_ci(a, b, level: float = 0.95) -> tuple[float, float, float]:
    """``(mean(a) / mean(b), low, high)``: the ratio of the means of two independent samples and its
    two-sided ``level`` interval, Student's t on :func:`log_ratio` (delta method, Welch-Satterthwaite
    degrees of freedom).  NaN when either sample has fewer than two values or a mean that is not positive."""
    return log_ratio_interval(*log_ratio(a, b), level=level)


def measure(render, reference, sigmas=(1.0, 2.0), periods=()) -> dict:
    """All scalar measures of one render: mse, rel_mse, mse_blur{s}, gain_blur{s}, lowfreq, tiling{p}."""
    e = error_image(render, reference)
    out = {"mse": mse(e), "rel_mse": rel_mse(render, reference)}
    for s in sigmas:
        tag = f"{float(s):g}"
        out[f"mse_blur{tag}"] = blurred_mse(e, s)
        out[f"gain_blur{tag}"] = blur_gain(e, s)
    out["lowfreq"] = low_frequency_fraction(e)
    for p in periods:
        out[f"tiling{int(p)}"] = tiling_ratio(e, p)
    return out
