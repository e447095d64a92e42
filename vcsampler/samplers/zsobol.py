"""The ``zsobol`` Mitsuba sampler: Morton-ordered, Owen-scrambled Sobol (Ahmed and Wonka 2020).

.. pluginparameters::

 * - name
   - type
   - default
   - meaning
 * - ``sample_count``
   - int in [1, 2**20]
   - 4
   - samples per pixel, rounded up to a power of two (as in pbrt-v4)
 * - ``seed``
   - int >= 0
   - 0
   - sampler seed, combined with the render seed
 * - ``ordering``
   - ``pbrt``, ``seeded``
   - ``pbrt``
   - the random Z-order: ``pbrt`` as pbrt-v4 (the same for every seed), or ``seeded`` (one per render
     seed and pass, so that renders at different seeds are independent; below)
 * - ``film_width``, ``film_height``, ``film_offset_x``, ``film_offset_y``, ``block_size``
   - int
   - set by ``vcsampler.bind``
   - the film binding (:mod:`vcsampler.samplers.binding`)

Design
------
A port of the algorithm of pbrt-v4's ``ZSobolSampler`` (the default sampler of pbrt-v4; Pharr, Jakob
and Humphreys 2023, Section 8.7.7), written from the paper "Screen-Space Blue-Noise Diffusion of
Monte Carlo Sampling Error via Hierarchical Ordering of Pixels" (Ahmed and Wonka, SIGGRAPH Asia 2020)
and the documented algorithm:

* One Sobol sequence serves the whole image.  Sample ``j`` of pixel ``p`` (``n = 2**l`` samples per
  pixel) has the Morton index ``m = (Morton(p) << l) | j``; pixels close in Z-order get consecutive
  blocks of the sequence, whose points are well stratified together -> blue-noise error on screen.
* ``m`` is read as base-4 digits from the top; each digit is mapped through one of the 24
  permutations of ``{0, 1, 2, 3}``, chosen by a hash of the digits above it and of the dimension
  (a random, hierarchy-preserving shuffle of the Z-order: Ahmed and Wonka's "random ordering").
  With odd ``l`` the lowest digit is a single bit, flipped by a hash bit.
* The resulting sample index picks the Sobol point (dimensions 0 and 1 of the Sobol sequence, i.e.
  van der Corput and Sobol_2), scrambled per dimension by a hash-based Owen scramble (Laine and
  Karras 2011, with Vegdahl's constants, as pbrt-v4's ``FastOwenScrambler``).

Dimensions: a 1D request consumes one dimension, a 2D request two (as pbrt does), and every request
re-derives the shuffled index with its own dimension, so the dimensions are decorrelated.
``sample_count`` is rounded up to a power of two (as in pbrt-v4); the Morton index must fit in 32
bits: ``2 * log2(resolution) + log2(spp) <= 32`` (e.g. 2048^2 pixels with 1024 spp).

Hashes are this package's lowbias32 (:mod:`vcsampler.samplers.hashing`), so the bits differ from
pbrt-v4's, not the distribution.

**Seeds.**  In pbrt-v4 the seed enters only the Owen scrambles: the digit permutations of the Z-order
hash the digits above and the dimension, so every seed gives each pixel the same block of the
sequence, and the hash-based scramble's top output bits depend on a few bits of its seed (the
top one is the input's top bit xor the seed's lowest bit) -- the coarse structure that decides most of
a low-count error takes a few dozen values per dimension.  Two render seeds then often give a pixel
nearly the same points, and their images correlate (``vcsampler check``: seed-duplicates |r| up to
0.73, where independent seeds give 0.01-0.06), which averaging seeds, or an interval computed from
seeds, does not expect.  ``ordering=seeded`` adds the round key (seed property, render seed, pass) to
the digit permutations' hash: each seed its own random Z-order, as random as pbrt's fixed one for a
single render (so the same error distribution per render) and independent across seeds.
"""
from __future__ import annotations

from itertools import permutations

import numpy as np

from ..points.sobol import reverse_bits32, sobol_2
from . import hashing
from .base import PropertyReader, ScreenParameters, ScreenSampler

#: the 24 permutations of (0, 1, 2, 3), flattened: entry 4 p + d is permutation p applied to digit d
DIGIT_PERMUTATIONS = np.array(list(permutations(range(4))), dtype=np.uint32).ravel()

#: pbrt-v4's dimension multiplier in the digit hash (0101... bit pattern)
DIM_MULT = 0x55555555


def round_up_pow2(n: int) -> int:
    return 1 << max(0, int(n - 1).bit_length())


def owen_scramble(v, seed, brev=reverse_bits32):
    """Hash-based Owen scramble of the fixed-point value ``v`` (Laine-Karras style, Vegdahl's constants).

    Works on the bit-reversed value so that each output bit depends only on the bits above it.
    """
    v = brev(v)
    v = v ^ (v * 0x3D20ADEA)
    v = v + seed
    v = v * ((seed >> 16) | 1)
    v = v ^ (v * 0x05526C56)
    v = v ^ (v * 0x53A22864)
    return brev(v)


class ZSobolLayout:
    """Sizes of the Morton index: resolution (power of 2), log2 spp, base-4 digit count."""

    def __init__(self, width: int, height: int, spp: int):
        if spp & (spp - 1):
            raise ValueError(f"zsobol: sample_count must be a power of two here, got {spp}")
        self.res = round_up_pow2(max(width, height))
        self.log2_res = self.res.bit_length() - 1
        self.log2_spp = spp.bit_length() - 1
        self.odd = self.log2_spp & 1
        self.digits = self.log2_res + (self.log2_spp + 1) // 2
        self.nbits = 2 * self.log2_res + self.log2_spp
        if self.nbits > 32:
            raise ValueError(f"zsobol: a {width}x{height} pixel grid at {spp} spp needs a {self.nbits}-bit "
                             f"Morton index; at most 32 bits are supported (2*log2(resolution) + log2(spp) <= 32)")


#: the choices of the property ``ordering``
ORDERINGS = ("pbrt", "seeded")


def shuffled_index(ops, perms, layout: ZSobolLayout, m, dim, okey=0):
    """Ahmed and Wonka's randomly ordered Morton index: each base-4 digit permuted by a hash of the
    digits above it and of the dimension (and of ``okey``: 0 for pbrt-v4's ordering, the round key for
    ``ordering=seeded``); odd ``log2 spp``: the last bit flipped by a hash bit."""
    dmul = (dim * DIM_MULT) ^ okey
    idx = m & 0
    for i in range(layout.digits - 1, layout.odd - 1, -1):
        shift = 2 * i - layout.odd
        digit = (m >> shift) & 3
        higher = (m >> (shift + 2)) if shift + 2 < 32 else (m & 0)
        p = (hashing.mix32(higher ^ dmul) >> 24) % 24
        idx = idx | (ops.gather(perms, p * 4 + digit) << shift)
    if layout.odd:
        idx = idx | ((m & 1) ^ (hashing.mix32((m >> 1) ^ dmul) & 1))
    return idx


def value_1d(ops, perms, layout, rkey, dim, m, okey=0):
    idx = shuffled_index(ops, perms, layout, m, dim, okey)
    seed = hashing.combine(rkey, dim)
    return owen_scramble(ops.brev(idx), seed, ops.brev)


def value_2d(ops, perms, layout, rkey, dim, m, okey=0):
    idx = shuffled_index(ops, perms, layout, m, dim, okey)
    s0 = hashing.combine(rkey, dim)
    s1 = hashing.mix32(s0 ^ hashing.SALT_D)
    x = owen_scramble(ops.brev(idx), s0, ops.brev)
    y = owen_scramble(sobol_2(idx, layout.nbits), s1, ops.brev)
    return x, y


class ZSobolSampler(ScreenSampler):
    """Mitsuba sampler ``zsobol``: parameters and design in :mod:`vcsampler.samplers.zsobol`."""

    PLUGIN = "zsobol"

    @classmethod
    def read_parameters(cls, props: PropertyReader) -> tuple:
        ordering = props.get("ordering", ORDERINGS[0])
        if ordering not in ORDERINGS:
            raise ValueError(f"zsobol: property 'ordering' must be one of {', '.join(map(repr, ORDERINGS))}, "
                             f"got {ordering!r}")
        return ScreenParameters.read(props), ordering

    def _configure(self, params: tuple) -> None:
        params, self.ordering = params
        ScreenSampler._configure(self, params)
        mi = self.mi
        self._tables.perms = self._ops.table(DIGIT_PERMUTATIONS)
        rounded = round_up_pow2(self._spp)
        if rounded != self._spp:
            mi.Log(mi.LogLevel.Warn, f"zsobol: sample_count {self._spp} rounded up to {rounded} "
                                     f"(a power of two is needed)")
            self._spp = rounded
            mi.Sampler.set_sample_count(self, rounded)

    def set_sample_count(self, spp):
        ScreenSampler.set_sample_count(self, round_up_pow2(spp) if isinstance(spp, int) and spp > 0 else spp)

    def _seed_pixels(self, lx, ly):
        g = self._grid
        # pixel coordinates made non-negative (sample_border puts the first column at -border)
        bx, by = g.origin_x - min(0, g.origin_x), g.origin_y - min(0, g.origin_y)
        self._layout = ZSobolLayout(g.width + bx, g.height + by, self._spp)
        self._morton = hashing.morton2(lx + bx, ly + by)

    def _extra_state(self):
        return (self._morton,)

    def _global_index(self):
        return (self._morton << self._layout.log2_spp) | self._sample_index()

    def _okey(self):
        return self._rkey if self.ordering == "seeded" else 0

    def _sample_1d(self):
        d = self._dim
        self._dim = d + 1
        return value_1d(self._ops, self._tables.perms, self._layout, self._rkey, d, self._global_index(),
                        self._okey())

    def _sample_2d(self):
        d = self._dim
        self._dim = d + 2
        return value_2d(self._ops, self._tables.perms, self._layout, self._rkey, d, self._global_index(),
                        self._okey())
