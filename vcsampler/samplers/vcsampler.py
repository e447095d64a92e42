"""The ``vcsampler`` Mitsuba sampler: stratified per-pixel sets, rotated by a tiled void-and-cluster mask.

Design
------
Let the mask have ``M x N`` cells with ranks ``r[y, x]`` in ``0..MN-1`` (Ulichney 1993; the paper's
stochastic dither array, Section 3.3) and let ``n`` be the samples per pixel.  Every dimension ``d``
(one per ``next_1d`` / ``next_2d`` call) of pixel ``(x, y)`` gets a mask value

    u_d(x, y) = (r[(y + oy) mod M, (x + ox) mod N] + jitter) / (MN)

read from the tiled mask under a toroidal shift ``(ox, oy)`` hashed from (seed, dimension, round) --
a different shift for every dimension and for both coordinates of a 2D dimension, so dimensions are
decorrelated while each is the mask itself: blue noise across the screen (Georgiev and Fajardo 2016,
"dithered sampling").  The ``jitter`` (the hash bits the shift did not use, for power-of-two masks)
spreads a rank over its level ``[r, r+1) / MN``: for a uniformly random shift ``u`` is exactly uniform
on ``[0, 1)``.  Sample ``j`` of the pixel is then a Cranley-Patterson rotation (Cranley and Patterson
1976) of a per-pixel stratified base set by ``u``:

* 1D dimensions -- ``(k' + u) / n`` with ``k' = (perm_d(j) + c_d) mod n``: the rotation ``u / n`` stays
  inside the stratum, so the pixel's ``n`` samples are exactly one per stratum ``[i/n, (i+1)/n)``, and
  the pixel's error is a smooth, 1-periodic function of ``u`` (shifting by ``1/n`` maps the lattice
  onto itself): blue-noise error at every sample count, not only at 1 spp (a full rotation
  ``k/n + u`` would make the error ``1/n``-periodic in ``u`` and fold the mask's spectrum).
* 2D dimensions -- the ``pattern`` property:

  - ``lattice`` (default): the Korobov rank-1 lattice ``(k/n, {k g/n})`` with the best minimum distance
    (``g`` coprime to ``n``, so both projections are stratified like the 1D case), shifted by
    ``(u_x B1 + u_y B2) / n`` with ``B1, B2`` its reduced basis: a shift within one lattice cell, so
    again a smooth, 1-periodic error in ``(u_x, u_y)`` and blue noise at every sample count;
  - ``net`` (``n = 2**m`` only): the (0,m,2)-net of the first ``n`` Sobol points (van der Corput,
    Sobol_2), its strata digitally shifted (xor) by a hash of (dimension, pixel), with
    ``(u_x, u_y) / n`` as the offset inside the finest stratum: the net property is kept exactly in
    every pixel and each sample is uniform.  The error is the net's own (white) integration error
    plus a part smooth in ``u`` (blue).  (A digital shift shared by all pixels kept the error bluer on
    smooth integrands, but gave every pixel the same net error: a screen-wide offset per render,
    3.9e-2 RMS at 4 spp on the test integrand.)  On the harness's scenes ``net`` has the lowest blurred
    MSE at 4-16 spp; ``lattice`` the lowest MSE overall, hence the default;
  - ``sobol``: the same first ``n`` points of the (0,2)-sequence (for any ``n``), rotated by
    ``(u_x, u_y)`` over the whole torus;
  - ``mask``: the cells of ranks ``0..n-1`` of the mask (Eq. 5 with ``T = n``) -- the paper's
    progressive Poisson-disk-like point set from the stacking property (Section 3.2) -- rotated by
    ``(u_x, u_y)``;
  - ``bestcandidate``: a progressive Mitchell best-candidate set (Mitchell 1991), rotated likewise.

  The last three are blue noise at 1 spp only (measured: the full rotation folds the spectrum).
* ``perm_d`` -- a pseudo-random permutation of ``0..n-1`` per dimension and round (Kensler 2013;
  its hash directly for power-of-two ``n``, ``mi.permute_kensler`` otherwise), so that the pairing of
  the strata of different dimensions is random (padding, Kollig and Keller 2002); ``c_d`` -- a
  uniform cyclic offset (own hash), which makes each sample's stratum uniform and independent across
  dimensions whatever the permutation: every sample is exactly uniform, every estimate unbiased.

Everything is 32-bit fixed point: base points and rotations are ``uint32`` fractions of ``2**32``,
the rotation is a wrapping add (``u / n``: a shift right by ``log2 n``), and the result's top 24 bits
become the float32 sample.  Hashes are Wellons' lowbias32 (:mod:`vcsampler.samplers.hashing`), not TEA
with 4 rounds.

Properties
----------
``sample_count`` (int, 4), ``seed`` (int, 0), ``mask`` (path of a ``.npy``/``.exr`` mask from
``vcsampler mask``) or ``mask_size`` (int, 128), ``sigma`` (float, 1.5) and ``mask_seed`` (int, 0) for
a generated (cached) mask, ``pattern`` (``lattice`` | ``net`` | ``sobol`` | ``mask`` | ``bestcandidate``), and the binding
``film_width``/``film_height``/``film_offset_x``/``film_offset_y``/``block_size``
(:mod:`vcsampler.samplers.binding`).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import hashing, patterns
from .base import per_variant, screen_sampler_class

PATTERNS = ("lattice", "net", "sobol", "mask", "bestcandidate")
DEFAULT_PATTERN = "lattice"
DEFAULT_MASK_SIZE = 128
#: seed of the best-candidate base set of pattern "bestcandidate"
BC_PATTERN_SEED = 0


# ---- tables (numpy) ---------------------------------------------------------------------------

def rotation_table(ranks: np.ndarray) -> np.ndarray:
    """``floor(rank * 2**32 / (M N))`` per cell, row-major: the start of each rank's level in fixed point."""
    r = np.asarray(ranks, dtype=np.uint64).ravel()
    return ((r << np.uint64(32)) // np.uint64(r.size)).astype(np.uint32)


def base_2d(pattern: str, n: int, ranks: np.ndarray) -> np.ndarray:
    """``(n, 2)`` uint32 base set of a 2D dimension for ``pattern``."""
    if pattern == "lattice":
        return patterns.rank1_lattice(n)[0]
    if pattern in ("sobol", "net"):
        if pattern == "net" and n & (n - 1):
            raise ValueError(f"vcsampler: pattern 'net' needs a power-of-two sample_count, got {n} "
                             f"(use pattern 'lattice' or 'sobol')")
        return patterns.sobol_02(n)
    if pattern == "mask":
        return patterns.mask_positions(ranks, n)
    if pattern == "bestcandidate":
        return patterns.best_candidate_sets(n, 1, BC_PATTERN_SEED)[0]
    raise ValueError(f"pattern must be one of {', '.join(PATTERNS)}; got {pattern!r}")


def check_pattern(pattern) -> str:
    if pattern not in PATTERNS:
        raise ValueError(f"vcsampler: property 'pattern' must be one of {', '.join(repr(p) for p in PATTERNS)}, "
                         f"got {pattern!r}")
    return pattern


@lru_cache(maxsize=8)
def _generated_mask(size: int, sigma: float, seed: int):
    from ..mask import cached_mask
    return cached_mask(size, sigma, seed)


def resolve_mask(path=None, size=DEFAULT_MASK_SIZE, sigma=1.5, seed=0):
    """The :class:`~vcsampler.mask.RankMask` from a file, or generated (disk-cached) from its parameters."""
    from ..mask import check_seed, check_sigma, load_mask
    if path:
        return load_mask(path)
    if isinstance(size, bool) or not isinstance(size, int) or not 2 <= size <= 4096:
        raise ValueError(f"vcsampler: property 'mask_size' must be an integer in [2, 4096], got {size!r}")
    return _generated_mask(size, check_sigma(sigma), check_seed(seed))


# ---- the arithmetic (numpy or Dr.Jit through `ops`) -----------------------------------------------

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
        self.split_bits = pow2(rows) and pow2(cols) and rows <= 65536 and cols <= 65536

    def _wrap(self, v, n):
        return self.ops.select(v >= n, v - n, v)

    def _mod(self, h, n):
        return h & (n - 1) if n & (n - 1) == 0 else h % n

    def _shifts(self, key, salt):
        """Toroidal shift ``(ox, oy)``, uniform on the cells: from the low and high 16 bits of one
        hash for power-of-two sides up to 65536 (exactly uniform), else from two hashes."""
        h1 = hashing.mix32(key ^ salt)
        if self.split_bits:
            return h1, h1 & (self.cols - 1), (h1 >> 16) & (self.rows - 1)
        h2 = hashing.mix32(h1 ^ hashing.SALT_F)
        return h2, self._mod(h1, self.cols), self._mod(h2, self.rows)

    def __call__(self, key, salt, mx, my, pixkey):
        """Rotation for dimension key ``key`` and coordinate ``salt``; ``mx, my``: pixel mod (cols, rows)."""
        h, ox, oy = self._shifts(key, salt)
        sx = self._wrap(mx + ox, self.cols)
        sy = self._wrap(my + oy, self.rows)
        start = self.ops.gather(self.table, sy * self.cols + sx)
        return start + self._jitter(h, pixkey)

    def _jitter(self, h, pixkey):
        """Offset inside the rank's level ``[0, 2**32 / (M N))``, uniform and independent of the shift.

        Power-of-two sides: the ``32 - log2(M N)`` bits of the shift hash that the shift did not use
        (bits ``a..15`` and ``16 + b..31`` for ``N = 2**a``, ``M = 2**b``) -- exactly uniform.
        Otherwise: a further hash of (shift hash, pixel), divided down to the level width.
        """
        if self.split_bits:
            a, b = self.cols.bit_length() - 1, self.rows.bit_length() - 1
            low = (h >> a) & ((1 << (16 - a)) - 1)
            return low | ((h >> (16 + b)) << (16 - a)) if b < 16 else low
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


def value_1d(ops, rotation: MaskRotation, lattice, n: int, rkey, dim, j, mx, my, pixkey):
    """Fixed-point value of sample ``j`` in 1D dimension ``dim``: ``(k' + u) / n`` (``lattice``: ops
    table of ``k / n``).  The rotation ``u / n`` stays inside the stratum, so the pixel's error is a
    smooth 1-periodic function of the mask value ``u`` -- blue noise at any sample count."""
    key = dimension_key(rkey, dim)
    u = rotation(key, hashing.SALT_A, mx, my, pixkey)
    if n == 1:
        return u
    return ops.gather(lattice, _stratum_index(ops, hashing.combine(key, pixkey), j, n)) + _scale_down(u, n)


def value_2d(ops, rotation: MaskRotation, base, n: int, rkey, dim, j, mx, my, pixkey, basis=None):
    """Fixed-point ``(x, y)`` of sample ``j`` in 2D dimension ``dim`` (``base``: ops table, interleaved x, y).

    ``basis`` (pattern ``lattice``): integer reduced basis ``B1, B2`` of the rank-1 lattice; the
    rotation is ``(u_x B1 + u_y B2) / n``, a shift within one lattice cell (1-periodic in the mask
    values, as in 1D).  Otherwise the rotation is ``(u_x, u_y)`` over the whole torus.
    """
    key = dimension_key(rkey, dim)
    ux = rotation(key, hashing.SALT_A, mx, my, pixkey)
    uy = rotation(key, hashing.SALT_B, mx, my, pixkey)
    if n == 1:
        return base[0] + ux, base[1] + uy
    if basis == "net":
        # (0,m,2)-net, n = 2**m: strata digitally shifted by r (uniform, per dimension and pixel), the mask
        # value as the offset inside the finest stratum -- every point stays in its elementary intervals
        m = n.bit_length() - 1
        k = ops.permute(j, n, hashing.mix32(hashing.combine(key, pixkey) ^ hashing.SALT_C))
        r = hashing.mix32(hashing.combine(key, pixkey) ^ hashing.SALT_D)
        rx = (r & (n - 1)) << (32 - m)
        ry = (hashing.mix32(r ^ hashing.SALT_E) & (n - 1)) << (32 - m)
        return ((ops.gather(base, 2 * k) ^ rx) + (ux >> m),
                (ops.gather(base, 2 * k + 1) ^ ry) + (uy >> m))
    if basis is None:
        k = ops.permute(j, n, hashing.mix32(hashing.combine(key, pixkey) ^ hashing.SALT_C))
        return ops.gather(base, 2 * k) + ux, ops.gather(base, 2 * k + 1) + uy
    k = _stratum_index(ops, hashing.combine(key, pixkey), j, n)
    (b1x, b1y), (b2x, b2y) = ((c & hashing.U32_MASK for c in b) for b in basis)
    sx, sy = _scale_down(ux, n), _scale_down(uy, n)
    return (ops.gather(base, 2 * k) + (sx * b1x + sy * b2x),
            ops.gather(base, 2 * k + 1) + (sx * b1y + sy * b2y))


# ---- the plugin ------------------------------------------------------------------------------------

@per_variant("vcsampler")
def vcsampler_class(mi, dr):
    Base = screen_sampler_class(mi, dr)

    class VCSampler(Base):
        """Mitsuba sampler ``vcsampler`` (see the module docstring)."""
        PLUGIN = "vcsampler"

        def _configure(self, props):
            self.pattern = check_pattern(props.get("pattern", DEFAULT_PATTERN) if "pattern" in props
                                         else DEFAULT_PATTERN)
            path = props.get("mask") if "mask" in props else None
            if path:  # relative to the scene file, like Mitsuba's own file properties
                resolver = mi.file_resolver() if hasattr(mi, "file_resolver") else mi.Thread.thread().file_resolver()
                path = str(resolver.resolve(str(path)))
            size = props.get("mask_size") if "mask_size" in props else DEFAULT_MASK_SIZE
            if isinstance(size, float) and size.is_integer():
                size = int(size)
            sigma = props.get("sigma") if "sigma" in props else 1.5
            mseed = props.get("mask_seed") if "mask_seed" in props else 0
            self.mask = resolve_mask(path, size, sigma, mseed)
            rows, cols = self.mask.shape
            self._rotation = MaskRotation(self._ops, rotation_table(self.mask.ranks), rows, cols)
            self._on_sample_count()

        def _on_sample_count(self):
            n = self._spp
            ops = self._ops
            self._tables.lattice = ops.table(patterns.lattice_1d(n))
            b = base_2d(self.pattern, n, self.mask.ranks)
            self._tables.base = ops.table(b) if n > 1 else (int(b[0, 0]), int(b[0, 1]))
            self._tables.basis = (patterns.rank1_lattice(n)[1] if self.pattern == "lattice"
                                  else "net" if self.pattern == "net" else None)

        @property
        def _base(self):
            return self._tables.base

        @property
        def _basis(self):
            return self._tables.basis

        def _seed_pixels(self, lx, ly):
            rows, cols = self.mask.shape
            g = self._grid
            self._mx = (lx + (g.origin_x % cols)) % cols
            self._my = (ly + (g.origin_y % rows)) % rows

        def _extra_state(self):
            return (self._mx, self._my)

        def _sample_1d(self):
            d = self._next_dim()
            return value_1d(self._ops, self._rotation, self._tables.lattice, self._spp, self._rkey, d,
                            self._sample_index(), self._mx, self._my, self._pixkey)

        def _sample_2d(self):
            d = self._next_dim()
            return value_2d(self._ops, self._rotation, self._tables.base, self._spp, self._rkey, d,
                            self._sample_index(), self._mx, self._my, self._pixkey, self._tables.basis)

        def to_string(self):
            return (Base.to_string(self)[:-1] + f", pattern={self.pattern!r}, mask={self.mask.shape[0]}x"
                    f"{self.mask.shape[1]} sigma={self.mask.sigma}]")

    return VCSampler
