"""The harness's bias check (vcsampler.harness.bias) on synthetic cells, and its place in the report."""
import math

import numpy as np
import pytest

from vcsampler.harness import bias, report

G = bias.GRID


def _ref(shape=(64, 64), batches=None, seed=0):
    rng = np.random.default_rng(seed)
    img = np.full((*shape, 3), 0.5) + 0.01 * rng.standard_normal((*shape, 3))
    return bias.reference_blocks(img, batches)


def test_block_means_and_weights():
    e = np.arange(20 * 13, dtype=np.float64).reshape(20, 13)  # sides not multiples of the grid
    b, w = bias.block_means(e), bias.block_weights(e.shape)
    assert b.shape == (G, G) and w.sum() == e.size and set(np.unique(w)) <= {2.0, 3.0, 4.0, 6.0}
    assert math.isclose((b * w).sum() / w.sum(), e.mean())
    ys, xs = np.linspace(0, 20, G + 1).round().astype(int), np.linspace(0, 13, G + 1).round().astype(int)
    assert b[3, 5] == e[ys[3]:ys[4], xs[5]:xs[6]].mean()
    with pytest.raises(ValueError, match=r"sides >= 8"):
        bias.block_means(np.zeros((7, 64)))


def test_reference_variance_from_batches():
    rng = np.random.default_rng(1)
    batches = 0.5 + 0.1 * rng.standard_normal((4, 16, 16, 3))
    ref = bias.reference_blocks(batches.mean(axis=0), list(batches), batch_spp=16)
    from vcsampler.harness import metrics
    bm = np.stack([bias.block_means(metrics.luminance(x)) for x in batches])
    assert np.allclose(ref["var"], bm.var(axis=0, ddof=1) / 4) and ref["dof"] == 3
    assert math.isclose(ref["var_mean"], bm.mean(axis=(1, 2)).var(ddof=1) / 4)
    user = bias.reference_blocks(batches.mean(axis=0))  # a user's file: no error known
    assert user["var"] is None and user["var_mean"] == 0 and user["dof"] == math.inf
    with pytest.raises(ValueError, match="at least 2"):
        bias.reference_blocks(batches.mean(axis=0), batches[:1], batch_spp=16)
    with pytest.raises(ValueError, match="size"):
        bias.reference_blocks(batches.mean(axis=0), [batches[0], batches[1, :8]], batch_spp=16)


def _cells(rng, n, k=16, sd=0.05, shift=None):
    """``n`` unbiased cells of ``k`` renders (normal block errors of sd ``sd``); ``shift``: added to cell 0."""
    cells = {(f"s{i % 4}", "independent" if i < 4 else f"smp{i}", 4): rng.normal(0, sd, (k, G, G)) for i in range(n)}
    if shift is not None:
        key = ("s0", "smp_biased", 4)
        cells[key] = rng.normal(0, sd, (k, G, G)) + shift
    return cells


def test_unbiased_cells_pass_and_a_biased_one_is_found():
    """200 unbiased cells (16 renders each): none flagged at the family-wise 1 % (the chance of any
    false flag is below 1 % by Holm, so a fixed seed passing is not luck); a cell whose whole image is
    off by 12 standard errors of the image mean (1.5 of one block's: no block test sees it) is found
    through the image mean.  With 16 renders, Holm over 201 cells and Bonferroni over 65 tests ask
    for |t| above 8.1 (Student's t with 15 degrees of freedom at p = 0.01 / 201 / 65): 12 passes, 6 would not."""
    rng = np.random.default_rng(20261225)
    refs = {f"s{i}": _ref(seed=i) for i in range(4)}
    out = bias.check_cells(_cells(rng, 200), refs)
    assert len(out) == 200 and not any(r["biased"] for r in out.values())
    ps = np.array([r["p"] for r in out.values()])
    assert 0.2 < np.median(ps) <= 1  # Bonferroni over 65 tests: most cells far from significance
    shift = 12 * 0.05 / math.sqrt(16 * G * G)  # twelve standard errors of the image mean
    out = bias.check_cells(_cells(rng, 200, shift=shift), refs)
    flagged = [k for k, r in out.items() if r["biased"]]
    assert flagged == [("s0", "smp_biased", 4)]
    r = out[flagged[0]]
    assert abs(r["rel_bias"] - shift / refs["s0"]["mean"]) < 3 * r["rel_bias_ci"] / 1.96
    assert all(out[k]["bias_sq"] < 0.5 * shift ** 2 for k in out if k != flagged[0])


def test_the_squared_bias_is_estimated_without_bias():
    """``bias_sq``: the blocks' squared means less their noise, averaged, then floored at 0.  A bias of 5
    standard errors of a block mean in every block (b^2 = 25 v): each block's m^2 - v has sd
    sqrt(2 v^2 + 4 b^2 v) ~ 10 v, over 64 blocks ~ 1.3 v, 5 % of b^2 -- within 20 % (4 sd); an unbiased cell
    reads 0 within ~0.18 v per block on average, i.e. below 0.3 v (the floor at 0 comes last, so noise
    does not pile up)."""
    rng = np.random.default_rng(8)
    refs = {"s0": _ref()}
    sd, k = 0.05, 16
    v = sd ** 2 / k
    b = 5 * math.sqrt(v)
    biased = bias.cell_test(rng.normal(b, sd, (k, G, G)), refs["s0"], spp=4)
    assert abs(biased["bias_sq"] / b ** 2 - 1) < 0.2
    zero = [bias.cell_test(rng.normal(0, sd, (k, G, G)), refs["s0"], spp=4)["bias_sq"] for _ in range(20)]
    assert np.mean(zero) < 0.3 * v


def test_a_local_bias_is_found_in_its_block():
    rng = np.random.default_rng(3)
    refs = {"s0": _ref()}
    x = rng.normal(0, 0.05, (16, G, G))
    x[:, 2, 6] += 8 * 0.05 / 4  # eight standard errors of that block's mean, nothing elsewhere
    r = bias.check_cells({("s0", "a", 4): x}, refs)[("s0", "a", 4)]
    assert r["biased"] and r["block"] == (2, 6) and r["block_rel_bias"] > 0


def test_the_reference_error_counts():
    """A mean off by 4 of its own standard errors in every block is no bias when the reference's batches
    vary as much (its error then explains it)."""
    rng = np.random.default_rng(4)
    x = rng.normal(0, 0.05, (16, G, G)) + 4 * 0.05 / 4
    exact = {"s0": _ref()}
    noisy = dict(_ref(), var=np.full((G, G), (8 * 0.05 / 4) ** 2), var_mean=(8 * 0.05 / 4) ** 2, dof=3.0)
    assert bias.check_cells({("s0", "a", 4): x}, exact)[("s0", "a", 4)]["biased"]
    assert not bias.check_cells({("s0", "a", 4): x}, {"s0": noisy})[("s0", "a", 4)]["biased"]


def test_heavy_tails_are_floored_by_independent():
    """A heavy-tailed error whose rare large values no seed drew: the renders' mean is low and their
    spread small, which alone reads as bias; with ``independent``'s variance at the same count as the
    floor (it drew its tail) it does not."""
    rng = np.random.default_rng(5)
    refs = {"s0": _ref()}
    k = 16
    quiet = rng.normal(-0.02, 0.005, (k, G, G))  # the tail's share missing, little spread
    alone = bias.check_cells({("s0", "x", 4): quiet}, refs)
    assert alone[("s0", "x", 4)]["biased"]
    ind = rng.normal(0, 0.05, (k, G, G))
    ind[3] += 0.8  # independent drew the tail once
    both = bias.check_cells({("s0", "x", 4): quiet, ("s0", "independent", 2): ind}, refs)
    assert not both[("s0", "x", 4)]["biased"] and not both[("s0", "independent", 2)]["biased"]
    # the floor is independent's variance at its nearest count, scaled by the count ratio (1/spp)
    fl = bias.floors(refs["s0"], 4, [(2, ind)])
    assert np.allclose(fl["blocks"], ind.var(axis=0, ddof=1) / 2)


def test_heavy_tails_are_floored_by_the_reference_batches():
    """A quiet cell (16 renders at 4 spp that missed the tail of block (0, 0): mean 0.006 low, spread
    0.001) and no independent in the run: against the reference's own error alone (16 batches of 256
    samples, block means spread by 0.002: standard error 0.0005) it reads as bias; the floor -- one
    batch's variance per sample, 0.002^2 * 256 / 4 per render, standard error 0.004 over 16 renders --
    explains it."""
    rng = np.random.default_rng(7)
    batches = 0.5 + 1e-4 * rng.standard_normal((16, 64, 64, 3))
    batches[:, :8, :8] += rng.normal(0, 0.002, 16)[:, None, None, None]
    ref = bias.reference_blocks(batches.mean(axis=0), batches, batch_spp=256)
    assert ref["batch"]["spp"] == 256 and ref["dof"] == 15
    quiet = rng.normal(0, 0.001, (16, G, G))
    quiet[:, 0, 0] -= 0.006
    fl = bias.floors(ref, 4)
    assert np.allclose(fl["blocks"], ref["batch"]["blocks"] * 64) and bias.floors(bias.reference_blocks(
        batches.mean(axis=0)), 4) is None  # no batches, no independent: no floor
    with_floor = bias.cell_test(quiet, ref, fl, spp=4)
    without = bias.cell_test(quiet, ref, spp=4)
    assert with_floor["p"] > 0.05 and without["p"] < 1e-6 and without["block"] == (0, 0)
    with pytest.raises(ValueError, match="batch_spp"):
        bias.reference_blocks(batches.mean(axis=0), batches)


def test_blocks_without_noise_are_not_bias():
    """A background every render gives exactly and the reference's float sums miss by 1.4e-5 relative
    (measured on 1024-sample batches): no variance anywhere, but no bias either, however many seeds --
    the rounding is a floor on the mean's error, not on a render's.  A real 1e-3 offset in such a block
    is found."""
    rng = np.random.default_rng(9)
    batches = np.full((4, 64, 64, 3), 0.5)
    batches[:, 32:] += 1e-3 * rng.standard_normal((4, 32, 64, 3))  # noise in the lower half only
    ref = bias.reference_blocks(batches.mean(axis=0), list(batches), batch_spp=1024)
    assert bias.resolution(ref, 4) == bias.RESOLUTION == bias.resolution(_ref(), 4)  # 1028 * 2^-24 < 1e-4
    big = bias.reference_blocks(batches.mean(axis=0), list(batches), batch_spp=16384)
    assert math.isclose(bias.resolution(big, 16), 16400 * bias.FLOAT_EPS)  # 1e-3: sums of 16384 samples
    for k in (16, 1024):
        x = np.zeros((k, G, G))
        x[:, 4:] = rng.normal(0, 1e-3 / 16, (k, 4, G))
        x[:, :4] = -1.4e-5 * 0.5
        r = bias.cell_test(x, ref, bias.floors(ref, 4), spp=4)
        assert r["p"] == 1.0, (k, r)
        x[:, :4] = -1e-3 * 0.5  # 0.1 %: ten times the rounding floor
        assert bias.cell_test(x, ref, bias.floors(ref, 4), spp=4)["p"] < 1e-6


def test_values_that_are_not_finite_are_not_checked():
    x = np.zeros((8, G, G))
    x[3, 2, 2] = np.nan
    assert bias.check_cells({("s0", "a", 4): x}, {"s0": _ref()}) == {("s0", "a", 4): None}


def test_too_few_seeds_are_not_checked():
    out = bias.check_cells({("s0", "a", 4): np.zeros((2, G, G))}, {"s0": _ref()})
    assert out == {("s0", "a", 4): None}


def test_report_section_csv_and_criteria_marks():
    """The report names the biased cell, the summary CSV carries the check's columns, and a criteria
    row whose best other sampler is that cell says so."""
    rng = np.random.default_rng(6)
    ref = _ref(seed=0)
    blocks = {("sc", "vcsampler", 4): rng.normal(0, 0.05, (8, G, G)),
              ("sc", "independent", 4): rng.normal(0, 0.1, (8, G, G)),
              ("sc", "stratified", 4): rng.normal(-0.2, 0.01, (8, G, G)),
              ("sc", "zsobol", 4): None}  # cached before the check: not checked
    data = {"blocks": blocks, "reference_blocks": {"sc": ref}}
    checked = report.bias_results(data)
    assert checked[("sc", "stratified", 4)]["biased"] and not checked[("sc", "vcsampler", 4)]["biased"]
    cfg = {"scenes": ["sc"], "spp": [4]}
    text = "\n".join(report._bias_section(data, cfg, ["vcsampler", "independent", "stratified", "zsobol"], checked))
    assert "| sc | stratified | 4 |" in text and "Not checked: 1 cells" in text
    assert "| stratified | 1 | 1 |" in text and "| vcsampler | 1 | 0 |" in text
    summary = {k: {"n": 8, "time_s": 1.0, "mse": (v, 0.0), "mse_blur1": (v, 0.0)}
               for k, v in ((("sc", "vcsampler", 4), 2.0), (("sc", "stratified", 4), 1.0),
                            (("sc", "independent", 4), 3.0))}
    head, *rows = report.summary_csv(summary, checked).splitlines()
    assert head.endswith("bias_rel,bias_rel_ci95,bias_p_holm,biased")
    assert [r.split(",")[-1] for r in rows] == ["0", "1", "0"]  # independent, stratified, vcsampler
    biased = frozenset(k for k, r in checked.items() if r and r["biased"])
    crit = report.criteria(summary, cfg, ["vcsampler", "independent", "stratified"], biased)
    low = [r for r in crit if r["criterion"] == "blur_low"][0]
    assert low["best_other"] == "stratified" and low["best_other_biased"] and not low["met"]
    mse = [r for r in crit if r["criterion"] == "mse_4up"][0]
    assert mse["biased_peers"] == ["stratified"]
    assert "stratified (biased)" in "\n".join(report._criteria_section(cfg, summary, ["vcsampler", "independent",
                                                                                      "stratified"], biased))


def test_joint_strata_sees_the_dependence_of_two_dimensions(mi_variant, eval_script):
    """eval/joint_strata.py on 4 spp: ``independent`` and ``vcsampler`` have two dimensions of a sample
    independent (stratum coincidence x n within 0.05 of 1 over 4 seeds x 16384 lanes x 2 pairs, whose
    binomial sd is ~0.005; no equal values), Mitsuba's ``ldsampler`` gives the same number in two dimensions of
    a quarter of its samples and ``stratified`` almost never puts dimensions d and d + 2 in one stratum."""
    mod = eval_script("joint_strata")
    n = 4
    stats = {}
    for name in ("independent", "vcsampler", "stratified", "ldsampler"):
        u = mod.draws(name, n)
        s = np.minimum((u * n).astype(np.int64), n - 1)
        stats[name] = (n * np.mean(s[..., :-2] == s[..., 2:]), np.mean(u[..., :-1] == u[..., 1:]))
    for name in ("independent", "vcsampler"):
        assert abs(stats[name][0] - 1) < 0.05 and stats[name][1] == 0, (name, stats[name])
    assert stats["stratified"][0] < 0.1 and stats["ldsampler"][1] > 0.2


def test_report_section_without_block_means():
    """Data of renders cached before the check (no block means): the section says nothing was checked."""
    data = {"blocks": {("sc", "a", 4): None}, "reference_blocks": {"sc": _ref()}}
    text = "\n".join(report._bias_section(data, {"scenes": ["sc"]}, ["a"], report.bias_results(data)))
    assert "No cell could be checked" in text and "Not checked: 1 cells" in text and "| a | 0 | 0 |" in text



def test_bias_vs_independent_script(mi_variant, eval_script, capsys):
    """eval/bias_vs_independent.py on a tiny film: independent against itself reads z = 0 exactly, and
    an unbiased sampler's mean z^2 is near 1 (16 x 16 pixels, 16 seeds: within [0.5, 2])."""
    from pathlib import Path
    mod = eval_script("bias_vs_independent")
    scene = Path(__file__).resolve().parents[1] / "scenes" / "heldout" / "two_lamps.xml"
    assert mod.main(["--scene", str(scene), "--size", "16", "--spp", "2", "--seeds", "16",
                     "--samplers", "independent,vcsampler"]) == 0
    rows = {ln.split("|")[1].strip(): ln.split("|")[2:5] for ln in capsys.readouterr().out.splitlines()
            if ln.startswith("| independent") or ln.startswith("| vcsampler")}
    assert float(rows["independent"][0]) == 0.0 and rows["independent"][1].strip().startswith("0.0")
    assert 0.5 <= float(rows["vcsampler"][0]) <= 2.0


def test_the_command_line_names_the_biased_samplers():
    from vcsampler.cli.evaluate import bias_line
    ok = {"p": 1.0, "biased": False}
    bad = {"p": 0.0, "biased": True}
    assert bias_line({}) == "bias check: no cell could be checked"
    assert bias_line({("s", "a", 4): ok, ("s", "b", 4): None}) == "bias check: no biased cell among 1"
    line = bias_line({("s", "a", 4): ok, ("s", "b", 4): bad, ("t", "b", 16): bad, ("s", "c", 1): bad})
    assert line.startswith("bias check: biased cells among 4 -- b 2, c 1")
