"""Guarantees a mutation review found untested: each test here fails when the property it names breaks.

Uniformity of every stratum and rotation path (the unbiasedness proofs' premises), the sampler's seed
property and rounds, the rotation files' checks on loading, and a record of the sample bits."""
import hashlib

import numpy as np
import pytest
from scipy import stats

from vcsampler.samplers import hashing
from vcsampler.samplers.base import NumpyOps


@pytest.mark.parametrize("n", [4, 6, 16])
def test_stratum_offsets_alone_make_each_stratum_uniform(monkeypatch, n):
    """``_stratum_index`` = ``(perm(j) + c) mod n``: the offset ``c`` alone makes the stratum of a
    sample uniform (the proof does not rely on the permutation): with the permutation replaced by the
    identity, 2^16 keys put sample 0 in each stratum equally often (chi-square, alpha 1e-4)."""
    from vcsampler.samplers import vcsampler as V
    ops = NumpyOps()
    monkeypatch.setattr(ops, "permute", lambda j, n, seed: np.asarray(j, dtype=np.uint32) + 0 * seed)
    keys = hashing.mix32(np.arange(1 << 16, dtype=np.uint32))
    k = V._stratum_index(ops, keys, np.zeros_like(keys), n)
    counts = np.bincount(k.astype(np.int64), minlength=n)
    assert len(counts) == n and stats.chisquare(counts).pvalue > 1e-4


@pytest.mark.parametrize("side", [48, 64])
def test_rank_mask_rotation_is_uniform_at_one_pixel(side):
    """``MaskRotation`` (the rank mask's rotations, both the power-of-two and the general path): at one
    pixel, over 2^16 consecutive seed properties (their offset states and dimension keys), the rank
    level is uniform over the M N levels (chi-square over 64 bins; exactly uniform for the power-of-two
    side) and the jitter inside the level uniform (Kolmogorov-Smirnov), alpha 1e-4 each."""
    from vcsampler.masks import cached_mask
    from vcsampler.samplers.vcsampler import MaskRotation, rotation_table
    mask = cached_mask(side, 1.5, 0)
    rot = MaskRotation(NumpyOps(), rotation_table(mask.ranks), side, side)
    seeds = np.arange(1 << 16, dtype=np.uint32)
    state = hashing.offset_state(seeds, np.zeros(1, dtype=np.uint32), np.zeros(1, dtype=np.uint32))
    keys = hashing.mix32(seeds * np.uint32(7919))
    okeys = hashing.offset_key(np.full(1, 2, dtype=np.uint32))
    u = rot(keys, okeys, np.uint32(hashing.SALT_A), np.uint32(5), np.uint32(9), np.uint32(12345), state)
    if side & (side - 1) == 0:
        levels = (u.astype(np.uint64) * np.uint64(side * side)) >> np.uint64(32)
        assert np.array_equal(np.bincount(levels.astype(np.int64)), np.full(side * side, (1 << 16) // side ** 2))
    u = u.astype(np.float64)
    x = u / 2.0 ** 32
    counts = np.histogram(x, bins=64, range=(0, 1))[0]
    assert stats.chisquare(counts).pvalue > 1e-4
    level = np.floor(x * side * side)
    assert stats.kstest(x * side * side - level, "uniform").pvalue > 1e-4


def test_a_rotation_file_with_a_broken_later_mask_is_refused_on_loading(tmp_path):
    """Every mask of every count is checked when a file is loaded, not only mask 0 of the counts a test
    builds by hand: the shipped file with mask 1 of 4 spp made a non-permutation is refused."""
    import io
    from importlib.resources import files

    from vcsampler.optimize import RotationFileError, load_rotations
    with np.load(io.BytesIO(files("vcsampler.data").joinpath("rotations.npz").read_bytes())) as z:
        arrays = {k: z[k] for k in z.files}
    bad = arrays["masks_4"].copy()
    bad[1, 0, 0] = bad[1, 0, 1]
    arrays["masks_4"] = bad
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(RotationFileError, match="rotation mask 1 for 4 spp is not a permutation"):
        load_rotations(tmp_path / "bad.npz")


def _sampler(mi, spp, **props):
    return mi.load_dict({"type": "vcsampler", "sample_count": spp, "film_width": 4, "film_height": 4, **props})


@pytest.mark.parametrize("name", ["vcsampler", "zsobol", "bestcandidate"])
def test_the_seed_property_changes_the_samples(mi, name):
    """Two samplers that differ in their seed property draw different values at the same render seed
    (and the same property, the same values)."""
    def draw(seed):
        s = mi.load_dict({"type": name, "sample_count": 4, "film_width": 4, "film_height": 4, "seed": seed})
        s.seed(7, 64)
        return np.array(s.next_1d()), np.array(s.next_2d())
    a, b, c = draw(0), draw(1), draw(0)
    assert not np.array_equal(a[0], b[0]) and not np.array_equal(a[1], b[1])
    assert np.array_equal(a[0], c[0]) and np.array_equal(a[1], c[1])


def test_no_two_seeds_share_the_film_sets_of_the_pixels(mi):
    """Pixel estimates of an edge in the film dimension (4 spp, 32^2 px) do not correlate between two
    seeds: seed properties 0..15 at render seed 0, render seeds 0..15 at property 0.  Offsets hashed
    from the seed coincided for 1 pair in 4096 (seed properties 10 and 13: r = 0.98, every pixel the
    same set); the offset counter gives distinct seeds distinct offsets.  Unrelated sets: |r| ~ 0.03
    (1 / sqrt(1024)); bound 0.3."""
    y, x = np.mgrid[0:32, 0:32]

    def estimates(seed, render_seed):
        s = mi.load_dict({"type": "vcsampler", "sample_count": 4, "seed": seed, "film_width": 32,
                          "film_height": 32})
        est = sum((lambda v: v[0] + 0.37 * v[1] < 0.61)(s.values_2d(x, y, np.full_like(x, j), 0, render_seed))
                  for j in range(4)) / 4.0
        return (est - est.mean()).ravel()

    for runs in ([estimates(k, 0) for k in range(16)], [estimates(0, k) for k in range(16)]):
        r = np.corrcoef(np.array(runs))
        np.fill_diagonal(r, 0.0)
        assert np.abs(r).max() < 0.3, np.unravel_index(np.abs(r).argmax(), r.shape)


def test_a_new_seed_property_or_render_seed_reuses_the_kernels(mi, jit_variant):
    """The seeds reach the kernels as data (opaque), not literals: a sampler with another ``seed``
    property, seeded with another render seed, launches only kernels the first one compiled."""
    import drjit as dr

    def kernels(seed, render_seed):
        s = mi.load_dict({"type": "vcsampler", "sample_count": 4, "seed": seed, "film_width": 8,
                          "film_height": 8})
        dr.kernel_history_clear()
        s.seed(render_seed, 256)
        for _ in range(2):
            dr.eval(s.next_2d(), s.next_1d(), s.next_2d())
            s.advance()
        return {h["hash"] for h in dr.kernel_history() if h.get("type") == dr.KernelType.JIT}

    old = dr.flag(dr.JitFlag.KernelHistory)
    dr.set_flag(dr.JitFlag.KernelHistory, True)
    try:
        first = kernels(0, 0)
        assert first and kernels(7, 3) <= first and kernels(70000, 123456789) <= first
    finally:
        dr.set_flag(dr.JitFlag.KernelHistory, old)


def test_rounds_past_the_sample_count_are_fresh_and_stratified(mi):
    """advance() past sample_count starts a new round with fresh hashes: each round's 1D values of a
    pixel are stratified (one per stratum of 1/4) and the rounds differ."""
    s = _sampler(mi, 4, film_width=1, film_height=1)
    s.seed(3, 1)
    rounds = []
    for _round in range(3):
        vals = []
        for _ in range(4):
            vals.append(float(np.array(s.next_1d())[0]))
            s.advance()
        rounds.append(np.array(vals))
    for v in rounds:
        assert sorted(np.floor(v * 4).astype(int)) == [0, 1, 2, 3], v
    assert not np.allclose(rounds[0], rounds[1]) and not np.allclose(rounds[1], rounds[2])


def test_the_sample_bits_are_those_recorded(mi):
    """The values of ``values_2d`` for fixed pixels, samples, dimensions and seed at 1, 4, 6 and 16 spp
    (the film nets at 4 and 16, the Latin film set at 6, the shading lattices) hash to the recorded
    digests.  Any change of the sample values -- deliberate or not -- fails here; a deliberate one
    updates the digests and says so (the reports of docs/results are renders of these bits)."""
    x, y = np.meshgrid(np.arange(8), np.arange(8))
    got = {}
    for spp in (1, 4, 6, 16):
        s = _sampler(mi, spp, film_width=8, film_height=8)
        h = hashlib.sha256()
        for dim in (0, 1, 3, 5):
            for j in range(spp):
                vx, vy = s.values_2d(x, y, np.full_like(x, j), dimension=dim, render_seed=2)
                h.update(vx.astype(np.float64).tobytes() + vy.astype(np.float64).tobytes())
        got[spp] = h.hexdigest()[:16]
    assert got == RECORDED_BITS, got


#: sha256 prefixes of test_the_sample_bits_are_those_recorded's values (this version's sample values: the
#: shading masks trained also on light selections; the digests before them: d0e4aaffa5038d41,
#: 2c3cbcb4c40efea5, 895ba760e18082bd, 6a82bfe12b23424a)
RECORDED_BITS = {1: '1e502ca8092ab1e3', 4: '7e061bea18d839ec', 6: 'bf2661b2ff999785', 16: '439a26fada4909df'}
