"""Rank-mask generator (void and cluster): permutation, determinism, shift invariance, exactness
against direct energy sums, blue-noise dot profiles, argument checks, files and cache."""
import math
import os

import numpy as np
import pytest

from vcsampler import masks as vm
from vcsampler.masks import (
    MaskFileError,
    RankMask,
    cached_mask,
    initial_pattern,
    is_permutation,
    load_mask,
    save_mask,
    thresholds,
    void_and_cluster,
    void_and_cluster_reference,
)
from vcsampler.masks.generate import _toroidal_kernel


@pytest.mark.parametrize("shape", [2, (2, 3), (3, 5), 16, (24, 40), (40, 24), 64])
def test_ranks_are_a_permutation(shape):
    r = void_and_cluster(shape, seed=1)
    m, n = vm.normalize_shape(shape)
    assert r.dtype == np.uint32 and r.shape == (m, n)
    assert is_permutation(r)


def test_same_seed_same_bits_other_seed_other_mask():
    a = void_and_cluster(48, 1.5, seed=3)
    b = void_and_cluster(48, 1.5, seed=3)
    c = void_and_cluster(48, 1.5, seed=4)
    assert a.tobytes() == b.tobytes()
    assert (a != c).mean() > 0.9


@pytest.mark.parametrize("shift", [(1, 0), (0, 7), (13, 29), (-5, 11)])
def test_rolling_the_initial_pattern_rolls_the_ranks(shift):
    pattern = initial_pattern((48, 40), seed=5, initial_density=0.1)
    base = void_and_cluster((48, 40), initial=pattern)
    rolled = void_and_cluster((48, 40), initial=np.roll(pattern, shift, axis=(0, 1)))
    assert np.array_equal(rolled, np.roll(base, shift, axis=(0, 1)))


# -------------------------------------------------------------------------------------------------
# exactness: replay the ranking with energies summed directly over all pairs of the torus

def _pair_kernel(m, n, sigma):
    k = _toroidal_kernel(m, n, sigma)
    yy, xx = np.divmod(np.arange(m * n), n)
    pair = k[(yy[:, None] - yy[None, :]) % m, (xx[:, None] - xx[None, :]) % n]
    np.fill_diagonal(pair, 0.0)
    return pair


def replay_worst_excess(ranks, sigma):
    """Largest relative energy gap between each choice the generator made and the exact best choice.

    For every rank step the exact energies (direct float64 sums over the minority, no truncation)
    are recomputed; the chosen cell must be optimal: its energy may differ from the optimum only by
    rounding.  Returns max over steps of |E(chosen) - E(best)| / |E(best)|.
    """
    m, n = ranks.shape
    size = m * n
    r = ranks.ravel().astype(np.int64)
    order = np.argsort(r)
    pair = _pair_kernel(m, n, sigma)
    # the pattern phase 0 converged to is the set of ranks below n0; find n0 from phase 1's rule:
    # every n0 with ranks < n0 forming the start is consistent, and the algorithm's n0 is the initial count
    worst = 0.0
    n0 = int(math.floor(0.1 * size)) if size >= 10 else 1
    cur = r < n0
    for k in range(n0 - 1, -1, -1):  # phase 1: the removed cell is the tightest cluster of the 1s
        e = pair[cur].sum(axis=0)
        c = order[k]
        best = e[cur].max()
        if best > 0:  # the last point has no energy
            worst = max(worst, abs(e[c] - best) / best)
        cur[c] = False
    cur = r < n0
    for k in range(n0, size):
        c = order[k]
        if k < size // 2:  # phase 2: the added cell is the largest void
            e = pair[cur].sum(axis=0)
            best = e[~cur].min()
        else:  # phase 3: the tightest cluster of the 0s
            e = pair[~cur].sum(axis=0)
            best = e[~cur].max()
        if best > 0:
            worst = max(worst, abs(e[c] - best) / best)
        cur[c] = True
    return worst


@pytest.mark.parametrize("shape,sigma,seed", [((32, 32), 1.5, 0), ((24, 40), 1.5, 1), ((32, 32), 0.75, 2),
                                              ((32, 32), 3.0, 3)])
def test_every_choice_is_optimal_under_exact_energies(shape, sigma, seed):
    # the fast generator truncates the filter in the dense phases and rescales in the sparse ones;
    # the replay shows no choice is worse than the exact optimum beyond float64 rounding (1e-9 is
    # ~1e7 ulps: room for summation-order differences, far below any real energy gap)
    ranks = void_and_cluster(shape, sigma, seed)
    assert replay_worst_excess(ranks, sigma) < 1e-9


def test_reference_agrees_up_to_exact_ties():
    # same choices as the exact reference wherever the choice is not an exact tie; ties occur only
    # in the first and last two ranks (two points left: equal energies) on these masks
    for seed in range(3):
        a = void_and_cluster(16, 1.5, seed)
        b = void_and_cluster_reference(16, 1.5, seed)
        differ = np.flatnonzero(a.ravel() != b.ravel())
        assert set(a.ravel()[differ].tolist()) <= {0, 1, 254, 255}


# -------------------------------------------------------------------------------------------------
# blue noise

def _low_frequency_power(profile):
    """Mean normalised periodogram over frequencies below half the principal frequency.

    P(k) = |DFT(g - d)|^2 / (M N d (1 - d)), whose expectation is 1 at every k != 0 for white noise
    of density d; Ulichney's principal frequency is f_g = sqrt(d) cycles/pixel (d <= 1/2).
    """
    m, n = profile.shape
    g = profile.astype(np.float64)
    d = g.mean()
    p = np.abs(np.fft.fft2(g - d)) ** 2 / (m * n * d * (1 - d))
    fy = np.fft.fftfreq(m)[:, None]
    fx = np.fft.fftfreq(n)[None, :]
    f = np.hypot(fy, fx)
    fg = math.sqrt(min(d, 1 - d))
    sel = (f > 0) & (f < fg / 2)
    return p[sel].mean(), sel.sum()


@pytest.mark.parametrize("density", [0.01, 0.05, 0.10, 0.20, 0.50])
def test_dot_profiles_are_blue_noise(density):
    ranks = cached_mask(128, 1.5, 0).ranks
    profile = ranks < round(density * ranks.size)
    low, count = _low_frequency_power(profile)
    # white noise: the mean of `count` (>= 60) independent Exp(1)-distributed values, 1 +- 1/sqrt(count)
    # (std <= 0.13); blue noise keeps little power below f_g/2 (measured 0.07-0.12 for d <= 20 %, 0.28
    # at 50 %, where f_g/2 is already 0.35 cycles/pixel).  0.35 is > 5 white-noise std below 1.
    assert count >= 60
    assert low < 0.35
    rng = np.random.default_rng(0)
    white, _ = _low_frequency_power(rng.random(ranks.shape) < density)
    assert white > 0.65 and low < 0.4 * white


def test_lowest_ranks_are_well_spread():
    # the pitfall a truncated filter falls into: the 0.4 % profile of a 128^2 mask (66 points)
    # dropped to rho 0.36; exact energies give ~0.66.  rho = d_min / d_max, d_max = sqrt(2/(sqrt(3) n)).
    from scipy.spatial import cKDTree
    ranks = cached_mask(128, 1.5, 0).ranks
    count = 66
    ys, xs = np.nonzero(ranks < count)
    pts = np.column_stack([xs, ys]) / 128.0
    d, _ = cKDTree(pts, boxsize=1.0).query(pts, k=2)
    rho = d[:, 1].min() / math.sqrt(2 / (math.sqrt(3) * count))
    assert rho > 0.6


def test_stacking_and_thresholds():
    mask = cached_mask(64, 1.5, 0)
    t = mask.thresholds()
    assert t.min() == pytest.approx(0.5 / 4096) and t.max() == pytest.approx(1 - 0.5 / 4096)
    assert np.array_equal(thresholds(mask.ranks), t)
    small, big = mask.dot_profile(100), mask.dot_profile(400)
    assert small.sum() == 100 and big.sum() == 400 and np.all(big[small])


# -------------------------------------------------------------------------------------------------
# argument checks

@pytest.mark.parametrize("kwargs,name", [
    (dict(shape=1), "shape"), (dict(shape=(1, 8)), "shape"), (dict(shape=(8, 8, 8)), "shape"),
    (dict(shape=8.0), "shape"), (dict(shape=(8, 2.5)), "shape"), (dict(shape="8"), "shape"),
    (dict(shape=8, sigma=0), "sigma"), (dict(shape=8, sigma=-1), "sigma"), (dict(shape=8, sigma=float("nan")), "sigma"),
    (dict(shape=8, initial_density=0), "initial_density"), (dict(shape=8, initial_density=0.5), "initial_density"),
    (dict(shape=8, initial_density=-0.1), "initial_density"), (dict(shape=8, seed=-1), "seed"),
    (dict(shape=8, seed=1.5), "seed"),
])
def test_bad_arguments_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        void_and_cluster(**kwargs)


def test_bad_initial_pattern():
    with pytest.raises(ValueError, match="initial"):
        void_and_cluster(8, initial=np.zeros((8, 8), bool))
    with pytest.raises(ValueError, match="initial"):
        void_and_cluster(8, initial=np.ones((4, 4), bool))


# -------------------------------------------------------------------------------------------------
# files and cache

@pytest.mark.parametrize("suffix", [".npy", ".exr"])
def test_save_load_roundtrip(tmp_path, suffix):
    mask = RankMask(void_and_cluster((16, 24), 2.0, 7), 2.0, 7, 0.1)
    path = save_mask(mask, tmp_path / f"m{suffix}")
    back = load_mask(path)
    assert np.array_equal(back.ranks, mask.ranks)
    assert (back.sigma, back.seed, back.initial_density, back.shape) == (2.0, 7, 0.1, (16, 24))
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temp files left


@pytest.mark.parametrize("suffix", [".npy", ".exr"])
def test_truncated_or_corrupt_files_are_refused(tmp_path, suffix):
    path = save_mask(RankMask(void_and_cluster(16)), tmp_path / f"m{suffix}")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(MaskFileError):
        load_mask(path)
    path.write_bytes(b"not a mask at all")
    with pytest.raises(MaskFileError):
        load_mask(path)


def test_non_permutation_and_foreign_files_are_refused(tmp_path):
    bad = np.arange(64, dtype=np.uint32).reshape(8, 8)
    bad[0, 0] = 5
    np.save(tmp_path / "dup.npy", bad)
    with pytest.raises(MaskFileError, match="permutation"):
        load_mask(tmp_path / "dup.npy")
    np.save(tmp_path / "float.npy", np.zeros((8, 8)))
    with pytest.raises(MaskFileError):
        load_mask(tmp_path / "float.npy")
    import OpenEXR
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                      {"RGB": np.zeros((8, 8, 3), np.float32)}) as f:
        f.write(str(tmp_path / "photo.exr"))
    with pytest.raises(MaskFileError, match="rank"):
        load_mask(tmp_path / "photo.exr")
    with pytest.raises(FileNotFoundError):
        load_mask(tmp_path / "missing.exr")
    with pytest.raises(ValueError, match=".npy or .exr"):
        save_mask(RankMask(void_and_cluster(8)), tmp_path / "m.png")


def test_cache_regenerates_a_corrupt_entry(tmp_path, monkeypatch):
    monkeypatch.setenv("VCSAMPLER_CACHE", str(tmp_path))
    first = cached_mask(16, 1.5, 2)
    path = vm.cache_path(16, 1.5, 2)
    assert path.exists()
    path.write_bytes(b"garbage")
    again = cached_mask(16, 1.5, 2)
    assert np.array_equal(first.ranks, again.ranks)
    assert is_permutation(load_mask(path).ranks)
    other = cached_mask(16, 1.5, 3)
    assert not np.array_equal(first.ranks, other.ranks)
    assert len([p for p in os.listdir(tmp_path) if p.endswith(".npy")]) == 2


def replay_excesses(ranks, sigma, exact_below=300, refresh=64):
    """Like :func:`replay_worst_excess` on larger masks: exact energies kept incrementally (a fresh
    direct sum every ``refresh`` steps and at every step while the minority has < ``exact_below``
    cells, where subtraction would cancel), returning the relative excess of every step."""
    m, n = ranks.shape
    size = m * n
    r = ranks.ravel().astype(np.int64)
    order = np.argsort(r)
    pair = _pair_kernel(m, n, sigma)
    n0 = int(math.floor(0.1 * size))
    out = []
    cur = r < n0
    e = pair[cur].sum(axis=0)
    for k in range(n0 - 1, -1, -1):
        c = order[k]
        best = e[cur].max()
        if best > 0:
            out.append(abs(e[c] - best) / best)
        cur[c] = False
        e = pair[cur].sum(axis=0) if (k % refresh == 0 or k < exact_below) else e - pair[c]
    cur = r < n0
    e = pair[cur].sum(axis=0)
    for k in range(n0, size // 2):
        c = order[k]
        best = e[~cur].min()
        out.append(abs(e[c] - best) / best)
        cur[c] = True
        e += pair[c]
    e = pair[~cur].sum(axis=0)
    for k in range(size // 2, size):
        c = order[k]
        best = e[~cur].max()
        if best > 0:
            out.append(abs(e[c] - best) / best)
        cur[c] = True
        e = pair[~cur].sum(axis=0) if (k % refresh == 0 or size - k < exact_below) else e - pair[c]
    return np.array(out)


def test_truncated_box_on_a_64_mask_is_exact_and_the_wide_cut_is_near_exact():
    # 64^2 at sigma 1.5: the dense box (25x25) covers a fraction of the torus, yet every choice is
    # optimal to rounding.  Sigma 6 uses the 4-sigma cut of wide filters (box 49x49): measured, 3.4 %
    # of the choices differ from the exact optimum, by at most 3.5e-5 relative energy (near-ties).
    assert replay_excesses(void_and_cluster(64, 1.5, 0), 1.5).max() < 1e-9
    wide = replay_excesses(void_and_cluster(64, 6.0, 0), 6.0)
    assert wide.max() < 1e-4 and (wide > 1e-9).mean() < 0.05
