"""The error after a real denoiser (OIDN through pyoidn), its report columns, and the ratio intervals."""
import math

import numpy as np
import pytest

from vcsampler.harness import denoise, metrics, report


def test_ratio_ci_value_and_coverage():
    r, lo, hi = metrics.ratio_ci([2.0, 2.2, 1.8, 2.0], [1.0, 1.1, 0.9, 1.0])
    assert r == pytest.approx(2.0) and lo < 2.0 < hi and lo > 1.5 and hi < 2.7
    assert all(math.isnan(x) for x in metrics.ratio_ci([1.0], [1.0, 2.0]))
    assert all(math.isnan(x) for x in metrics.ratio_ci([0.0, 0.0], [1.0, 2.0]))
    # coverage: MSE-like (lognormal) samples of 8 seeds with a true ratio of means of 1.5
    rng = np.random.default_rng(1)
    hits, trials = 0, 2000
    for _ in range(trials):
        a = 1.5 * rng.lognormal(0.0, 0.4, 8) / math.exp(0.08)
        b = rng.lognormal(0.0, 0.4, 8) / math.exp(0.08)
        _, lo, hi = metrics.ratio_ci(a, b)
        hits += lo <= 1.5 <= hi
    # nominal 95 %; the delta method on 8 skewed values is a little liberal: binomial sd here is 0.005
    assert 0.90 <= hits / trials <= 0.98


def _records(with_denoiser: bool):
    rng = np.random.default_rng(0)
    out = []
    for s, scale in (("independent", 1.0), ("vcsampler", 0.5), ("zsobol", 0.7)):
        for n in (1, 4):
            for seed in range(6):
                m = scale / n * (1 + 0.1 * rng.standard_normal())
                rec = {"scene": "toy", "sampler": s, "spp": n, "spp_requested": [n], "seed": seed, "size": 16,
                       "time_s": 0.01, "code": "x", "mse": m, "rel_mse": m, "mse_blur1": m / 4, "mse_blur2": m / 8,
                       "gain_blur1": 1.0, "gain_blur2": 1.0, "lowfreq": 0.2}
                if with_denoiser:
                    rec["mse_oidn"] = m / 3
                    rec["mse_oidn_aux"] = m / 5 * (0.6 if s == "vcsampler" else 1.0)
                out.append(rec)
    return out


def test_report_has_the_denoiser_columns_only_when_measured():
    cfg = {"scenes": ["toy"], "spp": [1, 4], "samplers": ["independent", "vcsampler", "zsobol"], "seeds": 6,
           "size": 16, "ref_spp": 64, "ref_batches": 4, "extra": {}}
    with_dn, without = _records(True), _records(False)
    assert "mse_oidn_aux" in report.records_csv(with_dn).splitlines()[0]
    assert "mse_oidn_aux_ci95" in report.summary_csv(report.summarize(with_dn)).splitlines()[0]
    assert "mse_oidn" not in report.records_csv(without) and "mse_oidn" not in report.summary_csv(
        report.summarize(without))
    verdict = report.verdict(report.summarize(with_dn), cfg, cfg["samplers"])
    assert {"mse_oidn", "mse_oidn_aux"} <= {r["metric"] for r in verdict}
    assert not {"mse_oidn", "mse_oidn_aux"} & {r["metric"] for r in report.verdict(report.summarize(without), cfg,
                                                                                     cfg["samplers"])}
    text = "\n".join(report._denoiser_section(with_dn, cfg, cfg["samplers"]))
    # vcsampler's error after OIDN+aux is 0.6 x its share of the raw error (about 1 / (0.5 * 0.6) = 3.3x
    # below independent's), with the same seed noise
    rows = report.denoiser_rows(with_dn, cfg, cfg["samplers"])
    assert [r["verdict"] for r in rows] == ["helps", "helps"]
    assert all(r["mse_oidn_aux"][0] == pytest.approx(r["mse"][0] / 0.6) and r["mse_oidn_aux"][1] > 2 for r in rows)
    assert all(r["best_other"] == "zsobol" for r in rows)
    # the denoiser gain (MSE before / after OIDN+aux, per render) is 5 / 0.6 for ours and 5 for independent
    assert all(r["gain"][0] == pytest.approx(1 / 0.6) and r["after"] == "lower" for r in rows)
    assert "helps at 1/4 spp" in text
    hint = "\n".join(report._denoiser_section(without, cfg, cfg["samplers"]))
    assert "pyoidn is not installed" in hint and "[denoise]" in hint
    off = "\n".join(report._denoiser_section(without, dict(cfg, extra={"denoise_off": True}), cfg["samplers"]))
    assert "--no-denoise" in off


needs_oidn = pytest.mark.skipif(not denoise.available(), reason="pyoidn is not installed")


@needs_oidn
def test_oidn_denoises_deterministically():
    rng = np.random.default_rng(3)
    y, x = np.mgrid[0:32, 0:32] / 32.0
    clean = np.stack([0.3 + 0.4 * x, 0.2 + 0.5 * y, 0.4 + 0.0 * x], -1).astype(np.float32)
    noisy = np.clip(clean + 0.15 * rng.standard_normal(clean.shape), 0, None).astype(np.float32)
    out = denoise.denoised(noisy)
    assert out.shape == noisy.shape and out.dtype == np.float32
    np.testing.assert_array_equal(out, denoise.denoised(noisy))
    assert metrics.mse(metrics.error_image(out, clean)) < 0.3 * metrics.mse(metrics.error_image(noisy, clean))
    albedo = np.full_like(clean, 0.5)
    normal = np.zeros_like(clean)
    normal[..., 2] = 1.0
    m = denoise.measure(noisy, albedo, normal, clean)
    assert set(m) == {"mse_oidn", "mse_oidn_aux"} and all(0 < v < 0.3 * 0.15 ** 2 for v in m.values())
    bad = noisy.copy()
    bad[0, 0] = np.nan  # a NaN never reaches OIDN
    assert np.isfinite(denoise.denoised(bad)).all()
    grey = noisy[..., 1:2]  # a monochrome variant's film: one channel, denoised as grey RGB
    out = denoise.denoised(grey)
    assert out.shape == (32, 32, 3)
    ref = clean[..., 1:2]
    assert metrics.mse(metrics.error_image(out, ref)) < 0.5 * metrics.mse(metrics.error_image(grey, ref))


@needs_oidn
def test_aovs_are_albedo_and_normals_with_the_scenes_sampler(mi, tmp_path):
    from vcsampler.harness import sources
    sc = sources.BuiltinScene("soft_shadow", 16, mi.variant()).load({"type": "independent", "sample_count": 4},
                                                                     tmp_path)
    albedo, normal = denoise.render_aovs(sc, 4, 0)
    assert albedo.shape == normal.shape == (16, 16, 3)
    assert albedo.min() >= 0 and albedo.max() <= 1 and albedo.max() > 0.1
    length = np.linalg.norm(normal, axis=-1)
    assert np.all(length < 1.0001) and np.median(length) > 0.9
    a2, n2 = denoise.render_aovs(sc, 4, 0)
    np.testing.assert_array_equal(albedo, a2)
    np.testing.assert_array_equal(normal, n2)
