"""The ``vcsampler`` Mitsuba sampler: per-pixel lattices rotated by tiled masks, blue-noise error on screen.

.. pluginparameters::

 * - name
   - type
   - default
   - meaning
 * - ``sample_count``
   - int in [1, 2**20]
   - 4
   - samples per pixel (any count; ``net`` needs a power of two)
 * - ``seed``
   - int >= 0
   - 0
   - sampler seed, combined with the render seed
 * - ``pattern``
   - ``lattice`` | ``net``
   - ``lattice``
   - per-pixel base set of the 2D dimensions (:class:`Pattern`, design below)
 * - ``rotations``
   - ``optimized`` | ``mask``
   - ``optimized``
   - where the 2D dimensions' rotations come from: the optimised rotation masks of the sample count
     (:mod:`vcsampler.optimize`), or two shifted copies of the rank mask (:class:`Rotations`)
 * - ``rotation_masks``
   - string
   - the shipped set
   - rotation-mask file from ``vcsampler optimize``, relative to the scene file
 * - ``shading_set``
   - ``auto`` | ``lattice`` | ``reversed``
   - ``auto``
   - with optimised rotations, the base set of the 2D dimensions after the film's where the set has masks
     for the reversed lattice (the shipped set: 4 spp): ``reversed`` -- its strips of ``x`` are sub-nets
     for light selection --, ``lattice``, or ``auto``: ``reversed`` when the sampler is bound to a scene
     none of whose emitters samples an image (an environment map, a bitmap-textured light), else
     ``lattice`` (:class:`ShadingSet`)
 * - ``optimized_dimensions``
   - int >= 0
   - 0
   - with optimised rotations: the dimensions ``d >= optimized_dimensions`` read the rank mask instead
     (0: every dimension reads the optimised masks, later ones reusing masks 1-3)
 * - ``wavelength_samples``
   - int in [1, 64]
   - the variant's
   - wavelengths Mitsuba draws from one 1D sample ``x`` (``x + i/W``, its hero-wavelength sampling: 4
     in spectral variants, 1 otherwise): the 1D sets are stratified modulo ``1/W`` as well (design below)
 * - ``mask``
   - string
   - --
   - rank-mask file (``.npy`` / ``.exr`` from ``vcsampler mask``), relative to the scene file
 * - ``mask_size``
   - int in [2, 4096]
   - 128
   - side of the generated (disk-cached) mask when ``mask`` is not given
 * - ``sigma``
   - float > 0
   - 1.5
   - void-and-cluster filter width of the generated mask
 * - ``mask_seed``
   - int >= 0
   - 0
   - seed of the generated mask
 * - ``film_width``, ``film_height``, ``film_offset_x``, ``film_offset_y``, ``block_size``
   - int
   - set by ``vcsampler.bind``
   - the film binding (:mod:`vcsampler.samplers.binding`)

Design
------
Let the mask have ``M x N`` cells with ranks ``r[y, x]`` in ``0..MN-1`` (Ulichney 1993; the paper's
stochastic dither array, Section 3.3) and let ``n`` be the samples per pixel.  Every dimension ``d``
(one per ``next_1d`` / ``next_2d`` call) of pixel ``(x, y)`` gets a mask value

    u_d(x, y) = (r[(y + oy) mod M, (x + ox) mod N] + jitter) / (MN)

read from the tiled mask under a toroidal shift ``(ox, oy)`` -- a different shift for every dimension
and for both coordinates of a 2D dimension, so dimensions are decorrelated while each is the mask
itself: blue noise across the screen (Georgiev and Fajardo 2016, "dithered sampling").  For
power-of-two masks the shift is a keyed bijection of the pass's *offset counter*
(:func:`~vcsampler.samplers.hashing.offset_state`, :func:`~vcsampler.samplers.hashing.offset_index`):
two seeds (or rounds) less than ``MN`` apart never put the mask under the same shift, so no two such
renders share their pixels' sets; other sides hash it from (seed, dimension, round).  The ``jitter``
(a hash of the dimension's key) spreads a rank over its level ``[r, r+1) / MN``: for a uniformly
random shift ``u`` is exactly uniform on ``[0, 1)``.  Sample ``j`` of the pixel is then a
Cranley-Patterson rotation (Cranley and Patterson 1976) of a per-pixel stratified base set by ``u``:

* 1D dimensions -- ``(k' + u) / n`` with ``k' = (perm_d(j) + c_d) mod n``: the rotation ``u / n`` stays
  inside the stratum, so the pixel's ``n`` samples are exactly one per stratum ``[i/n, (i+1)/n)``, and
  the pixel's error is a smooth, 1-periodic function of ``u`` (shifting by ``1/n`` maps the lattice
  onto itself): blue-noise error at every sample count, not only at 1 spp (a full rotation
  ``k/n + u`` would make the error ``1/n``-periodic in ``u`` and fold the mask's spectrum).
  Spectral variants turn one 1D sample ``x`` into ``W`` hero wavelengths at ``x + i/W`` (Mitsuba's
  ``math::sample_shifted``; Wilkie et al. 2014, "Hero wavelength spectral sampling"); with the
  offset ``u`` shared by all strata, ``(k + u)/n + i/W`` repeats the same wavelengths in every block
  of ``n / gcd(n, W)`` strata (at 4 spp every sample of a pixel would get the same four).  So with
  ``g = gcd(n, W) > 1`` the offset depends on the block ``a = floor(k g / n)`` of the stratum:
  ``(k + {u + a/W}) / n``.  Then the ``nW`` wavelength samples of a pixel fill the ``nW`` strata of
  width ``1/(nW)`` once each (:func:`hero_offset_block`, proof there), and each sample stays
  uniform in its stratum (``{u + a/W}`` is uniform for a uniform ``u``).  ``W = 1`` (RGB, mono)
  and odd ``n`` leave the set as it was.  The sampler cannot tell the wavelength request from the
  other 1D requests, so the offsets apply to all of them; the error stays a 1-periodic function of
  ``u``, continuous for ``1/W``-periodic integrands (the wavelength sums) but, for others, with a jump
  where a block's offset wraps (``u = 1 - a/W``): on smooth 1D integrands 3-30 % more error at even
  counts but 4 (6 % less there), on steps the same (``eval/hero_wavelengths.py``).
* 2D dimensions -- the ``pattern`` property (:class:`Pattern`):

  - ``lattice`` (default): the Korobov rank-1 lattice ``(k/n, {k g/n})`` with the best minimum distance
    (``g`` coprime to ``n``, so both projections are stratified like the 1D case), shifted by
    ``(u_x B1 + u_y B2) / n`` with ``B1, B2`` its reduced basis: a shift within one lattice cell.
    With ``rotations = optimized`` (default) ``(u_x, u_y)`` is read from the *optimised rotation
    masks* of the sample count (:class:`OptimizedRotation`): 64 x 64 permutations of a grid of
    shifts, optimised from the void-and-cluster mask for the squared error after a 1-pixel Gaussian
    filter on random edges, image-row/column edges (mask 0), smooth bumps and light selections (masks
    1-3; :mod:`vcsampler.optimize`), mask 0 for the film position (dimension 0) and masks 1-3 in turn
    for the later 2D dimensions.
    The masks come with their own base sets (:mod:`vcsampler.optimize.bases`): for the film dimension,
    where it integrates edges, bumps and pixel-sized disks better (4 and 16 spp in the shipped set),
    a searched (0,m,2)-net ``q`` instead of the lattice, moved by the digital shift
    ``q xor (u_x >> a, u_y >> b)`` inside its ``2^-a x 2^-b`` boxes, and at 6 spp a Latin set.
    For the later dimensions, at 4 spp, the set also has masks for the *reversed lattice*
    ``(rev(k)/n, {3k/n})`` (:func:`vcsampler.optimize.bases.reversed_lattice`), moved ``x`` inside its
    stratum and ``y`` by a full rotation: where a scene's emitter pair selects among lights by its
    first coordinate, the strip of each light holds a net of the pixel's points instead of the
    lattice's points on a line.  Environment maps and textured lights turn the pair into axis-aligned
    regions whose error the lattice arranges best, so ``shading_set = auto`` moves it only where no
    emitter samples an image (:class:`ShadingSet`; docs/rotations.md measures both sides).
    They make the error itself blue noise, jointly in both coordinates and along the lattice's own
    error frequencies; the two independently shifted scalar masks of ``rotations = mask`` are blue
    per coordinate only.  Counts the set has no masks for (the shipped set: 1-64, 128, 256) use
    ``rotations = mask``.  Each sample stays exactly uniform either way (proof in
    :mod:`vcsampler.optimize.rotations`);
  - ``net`` (``n = 2**m`` only): the (0,m,2)-net of the first ``n`` Sobol points (van der Corput,
    Sobol_2), its strata digitally shifted (xor) by a hash of (dimension, pixel), with
    ``(u_x, u_y) / n`` as the offset inside the finest stratum: the net property is kept exactly in
    every pixel and each sample is uniform.  The error is the net's own (white) integration error
    plus a part smooth in ``u`` (blue).  (A digital shift shared by all pixels kept the error bluer on
    smooth integrands, but gave every pixel the same net error: a screen-wide offset per render,
    3.9e-2 RMS at 4 spp on the test integrand.)  On the harness's scenes ``net`` has the lowest blurred
    MSE at 4-16 spp; ``lattice`` the lowest MSE overall, hence the default.

  (Base sets rotated over the whole torus -- the (0,2)-sequence, the mask's own lowest ranks, a
  best-candidate set -- were retired: blue noise at 1 spp only, see docs/samplers.md.)
* ``perm_d`` -- a pseudo-random permutation of ``0..n-1`` per dimension and round (Kensler 2013;
  its hash directly for power-of-two ``n``, ``mi.permute_kensler`` otherwise), so that the pairing of
  the strata of different dimensions is random (padding, Kollig and Keller 2002); ``c_d`` -- a
  uniform cyclic offset (own hash), which makes each sample's stratum uniform and independent across
  dimensions whatever the permutation: every sample is exactly uniform, every estimate unbiased.

Everything is 32-bit fixed point: base points and rotations are ``uint32`` fractions of ``2**32``,
the rotation is a wrapping add (``u / n``: a shift right by ``log2 n``), and the result's top 24 bits
become the float32 sample.  Lattice points are computed in the kernel (``floor(k 2**32 / n)`` by a
multiply and a division by the constant ``n``, :func:`fixed_fraction`), not gathered from a table: the
same bits, one gather per dimension (the mask's) instead of two or three; the film's own base set,
where it differs (a net, a Latin set), is gathered for dimension 0 only, and traced only for the first
request since ``seed`` / ``advance`` (inside Mitsuba's symbolic loops every later request is a shading
dimension: :meth:`~vcsampler.samplers.base.ScreenSampler._may_be_first`).  Hashes are Wellons'
lowbias32 (:mod:`vcsampler.samplers.hashing`), not TEA with 4 rounds.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from ..masks import RankMask, cached_mask, check_sigma, load_mask
from ..points.sobol import reverse_bits32, sobol_02
from ..validation import check_seed
from . import hashing, patterns
from .base import PropertyReader, ScreenParameters, ScreenSampler, pixel_key

DEFAULT_MASK_SIZE = 128


class _Option(str, enum.Enum):
    """A string-valued plugin option: prints as its value; :meth:`_parse` checks a property string."""

    def __str__(self):
        return self.value

    __format__ = str.__format__

    @classmethod
    def _names(cls) -> str:
        return ", ".join(repr(p.value) for p in cls)

    @classmethod
    def _parse(cls, prop: str, value):
        try:
            return cls(value)
        except ValueError:
            raise ValueError(f"vcsampler: property {prop!r} must be one of {cls._names()}, got {value!r}") from None


class Pattern(_Option):
    """The per-pixel base set of the 2D dimensions (property ``pattern``)."""

    LATTICE = "lattice"   # Korobov rank-1 lattice, shifted inside one lattice cell (any sample count)
    NET = "net"           # (0,m,2)-net of the first 2^m Sobol' points, strata digitally shifted per pixel

    @classmethod
    def parse(cls, value) -> Pattern:
        """The pattern named ``value``; ValueError for an unknown or retired name."""
        if value in RETIRED_PATTERNS:
            raise ValueError(f"vcsampler: pattern {value!r} was retired (it lost to 'lattice' and 'net' on "
                             f"every measure, see docs/samplers.md); property 'pattern' must be one of "
                             f"{cls._names()}")
        return cls._parse("pattern", value)


#: base sets of earlier versions, rotated over the whole torus: blue noise at 1 spp only (docs/samplers.md)
RETIRED_PATTERNS = ("sobol", "mask", "bestcandidate")
DEFAULT_PATTERN = Pattern.LATTICE
#: the pattern names, default first
PATTERNS = tuple(p.value for p in Pattern)


# ---- properties ----------------------------------------------------------------------------------

@lru_cache(maxsize=8)
def _generated_mask(size: int, sigma: float, seed: int):
    return cached_mask(size, sigma, seed)


def resolve_mask(path=None, size=DEFAULT_MASK_SIZE, sigma=1.5, seed=0) -> RankMask:
    """The :class:`~vcsampler.masks.RankMask` from a file, or generated (disk-cached) from its parameters."""
    if path:
        return load_mask(path)
    if isinstance(size, bool) or not isinstance(size, int) or not 2 <= size <= 4096:
        raise ValueError(f"vcsampler: property 'mask_size' must be an integer in [2, 4096], got {size!r}")
    try:
        sigma = check_sigma(sigma)
        seed = check_seed(seed, "mask_seed")
    except ValueError as exc:  # "<name> must be ..." -> the property's name as the XML has it
        name, _, rest = str(exc).partition(" ")
        raise ValueError(f"vcsampler: property '{name}' {rest}") from None
    return _generated_mask(size, sigma, seed)


class Rotations(_Option):
    """Where the 2D dimensions' rotations come from (property ``rotations``)."""

    OPTIMIZED = "optimized"  # the optimised rotation masks of the sample count (vcsampler.optimize)
    MASK = "mask"            # two toroidally shifted copies of the rank mask, one per coordinate

    @classmethod
    def parse(cls, value) -> Rotations:
        """The rotation source named ``value``; ValueError otherwise."""
        return cls._parse("rotations", value)


DEFAULT_ROTATIONS = Rotations.OPTIMIZED


class ShadingSet(_Option):
    """The base set of the 2D dimensions after the film's, with optimised rotations (property ``shading_set``).

    ``auto`` decides from the scene the sampler is bound to (``vcsampler.bind`` / ``load_file`` /
    ``load_dict``): ``reversed`` when no emitter samples an image -- no environment map, no emitter with
    a bitmap texture (a traversed ``TensorXf``: :func:`vcsampler.samplers.emitters_sample_images`) --,
    ``lattice`` otherwise and when the sampler knows no scene (bound to a sensor or a film only).
    Only counts whose rotation set has reversed-lattice masks change (the shipped set: 4 spp).
    """

    AUTO = "auto"          # reversed without image-sampling emitters, else lattice
    LATTICE = "lattice"    # the rank-1 lattice (or the count's shading set) everywhere
    REVERSED = "reversed"  # the reversed lattice wherever the rotation set has masks for it

    @classmethod
    def parse(cls, value) -> ShadingSet:
        """The choice named ``value``; ValueError otherwise."""
        return cls._parse("shading_set", value)


DEFAULT_SHADING_SET = ShadingSet.AUTO


@dataclass(frozen=True)
class Parameters:
    """Every property of a ``vcsampler`` plugin, read and checked (:meth:`VCSampler.read_parameters`)."""

    screen: ScreenParameters
    pattern: Pattern
    mask: RankMask
    rotations: Rotations = DEFAULT_ROTATIONS
    rotation_set: object = None   # a vcsampler.optimize.RotationSet (None: rotations = mask)
    optimized_dimensions: int = 0  # dimensions from this one on read the rank mask (0: none do)
    wavelength_samples: int | None = None  # hero wavelengths per 1D sample (None: the variant's)
    shading_set: ShadingSet = DEFAULT_SHADING_SET


# ---- the arithmetic (numpy or Dr.Jit through `ops`) -----------------------------------------------

def rotation_table(ranks: np.ndarray) -> np.ndarray:
    """``floor(rank * 2**32 / (M N))`` per cell, row-major: the start of each rank's level in fixed point."""
    r = np.asarray(ranks, dtype=np.uint64).ravel()
    return ((r << np.uint64(32)) // np.uint64(r.size)).astype(np.uint32)


class MaskRotation:
    """``u_d(x, y)`` in fixed point: a shifted, jittered lookup of the rotation table."""

    def __init__(self, ops, rot_table: np.ndarray, rows: int, cols: int):
        self.ops = ops
        self.table = ops.table(rot_table)
        self.rows, self.cols = rows, cols
        size = rows * cols
        self.level_shift = size.bit_length() - 1 if size & (size - 1) == 0 else None
        self.size = size
        pow2 = lambda n: n & (n - 1) == 0  # noqa: E731
        self.split_bits = pow2(rows) and pow2(cols) and rows * cols <= 1 << 24

    def _wrap(self, v, n):
        return self.ops.select(v >= n, v - n, v)

    def _mod(self, h, n):
        return h & (n - 1) if n & (n - 1) == 0 else h % n

    def _shifts(self, key, okey, salt, state):
        """Toroidal shift ``(ox, oy)``, uniform on the cells.  Power-of-two sides, at most ``2**24``
        cells: the cell :func:`~vcsampler.samplers.hashing.offset_index` of the pass's offset counter
        (distinct for seeds less than the cell count apart, see there) and, for the jitter, a hash of
        the dimension key; otherwise two hashes of the key."""
        h1 = hashing.mix32(key ^ salt)
        if self.split_bits:
            a = self.cols.bit_length() - 1
            idx = hashing.offset_index(state, hashing.mix32(okey ^ salt), self.level_shift)
            return h1, idx & (self.cols - 1), idx >> a
        h2 = hashing.mix32(h1 ^ hashing.SALT_F)
        return h2, self._mod(h1, self.cols), self._mod(h2, self.rows)

    def __call__(self, key, okey, salt, mx, my, pixkey, state):
        """Rotation for dimension key ``key``, offset key ``okey`` (:func:`~vcsampler.samplers.hashing.
        offset_key`) and coordinate ``salt``; ``mx, my``: pixel mod (cols, rows); ``state``: the pass's
        offset state."""
        h, ox, oy = self._shifts(key, okey, salt, state)
        sx = self._wrap(mx + ox, self.cols)
        sy = self._wrap(my + oy, self.rows)
        start = self.ops.gather(self.table, sy * self.cols + sx)
        return start + self._jitter(h, pixkey)

    def _jitter(self, h, pixkey):
        """Offset inside the rank's level ``[0, 2**32 / (M N))``, uniform and independent of the shift.

        Power-of-two sides: the top ``32 - log2(M N)`` bits of a hash of the dimension key (the shift
        comes from the offset counter) -- exactly uniform.  Otherwise: a further hash of (shift hash,
        pixel), divided down to the level width.
        """
        if self.split_bits:
            return h >> self.level_shift
        jit = hashing.mix32(h ^ pixkey ^ hashing.SALT_E)
        return jit // self.size


def dimension_key(rkey, dim):
    """Hash of (round key, dimension): one lowbias32 round of ``rkey + dim * golden``."""
    return hashing.mix32(rkey + dim * hashing.GOLDEN)


def _scale_down(u, n: int):
    """``u / n`` in fixed point: a rotation confined to one stratum / lattice cell."""
    return u >> (n.bit_length() - 1) if n & (n - 1) == 0 else u // n


def _stratum_index(ops, key, j, n: int):
    """Permuted, cyclically offset stratum of sample ``j``: ``(perm_d(j) + c_d) mod n`` with the offset
    ``c_d`` uniform (its own hash), so each sample's stratum is uniform and independent across
    dimensions whatever the permutation.  Callers key it by (dimension, pixel): with one permutation
    for all pixels every pixel would pair its strata across dimensions alike and neighbouring pixels
    would make the same error (a low-frequency, "red" error growing with spp -- measured by the
    harness: blur gain 4.4 at 64 spp on the Cornell box, 0.9 once keyed per pixel)."""
    k = ops.permute(j, n, hashing.mix32(key ^ hashing.SALT_C))
    hc = hashing.mix32(key ^ hashing.SALT_D)
    k = k + (hc & (n - 1) if n & (n - 1) == 0 else hc % n)
    return ops.select(k >= n, k - n, k)


def variant_wavelengths(mi, dr) -> int:
    """The wavelengths a spectral variant draws from one 1D sample (``dr.size_v`` of its unpolarised
    spectrum: 4 in Mitsuba's builds), 1 in RGB and monochrome variants."""
    return int(dr.size_v(mi.UnpolarizedSpectrum)) if mi.is_spectral else 1


def hero_offset_block(k, n: int, w: int):
    """The block ``a = floor(k g / n)`` of stratum ``k`` (``g = gcd(n, w)``) whose 1D offset is ``u + a/w``.

    Claim: for ``0 <= k < n`` the values ``x_k = (k + {u + a_k/w}) / n`` put the ``n w`` points
    ``{x_k + i/w}`` (``0 <= i < w``) in the ``n w`` strata of width ``1/(n w)`` once each, for every
    ``u`` in ``[0, 1)``.  Proof: write ``n = g q``, ``w = g v`` (``gcd(q, v) = 1``), ``k = a q + b``
    (``a < g``, ``b < q``) and ``c = floor(w u)``.  In units of ``1/(n w)`` the point ``x_k + i/w``
    lies in the cell ``w k + e_a + i n (mod n w)`` with ``e_a = (c + a) mod w``.  Modulo ``n``,
    ``w k = g v (a q + b) = v a n + g v b = g v b``, so the cell is ``g v b + e_a (mod n)``; modulo
    ``g`` that is ``e_a = c + a (mod g)``, which fixes ``a``; then ``g v b (mod g q)`` fixes
    ``v b mod q``, so ``b`` (``v`` is invertible mod ``q``).  The ``n`` strata have distinct cells mod
    ``n``, and ``i = 0..w-1`` visits the ``w`` cells of each class.  (Tested for ``n < 70``.)
    """
    g = math.gcd(n, w)
    if g == 1:
        return k * 0
    if n & (n - 1) == 0 and g & (g - 1) == 0:
        return k >> ((n // g).bit_length() - 1)
    return (k * g) // n


#: compute lattice base points instead of gathering them from their tables (the same bits; False: gather,
#: which the tests compare against)
COMPUTE_LATTICES = True
#: counts below which base points are computed: ``k * r`` and ``k * g`` stay below ``2**32``
_ARITH_LIMIT = 1 << 16


def fixed_fraction(k, n: int):
    """``floor(k * 2**32 / n)`` for ``0 <= k < n < 2**16`` in 32-bit arithmetic: ``k q + (k r) // n`` with
    ``2**32 = q n + r`` (exact: ``k 2**32 = k q n + k r``; ``k q < 2**32`` and ``k r < n**2``); a shift for
    a power of two.  The values of :func:`vcsampler.samplers.patterns.lattice_1d`, computed instead of
    gathered."""
    if n & (n - 1) == 0:
        return k << (32 - (n.bit_length() - 1)) if n > 1 else k * 0
    q, r = divmod(1 << 32, n)
    return k * q + (k * r) // n


def _lattice_generator(points, n: int):
    """``(g, reversed)`` when the fixed-point ``(n, 2)`` base set is the rank-1 lattice ``(frac(k),
    frac(k g mod n))`` (``reversed`` False) or, for a power-of-two ``n``, the reversed lattice ``(rev(k) / n,
    frac(k g mod n))`` (``reversed`` True; ``rev(k) / n`` in fixed point is ``brev32(k)``), point ``k`` in
    row ``k``; else None (the set is gathered from its table)."""
    pts = np.asarray(points, dtype=np.uint32).reshape(-1, 2)
    if n < 2 or n >= _ARITH_LIMIT or len(pts) != n:
        return None
    frac = patterns.lattice_1d(n)
    k = np.arange(n, dtype=np.uint32)
    if np.array_equal(pts[:, 0], frac):
        rev = False
    elif n & (n - 1) == 0 and np.array_equal(pts[:, 0], reverse_bits32(k)):
        rev = True
    else:
        return None
    g = int(np.rint(pts[1, 1] * float(n) / 2.0 ** 32)) % n
    return (g, rev) if np.array_equal(pts[:, 1], frac[(k.astype(np.int64) * g) % n]) else None


class Lanes(NamedTuple):
    """Per-lane inputs of a sample value: Dr.Jit ``UInt32`` arrays (numpy ``uint32`` in scalar variants)."""

    rkey: object    # round key: hash of (seed property, render seed, round)
    index: object   # index of the lane's sample in its pixel
    mx: object      # pixel column modulo the mask's columns
    my: object      # pixel row modulo the mask's rows
    pixkey: object  # hash of the absolute pixel coordinates
    rx: object = None  # pixel column modulo the side of the optimised rotation masks
    ry: object = None  # pixel row modulo that side
    ostate: object = 0  # offset state of the pass (:func:`vcsampler.samplers.hashing.offset_state`)


class OptimizedRotation:
    """``(u1, u2)`` of a 2D dimension in fixed point from the optimised rotation masks of one sample count.

    Dimension 0 (Mitsuba's film position) reads mask 0, a later dimension ``d`` mask
    ``1 + (d - 1) mod (K - 1)``; each under a toroidal offset, the cell
    :func:`~vcsampler.samplers.hashing.offset_index` of the pass's offset counter keyed by the dimension:
    distinct seeds (and rounds) put a mask under distinct offsets, and dimensions sharing a mask are
    decorrelated by their keys.  The value ``v`` of the pixel is the grid cell
    ``(v >> log2 M, v & (M - 1))``; the bits below it are a uniform jitter, the top bits of two hashes of
    the dimension key.  With the offset and jitter uniform and the mask a permutation, ``(u1, u2)`` is
    exactly uniform on ``[0, 1)^2`` (proof: :mod:`vcsampler.optimize.rotations`).
    """

    def __init__(self, ops, masks):
        self.ops = ops
        v = np.asarray(masks.values, dtype=np.uint32)
        self.count, self.side = v.shape[0], v.shape[1]
        self.table = ops.table(v.reshape(-1))
        self.bits = self.side.bit_length() - 1

    def mask_index(self, dim):
        """0 for dimension 0, ``1 + (dim - 1) mod (K - 1)`` for the others."""
        if self.count == 1:
            return dim * 0
        return self.ops.select(dim == 0, dim * 0, 1 + (dim + (self.count - 2)) % (self.count - 1))

    def __call__(self, key, okey, dim, rx, ry, state):
        """``(u1, u2)`` for dimension key ``key``, offset key ``okey`` and offset state ``state``
        (:mod:`vcsampler.samplers.hashing`); ``rx, ry``: the pixel modulo the masks' side."""
        M, b = self.side, self.bits
        idx = hashing.offset_index(state, hashing.mix32(okey ^ hashing.SALT_A), 2 * b)
        sx = (rx + (idx & (M - 1))) & (M - 1)
        sy = (ry + (idx >> b)) & (M - 1)
        v = self.ops.gather(self.table, self.mask_index(dim) * (M * M) + sy * M + sx)
        # the jitter below the value's cell, independent of the offset (which comes from the counter):
        # the top 32 - b bits of two hashes of the dimension key
        j1 = hashing.mix32(key ^ hashing.SALT_A) >> b
        j2 = hashing.mix32(key ^ hashing.SALT_B) >> b
        return ((v >> b) << (32 - b)) | j1, ((v & (M - 1)) << (32 - b)) | j2


class Values:
    """The sample values of one configuration: mask rotation, pattern and sample count ``n``.

    A plain object holding constant tables (not loop state).  ``value_1d`` / ``value_2d`` return the
    fixed-point value(s) of dimension ``dim`` for :class:`Lanes`.
    """

    def __init__(self, ops, rotation: MaskRotation, n: int, pattern: Pattern, optimized=None, limit: int = 0,
                 wavelengths: int = 1):
        self.ops, self.rotation, self.n, self.pattern = ops, rotation, n, pattern
        self.limit = int(limit)
        # hero wavelengths drawn from one 1D sample: the 1D offset depends on the stratum's block
        self.wavelengths = int(wavelengths) if math.gcd(n, int(wavelengths)) > 1 else 1
        self.optimized = OptimizedRotation(ops, optimized) if optimized is not None else None
        # 1D dimensions: the optimised 1D mask of the count when the set has one, else the rank mask
        self.rotation_1d = None
        if optimized is not None and optimized.values_1d is not None:
            m = optimized.side
            self.rotation_1d = MaskRotation(ops, rotation_table(np.asarray(optimized.values_1d[0])), m, m)
        if pattern is Pattern.NET and n & (n - 1):  # before any table of n entries is made
            raise ValueError(f"vcsampler: pattern 'net' needs a power-of-two sample_count, got {n} "
                             f"(use pattern 'lattice')")
        self.lattice = ops.table(patterns.lattice_1d(n))
        if pattern is Pattern.NET:
            base, self.basis = sobol_02(n), None
        else:
            base, self.basis = patterns.rank1_lattice(n)
        self.box = None
        # optimised masks: the film dimension may move another base set than the others
        self.split = False
        if optimized is not None and n > 1:
            film, shading = optimized.film, optimized.shading
            self.basis, self.box = shading.basis, shading.box
            self.film_basis, self.film_box = film.basis, film.box
            self.split = film.name != shading.name
            base = shading.fixed_points()
            self.film_table = ops.table(film.fixed_points()) if self.split else None
        self.base = ops.table(base) if n > 1 else (int(base[0, 0]), int(base[0, 1]))
        # a lattice base set is computed, not gathered: (frac(k), frac(k g mod n)) (None: gather the table)
        self.arithmetic = COMPUTE_LATTICES and n < _ARITH_LIMIT
        self.generator = _lattice_generator(base, n) if self.arithmetic and pattern is Pattern.LATTICE else None

    def value_1d(self, lanes: Lanes, dim):
        """``(k' + u) / n`` with ``k'`` the permuted stratum of the sample: the rotation ``u / n`` stays
        inside the stratum, so the pixel's error is a smooth 1-periodic function of the mask value ``u``
        -- blue noise at any sample count."""
        ops, n = self.ops, self.n
        key, okey = dimension_key(lanes.rkey, dim), hashing.offset_key(dim)
        u = self._offset_1d(lanes, key, okey, hashing.SALT_A)
        if n == 1:
            return u
        k = _stratum_index(ops, hashing.combine(key, lanes.pixkey), lanes.index, n)
        start = fixed_fraction(k, n) if self.arithmetic else ops.gather(self.lattice, k)
        if self.wavelengths > 1:  # offset {u + a/W}: the hero wavelengths of the pixel stratified
            u = u + fixed_fraction(hero_offset_block(k, n, self.wavelengths), self.wavelengths)
        return start + _scale_down(u, n)

    def _offset_1d(self, lanes: Lanes, key, okey, salt):
        """A 1D dimension's mask value ``u`` for dimension key ``key``, offset key ``okey`` and ``salt``: the
        optimised 1D mask of the count when the set has one, else the rank mask."""
        if self.rotation_1d is not None:
            return self.rotation_1d(key, okey, salt, lanes.rx, lanes.ry, lanes.pixkey, lanes.ostate)
        return self.rotation(key, okey, salt, lanes.mx, lanes.my, lanes.pixkey, lanes.ostate)

    def value_2d(self, lanes: Lanes, dim, may_be_film: bool = True):
        """Fixed-point ``(x, y)``: the pattern's base point of the sample, moved by the mask values.

        ``may_be_film``: whether ``dim`` can be dimension 0 (False: the film's own base set is not computed,
        :meth:`ScreenSampler._may_be_first`; a literal ``dim`` decides it in the kernel anyway).

        ``lattice``: rotation ``(u_x B1 + u_y B2) / n`` with the lattice's reduced basis ``B1, B2``, a
        shift within one lattice cell (1-periodic in the mask values, as in 1D).  ``net``: the strata
        digitally shifted by a hash of (dimension, pixel), ``(u_x, u_y) / n`` as the offset inside the
        finest stratum.
        """
        ops, n, base = self.ops, self.n, self.base
        key, okey, st = dimension_key(lanes.rkey, dim), hashing.offset_key(dim), lanes.ostate
        rank_u = lambda salt: self.rotation(key, okey, salt, lanes.mx, lanes.my, lanes.pixkey, st)  # noqa: E731
        if self.optimized is not None:
            ux, uy = self.optimized(key, okey, dim, lanes.rx, lanes.ry, st)
            if self.limit:  # later dimensions: the rank mask (property optimized_dimensions)
                rank = dim >= self.limit
                ux = ops.select(rank, rank_u(hashing.SALT_A), ux)
                uy = ops.select(rank, rank_u(hashing.SALT_B), uy)
        else:
            ux, uy = rank_u(hashing.SALT_A), rank_u(hashing.SALT_B)
        if n == 1:
            return base[0] + ux, base[1] + uy
        pkey = hashing.combine(key, lanes.pixkey)
        if self.pattern is Pattern.NET:
            # (0,m,2)-net, n = 2**m: strata digitally shifted by r (uniform, per dimension and pixel), the
            # mask value as the offset inside the finest stratum -- every point stays in its elementary
            # intervals
            m = n.bit_length() - 1
            k = ops.permute(lanes.index, n, hashing.mix32(pkey ^ hashing.SALT_C))
            r = hashing.mix32(pkey ^ hashing.SALT_D)
            rx = (r & (n - 1)) << (32 - m)
            ry = (hashing.mix32(r ^ hashing.SALT_E) & (n - 1)) << (32 - m)
            return ((ops.gather(base, 2 * k) ^ rx) + (ux >> m),
                    (ops.gather(base, 2 * k + 1) ^ ry) + (uy >> m))
        k = _stratum_index(ops, pkey, lanes.index, n)
        if self.generator is not None:  # the shading lattice computed, not gathered
            g, rev = self.generator
            px, py = (ops.brev(k) if rev else fixed_fraction(k, n)), fixed_fraction((k * g) % n, n)
        else:
            px, py = ops.gather(base, 2 * k), ops.gather(base, 2 * k + 1)
        x, y = self._moved(px, py, ux, uy, self.basis, self.box)
        if not self.split or not may_be_film:
            return x, y
        # dimension 0 moves the film's own base set, gathered for it only (a literal dimension folds the
        # masked gather away)
        film = dim == 0
        qx, qy = ops.gather(self.film_table, 2 * k, film), ops.gather(self.film_table, 2 * k + 1, film)
        fx, fy = self._moved(qx, qy, ux, uy, self.film_basis, self.film_box)
        return ops.select(film, fx, x), ops.select(film, fy, y)

    def _moved(self, px, py, ux, uy, basis, box=None):
        """Base point ``(px, py)`` moved by the rotation: ``(u_x B1 + u_y B2) / n`` inside the lattice cell
        for a lattice basis; for a net with boxes ``(a, b)`` the digital shift ``(u_x >> a, u_y >> b)``
        (xor) inside the point's box; ``(u_x, u_y)`` over the whole torus otherwise."""
        if box is not None:
            return px ^ (ux >> box[0]), py ^ (uy >> box[1])
        if basis is None:
            return px + ux, py + uy
        n = self.n
        (b1x, b1y), (b2x, b2y) = ((c & hashing.U32_MASK for c in b) for b in basis)
        sx, sy = _scale_down(ux, n), _scale_down(uy, n)
        return px + (sx * b1x + sy * b2x), py + (sx * b1y + sy * b2y)


# ---- the plugin ------------------------------------------------------------------------------------

class VCSampler(ScreenSampler):
    """Mitsuba sampler ``vcsampler``: parameters and design in :mod:`vcsampler.samplers.vcsampler`.

    Subclassing: :attr:`VALUES` is the class of the sample values (:class:`Values`); a subclass that
    changes how values are made (the diagnostic variants of ``eval/``) sets it to a :class:`Values`
    subclass and registers with :func:`vcsampler.samplers.register_subclass`.
    """

    PLUGIN = "vcsampler"
    #: the class of the sample values, built for every sample count (and on binding, ``shading_set=auto``)
    VALUES = Values

    @classmethod
    def read_parameters(cls, props: PropertyReader) -> Parameters:
        screen = ScreenParameters.read(props)
        pattern = Pattern.parse(props.get("pattern", DEFAULT_PATTERN.value))
        path = props.get("mask")
        if path:
            path = cls._resolve(path)
        size = props.get("mask_size", DEFAULT_MASK_SIZE)
        if isinstance(size, float) and size.is_integer():
            size = int(size)
        mask = resolve_mask(path, size, props.get("sigma", 1.5), props.get("mask_seed", 0))
        rotations = Rotations.parse(props.get("rotations", DEFAULT_ROTATIONS.value))
        rset = None
        if rotations is Rotations.OPTIMIZED:
            from ..optimize import default_rotations, load_rotations
            rpath = props.get("rotation_masks")
            rset = load_rotations(cls._resolve(rpath)) if rpath else default_rotations()
        limit = props.integer("optimized_dimensions", 0, minimum=0)
        waves = props.integer("wavelength_samples", None, minimum=1, maximum=64)
        shading = ShadingSet.parse(props.get("shading_set", DEFAULT_SHADING_SET.value))
        return Parameters(screen, pattern, mask, rotations, rset, limit, waves, shading)

    @classmethod
    def _resolve(cls, path) -> str:
        """``path`` relative to the scene file, like Mitsuba's own file properties."""
        mi = cls.mi
        resolver = mi.file_resolver() if hasattr(mi, "file_resolver") else mi.Thread.thread().file_resolver()
        return str(resolver.resolve(str(path)))

    def _configure(self, params: Parameters) -> None:
        ScreenSampler._configure(self, params.screen)
        self.pattern = params.pattern
        self.mask = params.mask
        self.rotations = params.rotations
        self.rotation_set = params.rotation_set
        self.optimized_dimensions = params.optimized_dimensions
        self.shading_set = params.shading_set
        self.wavelength_samples = (params.wavelength_samples if params.wavelength_samples is not None
                                   else variant_wavelengths(self.mi, self.dr))
        self._rside = self.rotation_set.config.side if self.rotation_set is not None else 1
        rows, cols = self.mask.shape
        self._rotation = MaskRotation(self._ops, rotation_table(self.mask.ranks), rows, cols)
        self._on_sample_count()

    def optimized_masks(self):
        """The optimised rotation masks used at the current sample count, or ``None`` when the 2D
        dimensions use the rank mask (``rotations = mask``, ``pattern = net``, or a sample count the
        rotation set has no masks for: then the rank-mask scheme, as documented above)."""
        masks = self._count_masks()
        return masks.with_reversed() if self.uses_reversed() else masks

    def _count_masks(self):
        """The rotation set's masks of the current count as stored (reversed-lattice masks unapplied), or None."""
        if self.rotation_set is None or self.pattern is not Pattern.LATTICE:
            return None
        return self.rotation_set.get(self._spp)

    def uses_reversed(self) -> bool:
        """Whether the dimensions after the film's move the reversed lattice (``shading_set``, and for
        ``auto`` the bound scene's emitters; only where the rotation set has masks for it)."""
        if self.shading_set is ShadingSet.LATTICE:
            return False
        if self.shading_set is ShadingSet.AUTO and self._emitter_images is not False:
            return False
        masks = self._count_masks()
        return masks is not None and masks.reversed is not None

    def _on_bind(self):
        if self.shading_set is ShadingSet.AUTO:
            self._on_sample_count()

    def _on_sample_count(self):
        self._tables.values = self.VALUES(self._ops, self._rotation, self._spp, self.pattern, self.optimized_masks(),
                                          self.optimized_dimensions, self.wavelength_samples)

    def _seed_pixels(self, lx, ly):
        rows, cols = self.mask.shape
        g = self._grid
        self._mx = (lx + (g.origin_x % cols)) % cols
        self._my = (ly + (g.origin_y % rows)) % rows
        m = self._rside
        # pixel coordinates modulo the rotation masks' side: derived from (mx, my) when the rank mask's
        # sides are multiples of it (the default, 128 and 64: no further per-lane state), else kept
        self._derive_r = cols % m == 0 and rows % m == 0
        if not self._derive_r:
            self._rx = (lx + (g.origin_x % m)) & (m - 1)
            self._ry = (ly + (g.origin_y % m)) & (m - 1)

    def _extra_state(self):
        r = (self._mx, self._my) if self._derive_r else (self._mx, self._my, self._rx, self._ry)
        return (self._ostate, *r)

    def _on_pass(self, base, render_seed, rnd):
        self._ostate = hashing.offset_state(base, render_seed, rnd)  # the masks' toroidal offsets

    def offset_state(self, render_seed: int, rnd: int):
        """The offset state (:func:`vcsampler.samplers.hashing.offset_state`) of round ``rnd`` of a
        render with seed ``render_seed``, as a one-element array of the variant."""
        return hashing.offset_state(*self._pass_inputs(render_seed, rnd))

    def _lanes(self) -> Lanes:
        m = self._rside
        rx, ry = ((self._mx & (m - 1), self._my & (m - 1)) if self._derive_r else (self._rx, self._ry))
        return Lanes(self._rkey, self._sample_index(), self._mx, self._my, self._pixkey, rx, ry, self._ostate)

    def _sample_1d(self):
        return self._tables.values.value_1d(self._lanes(), self._next_dim())

    def _sample_2d(self):
        first = self._may_be_first()  # before _next_dim counts this request
        return self._tables.values.value_2d(self._lanes(), self._next_dim(), may_be_film=first)

    def values_2d(self, x, y, index, dimension: int = 0, render_seed: int = 0):
        """What ``next_2d`` returns in 2D dimension ``dimension`` for sample ``index`` of film pixels
        ``(x, y)`` (absolute film coordinates; integer arrays of one shape) in round 0 of a render with
        seed ``render_seed``: ``(x values, y values)`` as float64 numpy arrays.

        Computed from the pixel coordinates, independently of how a wavefront maps lanes to pixels
        (the tests check Mitsuba's lane layout against it).
        """
        ops = self._ops
        x, y, index = np.broadcast_arrays(*(np.asarray(a, dtype=np.int64) for a in (x, y, index)))
        rows, cols = self.mask.shape
        u = lambda a: ops.u32(hashing.u32(a.ravel()))  # noqa: E731
        rkey = ops.u32([hashing.combine_int(self.render_key(render_seed), 0)])
        ostate = self.offset_state(render_seed, 0)
        m = self._rside
        lanes = Lanes(rkey, u(index), u(x % cols), u(y % rows), pixel_key(u(x), u(y)), u(x % m), u(y % m), ostate)
        vx, vy = self._tables.values.value_2d(lanes, ops.u32([dimension]))
        return tuple(np.asarray(ops.to_float(v), dtype=np.float64).reshape(x.shape) for v in (vx, vy))

    def to_string(self):
        opt = self.optimized_masks()
        rot = f"optimized {opt.masks}x{opt.side}^2" if opt is not None else "mask"
        if opt is not None and self.uses_reversed():
            rot += " (reversed lattice)"
        return (ScreenSampler.to_string(self)[:-1] + f", pattern={self.pattern.value!r}, rotations={rot}, "
                f"mask={self.mask.shape[0]}x{self.mask.shape[1]} sigma={self.mask.sigma}"
                + (f", wavelength_samples={self.wavelength_samples}" if self.wavelength_samples > 1 else "") + "]")
