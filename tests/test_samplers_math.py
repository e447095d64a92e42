"""Numpy-only parts of the sampler plugins: hashing, base point sets, film binding, ZSobol indexing."""
from __future__ import annotations

import math

import numpy as np
import pytest

from vcsampler.points.sobol import reverse_bits32, sobol_02, sobol_2
from vcsampler.samplers import binding, hashing, patterns, zsobol
from vcsampler.samplers.base import NumpyOps


def test_mix32_is_a_bijection_with_avalanche():
    x = np.arange(1 << 16, dtype=np.uint32)
    h = hashing.mix32(x)
    assert len(np.unique(h)) == x.size
    assert hashing.mix32_int(12345) == int(hashing.mix32(np.array([12345], np.uint32))[0])
    # flipping one input bit flips each output bit with probability ~1/2 (consecutive inputs unrelated)
    flips = np.unpackbits((h ^ hashing.mix32(x ^ np.uint32(1))).view(np.uint8)).mean()
    assert 0.45 < flips < 0.55
    assert hashing.combine_int(3, 4) == int(hashing.combine(np.array([3], np.uint32), np.array([4], np.uint32))[0])


@pytest.mark.parametrize("n", [1, 2, 4, 16, 256])
def test_permute_pow2_is_a_permutation(n):
    for p in (0, 1, 0xDEADBEEF, 12345):
        v = hashing.permute_pow2(np.arange(n, dtype=np.uint32), n, np.uint32(p))
        assert sorted(v.tolist()) == list(range(n))


def test_base_sets():
    assert np.array_equal(patterns.lattice_1d(4), np.array([0, 1 << 30, 2 << 30, 3 << 30], np.uint32))
    pts = sobol_02(64).astype(np.float64) / 2 ** 32
    for a in range(7):  # (0,6,2)-net: every elementary box of area 1/64 holds one point
        bx, by = 2 ** a, 2 ** (6 - a)
        cells = np.floor(pts[:, 0] * bx) * by + np.floor(pts[:, 1] * by)
        assert len(np.unique(cells)) == 64
    # the first points of the (0,2)-sequence (van der Corput, Sobol' dimension 2)
    assert np.array_equal(pts[:8] * 8, [[0, 0], [4, 4], [2, 6], [6, 2], [1, 5], [5, 1], [3, 3], [7, 7]])
    k = np.arange(64, dtype=np.uint32)
    assert np.array_equal(sobol_2(k, 6), sobol_2(k)) and np.array_equal(reverse_bits32(reverse_bits32(k)), k)
    with pytest.raises(ValueError, match="n"):
        sobol_02(0)


def test_rotation_offset_is_a_bijection_of_the_counter():
    """For a power-of-two mask the rotation's level at a pixel is a bijection of the offset counter
    modulo the cell count (offset_index is a keyed bijection, the mask a permutation): over 2^16
    consecutive counters (from two starts) every level is hit exactly 2^16 / (M N) times, for every
    dimension key; the jitter is the key's hash shifted down (a bijection of the key)."""
    from vcsampler.samplers.vcsampler import MaskRotation, rotation_table
    ranks = np.random.default_rng(1).permutation(16).reshape(4, 4).astype(np.uint32)
    rot = MaskRotation(NumpyOps(), rotation_table(ranks), 4, 4)
    t = np.arange(1 << 16, dtype=np.uint32)
    zero = np.uint32(0)
    okey = hashing.offset_key(np.full(1, 3, dtype=np.uint32))
    for start in (0, 0x9E3779B9):
        state = t + np.uint32(start)
        for key in (np.array([7], dtype=np.uint32), np.array([0xDEADBEEF], dtype=np.uint32)):
            u = rot(key, okey, np.uint32(hashing.SALT_A), zero, zero, zero, state)
            assert np.array_equal(np.bincount((u >> 28).astype(np.int64), minlength=16), np.full(16, 4096))
            assert len(np.unique(u & np.uint32((1 << 28) - 1))) == 1  # jitter: from the key alone
    keys = np.arange(1 << 16, dtype=np.uint32)
    u = rot(keys, okey, np.uint32(hashing.SALT_A), zero, zero, zero, state[:1])
    assert np.array_equal(u & np.uint32((1 << 28) - 1), hashing.mix32(keys ^ np.uint32(hashing.SALT_A)) >> 4)


def test_offset_index_is_a_bijection_and_nearby_seeds_get_distinct_offsets():
    """offset_index is a bijection of the counter modulo 2**bits for any key (bits 1..20); the counter
    is a bijection of each of (seed property, render seed, round) modulo every 2**b, so 4096
    consecutive values of any one input -- also across a multiple of 65536 -- put a 64^2 mask under
    4096 distinct offsets, and 2^18 consecutive seed properties put a 512^2 mask under every offset
    once (hashed offsets collided for 1 pair in 4096: seed properties 10 and 13 did)."""
    rng = np.random.default_rng(5)
    for bits in range(1, 21):
        t = np.arange(1 << bits, dtype=np.uint32) + np.uint32(0xC0FFEE)
        for key in rng.integers(0, 2 ** 32, (3, 1), dtype=np.uint64).astype(np.uint32):
            idx = hashing.offset_index(t, key, bits)
            assert idx.max() < (1 << bits) and len(np.unique(idx)) == len(t), bits
    zero, one = np.zeros(1, dtype=np.uint32), np.ones(1, dtype=np.uint32)
    key = hashing.offset_key(zero)
    for s in (np.arange(4096, dtype=np.uint32), np.arange(65536 - 2048, 65536 + 2048, dtype=np.uint32)):
        for state in (hashing.offset_state(s, zero, zero), hashing.offset_state(one, s, zero),
                      hashing.offset_state(one, 4 * one, s)):
            assert len(np.unique(hashing.offset_index(state, key, 12))) == 4096
    big = hashing.offset_index(hashing.offset_state(np.arange(1 << 18, dtype=np.uint32), 5 * one, zero), key, 18)
    assert np.array_equal(np.bincount(big.astype(np.int64), minlength=1 << 18), np.ones(1 << 18))
    # and offsets of the same pass differ between dimensions (their keys do)
    st = hashing.offset_state(np.full(64, 10, dtype=np.uint32), zero, zero)
    offs = hashing.offset_index(st, hashing.offset_key(np.arange(64, dtype=np.uint32)), 12)
    assert len(np.unique(offs)) > 60


def test_offsets_of_two_dimensions_are_unrelated_over_the_counters():
    """The relative toroidal offset of two dimensions' 64 x 64 masks, over the 4096 counters of a block,
    is spread like that of independent random offsets: over 300 random key pairs no value is taken by
    more than 40 counters (independent offsets: about 6-18, the maximum of 4096 draws into 4096 cells;
    a single key xor before a fixed permutation reached 3904 for some pairs)."""
    rng = np.random.default_rng(11)
    t = np.arange(4096, dtype=np.uint32)
    worst = 0
    for k1, k2 in rng.integers(0, 2 ** 32, (300, 2), dtype=np.uint64).astype(np.uint32):
        a = hashing.offset_index(t, np.full(1, k1, dtype=np.uint32), 12).astype(np.int64)
        b = hashing.offset_index(t, np.full(1, k2, dtype=np.uint32), 12).astype(np.int64)
        rel = ((b & 63) - (a & 63)) % 64 + 64 * (((b >> 6) - (a >> 6)) % 64)
        worst = max(worst, int(np.bincount(rel).max()))
    assert worst <= 40, worst


def test_binding_helpers():
    assert binding.auto_block_size(12, 10, 3) == 8 and binding.auto_block_size(70, 33, 3) == 32
    assert binding.spiral_blocks(3, 3, 1)[:5] == ((1, 1), (2, 1), (2, 2), (1, 2), (0, 2))
    assert hashing.morton_decode2(0b1101) == (3, 2)
    g = binding.FilmGrid(4, 3)
    assert binding.lane_layout(g, 48, 8) == 4
    with pytest.raises(binding.UnboundSamplerError, match="binding is wrong"):
        binding.lane_layout(g, 50, 8)
    with pytest.raises(binding.UnboundSamplerError, match="does not divide"):
        binding.lane_layout(g, 36, 8)
    with pytest.raises(ValueError, match="width"):
        binding.FilmGrid(0, 3)
    # 2x2 grid, one 2x2 block: exact, seed value 4 S + morton
    assert binding.decode_scalar_seed(1, binding.FilmGrid(2, 2), 2) == (1, 0, 0)
    assert binding.decode_scalar_seed(4 * 7 + 2, binding.FilmGrid(2, 2), 2) == (0, 1, 7)
    # 3x2 grid, 2x2 blocks cover 8 > 6 pixels: render seed 0 assumed
    assert binding.decode_scalar_seed(3, binding.FilmGrid(1, 2), 2) is None  # past the partial block
    assert binding.decode_scalar_seed(0, binding.FilmGrid(3, 2), 2) == (2, 0, 0)  # spiral starts mid
    assert binding.decode_scalar_seed(4, binding.FilmGrid(3, 2), 2) == (0, 0, 0)
    with pytest.raises(binding.UnboundSamplerError, match="render seed 0"):
        binding.decode_scalar_seed(8, binding.FilmGrid(3, 2), 2)


def test_zsobol_index_helpers():
    x = np.arange(256, dtype=np.uint32)
    assert int(reverse_bits32(np.array([1], np.uint32))[0]) == 1 << 31
    m = hashing.morton2(np.array([3], np.uint32), np.array([2], np.uint32))
    assert int(m[0]) == 0b1101 and hashing.morton_decode2(int(m[0])) == (3, 2)
    mx, my = hashing.morton_decode2(hashing.morton2(x, x[::-1]))
    assert np.array_equal(mx, x) and np.array_equal(my, x[::-1])
    # the digit shuffle permutes each aligned block of 4**k indices onto an aligned block
    lay = zsobol.ZSobolLayout(4, 4, 16)
    perms = NumpyOps().table(zsobol.DIGIT_PERMUTATIONS)
    idx = zsobol.shuffled_index(NumpyOps(), perms, lay, np.arange(256, dtype=np.uint32), np.uint32(3))
    assert sorted(idx.tolist()) == list(range(256))
    assert all(len(set((idx[16 * p:16 * p + 16] >> 4).tolist())) == 1 for p in range(16))
    lay_odd = zsobol.ZSobolLayout(2, 2, 8)
    idx = zsobol.shuffled_index(NumpyOps(), perms, lay_odd, np.arange(32, dtype=np.uint32), np.uint32(0))
    assert sorted(idx.tolist()) == list(range(32))
    v = zsobol.owen_scramble(np.arange(1024, dtype=np.uint32) << 22, np.uint32(77))
    assert len(np.unique(v >> 22)) == 1024  # a scramble of a stratified set stays stratified


def test_computed_lattice_points_equal_the_tables():
    """The plugin computes ``floor(k 2^32 / n)`` and the lattice's points instead of gathering them: the same
    values for every count it computes them for, and only sets that are that lattice are recognised."""
    from vcsampler.samplers.vcsampler import _lattice_generator, fixed_fraction
    for n in list(range(1, 300)) + [4097, 65535]:
        k = np.arange(n, dtype=np.uint32)
        assert np.array_equal(fixed_fraction(k, n), patterns.lattice_1d(n)), n
    for n in (2, 3, 6, 12, 16, 100, 1024):
        pts, _ = patterns.rank1_lattice(n)
        assert _lattice_generator(pts, n) == (patterns.korobov_generator(n), False)
        assert _lattice_generator(pts[::-1], n) is None  # the row order matters (point k in row k)
    from vcsampler.optimize.bases import reversed_lattice
    for n, g in ((4, 3), (16, 7), (64, 5)):
        assert _lattice_generator(reversed_lattice(n, g).fixed_points(), n) == (g, True)
    assert _lattice_generator(sobol_02(16), 16) is None
    assert _lattice_generator(patterns.rank1_lattice(1 << 16)[0], 1 << 16) is None  # k r may overflow


@pytest.mark.parametrize("n", [2, 3, 7, 16, 64, 100, 1024])
def test_rank1_lattice(n):
    """Korobov lattice: g coprime to n (both projections take every value i/n), the reduced basis spans
    a cell of area 1/n, and shifting by a basis vector maps the lattice onto itself."""
    import math
    pts, (b1, b2) = patterns.rank1_lattice(n)
    g = patterns.korobov_generator(n)
    assert math.gcd(g, n) == 1
    for c in (pts[:, 0], pts[:, 1]):
        assert np.array_equal(np.sort(c), patterns.lattice_1d(n))
    assert abs(b1[0] * b2[1] - b1[1] * b2[0]) == n
    lattice = {(int(k), int(k * g % n)) for k in range(n)}
    for bx, by in (b1, b2):
        assert {((x + bx) % n, (y + by) % n) for x, y in lattice} == lattice
    if n >= 64:  # well spread: minimum distance above 80 % of the hexagonal lattice's
        assert patterns.min_distance2(n, g) >= 0.8 ** 2 * 2 * n / np.sqrt(3)


def test_hero_offset_blocks_fill_the_wavelength_strata():
    """hero_offset_block's claim for every n < 70 and W = 2..8 (exactly, in fixed point as the plugin adds
    it): the n W points {x_k + i/W} of x_k = (k + {u + a_k/W})/n fill the n W strata of width 1/(n W),
    whatever the offset u; with W = 1 (or gcd(n, W) = 1) the blocks are all 0 -- the plain set."""
    from vcsampler.samplers.vcsampler import _scale_down, fixed_fraction, hero_offset_block
    rng = np.random.default_rng(8)
    for w in range(1, 9):
        for n in range(1, 70):
            k = np.arange(n, dtype=np.uint32)
            a = np.asarray(hero_offset_block(k, n, w), dtype=np.uint32)
            assert np.array_equal(a, (k.astype(np.int64) * math.gcd(n, w)) // n)
            if math.gcd(n, w) == 1:
                assert not a.any()
            for u in rng.integers(0, 2 ** 32, 8, dtype=np.uint64).astype(np.uint32):
                x = fixed_fraction(k, n) + _scale_down(u + fixed_fraction(a, w), n)  # uint32, wrapping
                heroes = (x.astype(np.uint64)[:, None] * w + (np.arange(w, dtype=np.uint64) << 32)[None, :])
                cells = (heroes * n >> 32) % (n * w)  # the stratum of width 1/(n w) of x_k + i/w, exactly
                assert len(np.unique(cells)) == n * w, (n, w)
