"""32-bit integer arithmetic for the samplers, written once for numpy and Dr.Jit: hashes, Morton codes.

Every function here (but the ``*_int`` ones, for keys computed once in Python) uses only ``^``,
``&``, ``|``, ``>>``, ``<<``, ``+`` and ``*`` on unsigned 32-bit integers, which wrap modulo 2**32
both for Dr.Jit ``UInt32`` arrays and for numpy ``uint32`` arrays, so the same code runs inside a
Mitsuba kernel, in the scalar variants (1-element numpy arrays) and in numpy tests.

:func:`mix32` is Chris Wellons' ``lowbias32`` finaliser (two xor-shift-multiply rounds found by his
"hash prospector"; bias 0.17 against 0.21 for MurmurHash3's ``fmix32``).  It is a bijection of the
32-bit integers with full avalanche, so consecutive inputs (dimension 0, 1, 2, ... or pass 0, 1, ...)
give unrelated outputs -- unlike TEA with 4 rounds, whose outputs for consecutive indices stay
correlated (Zafar et al. 2010 need 8+ rounds for good quality).
"""
from __future__ import annotations

import numpy as np

#: odd constants (golden ratio and two large primes' low bits) used to separate hash inputs
GOLDEN = 0x9E3779B9
SALT_A = 0x85EBCA6B
SALT_B = 0xC2B2AE35
SALT_C = 0x27D4EB2F
SALT_D = 0x165667B1
SALT_E = 0xD3A2646C
SALT_F = 0xFD7046C5

U32_MASK = 0xFFFFFFFF


def mix32(x):
    """Wellons' lowbias32: ``x ^= x>>16; x *= 0x7feb352d; x ^= x>>15; x *= 0x846ca68b; x ^= x>>16``."""
    x = x ^ (x >> 16)
    x = x * 0x7FEB352D
    x = x ^ (x >> 15)
    x = x * 0x846CA68B
    x = x ^ (x >> 16)
    return x


def combine(h, v):
    """Hash of the pair ``(h, v)``: ``mix32(h ^ mix32(v + GOLDEN))`` (order matters)."""
    return mix32(h ^ mix32(v + GOLDEN))


def to_unit_float(h, float_type):
    """The top 24 bits of ``h`` as a float in ``[0, 1 - 2**-24]`` (exactly representable in float32)."""
    return float_type(h >> 8) * (1.0 / 16777216.0)


# ---- toroidal offsets of the masks: distinct for nearby seeds --------------------------------------

#: odd multipliers of the render seed and of the round in the offset counter (:func:`offset_state`):
#: chosen so that no change of the three inputs by at most 8 each leaves the counter's low 10, 12, 14
#: or 16 bits unchanged
OFFSET_MUL_SEED = 0xF829
OFFSET_MUL_ROUND = 0x1639


def offset_state(base, render_seed, rnd):
    """The *offset counter* of a pass, ``t = (base + render_seed * OFFSET_MUL_SEED + rnd *
    OFFSET_MUL_ROUND) mod 2**32``.

    ``base``: the ``seed`` property, ``render_seed``: the seed of the render, ``rnd``: the round (all
    unsigned 32-bit).  ``t`` is a bijection of each input modulo ``2**b`` for every ``b`` (the
    multipliers are odd), so ``2**b`` consecutive values of any one input give counters distinct modulo
    ``2**b``, and :func:`offset_index` maps those to distinct offsets of a mask of ``2**b`` cells.  Such
    a mask has only ``2**b`` offsets: counters equal modulo ``2**b`` (say seeds ``2**b`` apart, 4096
    for the 64 x 64 rotation masks) share the offset in every dimension -- of more than ``2**b`` seeds
    some must share it; random offsets would give twice as many coinciding pairs.  A uniformly random
    ``seed`` property makes ``t`` uniform, and every offset exactly uniform.
    """
    return base + render_seed * OFFSET_MUL_SEED + rnd * OFFSET_MUL_ROUND


def offset_key(dim):
    """The offset key of dimension ``dim``: a hash of the dimension alone (the counter carries the
    seeds and the round)."""
    return mix32((dim + 1) * GOLDEN)


def offset_index(state, key, bits: int):
    """The toroidal offset, a cell index in ``[0, 2**bits)``, of a mask with ``2**bits`` cells
    (``bits <= 32``), for the offset counter ``state`` (:func:`offset_state`) and the key ``key``.

    A bijection of ``state mod 2**bits`` for every ``key``: three rounds of ``x *= odd; x ^= x >> s``
    modulo ``2**bits``, with other bits of the key xored in before the first two -- each step a
    bijection of ``Z / 2**bits``.  So two passes whose counters differ modulo ``2**bits`` put the mask
    under different offsets, and a counter uniform modulo ``2**bits`` gives an exactly uniform offset.
    The key bits between the rounds make the offsets of two dimensions (two keys) unrelated over the
    counters: the relative 2D offset of two 64 x 64 masks takes no value for more than 18 of the 4096
    counters over 1000 random key pairs, as independent random offsets would (one xor before a fixed
    permutation left it constant on up to 3904 of them for some key pairs).
    """
    m = (1 << bits) - 1
    x = (state ^ key) & m
    x = (x * 0x2C1B3C6D) & m
    x = x ^ (x >> max(1, (bits + 1) // 2))
    x = (x ^ (key >> 11)) & m
    x = (x * 0x297A2D39) & m
    x = x ^ (x >> max(1, bits // 3))
    x = (x ^ (key >> 21)) & m
    x = (x * 0x9E3779B1) & m
    return x ^ (x >> max(1, (bits + 1) // 2))


# ---- pure-Python int versions (for keys computed once per render in Python) --------------------

def mix32_int(x: int) -> int:
    x &= U32_MASK
    x ^= x >> 16
    x = (x * 0x7FEB352D) & U32_MASK
    x ^= x >> 15
    x = (x * 0x846CA68B) & U32_MASK
    x ^= x >> 16
    return x


def combine_int(h: int, v: int) -> int:
    return mix32_int((h & U32_MASK) ^ mix32_int((v + GOLDEN) & U32_MASK))


def u32(x) -> np.ndarray:
    """A numpy ``uint32`` array from ints (negative ints wrap modulo 2**32)."""
    return (np.asarray(x, dtype=np.int64) & U32_MASK).astype(np.uint32)


def permute_pow2(i, n: int, p):
    """A pseudo-random permutation of ``0..n-1`` for ``n`` a power of two, keyed by ``p``.

    The hash of Kensler's ``permute`` ("Correlated Multi-Jittered Sampling", Pixar technical memo
    13-01, 2013): xor-shifts restricted to the low ``log2 n`` bits and odd multiplications are
    bijections of ``Z / n``, so no cycle walking is needed when ``n`` is a power of two.
    """
    w = n - 1
    i = i ^ p
    i = i * 0xE170893D
    i = i ^ (p >> 16)
    i = i ^ ((i & w) >> 4)
    i = i ^ (p >> 8)
    i = i * 0x0929EB3F
    i = i ^ (p >> 23)
    i = i ^ ((i & w) >> 1)
    i = i * (1 | (p >> 27))
    i = i * 0x6935FA69
    i = i ^ ((i & w) >> 11)
    i = i * 0x74DCB303
    i = i ^ ((i & w) >> 2)
    i = i * 0x9E501CC3
    i = i ^ ((i & w) >> 2)
    i = i * 0xC860A3DF
    i = i & w
    i = i ^ (i >> 5)
    return (i + p) & w


# ---- Morton (Z-order) codes -----------------------------------------------------------------------

def part1by1(x):
    """Spread the low 16 bits of ``x`` to the even bit positions."""
    x = x & 0x0000FFFF
    x = (x | (x << 8)) & 0x00FF00FF
    x = (x | (x << 4)) & 0x0F0F0F0F
    x = (x | (x << 2)) & 0x33333333
    x = (x | (x << 1)) & 0x55555555
    return x


def compact1by1(x):
    """Gather the even bits of ``x`` into its low 16 bits (the inverse of :func:`part1by1`)."""
    x = x & 0x55555555
    x = (x | (x >> 1)) & 0x33333333
    x = (x | (x >> 2)) & 0x0F0F0F0F
    x = (x | (x >> 4)) & 0x00FF00FF
    x = (x | (x >> 8)) & 0x0000FFFF
    return x


def morton2(x, y):
    """Morton (Z-order) code of ``(x, y)``: x in the even bits, y in the odd bits (16 bits each)."""
    return part1by1(x) | (part1by1(y) << 1)


def morton_decode2(m):
    """``(x, y)`` of the Morton code ``m`` (the inverse of :func:`morton2`)."""
    return compact1by1(m), compact1by1(m >> 1)
