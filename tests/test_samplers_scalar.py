"""The sampler plugins in ``scalar_rgb``: same samples as the wavefront variant, contract, errors.

Switches the Mitsuba variant for this module only (restored afterwards).
"""
from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def variants(mi_variant):
    import mitsuba as mi
    before = mi.variant()
    yield before
    mi.set_variant(before)
    import vcsampler.samplers as vs
    vs.register()


def _use(variant):
    import mitsuba as mi

    import vcsampler.samplers as vs
    mi.set_variant(variant)
    vs.register()
    return mi, vs


@pytest.mark.parametrize("name", ["vcsampler", "bestcandidate", "zsobol"])
@pytest.mark.parametrize("size,seed", [((12, 10), 0), ((40, 20), 0), ((16, 16), 3)])
def test_scalar_render_equals_wavefront_render(variants, position_scene, name, size, seed):
    """Per-pixel seeding + advance() in scalar_rgb draws exactly the wavefront samples: the position
    AOV images agree to float rounding (the pixel is recovered from Mitsuba's seed value; 40x20 has
    several blocks along the spiral; 16x16 is a multiple of the block size, so a render seed != 0 is
    recovered too)."""
    w, h = size
    images = {}
    for variant in (variants, "scalar_rgb"):
        if variant == "scalar_rgb" and variants == "scalar_rgb" and images:
            continue
        mi, vs = _use(variant)
        d = position_scene(mi, w, h, 4, sampler=name, seed=4)
        images[variant] = np.array(mi.render(vs.load_dict(d), seed=seed))
    a, b = images[variants], images["scalar_rgb"]
    assert a.shape == b.shape == (h, w, 3)
    assert np.abs(a - b).max() < 1e-5


def test_scalar_contract_and_errors(variants, position_scene, error_chain):
    from scipy import stats
    mi, vs = _use("scalar_rgb")
    spp = 256
    s = mi.load_dict({"type": "vcsampler", "sample_count": spp, "film_width": 1, "film_height": 1,
                      "mask_size": 64})
    s.seed(0)
    xs, ys, zs = [], [], []
    for _ in range(spp):
        p = s.next_2d()
        xs.append(p[0])
        ys.append(p[1])
        zs.append(s.next_1d())
        s.advance()
    for v in (xs, ys, zs):
        v = np.array(v)
        assert 0 <= v.min() and v.max() < 1
        assert stats.chisquare(np.histogram(v, bins=16, range=(0, 1))[0]).pvalue > 1e-4
    # the 1D dimension is stratified: one sample per 1/256 stratum (up to 24-bit edge rounding)
    assert len(np.unique(np.floor(np.array(zs) * spp))) >= spp - 2
    c = s.clone()
    assert c.next_1d() == s.next_1d()

    unbound = mi.load_dict({"type": "vcsampler", "sample_count": 4, "mask_size": 64})
    with pytest.raises(Exception, match="does not know the film"):
        unbound.seed(0)
    # a multi-pass scalar render: Mitsuba's seed values then name blocks of later passes -> refused
    d = position_scene(mi, 12, 10, 4, spp_pass=2)
    with pytest.raises(Exception) as err:
        mi.render(vs.load_dict(d))
    assert "render seed 0" in error_chain(err.value)


def test_scalar_particle_tracer_is_refused(variants):
    """Scalar variants seed the particle tracer once per work range, with values that name no pixel: the
    sampler refuses it at load time with one line (it used to fall back to one pixel's samples, so
    different render seeds could give the same image)."""
    mi, vs = _use("scalar_rgb")
    d = mi.cornell_box()
    d["integrator"] = {"type": "ptracer"}
    d["sensor"]["film"].update(width=30, height=20)
    d["sensor"]["sampler"] = {"type": "vcsampler", "sample_count": 1}
    with pytest.raises(vs.UnboundSamplerError, match="particle tracer .ptracer. is not supported in scalar"):
        vs.load_dict(d)


@pytest.mark.parametrize("block", [4, 3])
def test_scalar_block_size_of_a_scene_file(variants, position_xml, position_scene, tmp_path, block):
    """An integrator's block_size in a scene file or dict reaches the sampler (Mitsuba seeds the pixels of
    a scalar render block by block), rounded up to a power of two as Mitsuba does: the scalar render of
    a 20x12 film, whose blocks of 4 tile it, equals the wavefront render at render seed 1."""
    images = {}
    for variant in (variants, "scalar_rgb"):
        mi, vs = _use(variant)
        path = tmp_path / "s.xml"
        path.write_text(position_xml(20, 12, 4, block_size=block))
        images[variant] = np.array(mi.render(vs.load_file(path), seed=1))
    assert np.abs(images[variants] - images["scalar_rgb"]).max() < 1e-5
    d = position_scene(mi, 20, 12, 4)
    d["integrator"]["block_size"] = block
    assert np.abs(np.array(mi.render(vs.load_dict(d), seed=1)) - images["scalar_rgb"]).max() < 1e-5


def test_spectral_variants_stratify_the_hero_wavelengths(variants):
    """Spectral variants: the default ``wavelength_samples`` is the variant's 4, the four hero wavelengths of
    the four samples of a pixel fill 16 strata, and scalar_spectral draws llvm_ad_spectral's values."""
    import vcsampler
    runs = ["scalar_spectral"] + (["llvm_ad_spectral"] if vcsampler.llvm_ok() else [])
    values = {}
    for variant in runs:
        mi, vs = _use(variant)
        s = mi.load_dict({"type": "vcsampler", "sample_count": 4, "film_width": 1, "film_height": 1})
        assert s.wavelength_samples == 4
        s.seed(0) if variant.startswith("scalar") else s.seed(0, 4)
        if variant.startswith("scalar"):
            out = []
            for _ in range(4):
                s.next_2d()
                out.append(float(s.next_1d()))
                s.advance()
            values[variant] = np.array(out)
        else:
            s.next_2d()
            values[variant] = np.array(s.next_1d(), dtype=np.float64)
    for v in values.values():
        heroes = np.mod(v[:, None] + np.arange(4)[None, :] / 4, 1.0).ravel()
        assert len(np.unique(np.floor(heroes * 16))) == 16
    if len(values) == 2:
        assert np.array_equal(values["scalar_spectral"], values["llvm_ad_spectral"])


def test_scalar_register_subclass_is_refused(variants):
    """A diagnostic subclass (the scripts of eval/) draws wavefronts: registering one in a scalar variant
    fails with one line naming the caller and the variant."""
    mi, vs = _use("scalar_rgb")
    from vcsampler.samplers.vcsampler import VCSampler
    with pytest.raises(ValueError, match="^diag: a llvm or cuda variant is needed, not scalar_rgb$"):
        vs.register_subclass("vcsampler_diag", VCSampler, "diag")
