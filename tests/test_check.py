"""Tests of the sampler battery: the statistics on synthetic arrays, the Mitsuba glue, the CLI.

Statistical tests use fixed seeds.  Tolerances: a battery on i.i.d. uniform values must PASS (Holm
keeps the family-wise false-alarm rate at alpha = 0.001, and the seeds are fixed, so the outcome is
deterministic); injected defects are sized far above the detection limit (each assertion notes the
z-score it relies on).
"""
import json

import numpy as np
import pytest

from vcsampler import check
from vcsampler.check import FAIL, INFO, PASS
from vcsampler.points.sobol import sobol_02


def _by(results, family, subject=None):
    out = [r for r in results if r.family == family and (subject is None or r.subject == subject)]
    assert out, (family, subject)
    return out


def _stratified_synthetic(rng, K, P, S, D):
    """Per pixel, each dimension pair (2j, 2j+1) jittered on a sqrt(S) grid, random stratum order."""
    n = int(round(np.sqrt(S)))
    x = np.empty((K, P * S, D), np.float32)
    cells = np.arange(S)
    for d in range(0, D, 2):
        perm = np.argsort(rng.random((K, P, S)), axis=2)          # independent random order per pixel
        cx, cy = cells[perm] % n, cells[perm] // n
        jx, jy = rng.random((K, P, S)), rng.random((K, P, S))
        x[:, :, d] = ((cx + jx) / n).reshape(K, -1)
        if d + 1 < D:
            x[:, :, d + 1] = ((cy + jy) / n).reshape(K, -1)
    return x


# ---- pure statistics ------------------------------------------------------------------------------

def test_holm_matches_hand_computation():
    p = [0.01, 0.04, 0.03, 0.005]
    # sorted: 0.005*4 = 0.02, 0.01*3 = 0.03, 0.03*2 = 0.06, 0.04*1 = 0.04 -> monotone 0.06
    np.testing.assert_allclose(check.holm(p), [0.03, 0.06, 0.06, 0.02])
    assert check.holm([]).size == 0


def test_seed_t_test_zero_spread():
    _, _, p = check.seed_t_test(np.full(10, 0.25), 0.25)
    assert p == 1.0
    _, t, p = check.seed_t_test(np.full(10, 0.26), 0.25)   # deterministic deviation: certain
    assert p == 0.0 and np.isinf(t)


def test_l2_star_matches_iid_expectation_and_02_reference():
    rng = np.random.default_rng(3)
    n = 16
    disc2 = check.l2_star_discrepancy_sq(rng.random((20000, n, 2)))
    # mean of 20000 values with relative sd ~ 0.8: relative SE ~ 0.006; 3 % is 5 SE
    assert disc2.mean() == pytest.approx(check.l2_star_iid_expectation(n), rel=0.03)
    # the (0,2)-sequence's first 16 points form a (0,4,2)-net: one point per elementary interval
    pts = sobol_02(16).astype(np.float64) / 2 ** 32
    for kx in range(5):
        cx = np.floor(pts[:, 0] * 2 ** kx).astype(int)
        cy = np.floor(pts[:, 1] * 2 ** (4 - kx)).astype(int)
        assert len(set(zip(cx, cy))) == 16
    ref, dia = check.discrepancy_02_reference(n)
    # measured: L2-star^2 0.14 of iid, diaphony^2 0.64 of iid (axis frequencies h = (16, 0) remain)
    assert ref < 0.2 * check.l2_star_iid_expectation(n) and dia < 0.75 / n
    # diaphony: E[F^2] = 1/n for iid points, and invariant under toroidal shifts
    f2 = check.diaphony_sq(rng.random((20000, n, 2)))
    assert f2.mean() == pytest.approx(1 / n, rel=0.03)
    y = rng.random((3, n, 2))
    np.testing.assert_allclose(check.diaphony_sq((y + [0.3, 0.71]) % 1.0), check.diaphony_sq(y), rtol=1e-4)
    # the battery's float32 pair terms agree with float64 to ~1e-6, and blocks of rows give the same sums
    np.testing.assert_allclose(check.diaphony_sq(y, dtype=np.float32), check.diaphony_sq(y), rtol=1e-5)
    np.testing.assert_allclose(check.diaphony_sq(y, chunk=5 * n), check.diaphony_sq(y), rtol=1e-12)
    # Warnock's formula against a brute-force integral for one small set
    x = rng.random((5, 2))
    g = (np.arange(400) + 0.5) / 400
    X, Y = np.meshgrid(g, g, indexing="ij")
    frac = ((x[:, 0][:, None, None] < X) & (x[:, 1][:, None, None] < Y)).mean(axis=0)
    brute = ((frac - X * Y) ** 2).mean()
    assert check.l2_star_discrepancy_sq(x) == pytest.approx(brute, rel=0.02)


def test_iid_uniform_passes_everything():
    rng = np.random.default_rng(11)
    K, W, H, S, D = 48, 6, 5, 4, 6
    x = rng.random((K, W * H * S, D), dtype=np.float32)
    res = check.run_battery(x, W, H, S)
    fails = [r for r in res if r.status == FAIL]
    assert not fails, fails
    strat = _by(res, "stratification")
    assert all(0.9 < r.effect < 1.1 for r in strat)          # iid: ratio to the iid expectation ~ 1
    assert {r.family for r in res} >= {"range", "uniformity", "pair-quadrant", "pair-table",
                                       "stratification", "pixel-alignment", "seed-correlation",
                                       "seed-duplicates", "neighbours"}


def test_injected_pair_correlation_fails_only_that_pair():
    rng = np.random.default_rng(5)
    K, W, H, S, D = 64, 8, 8, 4, 5
    x = rng.random((K, W * H * S, D), dtype=np.float32)
    copy = rng.random((K, W * H * S)) < 0.1                   # u2 = u0 in 10 % of the lanes
    x[:, :, 2] = np.where(copy, x[:, :, 0], x[:, :, 2])
    res = check.run_battery(x, W, H, S)
    q = _by(res, "pair-quadrant", "dims 0,2")[0]
    # E = 1/4 + 0.1/4 = 0.275; per-seed sd ~ 0.023, SE ~ 0.003: z ~ 9
    assert q.status == FAIL and q.statistic == pytest.approx(0.275, abs=0.01)
    assert _by(res, "pair-table", "dims 0,2")[0].status == FAIL
    failing = {r.subject for r in res if r.status == FAIL}
    assert failing == {"dims 0,2"}


def test_harmless_deviation_is_significant_but_passes():
    """A large run makes a 0.002 bias significant; the effect threshold (0.005) keeps it a PASS."""
    rng = np.random.default_rng(8)
    K, W, H = 160, 128, 128
    base = rng.random((K, W * H, 2), dtype=np.float32)
    out = {}
    for q in (0.008, 0.04):                                   # E - 1/4 = q / 4: 0.002 and 0.01
        x = base.copy()
        copy = rng.random((K, W * H)) < q
        x[:, :, 1] = np.where(copy, x[:, :, 0], x[:, :, 1])
        out[q] = _by(check.run_battery(x, W, H, 1), "pair-quadrant", "dims 0,1")[0]
    # per-seed sd ~ sqrt(3/16 / 16384) = 0.0034, SE over 160 seeds ~ 0.00027: z ~ 7.5 and ~ 37
    assert out[0.008].p_holm < check.ALPHA and out[0.008].effect < check.EFFECT_MASS
    assert out[0.008].status == PASS
    assert out[0.04].status == FAIL


def test_duplicated_and_ignored_seeds_fail():
    rng = np.random.default_rng(2)
    K, W, H, S, D = 20, 4, 4, 4, 4
    x = rng.random((K, W * H * S, D), dtype=np.float32)
    dup = x.copy()
    dup[7] = dup[3]
    res = check.run_battery(dup, W, H, S)
    d = _by(res, "seed-duplicates")[0]
    assert d.status == FAIL and d.statistic == 1
    same = np.repeat(x[:1], K, axis=0)                        # the seed changes nothing
    res = check.run_battery(same, W, H, S)
    assert _by(res, "seed-duplicates")[0].status == FAIL
    assert all(r.status == FAIL for r in _by(res, "seed-correlation"))
    # a seed correlated with the next one (values shared in 30 % of the lanes): r ~ 0.3
    cor = x.copy()
    share = rng.random(cor[1::2].shape) < 0.3
    cor[1::2] = np.where(share, cor[0::2], cor[1::2])
    res = check.run_battery(cor, W, H, S)
    assert any(r.status == FAIL for r in _by(res, "seed-correlation"))
    assert _by(res, "seed-duplicates")[0].status == PASS      # correlated, not duplicated


def test_stratification_and_pixel_alignment():
    rng = np.random.default_rng(4)
    K, W, H, S, D = 24, 6, 6, 16, 4
    x = _stratified_synthetic(rng, K, W * H, S, D)
    res = check.run_battery(x, W, H, S)
    assert not [r for r in res if r.status == FAIL]
    for r in _by(res, "stratification"):
        # jittered 4x4 grid: E[T^2] about 0.3 of the iid value here (RMS ratio ~0.55)
        assert 0.4 < r.effect < 0.7 and r.details["kind"] == "stratified"
    assert _by(res, "pixel-alignment")[0].statistic == 0
    # the sampler's pixels start one lane late: the integrator's groups mix two pixels
    shifted = np.roll(x, 1, axis=1)
    res = check.run_battery(shifted, W, H, S)
    al = _by(res, "pixel-alignment")[0]
    assert al.status == FAIL and al.statistic == 1
    # clumped pixels (every pixel's points near one random centre, marginals still uniform)
    c = rng.random((K, W * H, 1, D))
    clump = ((c + 0.15 * rng.random((K, W * H, S, D))) % 1.0).reshape(K, -1, D).astype(np.float32)
    res = check.run_battery(clump, W, H, S)
    assert all(r.status == FAIL and r.details["kind"] == "clumped" for r in _by(res, "stratification"))
    # a Cranley-Patterson rotation per pixel keeps the alignment (diaphony is shift invariant)
    rot = (x.reshape(K, W * H, S, D) + rng.random((K, W * H, 1, D))) % 1.0
    res = check.run_battery(rot.reshape(K, -1, D).astype(np.float32), W, H, S)
    assert _by(res, "pixel-alignment")[0].status == PASS


def test_neighbour_correlation_values_and_expectations():
    rng = np.random.default_rng(6)
    K, W, H, D = 64, 8, 8, 2
    x = rng.random((K, H, W, D))
    pos = x.copy()
    pos[:, :, 1::2] = pos[:, :, 0::2]                        # pixel (2i+1, y) repeats (2i, y)
    neg = x.copy()
    neg[:, :, 1::2] = 1.0 - neg[:, :, 0::2]                  # antithetic: r = -1 on those pairs
    # expected r_h = (pairs with r = +-1) / (all horizontal pairs) = 4/7; r_v = 0
    for arr, sign in ((pos, 1), (neg, -1)):
        flat = arr.reshape(K, W * H, D).astype(np.float32)
        rh, rv = check.neighbour_correlations(flat, W, H)
        # SE of the mean over 64 seeds x 56 pairs of independent terms ~ 1/sqrt(3584) = 0.017
        assert rh.mean() == pytest.approx(sign * 4 / 7, abs=0.06)
        assert abs(rv.mean()) < 0.06
    flat = neg.reshape(K, W * H, D).astype(np.float32)
    res = check.run_battery(flat, W, H, 1)
    nb = _by(res, "neighbours")
    assert all(r.status == INFO and r.note.startswith("blue") for r in nb)
    assert all(r.status == PASS for r in _by(check.run_battery(flat, W, H, 1, expect_neighbours="blue"),
                                             "neighbours"))
    assert all(r.status == FAIL for r in _by(check.run_battery(flat, W, H, 1, expect_neighbours="white"),
                                             "neighbours"))
    white = x.reshape(K, W * H, D).astype(np.float32)
    assert all(r.status == FAIL for r in _by(check.run_battery(white, W, H, 1, expect_neighbours="blue"),
                                             "neighbours"))
    assert all(r.note == "white" for r in _by(check.run_battery(white, W, H, 1), "neighbours"))


def test_out_of_range_values_fail():
    rng = np.random.default_rng(1)
    x = rng.random((8, 16, 2), dtype=np.float32)
    x[2, 3, 1] = 1.0
    res = check.run_battery(x, 4, 4, 1)
    assert _by(res, "range")[0].status == FAIL


def test_bad_input_raises_clear_errors():
    x = np.random.default_rng(0).random((4, 32, 3), dtype=np.float32)
    with pytest.raises(ValueError, match="width\\*height\\*spp"):
        check.run_battery(x, 4, 4, 1)
    with pytest.raises(ValueError, match="width"):
        check.run_battery(x, 0, 4, 8)
    with pytest.raises(ValueError, match="samples"):
        check.run_battery(x[0], 4, 4, 2)
    with pytest.raises(ValueError, match="alpha"):
        check.run_battery(x, 4, 4, 2, alpha=2.0)
    with pytest.raises(ValueError, match="pattern"):
        check.run_battery(x, 4, 4, 2, pattern=(3,))
    with pytest.raises(ValueError, match="expect_neighbours"):
        check.run_battery(x, 4, 4, 2, expect_neighbours="pink")


def test_report_tables_and_json(tmp_path):
    rng = np.random.default_rng(9)
    x = rng.random((16, 4 * 4 * 4, 4), dtype=np.float32)
    x2 = x.copy()
    x2[:, :, 2] = x2[:, :, 0]
    reps = [check.BatteryReport(n, check.run_battery(a, 4, 4, 4), {"width": 4, "height": 4, "spp": 4,
                                                                     "dims": 4, "seeds": 16})
            for n, a in (("good", x), ("bad", x2))]
    good, bad = reps
    assert good.passed and not bad.passed
    md = bad.to_markdown()
    assert "pair-quadrant" in md and "FAIL" in md and "Holm" in md
    rows = bad.to_rows()
    assert any(r["test"].strip() == "pair-quadrant" and r["subject"] == "dims 0,2" for r in rows)
    data = json.loads(bad.to_json())
    assert data["passed"] is False and data["family_size"] == bad.family_size
    assert len(data["results"]) == len(bad.results)
    table = check.summary_markdown(reps)
    assert "| good | bad |" in table and "| verdict | PASS | FAIL |" in table
    assert "FAIL" in bad.format_table()


# ---- Mitsuba glue ---------------------------------------------------------------------------------

@pytest.mark.slow
def test_known_answer_stratified_pair_0_2(jit_variant):
    """Mitsuba 3.9.1's stratified at 16 spp, 8x8: E[1(u0<1/2)1(u2<1/2)] ~ 0.26; independent/ldsampler ~ 0.25.

    Power: the per-seed sd of E for stratified is ~0.005 (measured), so with 40 seeds the SE is
    ~0.0008 and the 0.012 deviation is z ~ 15, far above the Holm threshold (z ~ 4.8 for 295 tests
    at alpha 0.001), and 9 SE above the 0.005 effect threshold: power ~ 1 (scripts/check_samplers.py
    prints the computed power).
    """
    from vcsampler.check import check_sampler
    reps = {n: check_sampler(n, spp=16, dims=16, seeds=40, width=8, height=8)
            for n in ("stratified", "independent", "ldsampler")}
    s = _by(reps["stratified"].results, "pair-quadrant", "dims 0,2")[0]
    assert s.status == FAIL and 0.255 < s.statistic < 0.27
    for n in ("independent", "ldsampler"):
        r = _by(reps[n].results, "pair-quadrant", "dims 0,2")[0]
        assert r.status == PASS and abs(r.statistic - 0.25) < 0.005, (n, r)
    assert reps["independent"].passed, reps["independent"].format_table()
    for rep in reps.values():
        for fam in ("replay", "clone", "recompile"):
            assert _by(rep.results, fam)[0].status == PASS, (rep.sampler, fam)
        assert rep.params["spp"] == 16


class _TeaSampler:
    """A duck-typed sampler: value = tea(lane * 64 + dim, seed); ``opaque`` decides how the seed enters."""

    def __init__(self, mi, dr, opaque, spp=4, copy_state=True):
        self.mi, self.dr, self.opaque, self.spp, self.copy_state = mi, dr, opaque, spp, copy_state
        self.dim, self.seed_v, self.n = 0, None, 0

    def sample_count(self):
        return self.spp

    def set_samples_per_wavefront(self, s):
        pass

    def seed(self, seed, wavefront_size):
        mi, dr = self.mi, self.dr
        self.n = wavefront_size
        self.seed_v = dr.opaque(mi.UInt32, seed) if self.opaque else mi.UInt32(seed)
        self.dim = 0

    def next_1d(self):
        mi, dr = self.mi, self.dr
        v0, _ = mi.sample_tea_32(dr.arange(mi.UInt32, self.n) * 64 + self.dim, self.seed_v, 8)
        self.dim += 1
        return mi.Float(v0 >> 8) * (1.0 / 16777216.0)

    def next_2d(self):
        a = self.next_1d()
        return self.mi.Point2f(a, self.next_1d())

    def clone(self):
        c = _TeaSampler(self.mi, self.dr, self.opaque, self.spp, self.copy_state)
        c.seed_v, c.n = self.seed_v, self.n
        if self.copy_state:                                   # the bug: a clone that forgets its dimension
            c.dim = self.dim
        return c


def test_contract_checks_detect_literal_seed_and_bad_clone(jit_variant):
    import drjit as dr
    import mitsuba as mi

    from vcsampler.check import check_sampler_object
    kw = dict(spp=4, dims=4, seeds=6, width=4, height=4)
    good = check_sampler_object(_TeaSampler(mi, dr, opaque=True), **kw)
    assert _by(good.results, "recompile")[0].status == PASS
    assert _by(good.results, "clone")[0].status == PASS
    assert _by(good.results, "replay")[0].status == PASS
    literal = check_sampler_object(_TeaSampler(mi, dr, opaque=False), **kw)
    rc = _by(literal.results, "recompile")[0]
    assert rc.status == FAIL and rc.statistic >= 4            # one new kernel per seed after seed 1
    bad_clone = check_sampler_object(_TeaSampler(mi, dr, opaque=True, copy_state=False), **kw)
    cl = _by(bad_clone.results, "clone")[0]
    assert cl.status == FAIL and "mid-stream" in cl.note


@pytest.mark.slow
def test_cli_exit_status_and_json(jit_variant, tmp_path, capsys):
    from vcsampler.cli import main
    out = tmp_path / "res.json"
    assert main(["check", "--sampler", "independent", "--spp", "4", "--dims", "4", "--seeds", "12",
                 "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["sampler"] == "independent" and data["passed"] is True
    assert main(["check", "--sampler", "stratified", "--spp", "16", "--dims", "4", "--seeds", "40"]) == 1
    text = capsys.readouterr().out
    assert "pair-quadrant" in text and "FAIL" in text
    assert main(["check", "--sampler", "independent", "--pattern", "2,3"]) == 2
    assert main(["check", "--sampler", "no_such_sampler", "--seeds", "2"]) == 2


def test_a_film_binding_in_the_spec_must_be_the_battery_film(jit_variant, capsys):
    """check sets the film of the plugins from --width / --height; a spec with another film binding is
    refused (it was silently replaced), the same one is fine."""
    from vcsampler.check.draw import sampler_dict
    from vcsampler.cli import main
    spec = '{"type": "vcsampler", "film_width": 4, "film_height": 4}'
    assert main(["check", "--sampler", spec, "--seeds", "2", "--dims", "2"]) == 2
    assert "film_width=4, film_height=4 is not the battery's film, 8x8 px" in capsys.readouterr().err
    assert sampler_dict(spec.replace("4,", "8,").replace("4}", "8}"), 4, 8, 8)["film_width"] == 8
    assert sampler_dict({"type": "vcsampler", "film_offset_x": 0}, 4, 8, 8)["film_height"] == 8


def test_detection_power_and_report_roundtrip():
    # the known-answer configuration: delta 0.012, per-seed sd 0.005, 40 seeds, 295 tests
    assert check.detection_power(0.012, 0.005, 40, 295) > 0.999
    assert check.detection_power(0.0, 0.005, 40, 295) == 0.0
    assert check.detection_power(0.006, 0.005, 10, 295) < check.detection_power(0.006, 0.005, 200, 295)
    rng = np.random.default_rng(0)
    x = rng.random((6, 16, 2), dtype=np.float32)
    rep = check.BatteryReport("a", check.run_battery(x, 4, 4, 1), {"spp": 1})
    back = check.BatteryReport.from_dict(json.loads(rep.to_json()))
    assert back.to_markdown() == rep.to_markdown()


def test_few_seeds_agreeing_by_chance_are_not_deterministic():
    # 3 seeds whose per-seed CDF at 1/64 happens to be the same count: not a certain deviation
    rng = np.random.default_rng(12)
    x = rng.random((3, 256, 1), dtype=np.float32)
    for k in range(3):                                         # exactly 3 of 256 values below 1/64
        v = x[k, :, 0]
        v[v < 1 / 64] = 0.5
        v[:3] = 0.01
    res = check.run_battery(x, 8, 8, 4)
    assert _by(res, "uniformity")[0].p > 1e-3
    _, _, p = check.seed_t_test(np.full(3, 3 / 256), 1 / 64, resolution=1 / 256)
    assert p > 1e-3


def test_seed_aliasing_by_one_pixel_fails():
    """Seed k + spp repeating seed k one pixel over (Mitsuba's sequence_index + seed) is flagged."""
    rng = np.random.default_rng(13)
    K, W, H, S, D = 24, 4, 4, 4, 2
    x = rng.random((K, W * H * S, D), dtype=np.float32)
    assert all(r.status == PASS for r in _by(check.run_battery(x, W, H, S), "seed-aliasing"))
    al = x.copy()
    for k in range(K - S):
        al[k + S, : -S] = al[k, S:]
    res = check.run_battery(al, W, H, S)
    assert all(r.status == FAIL and r.statistic > 0.9 for r in _by(res, "seed-aliasing"))


@pytest.mark.parametrize("shading_set", ["lattice", "reversed"])
def test_vcsampler_passes_the_battery_with_either_shading_set_at_4_spp(shading_set):
    """The battery (60 seeds, 8x8 px, 4 spp, 16 dimensions) passes for both shading sets of 4 spp: the
    lattice (a sampler bound to no scene) and the reversed lattice that shading_set=auto picks in scenes
    whose emitters sample no image."""
    from vcsampler.check import check_sampler
    rep = check_sampler({"type": "vcsampler", "shading_set": shading_set}, spp=4, dims=16, seeds=60, width=8,
                        height=8)
    assert rep.passed, rep.format_table()


def test_zsobol_seeds_correlate_unless_the_ordering_is_seeded():
    """pbrt-v4's ZSobol keys its Z-order by the dimension only, and the hash-based Owen scramble's top
    bits by a few seed bits: two render seeds often give a pixel nearly the same points
    (seed-duplicates fails, |r| 0.73 over 200 seeds).  ordering=seeded hashes the round key into the
    digit permutations: the battery passes, seed tests included (200 seeds, 8x8 px, 16 spp; the
    thresholds are the battery's)."""
    from vcsampler.check import check_sampler
    pbrt = check_sampler({"type": "zsobol"}, spp=16, dims=16, seeds=200, width=8, height=8)
    seeded = check_sampler({"type": "zsobol", "ordering": "seeded"}, spp=16, dims=16, seeds=200, width=8, height=8)
    (dup,) = [r for r in pbrt.results if r.family == "seed-duplicates"]
    assert dup.status == FAIL and dup.effect > 0.5
    assert seeded.passed, seeded.format_table()
