"""Point sets: Eq. 5 thresholding, Eq. 6 adaptive thresholding, best candidate, binning, references."""
import numpy as np
import pytest

import vcsampler as vc
from vcsampler.points import relative_radius


def _perm(shape, seed=0):
    m, n = shape
    return np.random.default_rng(seed).permutation(m * n).reshape(m, n).astype(np.uint32)


@pytest.fixture(scope="module")
def mask64():
    return vc.cached_mask(64, 1.5, 0)


# ---- threshold (Eq. 5) -----------------------------------------------------------------------------

def test_threshold_positions_and_rank_order():
    ranks = _perm((6, 10))
    pts = vc.threshold(ranks, 60)
    assert pts.shape == (60, 2) and pts.dtype == np.float64
    for r, (x, y) in enumerate(pts):  # point r is the cell of rank r, x = col / N, y = row / M
        row, col = np.argwhere(ranks == r)[0]
        assert (x, y) == (col / 10, row / 6)


def test_threshold_is_nested_with_and_without_jitter(mask64):
    big = vc.threshold(mask64, 900)
    bigj = vc.threshold(mask64, 900, jitter=True, seed=3)
    for k in (0, 1, 17, 400, 899):
        np.testing.assert_array_equal(vc.threshold(mask64, k), big[:k])
        np.testing.assert_array_equal(vc.threshold(mask64, k, jitter=True, seed=3), bigj[:k])
    # jitter stays inside the cell
    cell = np.floor(bigj * 64) / 64
    np.testing.assert_array_equal(cell, big)
    assert bigj.min() >= 0 and bigj.max() < 1


def test_threshold_selects_lowest_ranks(mask64):
    pts = vc.threshold(mask64, 300)
    cells = np.rint(pts * 64).astype(int)
    img = np.zeros((64, 64), bool)
    img[cells[:, 1], cells[:, 0]] = True
    np.testing.assert_array_equal(img, mask64.dot_profile(300))


def test_threshold_full_and_empty():
    ranks = _perm((4, 5))
    assert vc.threshold(ranks, 0).shape == (0, 2)
    assert np.unique(vc.threshold(ranks, 20), axis=0).shape == (20, 2)


@pytest.mark.parametrize("count", [-1, 66, 2.5, True, "3"])
def test_threshold_bad_count(count):
    with pytest.raises(ValueError, match="count"):
        vc.threshold(_perm((5, 13)), count)


def test_threshold_bad_ranks():
    with pytest.raises(ValueError, match="ranks"):
        vc.threshold(np.arange(10), 3)
    with pytest.raises(ValueError, match="ranks"):
        vc.threshold(np.zeros((4, 4)), 3)  # float dtype
    with pytest.raises(ValueError, match="permutation"):
        vc.threshold(np.zeros((4, 4), int), 3)


def test_vc_points_are_far_better_spread_than_white_noise(mask64):
    # 5 % density: VC's nearest neighbours are >= 2 cells apart; white noise has near coincidences
    rho_vc = relative_radius(vc.threshold(mask64, 205))
    rho_wn = max(relative_radius(vc.white_noise(205, s)) for s in range(5))
    assert rho_vc > 0.5 > 0.25 > rho_wn


# ---- adaptive_threshold (Eq. 6) ----------------------------------------------------------------------

def test_adaptive_constant_importance_is_exact_per_tile(mask64):
    for v in (0.0, 0.013, 0.25, 0.5, 0.999):
        pts, cells = vc.adaptive_threshold(np.full((128, 192), v), mask64)
        # per 64x64 tile exactly #{r: (r + 0.5) / 4096 < v} = ceil(4096 v - 0.5) cells; 6 tiles
        assert len(pts) == 6 * int(np.ceil(4096 * v - 0.5))


def test_adaptive_count_tracks_scale_times_sum(mask64):
    h, w = 256, 384
    f = np.tile(np.linspace(0.0, 0.8, w), (h, 1))
    for scale in (1.0, 0.5, 1 / 32):
        pts, cells = vc.adaptive_threshold(f, mask64, scale, offset=(3, 5))
        g = scale * f
        # rigorous bounds: in each 64-column tile the count lies between the counts of the tile's
        # smallest and largest importance values (thresholding is monotone in f)
        lo = hi = 0
        for c0 in range(0, w, 64):
            t = g[:64, c0:c0 + 64]
            lo += 4 * int(np.ceil(4096 * t.min() - 0.5))
            hi += 4 * int(np.ceil(4096 * t.max() - 0.5))
        assert lo <= len(pts) <= hi
        # and statistically: a blue-noise mask has almost no low-frequency energy, so the count is
        # within 1 % of scale * sum(f) (measured: 0.02 %, 0.3 % and 0.6 % for these scales)
        assert abs(len(pts) / g.sum() - 1) < 0.01


def test_adaptive_offset_is_a_toroidal_shift_of_the_mask(mask64):
    f = np.random.default_rng(1).random((100, 150))
    a = vc.adaptive_threshold(f, mask64, 0.3, offset=(7, -20))
    b = vc.adaptive_threshold(f, np.roll(mask64.ranks, (-7, 20), axis=(0, 1)), 0.3)
    np.testing.assert_array_equal(a.cells, b.cells)
    np.testing.assert_array_equal(a.points, b.points)
    c = vc.adaptive_threshold(f, mask64, 0.3, offset=(7 + 64, -20 - 128))
    np.testing.assert_array_equal(a.cells, c.cells)


def test_adaptive_points_match_cells_and_saturate(mask64):
    f = np.zeros((40, 70))
    f[:, 35:] = 1.0  # >= 1: always selected; 0: never
    f[0, 0] = 7.5
    res = vc.adaptive_threshold(f, mask64)
    pts, cells = res
    assert res.points is pts and res.cells is cells
    assert len(cells) == 40 * 35 + 1
    np.testing.assert_array_equal(pts[:, 0], cells[:, 1] / 70)
    np.testing.assert_array_equal(pts[:, 1], cells[:, 0] / 40)
    ptsj, cellsj = vc.adaptive_threshold(f, mask64, jitter=True, seed=2)
    np.testing.assert_array_equal(cellsj, cells)
    np.testing.assert_array_equal(np.floor(ptsj * [70, 40]).astype(int), cells[:, ::-1])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, -0.1])
def test_adaptive_rejects_bad_importance(mask64, bad):
    f = np.full((8, 8), 0.5)
    f[3, 4] = bad
    with pytest.raises(ValueError, match="importance"):
        vc.adaptive_threshold(f, mask64)


def test_adaptive_rejects_bad_arguments(mask64):
    f = np.full((8, 8), 0.5)
    for kwargs, word in [({"scale": -1}, "scale"), ({"scale": np.nan}, "scale"), ({"offset": (1,)}, "offset"),
                         ({"offset": (0.5, 1)}, "offset"), ({"offset": "ab"}, "offset")]:
        with pytest.raises(ValueError, match=word):
            vc.adaptive_threshold(f, mask64, **kwargs)
    with pytest.raises(ValueError, match="importance"):
        vc.adaptive_threshold(np.ones(5), mask64)


# ---- best candidate ----------------------------------------------------------------------------------

def test_best_candidate_deterministic_progressive_and_in_range():
    a = vc.best_candidate(800, seed=4)
    b = vc.best_candidate(800, seed=4)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(vc.best_candidate(300, seed=4), a[:300])
    assert not np.array_equal(vc.best_candidate(300, seed=5), a[:300])
    assert a.shape == (800, 2) and a.min() >= 0 and a.max() < 1
    assert vc.best_candidate(0).shape == (0, 2) and vc.best_candidate(1).shape == (1, 2)


def test_best_candidate_spacing():
    # measured relative radius with the default factor 3 over seeds 0..3: 0.709-0.723 at 1,035 points
    # (mean-NN version 0.823-0.835);
    # white noise's is ~0.02 (expected min distance of n uniform points ~ 1 / n).  The bound 0.64
    # leaves > 6 standard deviations of the seed-to-seed spread.
    for seed in range(2):
        pts = vc.best_candidate(1035, seed=seed)
        assert relative_radius(pts) > 0.64
        assert relative_radius(pts, kind="mean") > 0.78
    assert relative_radius(vc.white_noise(1035, 0)) < 0.1
    # more candidates, better spread; one candidate per point is white noise
    weak = vc.best_candidate(1035, seed=0, candidates=0, min_candidates=1)
    assert relative_radius(weak) < 0.1


def _winner_distances(pts, k0):
    """Toroidal distance of point k to its nearest predecessor, k >= k0, times sqrt(k)."""
    d = np.abs(pts[:, None, :] - pts[None, :, :])
    d = np.minimum(d, 1 - d)
    d = np.sqrt((d ** 2).sum(-1))
    d[np.triu_indices(len(pts))] = np.inf  # keep j < k
    k = np.arange(k0, len(pts))
    return d[k].min(axis=1) * np.sqrt(k)


def test_pruned_kernel_has_the_distribution_of_one_by_one_candidates():
    # The leaf/heap kernel claims to pick the farthest of c(k) = ceil(3 k) uniform candidates exactly
    # as drawing them one by one would.  Run the kernel both ways (direct_max = 0: pruned from the
    # start; direct_max huge: every candidate drawn) and compare the mean winner distance over
    # 30 seeds x 120 steps.  Measured: 0.7725 vs 0.7733 with sd 0.0006 per mean; the bound is ~4 sd
    # of the difference and far below the effect of a rule change (m = 1 vs 3 moves it by ~0.02).
    from vcsampler.points.bestcandidate_kernel import best_candidate_kernel
    n, k0 = 240, 120
    means = {}
    for direct_max in (0, 10 ** 9):
        per_seed = []
        for s in range(30):
            out = np.empty((n, 2))
            best_candidate_kernel(n, 1000 + s, 3.0, 1, 4.0, 0.005, direct_max, out, np.zeros(4, np.int64))
            per_seed.append(_winner_distances(out, k0).mean())
        means[direct_max] = (np.mean(per_seed), np.std(per_seed, ddof=1) / np.sqrt(len(per_seed)))
    (m0, s0), (m1, s1) = means.values()
    assert abs(m0 - m1) < 4 * np.hypot(s0, s1) + 1e-3


@pytest.mark.parametrize("kwargs,word", [({"n": -1}, "n"), ({"n": 2.0}, "n"), ({"n": 5, "seed": -2}, "seed"),
                                         ({"n": 5, "candidates": -1}, "candidates"),
                                         ({"n": 5, "candidates": np.inf}, "candidates"),
                                         ({"n": 5, "min_candidates": 0}, "min_candidates")])
def test_best_candidate_bad_arguments(kwargs, word):
    with pytest.raises(ValueError, match=word):
        vc.best_candidate(**kwargs)


# ---- binning and references ------------------------------------------------------------------------

def test_bin_points():
    p = np.array([[0.0, 0.999], [0.5, 0.25], [0.26, 0.74]])
    b, cells = vc.bin_points(p, 4, return_cells=True)
    np.testing.assert_array_equal(b, [[0.0, 0.75], [0.5, 0.25], [0.25, 0.5]])
    np.testing.assert_array_equal(cells, [[3, 0], [1, 2], [2, 1]])  # (row, col)
    bc = vc.best_candidate(2000, seed=0)
    binned = vc.bin_points(bc, 512)
    assert np.all(np.abs(binned - bc) < 1 / 512) and np.all(binned * 512 == np.floor(binned * 512))
    with pytest.raises(ValueError, match="N"):
        vc.bin_points(p, 0)
    with pytest.raises(ValueError, match="points"):
        vc.bin_points(p + 1, 4)


def test_white_noise_and_poisson_disk():
    np.testing.assert_array_equal(vc.white_noise(10, 3), vc.white_noise(10, 3))
    assert vc.white_noise(10, 3).shape == (10, 2)
    pd = vc.poisson_disk(200, seed=0)
    assert 180 <= len(pd) <= 200
    np.testing.assert_array_equal(pd, vc.poisson_disk(200, seed=0))
    radius = 0.75 * np.sqrt(2 / (np.sqrt(3) * 200))
    # scipy's sampler is not toroidal: its guarantee is the Euclidean minimum distance
    assert relative_radius(pd, torus=False) * np.sqrt(2 / (np.sqrt(3) * len(pd))) >= radius * (1 - 1e-9)
    with pytest.raises(ValueError, match="radius"):
        vc.poisson_disk(500, radius=0.5)
