"""Error measures of the evaluation harness (pure numpy, no Mitsuba)."""
import math

import numpy as np
import pytest

from vcsampler.harness import entries, metrics, references


def white(shape=(256, 256), seed=0):
    return np.random.default_rng(seed).standard_normal(shape)


def test_kernel_is_normalised_symmetric_and_toroidal():
    k = metrics.gaussian_kernel((32, 48), 2.0)
    assert k.shape == (32, 48)
    assert k.sum() == pytest.approx(1.0, abs=1e-12)
    assert k[0, 0] == k.max()
    # toroidal distance: pixel (0, 1) and (0, 47) are both one pixel from (0, 0)
    assert k[0, 1] == pytest.approx(k[0, 47], rel=1e-12)
    assert k[1, 0] == pytest.approx(k[31, 0], rel=1e-12)
    assert k[0, 1] / k[0, 0] == pytest.approx(math.exp(-1 / 8), rel=1e-12)


def test_blur_of_constant_is_constant_and_preserves_mean():
    e = np.full((16, 16), 3.0)
    assert np.allclose(metrics.blur(e, 1.0), 3.0)
    w = white((64, 64))
    assert metrics.blur(w, 2.0).mean() == pytest.approx(w.mean(), abs=1e-12)


def test_blur_gain_white_is_one():
    # 256^2 white pixels; a sigma-1 blur averages ~4 pi sigma^2 ~ 12.6 pixels, so the blurred MSE
    # rests on ~5200 effectively independent values: relative std ~ sqrt(2/5200) ~ 0.02 (sigma 2:
    # ~0.04).  Tolerances of 0.12 are 3-6 standard deviations.
    w = white()
    assert metrics.blur_gain(w, 1.0) == pytest.approx(1.0, abs=0.12)
    assert metrics.blur_gain(w, 2.0) == pytest.approx(1.0, abs=0.12)


def test_blur_gain_tells_blue_from_red():
    y, x = np.mgrid[0:64, 0:64]
    checker = np.where((x + y) % 2 == 0, 1.0, -1.0)        # all power at Nyquist: blue
    smooth = np.sin(2 * np.pi * x / 64) + np.cos(2 * np.pi * y / 32)   # all power at low f: red
    assert metrics.blur_gain(checker, 1.0) < 1e-3
    assert metrics.blur_gain(smooth, 1.0) > 5.0
    # the MSE of the blurred checker is (almost) zero, its plain MSE is 1
    assert metrics.mse(checker) == pytest.approx(1.0)
    assert metrics.blurred_mse(checker, 1.0) < 1e-3


def test_power_spectrum_parseval_and_white_level():
    w = 0.5 * white((128, 128), seed=3)
    p = metrics.power_spectrum(w)
    assert p.mean() == pytest.approx(metrics.mse(w), rel=1e-10)
    f, prof = metrics.radial_spectrum(w)
    assert f.size == 64 and f[0] == pytest.approx(0.5 / 128) and f[-1] < 0.5
    # white noise of variance 0.25: every ring averages ~0.25 (each ring holds >= ~6 bins; the mean
    # over all rings beyond the first few is 0.25 within a few %)
    assert np.nanmean(prof[4:]) == pytest.approx(0.25, rel=0.05)


def test_low_frequency_fraction():
    # white: the disc |f| < 0.25 holds pi/16 = 0.196 of the bins; with ~32768 independent bins of
    # 256^2 real noise the fraction's std is ~0.002, so 0.01 is ~4.5 standard deviations
    assert metrics.low_frequency_fraction(white()) == pytest.approx(math.pi / 16, abs=0.01)
    y, x = np.mgrid[0:64, 0:64]
    assert metrics.low_frequency_fraction(np.where((x + y) % 2 == 0, 1.0, -1.0)) == pytest.approx(0.0, abs=1e-12)
    assert metrics.low_frequency_fraction(np.sin(2 * np.pi * x / 16)) == pytest.approx(1.0, abs=1e-12)


def test_tiling_ratio_finds_a_repeated_tile():
    tile = white((32, 32), seed=5)
    tiled = np.tile(tile, (4, 4)) + 0.3 * white((128, 128), seed=6)
    assert metrics.tiling_ratio(tiled, 32) > 5.0
    # white noise: on-lattice bins (1/16 of them, ~1000) vs the rest: ratio 1 within ~0.1
    assert metrics.tiling_ratio(white((128, 128), seed=7), 32) == pytest.approx(1.0, abs=0.15)
    assert math.isnan(metrics.tiling_ratio(tiled, 128))      # the period is the whole image
    assert math.isnan(metrics.tiling_ratio(tiled, 48))       # does not divide 128


def test_relmse_luminance_and_shape_checks():
    ref = np.ones((4, 4, 3))
    img = ref * 1.1
    assert metrics.luminance(ref) == pytest.approx(np.ones((4, 4)))
    mono = np.arange(16.0).reshape(4, 4, 1)  # a monochrome variant's film
    assert np.array_equal(metrics.luminance(mono), mono[..., 0])
    assert metrics.rel_mse(img, ref) == pytest.approx(0.01 / (1 + metrics.REL_EPS))
    with pytest.raises(ValueError, match="shape"):
        metrics.error_image(np.ones((4, 4, 3)), np.ones((5, 4, 3)))
    with pytest.raises(ValueError, match="sigma"):
        metrics.blur(np.ones((4, 4)), 0.0)
    with pytest.raises(ValueError, match="image"):
        metrics.luminance(np.ones((4, 4, 2)))


def test_loglog_slope_and_ci():
    spp = np.array([1, 2, 4, 8, 16])
    assert metrics.loglog_slope(spp, 3.0 * spp ** -1.5) == pytest.approx(-1.5, abs=1e-12)
    assert math.isnan(metrics.loglog_slope([4], [1.0]))
    m, h = metrics.mean_ci([1.0, 2.0, 3.0])
    # t_{0.975, 2} = 4.3027, s = 1
    assert m == 2.0 and h == pytest.approx(4.302652729911275 / math.sqrt(3), rel=1e-9)
    assert math.isnan(metrics.mean_ci([5.0])[1])


def test_measure_keys():
    ref = np.random.default_rng(0).random((32, 32, 3))
    out = metrics.measure(ref + 0.01 * white((32, 32))[..., None], ref, periods=(16,))
    assert set(out) == {"mse", "rel_mse", "mse_blur1", "gain_blur1", "mse_blur2", "gain_blur2", "lowfreq",
                        "tiling16"}
    assert out["mse"] == pytest.approx(1e-4, rel=0.2)


def test_reference_batch_error_estimate():
    # B batches = truth + independent noise of std s: the mean's expected MSE is s^2 / B
    rng = np.random.default_rng(1)
    truth = rng.random((64, 64, 3))
    b = truth[None] + 0.1 * rng.standard_normal((4, 64, 64, 1))
    est, rel = references.batch_mse(b)
    # 4096 pixels x 3 dof each: the variance estimate is within a few % of 0.01 / 4
    assert est == pytest.approx(0.01 / 4, rel=0.1)
    actual = metrics.mse(metrics.error_image(b.mean(axis=0), truth))
    assert actual == pytest.approx(est, rel=0.15)
    with pytest.raises(ValueError, match="batches"):
        references.batch_mse(b[:1])


def test_entries_parse():
    assert entries.parse_entry("independent") == ("independent", {})
    assert entries.parse_entry("vcsampler:pattern=net,mask_size=64,sigma=1.9,x=true") == (
        "vcsampler", {"pattern": "net", "mask_size": 64, "sigma": 1.9, "x": True})
    assert entries.sampler_dict("vcsampler:pattern=net", 16) == {"type": "vcsampler", "sample_count": 16,
                                                                   "pattern": "net"}
    assert entries.slug("vcsampler:pattern=net,mask_size=64") == "vcsampler__pattern=net_mask_size=64"
    for bad in ("", "9x", "vc:pattern", "vc:=3", "vc:sample_count=4"):
        with pytest.raises(ValueError):
            entries.parse_entry(bad)


def test_cli_spp_list():
    from vcsampler.cli.evaluate import _int_list
    assert _int_list("1,4, 16") == [1, 4, 16]
    with pytest.raises(ValueError, match="--spp"):
        _int_list("1,a")



def test_measure_stores_each_blur_under_its_own_sigma():
    """measure()'s mse_blur1 / mse_blur2 are the blurred MSE at sigma 1 and 2 px (not each other's)."""
    rng = np.random.default_rng(3)
    ref = rng.random((32, 32, 3)).astype(np.float32)
    img = ref + rng.normal(0, 0.1, ref.shape).astype(np.float32)
    out = metrics.measure(img, ref)
    e = metrics.error_image(img, ref)
    assert out["mse_blur1"] == pytest.approx(metrics.blurred_mse(e, 1.0))
    assert out["mse_blur2"] == pytest.approx(metrics.blurred_mse(e, 2.0))
    assert out["mse_blur1"] > 1.5 * out["mse_blur2"]


def test_compare_runs_script(eval_script, tmp_path, capsys):
    """eval/compare_runs.py: B / A per cell and its geometric mean; a run twice as bad reads 2 with an
    interval around it; cells in one run only are left out; a missing folder or metric is one line."""
    mod = eval_script("compare_runs")
    rng = np.random.default_rng(4)
    cols = "scene,sampler,spp,seed,mse,mse_blur1\n"
    for name, scale in (("a", 1.0), ("b", 2.0)):
        (tmp_path / name).mkdir()
        lines = [f"s{k},x,{spp},{seed},{scale * v},{scale * v / 2}"
                 for k in range(3) for spp in (4, 16) for seed, v in enumerate(rng.uniform(0.8, 1.2, 12))]
        if name == "b":
            lines.append("only_b,x,4,0,1,1")
        (tmp_path / name / "measurements.csv").write_text(cols + "\n".join(lines) + "\n")
    rows, summary = mod.compare(mod.read_runs(tmp_path / "a", "mse"), mod.read_runs(tmp_path / "b", "mse"))
    assert len(rows) == 6 and all(lo < r < hi for _, r, lo, hi in rows)
    g, lo, hi, n = summary["x"]
    assert n == 6 and lo < 2.0 < hi and 1.8 < g < 2.2 and hi / lo < 1.3
    # the pooled interval: the cells' delta-method variances (not their t intervals divided by 1.96)
    a, b = mod.read_runs(tmp_path / "a", "mse"), mod.read_runs(tmp_path / "b", "mse")
    var = [metrics.log_ratio(b[k], a[k])[1] for k in sorted(set(a) & set(b))]
    assert math.isclose(math.log(hi / g), 1.96 * math.sqrt(sum(var)) / 6, rel_tol=1e-9)
    assert mod.main([str(tmp_path / "a"), str(tmp_path / "b")]) == 0
    assert "geometric mean" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="does not exist"):
        mod.read_runs(tmp_path / "nope", "mse")
    with pytest.raises(SystemExit, match="--metric 'lowfreq'"):
        mod.read_runs(tmp_path / "a", "lowfreq")


def test_compare_runs_two_entries_of_one_run(eval_script, tmp_path, capsys):
    """--entries X,Y: entry Y over entry X per (scene, count), in one run or across two; a malformed
    pair or a single folder without it is one line."""
    mod = eval_script("compare_runs")
    rng = np.random.default_rng(5)
    lines = [f"s{k},{name},{spp},{seed},{scale * v},{scale * v}"
             for name, scale in (("x", 1.0), ("y", 3.0)) for k in range(2) for spp in (4, 16)
             for seed, v in enumerate(rng.uniform(0.8, 1.2, 12))]
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "measurements.csv").write_text("scene,sampler,spp,seed,mse,mse_blur1\n" + "\n".join(lines) + "\n")
    assert mod.main([str(tmp_path / "a"), "--entries", "x,y", "--metric", "mse"]) == 0
    out = capsys.readouterr().out
    assert "y / x" in out and sum(ln.startswith(("s0 ", "s1 ")) for ln in out.splitlines()) == 4
    g = float(out.split("y / x")[-1].split()[0])
    assert 2.7 < g < 3.3
    for bad in (["--entries", "x"], ["--entries", "x,"]):
        with pytest.raises(SystemExit, match="two sampler entries"):
            mod.main([str(tmp_path / "a"), *bad])
    with pytest.raises(SystemExit, match="one with --entries"):
        mod.main([str(tmp_path / "a")])
