"""The evaluation harness end to end on tiny films: scenes, references, runner cache, report, CLI."""
import csv
import math
from pathlib import Path

import numpy as np
import pytest

from vcsampler.harness import entries, metrics, references, report, runner, scenes, sources


@pytest.fixture(scope="module")
def assets(tmp_path_factory):
    return tmp_path_factory.mktemp("assets")


@pytest.mark.parametrize("name", scenes.SCENES)
def test_scene_renders(mi_variant, assets, name):
    import mitsuba as mi
    d = scenes.scene_dict(name, 16, entries.sampler_dict("independent", 4), assets)
    sc = entries.load_scene(d)
    img = np.array(mi.render(sc, spp=4, seed=0))
    assert img.shape == (16, 16, 3)
    assert np.all(np.isfinite(img)) and img.mean() > 0.01


def test_scenes_render_in_spectral_and_mono_variants(mi_variant, assets):
    """Every built-in scene renders in scalar_spectral (and llvm_ad_mono where LLVM works) with vcsampler
    (the Python texture of dof_motion returns the variant's spectrum type and is registered again for
    each variant), and the harness measures a monochrome film."""
    import mitsuba as mi

    import vcsampler
    import vcsampler.samplers as vs
    try:
        for var, channels in [("scalar_spectral", 3)] + ([("llvm_ad_mono", 1)] if vcsampler.llvm_ok() else []):
            mi.set_variant(var)
            vs.register()
            for name in scenes.SCENES:
                d = scenes.scene_dict(name, 8, entries.sampler_dict("vcsampler", 2), assets)
                img = np.array(mi.render(entries.load_scene(d), spp=2, seed=0))
                assert img.shape == (8, 8, channels) and np.all(np.isfinite(img)) and img.mean() > 0.005, name
                assert metrics.mse(metrics.error_image(img, img)) == 0.0
            # the reference of a one-channel film is written and read back as grey RGB, its batches' mean
            src = sources.BuiltinScene("cornell", 8, var)
            ref, meta = references.cached_reference(assets / f"cache-{var}", src, 64, batches=2)
            direct = [references.render_batch(src, entries.REFERENCE_SAMPLER, 64, 2, b, assets)[0] for b in (0, 1)]
            want = np.mean([metrics.luminance(d) for d in direct], axis=0)
            assert ref.shape == (8, 8, 3) and np.allclose(metrics.luminance(ref), want, rtol=1e-5, atol=1e-6)
    finally:
        mi.set_variant(mi_variant)
        vs.register()


def test_dof_motion_uses_time(mi_variant, assets):
    """The moving texture depends on the shutter time: a closed shutter renders a different mean."""
    import mitsuba as mi
    d = scenes.scene_dict("dof_motion", 16, entries.sampler_dict("independent", 64), assets)
    sc = entries.load_scene(d)
    d2 = dict(d)
    d2["sensor"] = dict(d["sensor"], shutter_open=0.5, shutter_close=0.5)
    sc2 = entries.load_scene(d2)
    a = np.array(mi.render(sc, spp=64, seed=0))
    b = np.array(mi.render(sc2, spp=64, seed=0))
    # same seed and sampler; only the time differs: the stripes move, so many pixels change a lot
    assert np.mean(np.abs(a - b) > 0.05) > 0.05


def test_scene_argument_checks(mi_variant, assets):
    with pytest.raises(ValueError, match="scene must be one of"):
        scenes.scene_dict("teapot", 16, {"type": "independent"}, assets)
    with pytest.raises(ValueError, match="size"):
        scenes.scene_dict("cornell", 4, {"type": "independent"}, assets)
    with pytest.raises(ValueError, match="sampler"):
        scenes.scene_dict("cornell", 16, {"sample_count": 4}, assets)


def test_code_tag_keys_the_cache(mi_variant, tmp_path):
    import mitsuba as mi
    assert entries.code_tag("independent") == f"mi{mi.__version__}"
    ours = entries.code_tag("vcsampler:pattern=net")
    assert ours.startswith(f"mi{mi.__version__}-") and len(ours.split("-")[-1]) == 10
    assert entries.code_tag("vcsampler") == ours  # options do not change the code
    assert entries.code_tag("zsobol") != ours     # each plugin's own modules: zsobol reads no masks
    pkg = Path(entries.__file__).resolve().parents[1]
    closure = {f.relative_to(pkg).as_posix() for f in entries._package_closure(pkg / "samplers" / "vcsampler.py", pkg)}
    assert {"optimize/rotations.py", "masks/generate.py", "samplers/base.py"} <= closure
    assert "optimize/rotations.py" not in {f.relative_to(pkg).as_posix() for f in
                                           entries._package_closure(pkg / "samplers" / "zsobol.py", pkg)}
    # code, not docstrings
    m1, m2 = tmp_path / "m1.py", tmp_path / "m2.py"
    m1.write_text('"""One."""\ndef f():\n    """Doc."""\n    return 1  # note\n')
    m2.write_text('"""Two."""\ndef f():\n    """Other doc."""\n    return 1\n')
    assert entries._code_bytes(m1) == entries._code_bytes(m2)
    m2.write_text('"""Two."""\ndef f():\n    return 2\n')
    assert entries._code_bytes(m1) != entries._code_bytes(m2)
    # a file named by an option is part of the key, by content
    a, b = tmp_path / "a.npz", tmp_path / "b.npz"
    a.write_bytes(b"one")
    b.write_bytes(b"two")
    assert entries.code_tag(f"vcsampler:rotation_masks={a}") != entries.code_tag(f"vcsampler:rotation_masks={b}")


def test_used_counts_follow_the_sampler(mi_variant):
    assert runner.used_counts("stratified", [1, 2, 4, 8]) == {1: [1], 4: [2, 4], 9: [8]}
    assert runner.used_counts("ldsampler", [2, 4, 8]) == {4: [2, 4], 16: [8]}
    assert runner.used_counts("independent", [3]) == {3: [3]}


def _cfg(tmp_path, jobs=1, seeds=2, samplers=("independent", "stratified")):
    return runner.EvalConfig(scenes=("soft_shadow", "envmap"), samplers=samplers, spp=(1, 2, 4),
                             seeds=seeds, size=16, ref_spp=64, out=str(tmp_path / "out"),
                             cache=str(tmp_path / "cache"), jobs=jobs, progress=False)


@pytest.mark.slow
def test_run_resume_report(mi_variant, tmp_path):
    cfg = _cfg(tmp_path)
    data = runner.run(cfg)
    # independent: 1, 2, 4; stratified: 1 and 4 (2 rounds up to 4): 5 counts x 2 scenes x 2 seeds
    assert data["rendered"] == 20 and len(data["records"]) == 20
    strat4 = [r for r in data["records"] if r["sampler"] == "stratified" and r["spp"] == 4]
    assert strat4 and all(r["spp_requested"] == [2, 4] for r in strat4)
    for scene in cfg.scenes:
        _, meta = data["references"][scene]
        assert meta["spp"] == 64 and 0 < meta["mse_estimate"]
        smallest = min(r["mse"] for r in data["records"] if r["scene"] == scene)
        assert meta["mse_estimate"] < smallest  # the reference is better than any render
    # a second run renders nothing and gives the same numbers
    again = runner.run(cfg)
    assert again["rendered"] == 0
    def key(r):
        return r["scene"], r["sampler"], r["spp"], r["seed"]
    assert sorted((key(r), r["mse"]) for r in again["records"]) == sorted((key(r), r["mse"]) for r in data["records"])
    # one more seed renders only the new seed
    more = runner.run(runner.EvalConfig(**{**cfg.__dict__, "seeds": 3}))
    assert more["rendered"] == 10
    path = report.write_report(more, cfg.out)
    text = path.read_text()
    assert "## Verdict" in text and "## References" in text and "cannot be checked" in text
    # every render keeps its error's block means, and the bias check tests each cell of 3 seeds against
    # the reference's error from its batches
    from vcsampler.harness import bias
    assert all(b.shape == (3, bias.GRID, bias.GRID) for b in more["blocks"].values()) and len(more["blocks"]) == 10
    ref_blocks = more["reference_blocks"]["soft_shadow"]
    assert ref_blocks["dof"] == cfg.ref_batches - 1 and ref_blocks["var"].shape == (bias.GRID, bias.GRID)
    assert "## Bias check" in text and "| independent | 6 |" in text
    import mitsuba as mi
    assert f"Mitsuba variant `{mi.variant()}`" in text
    for scene in cfg.scenes:
        for stem in ("convergence", "spectrum", "crops"):
            png = tmp_path / "out" / f"{stem}_{scene}.png"
            assert png.exists() and png.read_bytes()[:4] == b"\x89PNG"
    rows = list(csv.DictReader(open(tmp_path / "out" / "measurements.csv")))
    assert len(rows) == 30 and {"mse", "mse_blur1", "gain_blur1", "lowfreq", "time_s"} <= set(rows[0])
    # killed while writing (here: at the plots), a run leaves no old report beside its new CSVs
    from unittest import mock
    with mock.patch.object(report, "_scene_section", side_effect=KeyboardInterrupt), \
            pytest.raises(KeyboardInterrupt):
        report.write_report(again, cfg.out)
    assert not path.exists() and (tmp_path / "out" / "measurements.csv").exists()


@pytest.mark.slow
def test_render_is_deterministic_across_processes(mi_variant, tmp_path):
    """Two spawned workers give the same measurements, to the bit, as the single-process run."""
    a = runner.run(_cfg(tmp_path / "a", samplers=("stratified",), seeds=1))
    b = runner.run(_cfg(tmp_path / "b", jobs=2, samplers=("stratified",), seeds=1))
    def key(r):
        return r["scene"], r["sampler"], r["spp"], r["seed"]
    ma = {key(r): {k: v for k, v in r.items() if k != "time_s"} for r in a["records"]}
    mb = {key(r): {k: v for k, v in r.items() if k != "time_s"} for r in b["records"]}
    assert ma == mb


def test_verdict_and_criteria_logic():
    """Synthetic summary: 'vcsampler' wins the blurred MSE at low spp, loses to ldsampler in MSE."""
    summ = {}
    cfg = {"scenes": ["s"], "spp": [1, 4, 16, 64, 256]}

    def put(sampler, spp, mse, blur):
        summ[("s", sampler, spp)] = {m: (mse, 0.0) for m in report.METRICS} | {"mse_blur1": (blur, 0.0)}

    for n in (1, 4, 16, 64, 256):
        put("independent", n, 1.0 / n, 0.2 / n)
        put("vcsampler", n, 0.5 / n ** 1.2, 0.01 / n)
        put("zsobol", n, 0.4 / n ** 1.3, 0.02 / n)
    for n in (1, 4, 16, 64, 256):
        put("ldsampler", n, 0.3 / n ** 1.4, 0.05 / n)
    put("stratified", 1, 1.0, 0.2)
    put("stratified", 9, 0.5 / 9, 0.1 / 9)   # 4 is not rendered: interpolated between 1 and 9
    v = {(r["metric"]): r for r in report.verdict(summ, cfg, ["independent", "vcsampler", "zsobol",
                                                               "ldsampler", "stratified"])}
    assert v["mse_blur1"]["low"]["best"] == "vcsampler"
    assert v["mse"]["high"]["best"] == "ldsampler"
    val, exact = report.value_at(summ, "s", "stratified", "mse", 4)
    assert not exact and val == pytest.approx(math.exp(math.log(1.0) + math.log(4) / math.log(9)
                                                       * (math.log(0.5 / 9) - math.log(1.0))))
    rows = report.criteria(summ, cfg, ["independent", "vcsampler", "zsobol", "ldsampler", "stratified"])
    blur = [r for r in rows if r["criterion"] == "blur_low"]
    mse = [r for r in rows if r["criterion"] == "mse_4up"]
    assert [r["spp"] for r in blur] == [1, 4, 16] and all(r["met"] for r in blur)
    # compared only where the peers render: stratified renders 1 and 9, ldsampler 1..256
    assert [r["spp"] for r in mse] == [4, 16, 64, 256]
    assert all(math.isnan(r["vs_stratified"]) for r in mse)
    # ldsampler's MSE falls faster: from some count on vcsampler is above it (no interval: no tie)
    assert not mse[-1]["met"] and mse[-1]["vs_ldsampler"] > 1
    geo = {(r["scene"], r["peer"]): r for r in rows if r["criterion"] == "blur_geomean"}
    # zsobol / ours = 2 at every count, ldsampler / ours = 5: both at least 1.25
    assert geo[("s", "zsobol")]["factor"] == pytest.approx(2.0) and geo[("all scenes", "ldsampler")]["met"]
    assert geo[("s", "ldsampler")]["factor"] == pytest.approx(5.0) and geo[("s", "ldsampler")]["counts"] == 3
    assert geo[("s", "zsobol")]["met"] and geo[("s", "ldsampler")]["met"]  # per scene, not only over all
    # a peer less than 1.25x above ours misses the factor, per scene and over all scenes
    for n in (1, 4, 16):
        put("zsobol", n, 0.4 / n ** 1.3, 0.012 / n)
    geo2 = {(r["scene"], r["peer"]): r for r in report.criteria(summ, cfg, ["independent", "vcsampler", "zsobol"])
            if r["criterion"] == "blur_geomean"}
    assert geo2[("s", "zsobol")]["factor"] == pytest.approx(1.2) and not geo2[("s", "zsobol")]["met"]
    assert not geo2[("all scenes", "zsobol")]["met"]
    # a tie within the interval counts as not above
    assert report._not_above((1.05, 0.1), (1.0, 0.1)) and not report._not_above((1.5, 0.1), (1.0, 0.1))
    # and the table says which: strictly lowest, or a tie
    assert [report._met_low({"met": m, "lowest": lo}) for m, lo in ((True, True), (True, False), (False, False))] \
        == ["yes", "yes (tie)", "**no**"]
    assert all(report._met_low(r) == "yes" for r in blur)
    rank = {r["sampler"]: r for r in report.ranking(summ, cfg, ["independent", "vcsampler", "stratified"])}
    assert rank["independent"]["blur_low"] == pytest.approx(1.0)
    # vcsampler's blurred MSE is 0.05 x independent's at every count; all are ranked on the points
    # common to all: stratified (rendered 1 and 9) has no value at 16, so only spp 1 and 4 count
    assert rank["vcsampler"]["blur_low"] == pytest.approx(0.05) and rank["vcsampler"]["blur_low_n"] == 2
    assert rank["stratified"]["blur_low_n"] == 2 and rank["independent"]["blur_low_n"] == 2


def test_cli_bad_input(mi_variant, tmp_path, capsys):
    from vcsampler.cli import main
    assert main(["eval", "-o", str(tmp_path), "--spp", "1,x", "--samplers", "independent"]) == 2
    assert main(["eval", "-o", str(tmp_path), "--samplers", "nosuchsampler"]) == 2
    assert main(["eval", "-o", str(tmp_path), "--scenes", "teapot", "--samplers", "independent"]) == 2
    assert main(["eval", "-o", str(tmp_path), "--samplers", "independent", "--seeds", "0"]) == 2
    err = capsys.readouterr().err
    assert "--spp" in err and "nosuchsampler" in err and "scene must be one of" in err and "seeds" in err
    assert not (tmp_path / "report.md").exists()


def test_reference_cache_roundtrip(mi_variant, tmp_path):
    src = sources.BuiltinScene("soft_shadow", 16, mi_variant)
    img, meta = references.cached_reference(tmp_path, src, 32, batches=2)
    path = references.reference_path(tmp_path, src.key, references.ref_key("multijitter", 32, 2))
    assert path.exists() and references.batch_path(tmp_path, src.key, "multijitter32x2", 1).exists()
    img2, meta2 = references.cached_reference(tmp_path, src, 32, batches=2)
    assert np.array_equal(img, img2) and meta == meta2
    assert meta["spp_per_batch"] == 16 and meta["batches"] == 2 and meta["sampler"] == "multijitter"
    # the mean of the cached batches, and the batch variance as its error estimate
    batches = [references.read_exr(references.batch_path(tmp_path, src.key, "multijitter32x2", b))[0]
               for b in range(2)]
    np.testing.assert_array_equal(img, np.mean(np.stack(batches), axis=0).astype(np.float32))
    assert meta["mse_estimate"] == pytest.approx(references.batch_mse(np.stack(batches))[0])


def test_non_finite_references_and_renders_are_refused(mi_variant, tmp_path, monkeypatch):
    """A reference with NaN or infinite pixels (Mitsuba's multijitter returns exactly 1.0 now and then,
    which a volumetric path tracer's free-flight distance turns into inf) is refused with one line naming
    the scene and the way out, before any sampler renders; a sampler's render with such pixels is kept
    and flagged, its (scene, sampler, count) cell has no measure, and the report names it (it crashed
    the report before)."""
    src = sources.BuiltinScene("soft_shadow", 16, mi_variant)
    good = np.ones((16, 16, 3), np.float32)
    bad = good.copy()
    bad[3, 4, 1] = np.nan
    meta = [{"spp_per_batch": 8, "render_s": 0.0}] * 2
    with pytest.raises(ValueError, match=r"reference of scene 'soft_shadow' .* has 1 pixels that are NaN or inf"
                                         r".*--ref-sampler independent"):
        references.combine(src, "multijitter", [good, bad], meta)
    assert references.combine(src, "multijitter", [good, good], meta)[0].shape == (16, 16, 3)
    cfg = runner.EvalConfig(scenes=("soft_shadow",), samplers=("independent",), spp=(2,), seeds=2, size=16,
                            ref_spp=32, ref_batches=2, out=str(tmp_path / "out"), cache=str(tmp_path / "cache"),
                            jobs=1, progress=False)
    real = runner.interrupt.render

    def broken(scene, **kw):
        img = np.array(real(scene, **kw))
        if kw.get("spp") == 2 and kw.get("seed") == 1:
            img[0, 0, 0] = np.inf
        return img
    monkeypatch.setattr(runner.interrupt, "render", broken)
    data = runner.run(cfg)  # a render with such pixels is kept, flagged, and its cell has no measure
    (rec,) = [r for r in data["records"] if r["seed"] == 1]
    assert rec["nonfinite_pixels"] == 1
    summary = report.summarize(data["records"])
    cell = summary[("soft_shadow", "independent", 2)]
    assert cell["nonfinite_seeds"] == [1] and all(math.isnan(cell[m][0]) for m in ("mse", "mse_blur1"))
    path = report.write_report(data, cfg.out)
    assert "`independent` on soft_shadow at 2 spp (seed 1: 1 pixels)" in path.read_text()


def test_report_header_names_the_references_really_used():
    """The header's reference count is the metadata's (samplers round a batch's count: ldsampler asked
    for 96 in 4 batches renders 4 x 64), and a user's reference file is named as such."""
    cfg = {"scenes": ["a", "b"], "ref_spp": 96}
    data = {"references": {"a": (None, {"spp": 256, "sampler": "ldsampler", "batches": 4, "mse_estimate": 1e-6}),
                           "b": (None, {"file": "mine.exr", "mse_estimate": None})}}
    text = report._references_text(data, cfg)
    assert text == ("rendered references 256 spp (`ldsampler`, 4 batches; 96 asked); the user's reference file "
                    "for 1 scene")


def test_interpolated_values_are_marked():
    """A sampler scored at a count it does not render (orthogonal: 4 and 9 spp, asked 8) is marked: the
    verdict lists it with '*', the ranking counts its interpolated points."""
    def row(v):
        return {m: (v, 0.0) for m in ("mse", "rel_mse", "mse_blur1", "mse_blur2")}
    summary = {("s", "independent", 8): row(1.0), ("s", "orthogonal", 4): row(0.5), ("s", "orthogonal", 9): row(0.2),
               ("s", "vcsampler", 8): row(0.4)}
    cfg = {"scenes": ["s"], "spp": [8]}
    samplers = ["independent", "orthogonal", "vcsampler"]
    (v,) = [r for r in report.verdict(summary, cfg, samplers) if r["metric"] == "mse"]
    assert v["low"]["best"] == "orthogonal" and v["low"]["interpolated"] == ["orthogonal"]
    rank = {r["sampler"]: r for r in report.ranking(summary, cfg, samplers)}
    assert rank["orthogonal"]["mse_4up_interpolated"] == 1 and rank["vcsampler"]["mse_4up_interpolated"] == 0
    text = "\n".join(report._verdict_section(cfg, summary, samplers) + report._ranking_section(cfg, summary, samplers))
    assert "**orthogonal***" in text and "(1 *1)" in text


def test_a_broken_first_seed_keeps_the_denoiser_columns():
    """A broken render (NaN pixels) has no denoiser measures; when it is seed 0 of its cell the cell still
    has every column the others have (the report indexed them: KeyError)."""
    recs = []
    for sampler in ("independent", "vcsampler"):
        for seed in range(2):
            r = {"scene": "s", "sampler": sampler, "spp": 4, "seed": seed, "time_s": 0.1,
                 **{m: 1.0 for m in report.METRICS}, "mse_oidn": 0.5, "mse_oidn_aux": 0.4}
            if sampler == "vcsampler" and seed == 0:
                r = {k: v for k, v in r.items() if not k.startswith("mse_oidn")}
                r.update({m: float("nan") for m in report.METRICS}, nonfinite_pixels=3)
            recs.append(r)
    summary = report.summarize(recs)
    row = summary[("s", "vcsampler", 4)]
    assert row["nonfinite_seeds"] == [0] and math.isnan(row["mse_oidn"][0])
    report.verdict(summary, {"scenes": ["s"], "spp": [4]}, ["independent", "vcsampler"])  # no KeyError
