"""Test integrands of the rotation-mask optimiser, with exact integrals, and the error tables of a base set.

A dimension pair of a renderer integrates functions of ``(x, y)`` in ``[0, 1)^2``.  The optimiser
(:mod:`vcsampler.optimize.anneal`) makes the *error* of a pixel's estimate blue noise across the screen
for a family of such functions, following Heitz et al. 2019 ("A Low-Discrepancy Sampler that
Distributes Monte Carlo Errors as a Blue Noise in Screen Space"), who train on random Heaviside
functions, and Belcour and Heitz 2021 ("Lessons Learned and Improvements when Building Screen-Space
Samplers with Blue-Noise Error Distribution"), who add smooth ones.  The families here:

* :func:`edges` -- Heavisides ``f = 1[nx x + ny y < c]``: a straight edge of uniform orientation through
  a uniform point of the square (visibility boundaries, texture and geometry edges);
* :func:`axis_steps` -- edges parallel to an axis, ``1[y < t]`` or ``1[x < t]``.  In the film position
  pair these are the edges of the image that run along a pixel row or column: every pixel of that
  row sees the *same* sub-pixel integrand, so the optimiser scores them with a 1D filter along the
  row (:data:`~vcsampler.optimize.anneal.ROWS`) instead of the 2D one;
* :func:`diagonal_steps` -- the film's diagonal image edges, ``x - y`` or ``x + y`` constant: the same
  sub-pixel integrand along each of the two diagonals of pixels the edge crosses, scored by the
  optimiser along them (:data:`~vcsampler.optimize.anneal.DIAGONALS`); off in the shipped set;
* :func:`bumps` -- smooth separable Gaussians ``exp(-(x-mx)^2 / 2 sx^2 - (y-my)^2 / 2 sy^2)``, not
  periodic on the torus (shading, light fall-off), exact integrals through ``erf``;
* :func:`rectangles` -- axis-aligned boxes ``1[x0 <= x < x1] 1[y0 <= y < y1]``, what a renderer's
  separable warps (piecewise-constant 2D distributions, environment-map sampling) make of a region;
* :func:`staircases` -- piecewise-constant functions of ``x`` alone, ``w_i`` on the strip
  ``[i/S, (i+1)/S)``: Mitsuba's emitter selection among ``S`` lights (the first coordinate of the
  emitter pair picks light ``floor(S x)``) where nothing else of the pair matters -- delta lights, or
  lights small enough that only which light a sample picks counts.  A pixel's error on them is the
  error of its points' counts per strip, which the shading masks arrange as any other;
* :func:`disks` -- ``1[|p - c| < r]`` with ``r`` about the pixel's size, clipped to the square: small
  bright lights, highlights and out-of-focus disks seen through the film position: the base-set
  test of :func:`vcsampler.optimize.bases.base_sets` adds them to edges and bumps.  The masks are
  trained on neither (``eval/sampler_level.py`` scores the samplers on rectangles).

:func:`light_selection_errors` scores point sets on edges seen through a light selection (the first
coordinate picks a strip and is rescaled, as Mitsuba's emitter selection does).

For the 1D dimensions (time, Russian roulette, lobe and light selection), :func:`steps_1d`
(``1[x < t]``: the discrete choices) and :func:`waves_1d` (``exp(a x) cos(b x + c)``: smooth, not
periodic).

:func:`error_table` evaluates, for a stack of ``V`` point sets (one per value of a rotation mask), the
error ``(1/n) sum_k f(p_k) - integral(f)`` of every integrand: the ``(V, F)`` table whose rows the
optimiser permutes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from .anneal import ANTIDIAGONALS, AREA, COLUMNS, DIAGONALS, ROWS

__all__ = ["Family", "edges", "axis_steps", "diagonal_steps", "bumps", "rectangles", "disks", "staircases",
           "staircase_energy_columns",
           "steps_1d", "waves_1d",
           "error_table", "halfplane_areas", "light_selection_errors"]


@dataclass(frozen=True)
class Family:
    """A batch of test integrands of one kind.

    ``kind``: ``"edge"`` (``params`` rows ``(nx, ny, c)``: ``f = 1[nx x + ny y < c]``), ``"box"`` (rows
    ``(x0, x1, y0, y1)``), ``"disk"`` (rows ``(cx, cy, r)``), ``"bump"`` (rows ``(mx, my, sx, sy)``) or
    ``"stair"`` (rows ``(S, w_0 .. w_7)``, :func:`staircases`); ``integrals``: exact integrals over the unit
    square; ``kernel``: how the optimiser filters their error images (:data:`AREA`, :data:`ROWS`,
    :data:`COLUMNS`);
    ``weight``: factor on their errors in the energy.
    """

    kind: str
    params: np.ndarray
    integrals: np.ndarray
    kernel: int = AREA
    weight: float = 1.0

    def __len__(self) -> int:
        return len(self.params)


@nb.njit(cache=True)
def _halfplane_area(nx, ny, c):
    """Area of ``{(x, y) in [0, 1]^2 : nx x + ny y < c}``: the unit square clipped by the half-plane."""
    px = np.array([0.0, 1.0, 1.0, 0.0])
    py = np.array([0.0, 0.0, 1.0, 1.0])
    ox = np.empty(8)
    oy = np.empty(8)
    m = 0
    for k in range(4):
        ax, ay, bx, by = px[k], py[k], px[(k + 1) % 4], py[(k + 1) % 4]
        fa, fb = nx * ax + ny * ay - c, nx * bx + ny * by - c
        if fa < 0:
            ox[m], oy[m] = ax, ay
            m += 1
        if (fa < 0) != (fb < 0):
            t = fa / (fa - fb)
            ox[m], oy[m] = ax + t * (bx - ax), ay + t * (by - ay)
            m += 1
    s = 0.0
    for k in range(m):
        s += ox[k] * oy[(k + 1) % m] - ox[(k + 1) % m] * oy[k]
    return abs(s) / 2.0


@nb.njit(cache=True)
def _halfplane_areas(params):
    out = np.empty(params.shape[0])
    for i in range(params.shape[0]):
        out[i] = _halfplane_area(params[i, 0], params[i, 1], params[i, 2])
    return out


def halfplane_areas(params) -> np.ndarray:
    """Exact integrals of the edges ``1[nx x + ny y < c]`` (rows ``(nx, ny, c)``) over the unit square."""
    return _halfplane_areas(np.ascontiguousarray(params, dtype=np.float64))


def edges(count: int, rng: np.random.Generator, weight: float = 1.0) -> Family:
    """``count`` random edges: uniform normal angle, the line through a uniform point of the square."""
    theta = rng.uniform(0.0, 2.0 * np.pi, count)
    normal = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    c = (normal * rng.uniform(0.0, 1.0, (count, 2))).sum(axis=1)
    params = np.concatenate([normal, c[:, None]], axis=1)
    return Family("edge", params, halfplane_areas(params), AREA, weight)


def axis_steps(count: int, axis: int, rng: np.random.Generator, weight: float = 1.0) -> Family:
    """``count`` steps ``1[y < t]`` (``axis=1``: a horizontal image edge, scored along pixel rows) or
    ``1[x < t]`` (``axis=0``: vertical, along columns), ``t`` uniform."""
    t = rng.uniform(0.0, 1.0, count)
    params = np.zeros((count, 3))
    params[:, axis] = 1.0
    params[:, 2] = t
    return Family("edge", params, t.copy(), ROWS if axis == 1 else COLUMNS, weight)


def diagonal_steps(count: int, orientation: int, rng: np.random.Generator, weight: float = 1.0) -> Family:
    """``count`` diagonal image edges, each a pair of columns ``A, B`` (:data:`DIAGONALS`, ``orientation``
    ``-1``: the line ``x - y = C`` of the image, or :data:`ANTIDIAGONALS`, ``+1``: ``x + y = C``), with
    ``tau = frac(C)`` uniform.  The pixels of the diagonal ``x - y = floor(C)`` see ``1[X - Y < tau]``
    and those of the next one ``1[X - Y < tau - 1]`` (``X, Y`` inside the pixel); for ``x + y = C`` the
    diagonals ``floor(C) - 1`` and ``floor(C)`` see ``1[X + Y < 1 + tau]`` and ``1[X + Y < tau]``.  Params
    rows ``A1, B1, A2, B2, ...`` (kind ``"edge"``)."""
    if orientation not in (-1, 1):
        raise ValueError(f"orientation must be -1 (x - y = C) or +1 (x + y = C), got {orientation!r}")
    tau = rng.uniform(0.0, 1.0, count)
    params = np.zeros((2 * count, 3))
    params[:, 0], params[:, 1] = 1.0, float(orientation)
    if orientation == -1:
        params[0::2, 2], params[1::2, 2] = tau, tau - 1.0
    else:
        params[0::2, 2], params[1::2, 2] = 1.0 + tau, tau
    return Family("edge", params, halfplane_areas(params), DIAGONALS if orientation == -1 else ANTIDIAGONALS,
                  weight)


def _gauss_1d_integral(m, s):
    """``int_0^1 exp(-(x - m)^2 / (2 s^2)) dx``."""
    r = s * math.sqrt(math.pi / 2.0)
    return r * (math.erf((1.0 - m) / (s * math.sqrt(2.0))) + math.erf(m / (s * math.sqrt(2.0))))


def bumps(count: int, rng: np.random.Generator, weight: float = 1.0) -> Family:
    """``count`` smooth separable Gaussian bumps: centre uniform in the square, widths in [0.15, 0.6]."""
    m = rng.uniform(0.0, 1.0, (count, 2))
    s = rng.uniform(0.15, 0.6, (count, 2))
    params = np.concatenate([m, s], axis=1)
    integ = np.array([_gauss_1d_integral(a, c) * _gauss_1d_integral(b, d) for a, b, c, d in params])
    return Family("bump", params, integ, AREA, weight)


def rectangles(count: int, rng: np.random.Generator, weight: float = 1.0) -> Family:
    """``count`` random axis-aligned rectangles ``1[x0 <= x < x1] 1[y0 <= y < y1]``, each pair of corners
    sorted from two uniform points (kind ``"box"``, params rows ``(x0, x1, y0, y1)``): what the separable
    warps of a renderer (piecewise-constant 2D distributions, environment-map importance sampling) make
    of a region of their domain."""
    lo, hi = np.sort(rng.random((2, count, 2)), axis=0)
    params = np.stack([lo[:, 0], hi[:, 0], lo[:, 1], hi[:, 1]], axis=1)
    return Family("box", params, (hi - lo).prod(axis=1), AREA, weight)


def _clipped_disk_areas(params, nodes: int = 4096) -> np.ndarray:
    """Areas of the disks ``|p - c| < r`` (``params`` rows ``(cx, cy, r)``) inside the unit square: the
    chord lengths clipped to ``[0, 1]``, integrated over ``y`` by the midpoint rule (error below 1e-6 for
    these radii)."""
    cx, cy, r = (params[:, i, None] for i in range(3))
    y = (np.arange(nodes) + 0.5) / nodes
    h = np.sqrt(np.maximum(r * r - (y - cy) ** 2, 0.0))
    return (np.clip(cx + h, 0.0, 1.0) - np.clip(cx - h, 0.0, 1.0)).sum(axis=1) / nodes


def disks(count: int, rng: np.random.Generator, weight: float = 1.0, radius=(0.1, 0.6)) -> Family:
    """``count`` random disks ``1[|p - c| < r]`` (kind ``"disk"``, params rows ``(cx, cy, r)``): centre
    uniform in the square, radius uniform in ``radius`` -- a small light or highlight about the size of
    a pixel, seen through the film-position dimension; exact integrals of the part inside the square."""
    c = rng.uniform(0.0, 1.0, (count, 2))
    r = rng.uniform(radius[0], radius[1], count)
    params = np.concatenate([c, r[:, None]], axis=1)
    return Family("disk", params, _clipped_disk_areas(params), AREA, weight)


#: the most strips of a staircase (:func:`staircases`)
MAX_STRIPS = 8


def staircases(count: int, rng: np.random.Generator, weight: float = 1.0) -> Family:
    """``count`` light selections: ``S`` uniform in 2..8 strips ``[i/S, (i+1)/S)`` of ``x``, the strip's value
    ``w_i`` uniform in [0, 1) (kind ``"stair"``, params rows ``(S, w_0 .. w_7)``, unused weights 0); exact
    integral ``mean(w)``.  Drawn per staircase: ``S``, then its ``S`` weights."""
    params = np.zeros((count, 1 + MAX_STRIPS))
    for f in range(count):
        s = int(rng.integers(2, MAX_STRIPS + 1))
        params[f, 0] = s
        params[f, 1:1 + s] = rng.random(s)
    integ = np.array([params[f, 1:1 + int(params[f, 0])].mean() for f in range(count)])
    return Family("stair", params, integ, AREA, weight)


def _strip_fractions(x, s: int) -> np.ndarray:
    """``(V, s)``: the fraction of each set's points whose ``x`` falls in each strip ``[i/s, (i+1)/s)``."""
    idx = np.minimum(np.floor(x * s).astype(np.int64), s - 1)
    return np.stack([(idx == i).mean(axis=1) for i in range(s)], axis=1)


def _stair_table(points, params, integrals, weight):
    """``(V, F)``: each set's mean of the strip values its points' ``x`` fall in, minus the integral."""
    x = points[..., 0]
    fractions = {s: _strip_fractions(x, s) for s in {int(v) for v in params[:, 0]}}  # once per strip count
    out = np.empty((points.shape[0], len(params)), dtype=np.float32)
    for f in range(len(params)):
        s = int(params[f, 0])
        out[:, f] = weight * (fractions[s] @ params[f, 1:1 + s] - integrals[f])
    return out


def staircase_energy_columns(points, family: Family) -> np.ndarray:
    """``(V, C)`` float32 columns whose squared filtered errors sum to the staircases' (``C <= 28``).

    A staircase's error is linear in the set's strip fractions ``c`` (:func:`_strip_fractions`):
    ``e_f = weight (w_f - mean w_f) . c`` (the fractions sum to 1).  So for the staircases of ``S`` strips,
    with ``D`` their centred weights, ``sum_f e_f e_f^T = weight^2 C D^T D C^T``, and with
    ``D^T D = U diag(l) U^T`` (rank ``<= S - 1``) the columns ``weight sqrt(l_k) C u_k`` have the same
    sum of outer products: any quadratic energy of the errors (the optimiser's ``sum_f e_f^T K e_f``) is
    the same on them, with at most ``S - 1`` columns per ``S`` instead of one per staircase."""
    if family.kind != "stair":
        raise ValueError(f"staircase_energy_columns needs a 'stair' family, got {family.kind!r}")
    x = np.ascontiguousarray(points, dtype=np.float64)[..., 0]
    params = np.asarray(family.params, dtype=np.float64)
    cols = []
    for s in sorted({int(v) for v in params[:, 0]}):
        w = params[params[:, 0] == s, 1:1 + s]
        d = w - w.mean(axis=1, keepdims=True)
        lam, u = np.linalg.eigh(d.T @ d)
        keep = lam > 1e-12 * max(1.0, float(lam.max()))
        cols.append(family.weight * (_strip_fractions(x, s) @ (u[:, keep] * np.sqrt(lam[keep]))))
    return np.concatenate(cols, axis=1).astype(np.float32)


def steps_1d(count: int, rng: np.random.Generator, weight: float = 1.0) -> Family:
    """``count`` 1D steps ``1[x < t]``, the levels ``t`` stratified: one uniform in each ``[i, i+1) / count``
    (kind ``"step1"``, params rows ``(t,)``) -- a mask must serve every level, as the rank mask does."""
    t = (np.arange(count) + rng.uniform(0.0, 1.0, count)) / count
    return Family("step1", t[:, None], t.copy(), AREA, weight)


def waves_1d(count: int, rng: np.random.Generator, weight: float = 1.0) -> Family:
    """``count`` smooth 1D functions ``exp(a x) cos(b x + c)``: ``a`` in [-3, 3], ``b`` in [0, 8], ``c`` in
    [0, 2 pi) (kind ``"wave1"``), with exact integrals ``Re[(e^(z) - 1) e^(ic) / z]``, ``z = a + ib``."""
    a = rng.uniform(-3.0, 3.0, count)
    b = rng.uniform(0.0, 8.0, count)
    c = rng.uniform(0.0, 2.0 * np.pi, count)
    z = a + 1j * b
    integ = np.real((np.exp(z) - 1.0) * np.exp(1j * c) / z)
    return Family("wave1", np.stack([a, b, c], axis=1), integ, AREA, weight)


@nb.njit(parallel=True, cache=True)
def _step1_table(points, params, integrals, weight):
    V, n = points.shape[0], points.shape[1]
    F = params.shape[0]
    out = np.empty((V, F), dtype=np.float32)
    for v in nb.prange(V):
        for f in range(F):
            s = 0
            for k in range(n):
                if points[v, k] < params[f, 0]:
                    s += 1
            out[v, f] = weight * (s / n - integrals[f])
    return out


@nb.njit(parallel=True, cache=True)
def _wave1_table(points, params, integrals, weight):
    V, n = points.shape[0], points.shape[1]
    F = params.shape[0]
    out = np.empty((V, F), dtype=np.float32)
    for v in nb.prange(V):
        for f in range(F):
            s = 0.0
            for k in range(n):
                x = points[v, k]
                s += math.exp(params[f, 0] * x) * math.cos(params[f, 1] * x + params[f, 2])
            out[v, f] = weight * (s / n - integrals[f])
    return out


#: 2D indicator integrands of :func:`_indicator_table`
_INDICATORS = {"edge": 0, "box": 1, "disk": 2}


@nb.njit(inline="always")
def _inside(kind, p, x, y):
    """Whether ``(x, y)`` is in the set ``p`` (a params row) of an indicator of kind 0 (half-plane
    ``nx x + ny y < c``), 1 (rectangle ``[x0, x1) x [y0, y1)``) or 2 (disk ``|(x, y) - c| < r``)."""
    if kind == 0:
        return p[0] * x + p[1] * y < p[2]
    if kind == 1:
        return p[0] <= x < p[1] and p[2] <= y < p[3]
    dx, dy = x - p[0], y - p[1]
    return dx * dx + dy * dy < p[2] * p[2]


@nb.njit(parallel=True, cache=True)
def _indicator_table(points, params, integrals, weight, kind):
    V, n = points.shape[0], points.shape[1]
    F = params.shape[0]
    out = np.empty((V, F), dtype=np.float32)
    for v in nb.prange(V):
        for f in range(F):
            s = 0
            for k in range(n):
                if _inside(kind, params[f], points[v, k, 0], points[v, k, 1]):
                    s += 1
            out[v, f] = weight * (s / n - integrals[f])
    return out


@nb.njit(parallel=True, cache=True)
def _bump_table(points, params, integrals, weight):
    V, n = points.shape[0], points.shape[1]
    F = params.shape[0]
    out = np.empty((V, F), dtype=np.float32)
    for v in nb.prange(V):
        for f in range(F):
            mx, my, sx, sy = params[f, 0], params[f, 1], params[f, 2], params[f, 3]
            s = 0.0
            for k in range(n):
                dx = (points[v, k, 0] - mx) / sx
                dy = (points[v, k, 1] - my) / sy
                s += math.exp(-0.5 * (dx * dx + dy * dy))
            out[v, f] = weight * (s / n - integrals[f])
    return out


def light_selection_errors(points, lights: int, edges: Family) -> np.ndarray:
    """``(F, V)`` errors of ``V`` point sets (``points``: ``(V, n, 2)``) on light-selection integrands
    ``f(x, y) = g_i(S x - i, y)``, ``i = floor(S x)``, ``S = lights``: the first coordinate picks one of
    ``S`` strips and is rescaled, as Mitsuba's emitter selection does with the first coordinate of an
    emitter pair, and ``g_i`` is the edge ``S f + i`` of ``edges`` (``len(edges) / S`` integrands)."""
    pts = np.asarray(points, dtype=np.float64)
    i = np.minimum((pts[..., 0] * lights).astype(np.int64), lights - 1)
    xr, y = pts[..., 0] * lights - i, pts[..., 1]
    p = edges.params.reshape(-1, lights, 3)
    exact = edges.integrals.reshape(-1, lights).mean(axis=1)
    out = np.empty((len(p), pts.shape[0]))
    for f in range(len(p)):
        e = p[f][i]
        out[f] = (e[..., 0] * xr + e[..., 1] * y < e[..., 2]).mean(axis=1) - exact[f]
    return out


def error_table(points, family: Family) -> np.ndarray:
    """``(V, F)`` float32: the weighted error of each of ``V`` point sets (``points``: ``(V, n, 2)`` in
    ``[0, 1)^2``, or ``(V, n)`` in ``[0, 1)`` for the 1D families) on each integrand of ``family``."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    one_d = family.kind in ("step1", "wave1")
    if (one_d and pts.ndim != 2) or (not one_d and (pts.ndim != 3 or pts.shape[2] != 2)):
        raise ValueError(f"points must be {'(V, n)' if one_d else '(V, n, 2)'} for {family.kind!r} "
                         f"integrands, got shape {pts.shape}")
    params = np.ascontiguousarray(family.params, dtype=np.float64)
    integ = np.ascontiguousarray(family.integrals, dtype=np.float64)
    if family.kind in _INDICATORS:
        return _indicator_table(pts, params, integ, float(family.weight), _INDICATORS[family.kind])
    kernel = {"bump": _bump_table, "stair": _stair_table, "step1": _step1_table, "wave1": _wave1_table}[family.kind]
    return kernel(pts, params, integ, float(family.weight))
