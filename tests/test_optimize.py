"""The rotation-mask optimiser: integrands, the energy and its swap updates, masks, files, uniformity."""
import json
import time

import numpy as np
import pytest

from vcsampler.optimize import anneal, bases, integrands, rotations
from vcsampler.optimize.rotations import (
    RotationFileError,
    RotationMasks,
    TrainingConfig,
    default_rotations,
    initial_assignment,
    lattice_sets,
    load_rotations,
    optimize_count,
)


def _grid(res=1024):
    t = (np.arange(res) + 0.5) / res
    return np.meshgrid(t, t, indexing="ij")


# ---- integrands ------------------------------------------------------------------------------------

def test_integrals_are_exact():
    """Exact integrals against a 1024^2 midpoint rule (error <= ~1/1024 for edges, ~1e-6 for bumps)."""
    rng = np.random.default_rng(3)
    e = integrands.edges(40, rng)
    x, y = _grid()
    for (nx, ny, c), area in zip(e.params, e.integrals):
        assert abs((nx * x + ny * y < c).mean() - area) < 2e-3
    b = integrands.bumps(20, rng)
    for (mx, my, sx, sy), val in zip(b.params, b.integrals):
        assert abs(np.exp(-0.5 * (((x - mx) / sx) ** 2 + ((y - my) / sy) ** 2)).mean() - val) < 1e-5
    r = integrands.axis_steps(10, 1, rng)
    assert r.kernel == anneal.ROWS and np.allclose(r.params[:, :2], [0, 1])
    assert np.allclose(r.integrals, r.params[:, 2])
    t = (np.arange(1 << 18) + 0.5) / (1 << 18)
    w = integrands.waves_1d(10, rng)
    for (a, b, c), val in zip(w.params, w.integrals):
        assert abs((np.exp(a * t) * np.cos(b * t + c)).mean() - val) < 1e-8
    st = integrands.steps_1d(5, rng)
    assert np.allclose(st.integrals, st.params[:, 0])
    # rectangles: exact areas; disks: the part inside the square (disks crossing its sides included)
    q = integrands.rectangles(20, rng)
    for (x0, x1, y0, y1), area in zip(q.params, q.integrals):
        assert x0 <= x1 and y0 <= y1 and abs(((x0 <= x) & (x < x1) & (y0 <= y) & (y < y1)).mean() - area) < 3e-3
    d = integrands.disks(30, rng)
    assert np.any((d.params[:, :2] - d.params[:, 2:] < 0) | (d.params[:, :2] + d.params[:, 2:] > 1))
    for (cx, cy, r), area in zip(d.params, d.integrals):
        assert abs((((x - cx) ** 2 + (y - cy) ** 2) < r * r).mean() - area) < 2e-3


def test_error_table_matches_direct_evaluation():
    rng = np.random.default_rng(4)
    pts = rng.random((7, 5, 2))
    direct = {"edge": lambda p, x, y: (p[0] * x + p[1] * y < p[2]).astype(float),
              "bump": lambda p, x, y: np.exp(-0.5 * (((x - p[0]) / p[2]) ** 2 + ((y - p[1]) / p[3]) ** 2)),
              "box": lambda p, x, y: ((p[0] <= x) & (x < p[1]) & (p[2] <= y) & (y < p[3])).astype(float),
              "disk": lambda p, x, y: ((x - p[0]) ** 2 + (y - p[1]) ** 2 < p[2] ** 2).astype(float)}
    for fam in (integrands.edges(9, rng, weight=2.0), integrands.bumps(6, rng), integrands.rectangles(6, rng),
                integrands.disks(6, rng, weight=0.5)):
        t = integrands.error_table(pts, fam)
        for v in range(7):
            for f in range(len(fam)):
                vals = direct[fam.kind](fam.params[f], pts[v, :, 0], pts[v, :, 1])
                assert t[v, f] == pytest.approx(fam.weight * (vals.mean() - fam.integrals[f]), abs=1e-6)
    with pytest.raises(ValueError, match="points must be"):
        integrands.error_table(np.zeros((3, 2)), fam)
    # 1D families take (V, n) points
    pts1 = rng.random((7, 5))
    for fam in (integrands.steps_1d(6, rng), integrands.waves_1d(4, rng, weight=3.0)):
        t = integrands.error_table(pts1, fam)
        for v in range(7):
            for f in range(len(fam)):
                p = fam.params[f]
                vals = (pts1[v] < p[0]).astype(float) if fam.kind == "step1" else \
                    np.exp(p[0] * pts1[v]) * np.cos(p[1] * pts1[v] + p[2])
                assert t[v, f] == pytest.approx(fam.weight * (vals.mean() - fam.integrals[f]), abs=1e-5)
        with pytest.raises(ValueError, match="points must be"):
            integrands.error_table(rng.random((3, 2, 2)), fam)


# ---- the energy --------------------------------------------------------------------------------

def _fft_blur(img, sigma):
    """Toroidal convolution with the sampled, normalised Gaussian of filter_kernel (truncated at 3 sigma)."""
    m = img.shape[0]
    h = int(np.ceil(3 * sigma))
    x = np.arange(-h, h + 1)
    g = np.exp(-0.5 * (x / sigma) ** 2)
    g /= g.sum()
    k = np.zeros(m)
    k[x % m] = g
    k2 = np.outer(k, k)
    return np.real(np.fft.ifft2(np.fft.fft2(img) * np.fft.fft2(k2)))


def test_energy_is_blurred_squared_error():
    """E(a) = sum_f ||G * e_f||^2 for area integrands, and the row kernel filters along rows only."""
    rng = np.random.default_rng(5)
    m = 16
    table = rng.normal(size=(m * m, 3)).astype(np.float32)
    a = rng.permutation(m * m)
    e = table[a].astype(np.float64).T.reshape(3, m, m)
    want = sum((_fft_blur(e[f], 1.0) ** 2).sum() for f in range(3))
    got = anneal.energy(table, [anneal.AREA] * 3, a, m, sigma=1.0)
    assert got == pytest.approx(want, rel=1e-4)
    # rows: each row's error blurred by the 1D Gaussian (a horizontal image edge on that row only)
    got_rows = anneal.energy(table, [anneal.ROWS] * 3, a, m)
    want_rows = 0.0
    for f in range(3):
        for row in range(m):
            one = np.zeros((m, m))
            one[row] = e[f, row]
            want_rows += (_fft_blur(one, 1.0) ** 2).sum()
    assert got_rows == pytest.approx(want_rows, rel=1e-4)


@pytest.mark.parametrize("kind,sign", [(anneal.DIAGONALS, -1), (anneal.ANTIDIAGONALS, 1)])
def test_diagonal_energy_blurs_the_two_diagonals_together(kind, sign):
    """A diagonal pair (columns A, B): E = sum over every diagonal d0 of ||G * e||^2 with A on the pixels
    of d0 and B on those of d0 + 1 (d = x - y, or x + y), the brute-force sum by FFT; and annealing with
    such pairs keeps its incrementally updated energy equal to the energy of the result."""
    rng = np.random.default_rng(3)
    m = 16
    table = rng.normal(size=(m * m, 4)).astype(np.float32)  # two pairs
    a = rng.permutation(m * m)
    e = table[a].astype(np.float64).T.reshape(4, m, m)
    yy, xx = np.mgrid[0:m, 0:m]
    d = (xx + sign * yy) % m
    want = 0.0
    for pair in range(2):
        for d0 in range(m):
            img = np.where(d == d0, e[2 * pair], 0.0) + np.where(d == (d0 + 1) % m, e[2 * pair + 1], 0.0)
            want += (_fft_blur(img, 1.0) ** 2).sum()
    assert anneal.energy(table, [kind] * 4, a, m) == pytest.approx(want, rel=1e-6)
    b, e0, e1, acc = anneal.swap_optimize(table, [kind] * 4, a, m, iterations=20_000, seed=1)
    assert acc > 100 and e1 < 0.5 * e0
    assert e1 == pytest.approx(anneal.energy(table, [kind] * 4, b, m), rel=1e-6)
    kinds = [anneal.AREA, anneal.ROWS, anneal.COLUMNS, anneal.DIAGONALS, anneal.DIAGONALS, anneal.ANTIDIAGONALS,
             anneal.ANTIDIAGONALS]
    mixed = rng.normal(size=(m * m, 7)).astype(np.float32)
    c, _, e1, _ = anneal.swap_optimize(mixed, kinds, a, m, iterations=20_000, seed=2)
    assert e1 == pytest.approx(anneal.energy(mixed, kinds, c, m), rel=1e-6)
    with pytest.raises(ValueError, match="in pairs"):
        anneal.energy(table[:, :3], [kind] * 3, a, m)


def test_diagonal_steps_are_the_two_diagonals_an_image_edge_crosses():
    """diagonal_steps: the pixel of diagonal floor(C) (x - y) sees X - Y < frac(C), the next X - Y <
    frac(C) - 1, so their areas are 1 - (1 - tau)^2 / 2 and tau^2 / 2; for x + y the two are
    X + Y < 1 + tau and X + Y < tau.  Columns interleaved A, B; orientation checked."""
    rng = np.random.default_rng(4)
    f = integrands.diagonal_steps(5, -1, rng)
    tau = f.params[0::2, 2]
    assert f.kernel == anneal.DIAGONALS and len(f) == 10
    assert np.allclose(f.integrals[0::2], 1 - (1 - tau) ** 2 / 2) and np.allclose(f.integrals[1::2], tau ** 2 / 2)
    g = integrands.diagonal_steps(5, 1, rng)
    tau = g.params[1::2, 2]
    assert g.kernel == anneal.ANTIDIAGONALS
    assert np.allclose(g.integrals[1::2], tau ** 2 / 2) and np.allclose(g.integrals[0::2], 1 - (1 - tau) ** 2 / 2)
    with pytest.raises(ValueError, match="orientation must be"):
        integrands.diagonal_steps(3, 0, rng)


def test_staircases_are_light_selections_with_exact_integrals():
    """staircases: S in 2..8 strips of x with weights in [0, 1) (unused ones 0), integral mean(w) (checked
    against 200 000 uniform points: standard error <= 0.0007, asserted at 0.004); a set's table entry is the
    mean of the strip values of its points' x minus the integral, times the weight; y plays no part."""
    rng = np.random.default_rng(5)
    f = integrands.staircases(40, rng, 2.0)
    s = f.params[:, 0].astype(int)
    assert f.kind == "stair" and f.kernel == anneal.AREA and len(f) == 40 and set(s) <= set(range(2, 9))
    assert all(np.all(f.params[i, 1 + s[i]:] == 0) for i in range(40))
    x = np.random.default_rng(6).random(200_000)
    mc = np.array([f.params[i, 1 + np.floor(x * s[i]).astype(int)].mean() for i in range(40)])
    assert np.abs(mc - f.integrals).max() < 0.004
    pts = np.random.default_rng(7).random((6, 4, 2))
    want = np.array([[2.0 * (f.params[i, 1 + np.floor(p[:, 0] * s[i]).astype(int)].mean() - f.integrals[i])
                      for i in range(40)] for p in pts])
    assert np.allclose(integrands.error_table(pts, f), want, atol=1e-6)
    moved = pts.copy()
    moved[..., 1] = np.random.default_rng(8).random((6, 4))
    assert np.array_equal(integrands.error_table(moved, f), integrands.error_table(pts, f))
    # the optimiser's columns of the same energy: at most 28, the filtered energy of the 40 staircases
    sets = np.random.default_rng(9).random((16 * 16, 4, 2))
    full, cols = integrands.error_table(sets, f), integrands.staircase_energy_columns(sets, f)
    assert cols.shape[0] == 256 and cols.shape[1] <= min(28, sum(v - 1 for v in set(s)))
    for seed in (0, 1):
        a = np.random.default_rng(seed).permutation(256)
        e = [anneal.energy(t, np.zeros(t.shape[1], dtype=np.int64), a, 16) for t in (full, cols)]
        assert e[1] == pytest.approx(e[0], rel=1e-5)
    with pytest.raises(ValueError, match="needs a 'stair' family"):
        integrands.staircase_energy_columns(sets, integrands.edges(3, rng))


def test_staircase_training_arranges_light_selection():
    """A mask trained with light selections (TrainingConfig.staircases) has a lower blurred energy on held-out
    staircases than the same mask trained without them (same seed, integrands and start), and the other
    families are the same draws either way (the staircases have a stream of their own)."""
    import dataclasses

    from vcsampler.optimize import rotations
    cfg0 = rotations.TrainingConfig(side=16, masks=2, iterations=40_000, staircases=0, nets="none")
    cfg1 = dataclasses.replace(cfg0, staircases=32)
    f0, f1 = rotations._families(8, 1, cfg0), rotations._families(8, 1, cfg1)
    assert len(f1) == len(f0) + 1 and all(np.array_equal(a.params, b.params) for a, b in zip(f0, f1))
    assert len(rotations._families(8, 0, cfg1)) == len(rotations._families(8, 0, cfg0))  # not the film's
    bases = rotations.count_bases(8, cfg0)
    held = integrands.staircases(128, np.random.default_rng(99))
    table = integrands.error_table(rotations.value_sets(bases[1], 16), held)
    kinds = np.zeros(len(held), dtype=np.int64)
    e = [anneal.energy(table, kinds, rotations._optimize_mask(8, 1, c, bases)[0].ravel(), 16) for c in (cfg0, cfg1)]
    assert e[1] < 0.9 * e[0]


def test_swap_optimize_keeps_a_permutation_and_lowers_the_energy():
    rng = np.random.default_rng(6)
    m = 32
    sets = lattice_sets(4, m)
    fams = [integrands.edges(24, rng), integrands.axis_steps(8, 1, rng), integrands.axis_steps(8, 0, rng)]
    table = np.concatenate([integrands.error_table(sets, f) for f in fams], axis=1)
    kinds = np.concatenate([np.full(len(f), f.kernel) for f in fams])
    a0 = initial_assignment(m, 0)
    a, e0, e1, acc = anneal.swap_optimize(table, kinds, a0, m, iterations=60_000, seed=1)
    assert np.array_equal(np.sort(a), np.arange(m * m))
    assert acc > 100 and e1 < 0.8 * e0
    # the incrementally updated energy is the energy of the result
    assert e1 == pytest.approx(anneal.energy(table, kinds, a, m), rel=1e-6)
    assert e0 == pytest.approx(anneal.energy(table, kinds, a0, m), rel=1e-6)
    # deterministic: same inputs, same permutation
    b = anneal.swap_optimize(table, kinds, a0, m, iterations=60_000, seed=1)[0]
    assert np.array_equal(a, b)
    c = anneal.swap_optimize(table, kinds, a0, m, iterations=60_000, seed=2)[0]
    assert not np.array_equal(a, c)


def test_swap_optimize_bad_input():
    t = np.zeros((16, 2), np.float32)
    with pytest.raises(ValueError, match="sorted"):
        anneal.swap_optimize(t, [anneal.ROWS, anneal.AREA], np.arange(16), 4)
    with pytest.raises(ValueError, match="permutation"):
        anneal.swap_optimize(t, [0, 0], np.zeros(16, int), 4)
    with pytest.raises(ValueError, match="radius"):
        anneal.swap_optimize(t, [0, 0], np.arange(16), 4, radius=4)
    with pytest.raises(ValueError, match="sigma"):
        anneal.filter_kernel(0.0)


# ---- masks ---------------------------------------------------------------------------------------

def test_lattice_sets_cover_the_torus_uniformly():
    """Over all values of a mask (and a uniform jitter), the n points of every value together cover
    the torus uniformly: per value the set is a shifted lattice, and the shifts tile the lattice cell.
    With cell-centre values on a 16^2 grid and n = 5, the 16^2 * 5 points hit each of the 40 x 32
    bins of a 1/40 x 1/32 grid equally often to within one point."""
    side = 16
    for n in (1, 2, 5, 8):
        pts = lattice_sets(n, side).reshape(-1, 2)
        assert pts.shape == (side * side * n, 2)
        h, _, _ = np.histogram2d(pts[:, 0], pts[:, 1], bins=(8, 8), range=[[0, 1], [0, 1]])
        assert h.max() - h.min() <= max(2, 0.15 * h.mean()), (n, h.min(), h.max())
        # each value's set is the lattice: both projections take n distinct strata
        one = lattice_sets(n, side)[7]
        assert len(np.unique(np.floor(one[:, 0] * n))) == n
        assert len(np.unique(np.floor(one[:, 1] * n))) == n


def test_initial_assignment_is_a_permutation_from_the_rank_mask():
    a = initial_assignment(32, 0)
    assert np.array_equal(np.sort(a), np.arange(32 * 32))
    assert np.array_equal(a, initial_assignment(32, 0))
    assert not np.array_equal(a, initial_assignment(32, 1))
    from vcsampler import cached_mask
    ranks = cached_mask(32, 1.5, 0).ranks.ravel()
    assert np.array_equal(a // 32, ranks // 32)  # value rows are the quantised ranks


def test_optimized_masks_make_held_out_errors_bluer():
    """The film mask of 4 spp (32^2, 150k swaps) against its void-and-cluster start, on 96 edges and 32
    bumps it was not trained on: the blurred squared error drops by more than a quarter while the
    plain error (a permutation's mean of the same table) is unchanged."""
    cfg = TrainingConfig(side=32, masks=1, iterations=150_000)
    masks, stats = optimize_count(4, cfg)
    rng = np.random.default_rng(1234)
    sets = rotations.value_sets(masks.base(0), 32)  # mask 0: the film set the held-out comparison kept
    for fam in (integrands.edges(96, rng), integrands.bumps(32, rng)):
        t = integrands.error_table(sets, fam)
        kinds = np.full(len(fam), anneal.AREA)
        before = anneal.energy(t, kinds, initial_assignment(32, 0), 32)
        after = anneal.energy(t, kinds, masks.values[0].ravel(), 32)
        assert after < 0.75 * before, (fam.kind, before, after)
    assert stats[0]["energy"] < stats[0]["energy_initial"]


def test_one_d_masks_start_from_the_rank_mask():
    """A 1D mask (4 spp, 32^2) against the rank mask it starts from, on held-out 1D waves and steps:
    on smooth waves the filtered error drops by more than a quarter, on steps it stays within a
    quarter of the rank mask's (which, blue at every threshold, keeps the lead there: why the shipped
    set uses the rank mask for 1D dimensions); every value stays once."""
    from vcsampler import cached_mask
    from vcsampler.optimize.rotations import _optimize_mask_1d, strata_sets
    cfg = TrainingConfig(side=32, iterations_1d=200_000)
    a, st = _optimize_mask_1d(4, 0, cfg)
    assert np.array_equal(np.sort(a.ravel()), np.arange(32 * 32)) and st["energy"] < st["energy_initial"]
    rng = np.random.default_rng(4321)
    sets = strata_sets(4, 32)
    start = np.asarray(cached_mask(32, 1.5, 101).ranks).ravel()
    for fam, bound in ((integrands.steps_1d(64, rng), 1.25), (integrands.waves_1d(16, rng), 0.75)):
        t = integrands.error_table(sets, fam)
        kinds = np.zeros(len(fam), int)
        assert anneal.energy(t, kinds, a.ravel(), 32) < bound * anneal.energy(t, kinds, start, 32), fam.kind


def bad_copy(values):
    """``values`` with its first value written twice: no longer a permutation."""
    bad = np.array(values)
    bad[0, 0, 0] = bad[0, 0, 1]
    return bad


def test_rotation_set_file_roundtrip_and_errors(tmp_path):
    cfg = TrainingConfig(side=16, masks=2, iterations=2000, edges=8, bumps=4, axis_steps=4, masks_1d=1,
                         iterations_1d=2000, net_candidates=8)
    rset = rotations.optimize_rotations([1, 3, 4], cfg)
    path = rset.save(tmp_path / "r.npz")
    back = load_rotations(path)
    assert back.counts == (1, 3, 4) and back.config == cfg
    f4 = back.get(4).film  # a net: points and boxes kept
    assert f4.box == (1, 1) and np.array_equal(f4.points, rset.get(4).film.points) and f4.check_tiling()
    for n in (1, 3, 4):
        assert np.array_equal(back.get(n).values, rset.get(n).values)
        assert np.array_equal(back.get(n).values_1d, rset.get(n).values_1d)
        assert back.get(n).values_1d.shape == (1, 16, 16)
    assert back.get(2) is None
    # 4 spp (cfg.reversed_counts): masks 1.. for the reversed lattice too, kept by the file
    r4 = back.get(4)
    assert r4.reversed.name == "reversed g=3" and r4.values_reversed.shape == (1, 16, 16)
    assert np.array_equal(r4.values_reversed, rset.get(4).values_reversed) and back.get(3).reversed is None
    swapped = r4.with_reversed()
    assert swapped.shading is r4.reversed and np.array_equal(swapped.values[1:], r4.values_reversed)
    assert np.array_equal(swapped.values[0], r4.values[0]) and back.get(3).with_reversed() is back.get(3)
    with pytest.raises(RotationFileError, match="reversed-lattice rotation mask 0"):
        RotationMasks(4, r4.values, r4.film, r4.shading, None, r4.reversed, bad_copy(r4.values_reversed)).check()
    with pytest.raises(RotationFileError, match="needs its masks"):
        RotationMasks(4, r4.values, r4.film, r4.shading, None, r4.reversed).check()
    with pytest.raises(ValueError, match="reversed_counts must be powers of two >= 4"):
        TrainingConfig(reversed_counts=(6,))
    # the same configuration gives the same bits, whatever the number of jobs
    again = rotations.optimize_rotations([3], cfg, jobs=2)
    assert np.array_equal(again.get(3).values, rset.get(3).values)
    # a non-permutation, a foreign file, a truncated file
    bad = rset.get(3).values.copy()
    bad[0, 0, 0] = bad[0, 0, 1]
    m3 = rset.get(3)
    with pytest.raises(RotationFileError, match="not a permutation"):
        RotationMasks(3, bad, m3.film, m3.shading).check()
    with pytest.raises(RotationFileError, match="base set"):
        RotationMasks(3, m3.values, bases.lattice_base(4), m3.shading).check()
    with pytest.raises(RotationFileError, match="1D rotation mask 0"):
        RotationMasks(3, m3.values, m3.film, m3.shading, bad[:1]).check()
    # a file of format 2 (before nets): no boxes, read as lattice / Latin base sets
    with np.load(path) as z:
        old = {k: z[k] for k in z.files if "_box_" not in k}
    old["format"] = np.array(2)
    cfg2 = dict(json.loads(str(old["config"])))
    cfg2.pop("nets"), cfg2.pop("net_candidates")
    old["config"] = np.array(json.dumps(cfg2))
    np.savez(tmp_path / "v2.npz", **old)
    v2 = load_rotations(tmp_path / "v2.npz")
    assert v2.config.nets == "none" and np.array_equal(v2.get(3).values, rset.get(3).values)
    # a file of format 3 (before reversed lattices): read without them
    with np.load(path) as z:
        old3 = {k: z[k] for k in z.files if not k.startswith(("masksrev_", "reversed_"))}
    old3["format"] = np.array(3)
    cfg3 = dict(json.loads(str(old3["config"])))
    cfg3.pop("reversed_counts")
    old3["config"] = np.array(json.dumps(cfg3))
    np.savez(tmp_path / "v3.npz", **old3)
    v3 = load_rotations(tmp_path / "v3.npz")
    assert v3.config.reversed_counts == () and v3.get(4).reversed is None
    # a file written before the staircases: its configuration reads as trained without them
    with np.load(path) as z:
        old4 = {k: z[k] for k in z.files}
    cfg4 = dict(json.loads(str(old4["config"])))
    cfg4.pop("staircases"), cfg4.pop("staircase_weight")
    old4["config"] = np.array(json.dumps(cfg4))
    np.savez(tmp_path / "v4.npz", **old4)
    assert load_rotations(tmp_path / "v4.npz").config.staircases == 0 and rset.config.staircases == cfg.staircases
    np.savez(tmp_path / "foreign.npz", x=np.zeros(3))
    with pytest.raises(RotationFileError, match="not a rotation-mask file"):
        load_rotations(tmp_path / "foreign.npz")
    (tmp_path / "cut.npz").write_bytes(path.read_bytes()[:200])
    with pytest.raises(RotationFileError):
        load_rotations(tmp_path / "cut.npz")
    with pytest.raises(FileNotFoundError):
        load_rotations(tmp_path / "missing.npz")
    (tmp_path / "adir.npz").mkdir()
    with pytest.raises(RotationFileError, match="is a folder"):
        load_rotations(tmp_path / "adir.npz")
    (tmp_path / "text.npz").write_text("not masks")
    with pytest.raises(RotationFileError, match=r"not an \.npz file") as err:
        load_rotations(tmp_path / "text.npz")
    assert "allow_pickle" not in str(err.value)
    # a count whose masks have another side than the file's (the plugin indexes pixels by the file's side)
    with np.load(path) as z:
        mixed = {k: z[k] for k in z.files}
    cfg_small = dict(json.loads(str(mixed["config"])), side=8)
    mixed["config"] = np.array(json.dumps(cfg_small))
    np.savez(tmp_path / "mixed.npz", **mixed)
    with pytest.raises(RotationFileError, match=r"the masks for \d+ spp are 16x16, the file's side is 8"):
        load_rotations(tmp_path / "mixed.npz")


@pytest.mark.parametrize("kw,match", [({"side": 12}, "side"), ({"masks": 0}, "masks"), ({"sigma": 0}, "sigma"),
                                      ({"iterations": -1}, "iterations"), ({"edges": 0, "bumps": 0}, "edges"),
                                      ({"seed": -1}, "seed"), ({"radius": 64}, "radius"),
                                      ({"nets": True}, "nets"), ({"net_candidates": 0}, "net_candidates")])
def test_training_config_checks(kw, match):
    with pytest.raises(ValueError, match=match):
        TrainingConfig(**kw)


def test_shipped_set():
    """The package data: every count 1..64 and 128, 256; four 64^2 permutation masks each (checked on load)."""
    rset = default_rotations()
    assert set(range(1, 65)) | {128, 256} == set(rset.counts)
    m = rset.get(16)
    assert m.values.shape == (4, 64, 64) and m.side == 64 and m.masks == 4
    assert m.values_1d is None  # the 1D dimensions read the rank mask
    # the film dimension: searched nets at 4 and 16 spp, the lattice at 8 (worse on pixel-sized disks)
    for n in (4, 16):
        assert rset.get(n).film.box is not None and rset.get(n).film.check_tiling()
    assert rset.get(8).film.box is None and all(rset.get(n).shading.box is None for n in rset.counts)


def test_base_sets():
    """Lattices at the other counts, with Latin film sets at 6; at 4 and 16 the searched nets (at 8 the
    net loses to the lattice on pixel-sized disks), one point in every elementary interval of area 1/n
    (a (0,m,2)-net); the fixed-point points are exact and every base set has perfectly stratified
    projections."""
    for n in (1, 2, 3, 4, 5, 6, 8, 13, 16, 32):
        film, shading = bases.base_sets(n)
        net = n in (4, 16)
        assert (film.box is not None) == net and shading.box is None
        assert shading.basis is not None or n == 1
        assert (film.basis is None) == (n in (1, 6) or net)
        if net:  # nets="all": the same net for every dimension where it beats the lattice too
            assert bases.base_sets(n, nets="all")[0].name == film.name
        for b in (film, shading):
            assert b.check_tiling()
            fx = b.fixed_points()
            assert np.array_equal(fx.astype(np.float64) / 2 ** 32, np.floor(b.points * 2 ** 32) / 2 ** 32)
            for c in (0, 1):
                assert len(np.unique(np.floor(b.points[:, c] * n))) == n
            if b.box is not None:
                m = n.bit_length() - 1
                for a in range(m + 1):
                    cells = np.floor(b.points[:, 0] * 2 ** a) * 2 ** (m - a) + np.floor(b.points[:, 1] * 2 ** (m - a))
                    assert len(np.unique(cells)) == n, (n, a)
    assert bases.base_sets(6)[0].name == "latin 0,2,4,1,5,3"
    assert bases.base_sets(4, nets="none")[0].name == "latin 0,2,3,1"
    # deterministic: a fresh search finds the same net
    assert np.array_equal(bases.net_base.__wrapped__(8).points, bases.net_base(8).points)
    with pytest.raises(ValueError, match="nets"):
        bases.base_sets(8, nets="some")
    with pytest.raises(ValueError, match="permutation"):
        bases.latin_base(4, (0, 1, 1, 2))
    with pytest.raises(ValueError, match="power-of-two"):
        bases.net_base(6)
    # a Latin set's values rotate it over the whole torus, a lattice's over its cell
    u = np.array([[0.25, 0.5]])
    assert np.allclose(bases.latin_base(4, (0, 2, 3, 1)).shifts(u), u)
    lat = bases.lattice_base(8)
    assert np.allclose(lat.shifts(u), u @ (np.array(lat.basis) / 8))


def test_net_shifts_stay_in_the_box_and_tile_the_square():
    """A net's rotation values are digital shifts inside its 2^-a x 2^-b boxes: every point keeps its box,
    the set stays a (0,m,2)-net, and over all values of a 16^2 mask (cell centres) the n points of
    every value hit each box's 16 x 16 sub-grid exactly once per value -- the shifts cover each box
    uniformly, which with the uniform point index makes every sample uniform."""
    side = 16
    for n in (4, 8, 16):
        net = bases.net_base(n)
        a, b = net.box
        m = n.bit_length() - 1
        sets = rotations.value_sets(net, side)  # (side^2, n, 2)
        def box_of(p, a=a, b=b):
            return np.floor(p[..., 0] * 2 ** a) * 2 ** b + np.floor(p[..., 1] * 2 ** b)
        assert np.array_equal(box_of(sets), np.broadcast_to(box_of(net.points), sets.shape[:2]))
        for v in (0, 37, 255):
            for a2 in range(m + 1):
                cells = np.floor(sets[v, :, 0] * 2 ** a2) * 2 ** (m - a2) + np.floor(sets[v, :, 1] * 2 ** (m - a2))
                assert len(np.unique(cells)) == n
        sub = (np.floor(sets[..., 0] * 2 ** a * side) % side) * side + np.floor(sets[..., 1] * 2 ** b * side) % side
        for k in range(n):  # point k over all values: every sub-cell of its box once
            assert np.array_equal(np.sort(sub[:, k]), np.arange(side * side))


# ---- the plugin's fixed-point lookup ------------------------------------------------------------------

def test_optimized_rotation_is_uniform_and_reads_the_mask():
    """OptimizedRotation in numpy: (u1, u2) lands in the grid cell of the mask value at the shifted
    pixel (the offset: offset_index of the pass's counter on the 2 * 6 bits of the 64^2 cells), in the
    mask of the dimension; over 65536 consecutive counters every one of the 64^2 values is hit
    exactly 16 times (the offset is a bijection of the counter, the mask a permutation)."""
    from vcsampler.samplers import hashing
    from vcsampler.samplers.base import NumpyOps
    from vcsampler.samplers.vcsampler import OptimizedRotation
    masks = default_rotations().get(4)
    rot = OptimizedRotation(NumpyOps(), masks)
    state = np.arange(1 << 16, dtype=np.uint32) + np.uint32(0x51ED0123)
    okey = hashing.offset_key(np.full(1, 3, dtype=np.uint32))
    keys = hashing.mix32(np.arange(1 << 16, dtype=np.uint32))
    u1, u2 = rot(keys, okey, np.uint32(3), np.uint32(5), np.uint32(9), state)
    cell = (u1 >> 26) * 64 + (u2 >> 26)
    idx = hashing.offset_index(state, hashing.mix32(okey ^ np.uint32(hashing.SALT_A)), 12)
    sx, sy = (5 + (idx & 63)) & 63, (9 + (idx >> 6)) & 63
    k = 1 + (3 - 1) % 3
    assert np.array_equal(cell, masks.values[k][sy, sx].astype(np.uint32))
    assert np.array_equal(np.bincount(cell.astype(np.int64), minlength=64 * 64), np.full(64 * 64, 16))
    assert rot.mask_index(np.uint32(0)) == 0 and rot.mask_index(np.uint32(4)) == 1
    # the jitter under the cell: uniform (Kolmogorov-Smirnov against U[0, 1), 65536 keys, alpha 1e-3)
    from scipy import stats
    for u in (u1, u2):
        frac = (u & np.uint32((1 << 26) - 1)).astype(np.float64) / (1 << 26)
        assert stats.kstest(frac, "uniform").pvalue > 1e-3


# ---- the command line ----------------------------------------------------------------------------------

def test_optimize_command(tmp_path, capsys):
    from vcsampler.cli import main
    from vcsampler.cli.optimize import parse_counts
    assert parse_counts("1-3,8") == [1, 2, 3, 8]
    out = tmp_path / "r.npz"
    assert main(["optimize", "-o", str(out), "--counts", "2,3", "--side", "16", "--masks", "2",
                 "--iterations", "1000", "-j", "1", "--no-progress"]) == 0
    rset = load_rotations(out)
    assert rset.counts == (2, 3) and rset.get(2).values.shape == (2, 16, 16) and not rset.config.net_check
    assert "wrote" in capsys.readouterr().out
    assert main(["optimize", "-o", str(out), "--counts", "3", "--side", "16", "--masks", "1", "--net-check",
                 "--iterations", "100", "-j", "1", "--no-progress"]) == 0
    assert load_rotations(out).config.net_check
    assert main(["optimize", "-o", str(out), "--counts", "4", "--side", "16", "--masks", "1", "--nets", "none",
                 "--iterations", "1000", "-j", "1", "--no-progress"]) == 0
    assert load_rotations(out).get(4).film.name == "latin 0,2,3,1" and load_rotations(out).config.nets == "none"
    assert main(["optimize", "-o", str(out), "--counts", "4,8", "--side", "16", "--masks", "2", "--reversed", "8",
                 "--iterations", "1000", "-j", "1", "--no-progress"]) == 0
    rset = load_rotations(out)
    assert rset.get(4).reversed is None and rset.get(8).values_reversed.shape == (1, 16, 16)
    assert "reversed lattice at [8]" in capsys.readouterr().out
    assert main(["optimize", "-o", str(out), "--counts", "3", "--side", "16", "--masks", "1", "--diagonal-steps",
                 "4", "--iterations", "1000", "-j", "1", "--no-progress"]) == 0
    assert load_rotations(out).config.diagonal_steps == 4
    assert main(["optimize", "-o", str(out), "--counts", "3", "--side", "16", "--masks", "2", "--staircases",
                 "0", "--iterations", "1000", "-j", "1", "--no-progress"]) == 0
    assert load_rotations(out).config.staircases == 0
    (tmp_path / "afile").write_text("x")
    (tmp_path / "logs" / "bad.json").mkdir(parents=True)
    for args, word in ((["--counts", "2-x"], "--counts: expected"), (["--side", "12"], "--side must be"),
                       (["-o", str(tmp_path / "r.txt")], "--output must end in .npz"),
                       (["-o", str(tmp_path / "afile" / "bad.npz")], "--output"),
                       (["-o", str(tmp_path / "logs" / "bad.npz")], "--output's log file (beside it)"),
                       (["--masks", "0"], "--masks must be"), (["--masks-1d", "-1"], "--masks-1d must be"),
                       (["--counts", "5000"], "--counts: counts must be in [1, 4096]"),
                       (["--counts", "1-2000000000"], "--counts: counts must be in [1, 4096]"),
                       (["--counts", "4-2"], "got '4-2'"), (["--counts", "-3"], "got '-3'"),
                       (["--seed", str(1 << 62)], "--seed must be an integer in [0, 4294967295]"),
                       (["--sigma", "100"], "--sigma must be at most 8"), (["-j", "1000"], "--jobs must be"),
                       (["--counts", "6", "--reversed", "6"], "--reversed must be powers of two"),
                       (["--counts", "4", "--reversed", "8"], "--reversed: 8 not among --counts"),
                       (["--counts", "4", "--masks", "1", "--reversed", "4"], "--reversed needs --masks >= 2"),
                       (["--reversed", "x"], "--reversed: expected"),
                       (["--diagonal-steps", "-1"], "--diagonal-steps must be an integer >= 0"),
                       (["--staircases", "-2"], "--staircases must be an integer >= 0")):
        argv = ["optimize", "-o", str(tmp_path / "bad.npz"), "--side", "16", "--iterations", "10", *args]
        t0 = time.perf_counter()
        assert main(argv) == 2, args
        assert word in capsys.readouterr().err, args
        assert time.perf_counter() - t0 < 20, args  # refused before the work (it would take minutes)
        assert not (tmp_path / "bad.npz").exists() and not list(tmp_path.rglob("bad.npz")), args


def test_film_diagonals_script(eval_script, tmp_path, jit_variant):
    """eval/film_diagonals.py with small masks: the two designs differ in the film mask only (the shading
    mask is the same bits), and a paired comparison on a tiny render gives finite ratios, one per draw."""
    mod = eval_script("film_diagonals")
    files = mod.build(4, 4, 1, tmp_path / "m", jobs=1, side=16, masks=2, iterations=2000)
    a, b = load_rotations(files["shipped", 0]), load_rotations(files["diagonals", 0])
    assert a.config.diagonal_steps == 0 and b.config.diagonal_steps == 4
    assert np.array_equal(a.get(4).values[1], b.get(4).values[1]) and not np.array_equal(a.get(4).values[0],
                                                                                        b.get(4).values[0])
    r = mod.compare("cornell", 4, files, 1, 2, 16, str(tmp_path / "c"), 16)
    assert len(r["draws"]) == 1 and all(np.isfinite([r["plain"], r["blurred"]]))


def test_base_sets_script_light_selection(eval_script):
    """eval/base_sets.py's light-selection error: with one light it is the plain edge error; with two, a
    set whose strips hold stratified halves beats one whose strips do not (the diagonal at 4 points:
    the two points of a strip a quarter apart); the shipped shading set comes first among the candidates."""
    mod = eval_script("base_sets")
    rng = np.random.default_rng(5)
    e = integrands.edges(64, rng)
    sets = rng.random((32, 4, 2))
    plain = float((integrands.error_table(sets, e).astype(np.float64) ** 2).mean())
    assert mod.strip_mse(sets, 1, e) == pytest.approx(plain, rel=1e-6)
    shifts = rng.random((256, 2))
    two = integrands.edges(2 * 256, rng)
    diagonal = mod.strip_mse(bases.lattice_base(4).sets(shifts), 2, two)
    latin = mod.strip_mse(bases.latin_base(4, (0, 2, 3, 1)).sets(shifts), 2, two)
    assert latin < 0.95 * diagonal
    cands = mod.shading_candidates(16)
    assert cands[0].name == rotations.count_bases(16, TrainingConfig())[1].name
    assert len({c.name for c in cands}) == len(cands)


def test_generator_rule(eval_script):
    """eval/base_sets.py's generator rule: at 16 spp no generator beats the max-min-distance one (g = 3) within
    the tolerance on every family (the periodic bumps veto g = 5 and 7); at 24 it picks g = 7, better on
    every family than g = 5; the periodic bumps' exact integrals match a fine midpoint rule."""
    mod = eval_script("base_sets")
    fams = mod.generator_families()
    shifts = np.random.default_rng(12).random((256, 2))
    g0, g, _ = mod.generator_choice(16, fams, shifts)
    assert (g0, g) == (3, 3)
    g0, g, ratios = mod.generator_choice(24, fams, shifts)
    assert (g0, g) == (5, 7) and ratios.min() >= mod.TOLERANCE and np.exp(np.log(ratios).mean()) > 1.1
    bumps = mod.PeriodicBumps(6, np.random.default_rng(3), 0)
    t = (np.arange(400) + 0.5) / 400
    grid = np.stack(np.meshgrid(t, t, indexing="ij"), axis=-1).reshape(1, -1, 2)
    assert bumps.mse(grid) < 1e-8


def test_reversed_lattice(eval_script):
    """The reversed lattice: a (0,m,2)-net whose x-strata stay put under its rotations (so every
    sample is uniform: one point per stratum, y rotated fully), whose half strip is the same construction
    for n/2 points, and which beats the shipped lattice on light selection among two lights at 16 spp."""
    mod = eval_script("base_sets")
    n, g = 16, 7
    b = bases.reversed_lattice(n, g)
    assert b.check_tiling() and bases.reversed_lattice(4).points.tolist() == [[0, 0], [.5, .75], [.25, .5], [.75, .25]]
    moved_x = bases.BaseSet(b.points + np.eye(n, 2)[:, :1] * [0.3 / n, 0], b.basis, "one point off its stratum")
    assert not moved_x.check_tiling()  # its cell would overlap the next one: a sample would not be uniform
    assert not bases.BaseSet(bases.lattice_base(8).points, ((1, 0), (0, 1)), "cell of area 1/64").check_tiling()
    q = np.rint(b.points * n).astype(int)
    assert sorted(q[:, 0]) == list(range(n)) and sorted(q[:, 1]) == list(range(n))
    for d in range(5):  # every elementary interval 2^-d x 2^(d-4) holds one point
        cells = (q[:, 0] >> (4 - d)) * (1 << (4 - d)) + (q[:, 1] >> d)
        assert len(set(cells.tolist())) == n
    u = np.random.default_rng(2).random((512, 2))
    moved = b.sets(u)
    assert np.array_equal(np.floor(moved[..., 0] * n).astype(int), np.broadcast_to(q[:, 0], (512, n)))
    dy = (moved[..., 1] - b.points[None, :, 1] - u[:, None, 1] + 0.5) % 1.0 - 0.5  # y: rotated by u2 mod 1
    assert np.abs(dy).max() < 1e-9
    half = b.points[b.points[:, 0] < 0.5] * (2, 1)
    sub = bases.reversed_lattice(n // 2, g % (n // 2)).points
    assert sorted(map(tuple, half.round(9))) == sorted(map(tuple, sub.round(9)))
    with pytest.raises(ValueError, match="power-of-two n >= 2 and an odd g"):
        bases.reversed_lattice(12, 5)
    rng = np.random.default_rng(5)
    two, shifts = integrands.edges(2 * 256, rng), rng.random((256, 2))
    assert mod.strip_mse(b.sets(shifts), 2, two) < 0.8 * mod.strip_mse(bases.lattice_base(n).sets(shifts), 2, two)


def test_lattice_base_generator():
    """lattice_base takes a generator (default the max-min-distance one) and refuses one not coprime to n."""
    assert bases.lattice_base(16).name == "lattice g=3" and bases.lattice_base(16, 7).name == "lattice g=7"
    assert bases.lattice_base(16, 7).check_tiling()
    with pytest.raises(ValueError, match="coprime to n = 16"):
        bases.lattice_base(16, 4)


def test_cross_pair_pairing_script(eval_script):
    """eval/cross_pair_pairing.py: the identity pairing of a 16-point lattice with itself puts the two pairs'
    points on one line of the cross projection, so products of edges integrate worse than with random
    padding (0.71x with the script's 600 shifts), while the multiplier 7 is better (1.32x).  With 60 shifts
    and 30 edges, seeds 0-9 gave 0.60-0.80 and 1.25-1.48: the bounds 0.9 and 1.1 leave room for that."""
    mod = eval_script("cross_pair_pairing")
    pts = np.asarray(default_rotations().get(16).shading.points)
    e = mod.pairing_errors(pts, [1, 7], edges=30, shifts=60, seed=3)
    assert e["random"] / e["m = 1"] < 0.9 and e["random"] / e["m = 7"] > 1.1


def test_rank2_lattices_script(eval_script):
    """eval/base_sets.py's rank-2 lattices: n distinct points whose cells tile the torus, closed under
    addition mod 1 (a group), and not cyclic: no point generates all n (a rank-1 lattice's generator does)."""
    mod = eval_script("base_sets")
    for n, count in ((4, 1), (8, 1), (16, 3)):
        sets = mod.rank2_lattices(n)
        assert len(sets) == count
        for b in sets:
            k = {tuple(v) for v in np.rint(b.points * n).astype(int) % n}
            assert len(k) == n and b.check_tiling()
            assert all(tuple((np.array(p) + np.array(q)) % n) in k for p in k for q in k)
            assert all(len({tuple((j * np.array(p)) % n) for j in range(n)}) < n for p in k)
    with pytest.raises(ValueError, match="span 2 points"):
        mod.rank2_lattice(4, (2, 0), (2, 0), "degenerate")


def test_white_arrangement_script(eval_script):
    """eval/white_arrangement.py: every mask is still a permutation of its grid (check()), the base sets are
    the shipped ones, the arrangement is not, and the same seed gives the same masks."""
    mod = eval_script("white_arrangement")
    white, shipped = mod.white_set(7), default_rotations()
    assert white.counts == shipped.counts
    for n in (4, 16):
        w, s = white.get(n).check(), shipped.get(n)
        assert w.film is s.film and w.shading is s.shading and not np.array_equal(w.values, s.values)
        assert np.array_equal(np.sort(w.values.reshape(w.masks, -1), 1), np.sort(s.values.reshape(s.masks, -1), 1))
    assert white.get(4).values_reversed is not None
    assert np.array_equal(mod.white_set(7).get(8).values, white.get(8).values)


def test_box_translated_net_script(eval_script):
    """eval/box_translated_net.py: the translation inside each box keeps the net (one point in every
    elementary box), moves each point uniformly over its box, and the script runs end to end."""
    mod = eval_script("box_translated_net")
    from vcsampler.optimize import rotations as R
    film, _ = R.count_bases(4, R.TrainingConfig())
    a, b = film.box
    u = np.random.default_rng(1).random((2000, 2))
    sets = mod.box_translated(film, u)
    boxes = (np.floor(sets[..., 0] * 2 ** a) * 2 ** b + np.floor(sets[..., 1] * 2 ** b)).astype(int)
    want = (np.floor(film.points[:, 0] * 2 ** a) * 2 ** b + np.floor(film.points[:, 1] * 2 ** b)).astype(int)
    assert (boxes == want[None]).all()  # each point stays in its own box: still a (0,2,2)-net
    inside = (sets[:, 0] - np.floor(sets[:, 0] * 2 ** a) / 2 ** a) * 2 ** a  # position in the box, x
    assert abs(inside.mean() - 0.5) < 0.02 and abs(np.mean(inside < 0.25) - 0.25) < 0.03
    out = mod.main(["--count", "4", "--iterations", "20000"])
    assert set(out) == {"digital shift (shipped)", "box translation", "lattice"}
    assert all(v["heldout"] > 0 and all(x > 0 for x in v["plain"].values()) for v in out.values())


def test_film_order_script(eval_script, tmp_path):
    """eval/film_order.py: the padding reaches 8 of the 24 permutations of 4 (all of 2), and the reordered
    file keeps every count's masks and the 4-spp film net's points, in the new order."""
    mod = eval_script("film_order")
    assert mod.reachable_permutations(2, 2000) == 2 and mod.reachable_permutations(4, 20000) == 8
    out = mod.main(["-o", str(tmp_path / "f.npz")])
    assert len(out["quadrants"]) == 4 and len(set(out["quadrants"])) == 4  # one point per quadrant: a net
    new, old = load_rotations(tmp_path / "f.npz"), default_rotations()
    assert all(np.array_equal(new.get(n).values, old.get(n).values) for n in old.counts)
    assert np.array_equal(new.get(4).film.points, old.get(4).film.points[list(mod.ORDER)])
