"""Environment lighting as a set of directional lights chosen by thresholding a dither array.

Paper Section 6 samples an importance image by a pointwise threshold against the stochastic dither
array (Eq. 6): a cell is selected where the importance exceeds the mask's threshold, so the selected
cells follow the importance and are spread as blue noise.  :func:`env_lights` applies this to a
lat-long environment map (:mod:`vcsampler.envlight.envmap`): every selected texel becomes a directional light
with a Horvitz-Thompson weight, so that the expected lighting over random mask offsets equals the
environment's exactly.  The baselines with the same expected count are here too:
:func:`independent_lights`, :func:`iid_lights` and :func:`median_cut_lights` (Debevec 2005).

Inclusion probabilities (water filling)
---------------------------------------
With importance ``I_c >= 0`` (default: luminance times solid angle, :func:`vcsampler.envlight.envmap.importance`)
and a requested ``count``, :func:`inclusion_probabilities` returns ``p_c = min(1, s I_c)`` with the
scale ``s`` chosen so that ``sum_c p_c = count`` exactly.  That is "scale the importance so
that its sum is count": when no cell saturates, ``p = count * I / sum(I)``; a cell whose scaled
importance exceeds 1 (a bright sun) is always taken, carries its whole energy in its weight (the
"excess"), and the scale of the other cells is raised so that the expected count still equals the
request (otherwise saturated cells would silently lower it).

Exact Eq. 6 threshold (why not ``points.adaptive_threshold``)
---------------------------------------------------------------
The mask ``R`` (``M x N`` ranks ``0 .. K-1``, ``K = M N``) is tiled over the map and shifted
toroidally by an offset ``(o_y, o_x)`` uniform on the mask, and a sub-rank jitter ``u`` uniform in
``[0, 1)`` is shared by the whole mask; cell ``c = (y, x)`` is selected iff

    p_c > t_c,   t_c = (R[(y + o_y) mod M, (x + o_x) mod N] + u) / K.

*Claim*: ``P(c selected) = p_c`` exactly for every ``p_c`` in ``[0, 1]``.
*Proof*: for a fixed cell, ``(y + o_y) mod M, (x + o_x) mod N`` is uniform over the mask cells when the
offset is, and ``R`` is a bijection onto ``0..K-1``, so the rank ``r`` at ``c`` is uniform on
``{0..K-1}``; with ``u`` independent and uniform on ``[0, 1)``, ``(r + u)`` is uniform on ``[0, K)``,
so ``t_c`` is uniform on ``[0, 1)`` and ``P(t_c < p_c) = p_c``.  QED.  The plain threshold
``(r + 0.5) / K`` of ``masks.thresholds`` would quantise ``P`` to multiples of ``1/K`` (a cell with
``p < 0.5/K`` would never be chosen: biased).  Cells at the same mask position in different tiles
share their threshold (the tiling correlation), which changes the joint law but not these marginals;
the default mask has the map's own size, so there is one tile and the x-period is the map's.
``points.adaptive_threshold`` applies Eq. 6 with the fixed thresholds ``(rank + 0.5) / K`` (its
``jitter`` moves points inside their pixel, it does not jitter the thresholds), so its inclusion
probabilities are quantised; it is not reused here.

Horvitz-Thompson weights
------------------------
A selected texel ``c`` becomes a light towards ``d_c`` carrying irradiance ``L_c Omega_c / p_c``
(RGB; ``Omega_c`` the texel solid angle of :func:`vcsampler.envlight.envmap.texel_solid_angles`).  For any
integrand ``f`` (e.g. the shading of one pixel, visibility included),
``E[sum_selected f(d_c) L_c Omega_c / p_c] = sum_c f(d_c) L_c Omega_c`` -- the texel quadrature of the
environment (Horvitz and Thompson 1952).  That quadrature equals Mitsuba's envmap emitter's integral
exactly for the total power and up to the texel-resolution quadrature error for shading.  Every
texel with radiance must have ``p_c > 0``, which holds when the importance is positive wherever the
radiance is (checked).

Light sets are returned as :class:`LightSet` (directions towards the sky, RGB irradiance weights) and
can be written as Mitsuba ``directional`` emitters (``direction`` = the direction light travels = minus
the direction to the sky; ``irradiance`` = the weight).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io import write_text
from ..masks import RankMask, cached_mask, is_permutation
from ..validation import check_int, check_seed
from . import envmap as _em

METHODS = ("dither", "independent", "iid", "median_cut")


# --------------------------------------------------------------------------------------------------
# the light set

@dataclass(frozen=True, eq=False)
class LightSet:
    """Directional lights: ``directions (n, 3)`` unit vectors towards the sky (emitter frame) and
    ``weights (n, 3)`` their RGB irradiance (W/m^2 on a surface facing the light).

    ``texels (n, 2)`` holds the (row, column) each light came from (``-1`` for median-cut centroids
    that are not at a texel centre) and ``probabilities (n,)`` the inclusion probability (or the
    expected multiplicity for i.i.d. sampling; 1 for median cut).
    """

    directions: np.ndarray
    weights: np.ndarray
    texels: np.ndarray
    probabilities: np.ndarray
    method: str
    count_requested: int
    seed: int | None = None
    extra: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.directions.shape[0])

    @property
    def total(self) -> np.ndarray:
        """Sum of the RGB weights (an unbiased estimate of :func:`vcsampler.envlight.envmap.total_power`)."""
        return self.weights.sum(axis=0)

    def to_dict(self, prefix: str = "envlight", to_world=None) -> dict:
        """``{name: directional emitter dict}`` to merge into a Mitsuba scene dict.

        ``to_world``: optional 3x3 rotation (or 4x4 transform) of the envmap emitter whose frame the
        directions are in.
        """
        dirs = self.directions
        if to_world is not None:
            m = np.asarray(to_world, dtype=np.float64)
            if m.shape not in ((3, 3), (4, 4)):
                raise ValueError(f"to_world must be a 3x3 or 4x4 matrix, got shape {m.shape}")
            dirs = dirs @ m[:3, :3].T
            dirs = dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
        width = max(1, len(str(len(self) - 1)))
        return {f"{prefix}_{i:0{width}d}": {
            "type": "directional",
            "direction": [float(-v) for v in d],
            "irradiance": {"type": "rgb", "value": [float(v) for v in w]},
        } for i, (d, w) in enumerate(zip(dirs, self.weights))}

    def to_xml(self, prefix: str = "envlight", to_world=None) -> str:
        """A Mitsuba 3 scene fragment: ``<scene version="3.0.0">`` with one directional emitter per light."""
        lines = ['<scene version="3.0.0">',
                 f'    <!-- {len(self)} directional lights from vcsampler.env_lights (method={self.method}, '
                 f'count={self.count_requested}, seed={self.seed}) -->']
        for name, em in self.to_dict(prefix, to_world).items():
            d = ", ".join(repr(v) for v in em["direction"])
            w = ", ".join(repr(v) for v in em["irradiance"]["value"])
            lines += [f'    <emitter type="directional" id="{name}">',
                      f'        <vector name="direction" value="{d}"/>',
                      f'        <rgb name="irradiance" value="{w}"/>',
                      '    </emitter>']
        lines.append("</scene>")
        return "\n".join(lines) + "\n"

    def write_xml(self, path, prefix: str = "envlight", to_world=None) -> Path:
        """Write :meth:`to_xml` atomically."""
        return write_text(Path(path), self.to_xml(prefix, to_world))


# --------------------------------------------------------------------------------------------------
# argument checks

def _check_count(count, limit: int | None = None) -> int:
    count = check_int(count, "count", 1)
    if limit is not None and count > limit:
        raise ValueError(f"count must be <= {limit} (the number of texels with positive importance), "
                         f"got {count}")
    return count


def _prepare(envmap, importance=None, blur: float = 0.0, clamp=None):
    """Validated map, texel solid angles and importance (positive wherever the radiance is)."""
    img = _em.check_envmap(envmap)
    h, w = img.shape[:2]
    if not np.any(img > 0):
        raise ValueError("envmap is all zero: there is no light to sample")
    omega = _em.texel_solid_angles(h, w)
    if importance is None:
        imp = _em.importance(img, blur=blur, clamp=clamp)
    else:
        imp = np.asarray(importance, dtype=np.float64)
        if imp.shape != (h, w):
            raise ValueError(f"importance must have shape {(h, w)} (the map's rows x columns), got {imp.shape}")
        if not np.all(np.isfinite(imp)) or np.any(imp < 0):
            raise ValueError("importance must be finite and >= 0")
    lit = np.any(img > 0, axis=2)
    if np.any(lit & (imp <= 0)):
        raise ValueError("importance must be > 0 wherever the radiance is > 0 "
                         f"({int(np.count_nonzero(lit & (imp <= 0)))} lit texels have zero importance): "
                         "their light could never be chosen and the weights would be biased")
    return img, omega, imp


# --------------------------------------------------------------------------------------------------
# probabilities and selections (pure numpy)

def inclusion_probabilities(importance, count) -> np.ndarray:
    """``p = min(1, s * importance)`` with ``s`` chosen so that ``sum(p) == count`` (water filling).

    ``count`` must not exceed the number of cells with positive importance.  Cells with zero
    importance get ``p = 0``.
    """
    imp = np.asarray(importance, dtype=np.float64)
    if imp.ndim < 1 or imp.size == 0 or not np.all(np.isfinite(imp)) or np.any(imp < 0):
        raise ValueError("importance must be a non-empty array of finite values >= 0")
    nnz = int(np.count_nonzero(imp))
    if nnz == 0:
        raise ValueError("importance is all zero: nothing can be sampled")
    count = _check_count(count, nnz)
    if count == nnz:                                              # everything with importance is taken
        return (imp > 0).astype(np.float64)
    flat = np.sort(imp.ravel())[::-1][:nnz]                      # positive, descending
    tail = np.cumsum(flat[::-1])[::-1]                            # tail[k] = sum(flat[k:])
    k = np.arange(nnz)
    scale = (count - k) / tail                                    # scale if the k largest saturate
    ok = scale * flat <= 1.0 + 1e-12                              # the (k+1)-th largest does not saturate
    first = int(np.argmax(ok)) if np.any(ok) else nnz
    if first >= nnz:                                              # count == nnz: everything is taken
        return (imp > 0).astype(np.float64)
    p = np.minimum(1.0, scale[first] * imp)
    p[p > 1.0 - 1e-12] = 1.0                                      # rounding at the saturation boundary
    return p


def _mask_ranks(mask, shape) -> np.ndarray:
    if mask is None:
        h, w = shape
        if h * w <= 512 * 512:
            return cached_mask((h, w)).ranks
        return cached_mask(256).ranks
    ranks = mask.ranks if isinstance(mask, RankMask) else np.asarray(mask)
    if ranks.ndim != 2 or not is_permutation(ranks):
        raise ValueError("mask must be a RankMask or a 2D array holding a permutation of 0..M*N-1")
    return ranks


def dither_selection(p, ranks, rng) -> np.ndarray:
    """Eq. 6 with a random toroidal offset and sub-rank jitter: bool array, ``P(sel_c) = p_c`` exactly.

    ``p (H, W)`` in [0, 1]; ``ranks (M, N)`` a rank mask, tiled; ``rng`` a ``numpy.random.Generator``
    (draws the offset row, the offset column and the jitter, in that order).
    """
    p = np.asarray(p, dtype=np.float64)
    ranks = np.asarray(ranks)
    m, n = ranks.shape
    h, w = p.shape
    oy = int(rng.integers(m))
    ox = int(rng.integers(n))
    u = float(rng.random())
    rows = (np.arange(h) + oy) % m
    cols = (np.arange(w) + ox) % n
    t = (ranks[rows[:, None], cols[None, :]].astype(np.float64) + u) / (m * n)
    return p > t


def _directions(img, ys, xs, omega, footprint: bool, rng):
    """Texel-centre directions and solid angles, or ones drawn in the texel footprint
    (``envmap.sample_texel_footprint``)."""
    if footprint:
        return _em.sample_texel_footprint(ys, xs, img.shape[0], img.shape[1], rng)
    return _em.texel_directions(*img.shape[:2])[ys, xs], omega[ys, xs]


def _lightset(img, omega, p, sel, method, count, seed, footprint, rng, extra=None) -> LightSet:
    ys, xs = np.nonzero(sel)
    dirs, solid = _directions(img, ys, xs, omega, footprint, rng)
    weights = img[ys, xs].astype(np.float64) * (solid / p[ys, xs])[:, None]
    return LightSet(dirs, weights, np.stack([ys, xs], axis=1), p[ys, xs], method, count, seed,
                    {"footprint": bool(footprint), **(extra or {})})


# --------------------------------------------------------------------------------------------------
# the methods

def env_lights(envmap, count, seed=0, *, method: str = "dither", mask=None, importance=None,
               blur: float = 0.0, clamp=None, footprint: bool = False) -> LightSet:
    """Directional lights for a lat-long environment map (paper Section 6, Eq. 6).

    Parameters
    ----------
    envmap : (H, W, 3) linear RGB radiance in Mitsuba's lat-long convention (:mod:`vcsampler.envlight.envmap`).
    count : int >= 1
        The expected number of lights (exact for ``dither``/``independent``, the number of draws for
        ``iid``, the number of regions for ``median_cut``).
    seed : int >= 0
        Picks the mask offset and jitter (``dither``), the coin flips (``independent``) or the draws
        (``iid``); same seed, same lights.  Unused by ``median_cut``.
    method : "dither" (default), "independent", "iid" or "median_cut".
    mask : RankMask or ranks array, optional
        The dither array (``dither`` only).  Default: ``cached_mask((H, W))`` (one tile, periodic in
        x like the map) for maps up to 512x512 texels, else a tiled 256x256 mask.
    importance : (H, W) array, optional
        Replaces the default importance ``envmap.importance(envmap, blur, clamp)``.
    blur, clamp : passed to :func:`vcsampler.envlight.envmap.importance`.
    footprint : bool
        False (default): each light sits at its texel's centre with weight ``L Omega / p``, and the
        expectation is the texel quadrature ``sum_c f(d_c) L_c Omega_c``.  True: each light's direction
        is drawn inside its texel's bilinear footprint (:func:`vcsampler.envlight.envmap.sample_texel_footprint`),
        which makes the expectation the integral against the *continuous* radiance of Mitsuba's envmap
        emitter exactly (no texel discretisation bias; shadows of small lights are no longer
        quantised to texel centres).  Not used by ``median_cut``.

    Returns
    -------
    LightSet with ``directions`` (towards the sky) and RGB ``weights`` (irradiance); for the random
    methods ``E[sum f(d) w] = sum_texels f(d_c) L_c Omega_c`` for every integrand ``f``.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if not isinstance(footprint, (bool, np.bool_)):
        raise ValueError(f"footprint must be True or False, got {footprint!r}")
    if method == "dither":
        return dither_lights(envmap, count, seed, mask=mask, importance=importance, blur=blur, clamp=clamp,
                             footprint=footprint)
    if method == "independent":
        return independent_lights(envmap, count, seed, importance=importance, blur=blur, clamp=clamp,
                                  footprint=footprint)
    if method == "iid":
        return iid_lights(envmap, count, seed, importance=importance, blur=blur, clamp=clamp, footprint=footprint)
    return median_cut_lights(envmap, count)


def dither_lights(envmap, count, seed=0, *, mask=None, importance=None, blur=0.0, clamp=None,
                  footprint: bool = False) -> LightSet:
    """The dither-array light set (see :func:`env_lights` and the module docstring)."""
    img, omega, imp = _prepare(envmap, importance, blur, clamp)
    seed = check_seed(seed)
    p = inclusion_probabilities(imp, count)
    ranks = _mask_ranks(mask, img.shape[:2])
    rng = np.random.default_rng(seed)
    sel = dither_selection(p, ranks, rng)
    return _lightset(img, omega, p, sel, "dither", int(count), seed, footprint, rng,
                     {"mask_shape": tuple(ranks.shape)})


def independent_lights(envmap, count, seed=0, *, importance=None, blur=0.0, clamp=None,
                       footprint: bool = False) -> LightSet:
    """Baseline: each texel taken independently with the same probabilities ``p_c`` (Poisson sampling)."""
    img, omega, imp = _prepare(envmap, importance, blur, clamp)
    seed = check_seed(seed)
    p = inclusion_probabilities(imp, count)
    rng = np.random.default_rng(seed)
    sel = rng.random(p.shape) < p
    return _lightset(img, omega, p, sel, "independent", int(count), seed, footprint, rng)


def iid_lights(envmap, count, seed=0, *, importance=None, blur=0.0, clamp=None,
               footprint: bool = False) -> LightSet:
    """Baseline: ``count`` i.i.d. texels drawn with probability ``q_c = I_c / sum(I)`` (with repetition).

    A texel drawn ``k`` times is one light of weight ``k L_c Omega_c / (count q_c)`` (the usual
    importance-sampling estimator, unbiased); ``probabilities`` holds ``count * q_c``.  With
    ``footprint`` every draw gets its own direction in the texel's footprint (so no merging).
    """
    img, omega, imp = _prepare(envmap, importance, blur, clamp)
    seed = check_seed(seed)
    count = _check_count(count)
    q = imp.ravel() / imp.sum()
    cdf = np.cumsum(q)
    cdf /= cdf[-1]
    rng = np.random.default_rng(seed)
    u = rng.random(count)
    idx = np.minimum(np.searchsorted(cdf, u, side="right"), q.size - 1)
    if footprint:
        ys, xs = np.divmod(np.sort(idx), img.shape[1])
        dirs, solid = _em.sample_texel_footprint(ys, xs, img.shape[0], img.shape[1], rng)
        cells = ys * img.shape[1] + xs
        weights = img[ys, xs].astype(np.float64) * (solid / (count * q[cells]))[:, None]
        return LightSet(dirs, weights, np.stack([ys, xs], axis=1), count * q[cells], "iid", count, seed,
                        {"footprint": True, "multiplicity": np.ones(count, dtype=np.int64)})
    cells, mult = np.unique(idx, return_counts=True)
    ys, xs = np.divmod(cells, img.shape[1])
    dirs = _em.texel_directions(*img.shape[:2])[ys, xs]
    weights = img[ys, xs].astype(np.float64) * (omega[ys, xs] * mult / (count * q[cells]))[:, None]
    return LightSet(dirs, weights, np.stack([ys, xs], axis=1), count * q[cells], "iid", count, seed,
                    {"footprint": False, "multiplicity": mult})


def median_cut_lights(envmap, count) -> LightSet:
    """Baseline: Debevec's median cut light-probe sampling (Debevec 2005), deterministic.

    The map's energy ``luminance * Omega`` is split recursively into regions of equal energy: each
    region (a rectangle of texels) is cut across its longer side -- lengths in radians, the width
    shortened by ``sin(theta)`` at the region's centre, as Debevec's cos-latitude weighting -- at the
    texel boundary closest to half its energy.  A power-of-two ``count`` gives Debevec's levels
    (every region split at every level); other counts split the most energetic regions of the last
    level.  Each region becomes one light at its energy centroid (the energy-weighted mean of its
    texel directions, normalised) carrying the region's total RGB power ``sum L Omega``, so the total
    power is exact.  Regions of one texel are not split (then fewer than ``count`` lights).
    """
    img, omega, _ = _prepare(envmap)
    count = _check_count(count)
    h, w = img.shape[:2]
    energy = _em.luminance(img) * omega
    dirs = _em.texel_directions(h, w)
    theta, _ = _em.texel_angles(h, w)
    dtheta, dphi = np.pi / (h - 1), 2 * np.pi / w
    # summed-area tables of energy (for the cuts) -- regions are [y0, y1) x [x0, x1)
    sat = np.zeros((h + 1, w + 1))
    sat[1:, 1:] = np.cumsum(np.cumsum(energy, axis=0), axis=1)

    def region_energy(r):
        y0, y1, x0, x1 = r
        return sat[y1, x1] - sat[y0, x1] - sat[y1, x0] + sat[y0, x0]

    def split(r):
        y0, y1, x0, x1 = r
        if y1 - y0 == 1 and x1 - x0 == 1:
            return None
        height = (y1 - y0) * dtheta
        width = (x1 - x0) * dphi * max(math.sin(0.5 * (theta[y0] + theta[y1 - 1])), 1e-6)
        along_x = (width > height and x1 - x0 > 1) or y1 - y0 == 1
        if along_x:
            cum = np.array([sat[y1, x] - sat[y0, x] - sat[y1, x0] + sat[y0, x0] for x in range(x0 + 1, x1)])
        else:
            cum = np.array([sat[y, x1] - sat[y0, x1] - sat[y, x0] + sat[y0, x0] for y in range(y0 + 1, y1)])
        total = region_energy(r)
        k = int(np.argmin(np.abs(cum - 0.5 * total)))
        if along_x:
            c = x0 + 1 + k
            return (y0, y1, x0, c), (y0, y1, c, x1)
        c = y0 + 1 + k
        return (y0, c, x0, x1), (c, y1, x0, x1)

    regions = [(0, h, 0, w)]
    while len(regions) < count:
        order = sorted(regions, key=region_energy, reverse=True)
        room = count - len(regions)              # splits still allowed
        new, done = [], 0
        for r in order:
            parts = split(r) if done < room else None
            if parts is None:
                new.append(r)
            else:
                new.extend(parts)
                done += 1
        if done == 0:
            break
        regions = new

    out_d, out_w = [], []
    for (y0, y1, x0, x1) in regions:
        e = energy[y0:y1, x0:x1]
        d = dirs[y0:y1, x0:x1]
        wsum = (img[y0:y1, x0:x1].astype(np.float64) * omega[y0:y1, x0:x1, None]).reshape(-1, 3).sum(axis=0)
        if e.sum() > 0:
            c = (d * e[..., None]).reshape(-1, 3).sum(axis=0)
        else:
            c = d.reshape(-1, 3).mean(axis=0)
        nrm = np.linalg.norm(c)
        c = c / nrm if nrm > 1e-12 else d[d.shape[0] // 2, d.shape[1] // 2]
        out_d.append(c)
        out_w.append(wsum)
    n = len(regions)
    return LightSet(np.array(out_d), np.array(out_w), -np.ones((n, 2), dtype=np.int64), np.ones(n),
                    "median_cut", count, None, {"regions": np.array(regions)})


# --------------------------------------------------------------------------------------------------
# picture of a light set over its map (paper Figures 3-5)

def draw_lights(envmap, lights: LightSet, width: int = 1024, exposure: float | None = None) -> np.ndarray:
    """``uint8 (h, width, 3)`` image: the tone-mapped map with a dot at each light's direction.

    The map is shown with ``x`` = azimuth, ``y`` = polar angle (Mitsuba's lat-long layout); dots are
    red with a white rim so that they show on bright and dark skies.
    """
    img = _em.check_envmap(envmap)
    h, w = img.shape[:2]
    width = check_int(width, "width", 16)
    out_h = max(8, int(round(width * h / w)))
    ys = np.clip(np.round((np.arange(out_h) + 0.5) / out_h * (h - 1)).astype(int), 0, h - 1)
    xs = np.clip(((np.arange(width) + 0.5) / width * w).astype(int), 0, w - 1)
    pic = img[ys][:, xs].astype(np.float64)
    lum = _em.luminance(img)
    if exposure is None:
        exposure = 0.5 / max(float(np.median(lum)), 1e-12)
    pic = pic * exposure
    pic = pic / (1.0 + pic)                                            # Reinhard
    pic = np.where(pic <= 0.0031308, 12.92 * pic, 1.055 * np.power(np.maximum(pic, 0), 1 / 2.4) - 0.055)
    pic = (np.clip(pic, 0, 1) * 255 + 0.5).astype(np.uint8)
    if len(lights):
        theta, phi = _em.direction_to_angles(lights.directions)
        px = phi / (2 * np.pi) * width
        py = theta / np.pi * out_h
        rad = max(1.5, width / 400)
        yy, xx = np.mgrid[-int(rad) - 2:int(rad) + 3, -int(rad) - 2:int(rad) + 3]
        dist = np.hypot(yy, xx)
        for cx, cy in zip(px, py):
            iy = np.clip(int(cy) + yy, 0, out_h - 1)
            ix = (int(cx) + xx) % width
            rim = dist <= rad + 1.2
            pic[iy[rim], ix[rim]] = 255
        for cx, cy in zip(px, py):
            iy = np.clip(int(cy) + yy, 0, out_h - 1)
            ix = (int(cx) + xx) % width
            core = dist <= rad
            pic[iy[core], ix[core]] = (200, 20, 20)
    return pic
