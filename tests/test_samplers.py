"""The Mitsuba sampler plugins: contract, pixel mapping, unbiasedness, blue noise, bad input.

Runs in the session's variant (``llvm_ad_rgb`` here); the scalar subset is in test_samplers_scalar.py.
Films are small (8x8 .. 64x64) and sample counts low, so that the whole file takes ~30 s.
"""
from __future__ import annotations

import numpy as np
import pytest

SAMPLERS = ["vcsampler", "bestcandidate", "zsobol"]


def _sampler(mi, name, spp, w=1, h=1, **extra):
    d = {"type": name, "sample_count": spp, "film_width": w, "film_height": h}
    d.update({k: v for k, v in extra.items()
              if name == "vcsampler" or k not in ("mask_size", "mask", "pattern", "sigma", "rotations",
                                                  "optimized_dimensions", "wavelength_samples")})
    return mi.load_dict(d)


def _np(x):
    return np.array(x, dtype=np.float64)


# ---- registration and API -----------------------------------------------------------------------

def test_import_registers_and_xml_one_line(mi, vs, tmp_path, error_chain):
    import vcsampler
    assert vcsampler.register is vs.register and vcsampler.bind is vs.bind
    assert set(vs.register()) == {"vcsampler", "bestcandidate", "zsobol"}
    xml = tmp_path / "scene.xml"
    xml.write_text("""<scene version="3.0.0">
      <sensor type="perspective">
        <film type="hdrfilm"><integer name="width" value="9"/><integer name="height" value="7"/></film>
        <sampler type="vcsampler"><integer name="sample_count" value="3"/>
          <integer name="mask_size" value="64"/><string name="pattern" value="lattice"/></sampler>
      </sensor>
      <integrator type="path"/><shape type="sphere"/><emitter type="constant"/>
    </scene>""")
    scene = vs.load_file(xml)
    s = scene.sensors()[0].sampler()
    assert s.film_grid.width == 9 and s.film_grid.height == 7 and s.pattern == "lattice"
    img = _np(mi.render(scene))
    assert img.shape == (7, 9, 3) and np.isfinite(img).all()
    # plain mi.load_file leaves it unbound -> clear error at seed(), no render with a wrong mapping
    plain = mi.load_file(str(xml))
    with pytest.raises(Exception) as err:
        mi.render(plain)
    assert "does not know the film" in error_chain(err.value)
    vs.bind(plain)
    assert np.allclose(_np(mi.render(plain)), img)


# ---- Mitsuba's sampler contract -------------------------------------------------------------------

@pytest.mark.parametrize("name", SAMPLERS)
def test_one_pixel_histograms_uniform_wavefront(mi, name):
    """All samples of one pixel: 1D and 2D histograms are uniform (chi-square, 1e-4 level)."""
    from scipy import stats
    spp = 1024
    s = _sampler(mi, name, spp, mask_size=64)
    s.seed(3, spp)
    for _ in range(3):  # dimensions 0..5, alternating 1D / 2D
        a = _np(s.next_1d())
        p = s.next_2d()
        x, y = _np(p.x), _np(p.y)
        for v in (a, x, y):
            assert v.min() >= 0 and v.max() < 1
            counts = np.histogram(v, bins=16, range=(0, 1))[0]
            assert stats.chisquare(counts).pvalue > 1e-4
        counts2 = np.histogram2d(x, y, bins=8, range=[[0, 1], [0, 1]])[0].ravel()
        assert stats.chisquare(counts2).pvalue > 1e-4


def test_vcsampler_pixel_is_stratified(mi):
    """vcsampler: each 1D dimension puts exactly one of the n samples in each stratum [i/n, (i+1)/n)
    (the rotation stays inside the stratum); the default 2D sets -- a rank-1 lattice shifted inside its
    cell at 7 spp, a (0,4,2)-net digitally shifted inside its boxes at 16 -- have both projections
    stratified the same way."""
    for spp in (16, 7):
        s = _sampler(mi, "vcsampler", spp, mask_size=64)
        s.seed(1, spp)
        for _ in range(3):
            v = _np(s.next_1d())
            assert sorted(np.floor(v * spp).astype(int).tolist()) == list(range(spp))
            p = s.next_2d()
            for c in (_np(p.x), _np(p.y)):
                assert sorted(np.floor(c * spp).astype(int).tolist()) == list(range(spp))


@pytest.mark.parametrize("name,mask_size", [(n, 64) for n in SAMPLERS] + [("vcsampler", 48)])
def test_marginal_uniform_over_seeds(mi, name, mask_size):
    """Fixed pixels, samples and dimension over 64 seeds (1536 values) are uniform on [0, 1)
    (rotation uniformity; mask_size 48 takes the non-power-of-two shift and jitter path)."""
    import drjit as dr
    from scipy import stats
    vals = []
    s = _sampler(mi, name, 4, 3, 2, mask_size=mask_size)
    for seed in range(64):
        s.seed(seed, 24)
        s.next_1d()
        vals.append(s.next_2d().y)
    v = np.concatenate([_np(x) for x in vals])  # 64 seeds x 24 lanes; lanes differ in pixel/sample
    dr.eval()
    counts = np.histogram(v, bins=16, range=(0, 1))[0]
    assert stats.chisquare(counts).pvalue > 1e-4


@pytest.mark.parametrize("name", SAMPLERS)
def test_scalar_use_matches_wavefront_use(mi, name):
    """seed(s, 1) + advance() per sample (scalar use) draws the same numbers as one wavefront."""
    spp = 8
    s = _sampler(mi, name, spp, mask_size=64)
    s.seed(5, spp)
    wave = [_np(s.next_1d()), _np(s.next_2d().x), _np(s.next_1d())]
    t = _sampler(mi, name, spp, mask_size=64)
    t.seed(5, 1)
    for j in range(spp):
        got = [_np(t.next_1d())[0], _np(t.next_2d().x)[0], _np(t.next_1d())[0]]
        assert got == [w[j] for w in wave]
        t.advance()


@pytest.mark.parametrize("name", SAMPLERS)
def test_clone_reproduces_and_seed_changes(mi, name):
    import drjit as dr
    s = _sampler(mi, name, 4, 4, 4, mask_size=64)
    s.seed(7, 64)
    s.next_1d()
    c = s.clone()
    assert dr.all(c.next_2d().x == s.next_2d().x)
    assert dr.all(c.next_1d() == s.next_1d())
    f = s.fork()
    f.seed(7, 64)
    s.seed(7, 64)
    assert dr.all(f.next_1d() == s.next_1d())
    s.seed(8, 64)
    f.seed(7, 64)
    assert not dr.all(f.next_1d() == s.next_1d())


@pytest.mark.parametrize("name", SAMPLERS)
def test_reseed_does_not_recompile(mi, name):
    import drjit as dr
    s = _sampler(mi, name, 4, 4, 4, mask_size=64)
    dr.set_flag(dr.JitFlag.KernelHistory, True)
    try:
        hits = []
        for seed in (11, 12, 13):
            s.seed(seed, 64)
            v = s.next_1d() + s.next_2d().y
            s.advance()
            v = v + s.next_1d()
            dr.eval(v)
            hits.append([k["cache_hit"] for k in dr.kernel_history() if k["type"] == dr.KernelType.JIT])
        assert hits[1] == hits[2] and all(hits[2]) and len(hits[2]) >= 1
    finally:
        dr.set_flag(dr.JitFlag.KernelHistory, False)


# ---- pixel mapping -------------------------------------------------------------------------------

def _expected_offsets(sampler, ax, ay, spp, render_seed=0):
    """Mean pixel-sample offset (dimension 0) of film pixels (ax, ay), from the sampler's values at
    those pixel coordinates (``values_2d``) -- independent of Mitsuba's lane layout."""
    fx, fy = sampler.values_2d(ax.ravel()[:, None], ay.ravel()[:, None], np.arange(spp)[None, :], 0, render_seed)
    return fx.mean(1), fy.mean(1)


def _check_positions(img, ax, ay, ox, oy):
    """World x (y) of the hit is affine in the film coordinate ax + ox (ay + oy): fit and check residuals."""
    for world, film in ((img[..., 0].ravel(), (ax + ox.reshape(ax.shape)).ravel()),
                        (img[..., 1].ravel(), (ay + oy.reshape(ay.shape)).ravel())):
        A = np.stack([film, np.ones_like(film)], 1)
        coef, *_ = np.linalg.lstsq(A, world, rcond=None)
        resid = world - A @ coef
        pixel = abs(coef[0])
        # float32 positions of a 20-unit plane: ~1e-6; a wrong mapping is off by a sample offset
        # difference, ~0.1-0.5 pixel
        assert np.abs(resid).max() < 1e-3 * pixel, np.abs(resid).max() / pixel


@pytest.mark.parametrize("case", ["single", "passes", "npot", "crop"])
def test_pixel_mapping_exact(mi, vs, position_scene, case):
    w, h, spp = 12, 10, 4
    kw = {}
    if case == "passes":
        kw["spp_pass"] = 1
    if case == "npot":
        spp = 3
    if case == "crop":
        kw["crop"] = (3, 2, 7, 5)
    scene = vs.load_dict(position_scene(mi, w, h, spp, seed=3, **kw))
    img = _np(mi.render(scene, seed=2))
    sampler = scene.sensors()[0].sampler()
    cx, cy = (kw["crop"][0], kw["crop"][1]) if "crop" in kw else (0, 0)
    hh, ww = img.shape[:2]
    ay, ax = np.mgrid[cy:cy + hh, cx:cx + ww]
    ox, oy = _expected_offsets(sampler, ax, ay, spp, render_seed=2)
    _check_positions(img, ax, ay, ox, oy)
    # and the mapping check is not vacuous: shifting the expected offsets by one pixel fails
    with pytest.raises(AssertionError):
        _check_positions(img, ax, ay, np.roll(ox, 1), np.roll(oy, 1))
    if case == "passes":  # a multi-pass render draws the very samples of the single-pass one
        single = _np(mi.render(vs.load_dict(position_scene(mi, w, h, spp, seed=3)), seed=2))
        assert np.allclose(img, single, atol=1e-5)


@pytest.mark.parametrize("name", SAMPLERS)
def test_crop_matches_full_render(mi, vs, position_scene, name):
    """A crop of the film renders the very samples of those pixels in the full render (box filter)."""
    full = _np(mi.render(vs.load_dict(position_scene(mi, 12, 10, 4, sampler=name, seed=5))))
    crop = _np(mi.render(vs.load_dict(position_scene(mi, 12, 10, 4, sampler=name, seed=5, crop=(3, 2, 7, 5)))))
    assert np.abs(crop - full[2:7, 3:10]).max() < 1e-5


@pytest.mark.parametrize("name", SAMPLERS)
def test_film_changed_after_binding_rebinds_itself(mi, vs, position_scene, name):
    """The standard Mitsuba workflow -- mi.traverse(scene), change the film, update() -- after binding: the
    sampler re-reads its film at seed() and renders what a scene loaded at the new size renders
    (32x32 -> 16x16 at 16 spp keeps a valid lane layout, so without re-binding it renders the old
    mapping silently)."""
    scene = vs.load_dict(position_scene(mi, 32, 32, 16, sampler=name, seed=1))
    params = mi.traverse(scene)
    params["sensor.film.size"] = [16, 16]
    params.update()
    got = _np(mi.render(scene, seed=2))
    want = _np(mi.render(vs.load_dict(position_scene(mi, 16, 16, 16, sampler=name, seed=1)), seed=2))
    assert got.shape == want.shape == (16, 16, 3) and np.array_equal(got, want)
    params["sensor.film.crop_size"] = [7, 5]
    params["sensor.film.crop_offset"] = [3, 2]
    params.update()
    got = _np(mi.render(scene, seed=2))
    want = _np(mi.render(vs.load_dict(position_scene(mi, 16, 16, 16, sampler=name, seed=1, crop=(3, 2, 7, 5))),
                         seed=2))
    assert got.shape == (5, 7, 3) and np.array_equal(got, want)


def test_sensors_with_identical_sampler_declarations(mi, vs, position_scene, position_xml, tmp_path):
    """Mitsuba's loader merges identical <sampler> declarations of two sensors into one object; load_file
    and load_dict then load without that merging, so each sensor's sampler is bound to its own film and
    renders what that sensor alone renders.  One sampler shared on purpose (a <ref>) is refused by bind."""
    def two(w, h):
        d = position_scene(mi, w, h, 4)
        other = position_scene(mi, 2 * w, 2 * h, 4)["sensor"]
        return {**d, "sensor_b": other}
    alone = np.array(mi.render(vs.load_dict(position_scene(mi, 8, 8, 4)), seed=1))
    scene = vs.load_dict(two(8, 8))
    a, b = scene.sensors()
    assert a.sampler() is not b.sampler() and a.sampler().film_grid.width == 8
    assert np.array_equal(np.array(mi.render(scene, sensor=0, seed=1)), alone)
    (tmp_path / "two.xml").write_text(position_xml(8, 8, 4, sensors=2))
    (tmp_path / "one.xml").write_text(position_xml(8, 8, 4))
    assert np.array_equal(np.array(mi.render(vs.load_file(tmp_path / "two.xml"), sensor=0, seed=1)),
                          np.array(mi.render(vs.load_file(tmp_path / "one.xml"), sensor=0, seed=1)))
    merged = mi.load_dict(two(8, 8))  # Mitsuba's own loader: one object for both sensors
    if merged.sensors()[0].sampler() is merged.sensors()[1].sampler():
        with pytest.raises(vs.SharedSamplerError, match="sampler serves sensors whose films differ"):
            vs.bind(merged)


def test_shading_set_follows_the_scene_emitters(mi, vs):
    """shading_set=auto: at 4 spp (the shipped set's reversed-lattice masks) the dimensions after the film's
    move the reversed lattice where no emitter samples an image (the Cornell box: one area light), the
    lattice with an environment map or a bitmap-textured light and where no scene is known; 'lattice' /
    'reversed' force the choice; a count without reversed masks keeps the lattice."""
    import drjit as dr

    def scene(extra=None, spp=4, **opts):
        d = mi.cornell_box()
        d["sensor"]["film"].update(width=8, height=8)
        d["sensor"]["sampler"] = {"type": "vcsampler", "sample_count": spp, **opts}
        if extra:
            d["extra"] = extra
        return vs.load_dict(d)

    def sampler(extra=None, spp=4, **opts):
        return scene(extra, spp, **opts).sensors()[0].sampler()

    image = mi.Bitmap(np.ones((8, 16, 3), np.float32))
    envmap = {"type": "envmap", "bitmap": image}
    textured = {"type": "rectangle", "emitter": {"type": "area", "radiance": {"type": "bitmap", "bitmap": image}}}
    auto = sampler()
    assert auto.uses_reversed() and auto.optimized_masks().shading.name.startswith("reversed")
    assert not sampler(envmap).uses_reversed() and not sampler(textured).uses_reversed()
    assert not sampler(shading_set="lattice").uses_reversed()
    assert sampler(envmap, shading_set="reversed").uses_reversed()
    assert not sampler(spp=8).uses_reversed()
    assert not _sampler(mi, "vcsampler", 4, 8, 8).uses_reversed()  # bound by hand: no scene known
    box = scene()
    vs.bind(box.sensors()[0])  # bound again to its sensor alone: keeps what the scene said
    assert box.sensors()[0].sampler().uses_reversed()
    forced = sampler(envmap, shading_set="reversed")
    lattice = sampler(shading_set="lattice")
    for s in (auto, forced, lattice):
        s.seed(3, 256)
    first = [(s.next_2d(), s.next_2d()) for s in (auto, forced, lattice)]  # the film, then a shading pair
    assert dr.all(first[0][0].x == first[2][0].x)  # the film dimension is the same in all three
    assert dr.all(first[0][1].x == first[1][1].x) and not dr.all(first[0][1].x == first[2][1].x)
    with pytest.raises(Exception, match="property 'shading_set' must be one of"):
        sampler(shading_set="net")


def test_hand_set_film_size_must_match_the_film(mi, vs, position_scene):
    d = position_scene(mi, 32, 32, 4)
    d["sensor"]["sampler"].update(film_width=64, film_height=16)
    with pytest.raises(ValueError, match="film_width=64, film_height=16.*do not match the film.*32x32"):
        vs.load_dict(d)
    d["sensor"]["sampler"].update(film_width=32, film_height=32)  # the film's own size is fine
    assert vs.load_dict(d).sensors()[0].sampler().film_grid.pixel_count == 1024
    scene = mi.load_dict(position_scene(mi, 32, 32, 4))
    scene.sensors()[0].sampler().bind_film(vs.FilmGrid(32, 32))  # a bare grid: nothing to re-read
    assert mi.render(scene).shape == (32, 32, 3)


@pytest.mark.parametrize("name,extra,spp", [("zsobol", {}, 16), ("vcsampler", {"pattern": "net", "mask_size": 64}, 16),
                                            ("vcsampler", {"mask_size": 64}, 4), ("vcsampler", {"mask_size": 64}, 16)])
def test_pixel_sets_are_nets(mi, name, extra, spp):
    """zsobol, vcsampler 'net' and the default vcsampler at 4 and 16 spp (its optimised masks move a
    (0,m,2)-net in the film dimension there): the samples of each pixel are a (0,m,2)-net in a 2D dimension (one
    point in every elementary interval of area 1/spp) -- for the default, dimension 0."""
    s = _sampler(mi, name, spp, 4, 4, **extra)
    m = spp.bit_length() - 1
    for seed in (0, 1):
        s.seed(seed, 16 * spp)
        if extra.get("pattern"):
            s.next_1d()
        p = s.next_2d()
        x, y = _np(p.x).reshape(16, spp), _np(p.y).reshape(16, spp)
        for a in range(m + 1):
            cells = np.floor(x * 2 ** a).astype(int) * 2 ** (m - a) + np.floor(y * 2 ** (m - a)).astype(int)
            assert all(len(np.unique(c)) == spp for c in cells)


def test_zsobol_sample_count_and_limits(mi):
    """zsobol rounds sample_count up to a power of two and refuses Morton indices over 32 bits."""
    assert _sampler(mi, "zsobol", 6, 4, 4).sample_count() == 8
    with pytest.raises(Exception, match="32 bits"):
        _sampler(mi, "zsobol", 4096, 1 << 15, 1).seed(0, 1)


def test_pixel_mapping_sample_border(mi, vs, position_scene):
    """sample_border with a tent filter (border 1): the lane grid is (w+2)x(h+2) from (-1, -1); the
    image must equal the splat of the expected samples of all those pixels."""
    w, h, spp = 10, 8, 4
    scene = vs.load_dict(position_scene(mi, w, h, spp, border=True, rfilter="tent", seed=1))
    sampler = scene.sensors()[0].sampler()
    g = sampler.film_grid
    assert (g.width, g.height, g.origin_x, g.origin_y) == (w + 2, h + 2, -1, -1)
    img = _np(mi.render(scene))
    # splat: sample at film position q gets tent weight (1-|dx|)(1-|dy|) at pixel centres within 1
    ay, ax = np.mgrid[-1:h + 1, -1:w + 1]
    ox_all, oy_all = (v.ravel() for v in sampler.values_2d(ax.ravel()[:, None], ay.ravel()[:, None],
                                                            np.arange(spp)[None, :]))
    qx, qy = (np.repeat(ax.ravel(), spp) + ox_all), (np.repeat(ay.ravel(), spp) + oy_all)
    # world position is affine in q: fit a, b on the interior using the splatted film coordinate
    num_x, num_y, den = np.zeros((h, w)), np.zeros((h, w)), np.zeros((h, w))
    for py in range(h):
        for px in range(w):
            wx = np.clip(1 - np.abs(qx - (px + 0.5)), 0, None)
            wy = np.clip(1 - np.abs(qy - (py + 0.5)), 0, None)
            wgt = wx * wy
            num_x[py, px], num_y[py, px], den[py, px] = (wgt * qx).sum(), (wgt * qy).sum(), wgt.sum()
    fx, fy = num_x / den, num_y / den  # expected mean film coordinate per pixel
    for world, film in ((img[..., 0].ravel(), fx.ravel()), (img[..., 1].ravel(), fy.ravel())):
        A = np.stack([film, np.ones_like(film)], 1)
        coef, *_ = np.linalg.lstsq(A, world, rcond=None)
        # Mitsuba evaluates the filter from a 32-entry table: allow 2 % of a pixel
        assert np.abs(world - A @ coef).max() < 0.02 * abs(coef[0])


# ---- unbiasedness ---------------------------------------------------------------------------------

def _cbox(mi, vs, sampler, size, spp, **extra):
    """The Cornell box opened at the top and lit by a constant sky: paths bounce several times and
    every path's contribution is bounded (no fireflies), so variance estimates are reliable; a box
    filter keeps the pixels' errors independent of their neighbours'."""
    d = mi.cornell_box()
    del d["light"], d["ceiling"]
    d["sky"] = {"type": "constant"}
    d["integrator"] = {"type": "path", "max_depth": 6}
    d["sensor"]["film"].update(width=size, height=size, rfilter={"type": "box"})
    d["sensor"]["sampler"] = {"type": sampler, "sample_count": spp, **extra}
    return vs.load_dict(d)


@pytest.fixture(scope="module")
def cbox_reference(mi, vs):
    """Independent-sampler reference of the 12x12 box: per-pixel mean and variance of the mean of 16
    renders of 256 spp, and the same for the image mean.  Seeds are 100003 apart: Mitsuba's
    ``independent`` streams of nearby render seeds overlap."""
    scene = _cbox(mi, vs, "independent", 12, 256)
    imgs = np.stack([_np(mi.render(scene, seed=100003 * (s + 1))) for s in range(16)])
    means = imgs.mean(axis=(1, 2, 3))
    return imgs.mean(0), imgs.var(0, ddof=1) / 16, means.mean(), means.var(ddof=1) / 16


def _bias_stats(mi, imgs, reference):
    ref, var_ref, gref, gvar_ref = reference
    n = len(imgs)
    mean, var = imgs.mean(0), imgs.var(0, ddof=1)
    ok = (var > 0) & (var_ref > 0)
    z = (mean - ref)[ok] / np.sqrt(var[ok] / n + var_ref[ok])
    g = imgs.mean(axis=(1, 2, 3))
    t = (g.mean() - gref) / np.sqrt(g.var(ddof=1) / n + gvar_ref)
    return t, (z ** 2).mean(), z.size


@pytest.mark.parametrize("name,extra", [("vcsampler", {"mask_size": 64}),
                                        ("vcsampler", {"mask_size": 64, "shading_set": "lattice"}),
                                        ("vcsampler", {"mask_size": 64, "rotations": "mask"}),
                                        ("vcsampler", {"mask_size": 64, "pattern": "net"}),
                                        ("bestcandidate", {}), ("zsobol", {})])
def test_unbiased_against_independent(mi, vs, cbox_reference, name, extra):
    """40 renders (seeds 0..39, 4 spp) against the independent reference.

    * image mean: t = (mean of the 40 image means - reference) / its standard error (the 40 image
      means are independent: one seed each); unbiased -> |t| < 4 (measured |t| < 1).  The standard
      error is ~0.3 % of the mean, so a bias of 1.5 % fails.
    * per pixel and channel: z = (mean - ref) / sqrt(var / 40 + var_ref); mean(z^2) is ~1.05 for an
      unbiased sampler (t with 39 degrees of freedom; measured 1.0-1.3); the bound 1.8 catches a bias
      confined to some pixels.
    A negative control (all dimensions drawing the same value) must fail the same check.
    """
    scene = _cbox(mi, vs, name, 12, 4, **extra)
    imgs = np.stack([_np(mi.render(scene, seed=s)) for s in range(40)])
    t, z2, count = _bias_stats(mi, imgs, cbox_reference)
    assert count > 300
    assert abs(t) < 4, t
    assert z2 < 1.8, z2
    if name == "vcsampler" and extra.get("pattern") is None and extra.get("rotations") is None:
        assert scene.sensors()[0].sampler().optimized_masks() is not None
        # the box has one untextured area light: the shading dimensions move the reversed lattice
        assert scene.sensors()[0].sampler().uses_reversed() == (extra.get("shading_set") != "lattice")
        sampler = scene.sensors()[0].sampler()
        sampler._next_dim = lambda: mi.UInt32(0)  # a dimension bug: every call reuses dimension 0
        bad = np.stack([_np(mi.render(scene, seed=s)) for s in range(40)])
        t_bad, z2_bad, _ = _bias_stats(mi, bad, cbox_reference)
        assert abs(t_bad) > 4 or z2_bad > 1.8, (t_bad, z2_bad)


# ---- screen-space blue noise ----------------------------------------------------------------------

def _low_fraction(e):
    n = e.shape[0]
    p = np.abs(np.fft.fft2(e - e.mean())) ** 2
    k = np.fft.fftfreq(n) * n
    r = np.hypot(k[:, None], k[None, :])
    p[0, 0] = 0
    return p[(r > 0) & (r <= n / 8)].sum() / p.sum()


@pytest.mark.parametrize("name,pattern,spp,bound", [("vcsampler", "lattice", 1, 0.015), ("zsobol", None, 1, 0.015),
                                                    ("vcsampler", "lattice", 4, 0.015),
                                                    ("vcsampler", "lattice", 16, 0.015),
                                                    ("vcsampler", "net", 4, 0.035), ("zsobol", None, 16, 0.015)])
def test_blue_noise_error(mi, name, pattern, spp, bound):
    """64x64 pixels: the pixel-mean error image of a smooth integrand over dimensions 0..3 has a
    fraction of its power at |k| <= N/8 far below white noise's (~pi/64 = 0.049; measured 0.003-0.010
    for these cases).  The bound 0.015 is under a third of white noise; the independent sampler is
    checked to be near 0.049.  'net' digitally shifts each pixel's net by its own hash, so
    the net's own (white) integration error adds to the blue part: measured 0.021 at 4 spp (bound
    0.035, still well below white noise) and 0.040 at 16 spp (not asserted)."""
    n = 64

    def error_image(s):
        p0, a1 = s.next_2d(), _np(s.next_1d())   # the calls in this order: dimensions 0-1, 2, 3-4, 5
        p2, a3 = s.next_2d(), _np(s.next_1d())
        x, y, u, v = _np(p0.x), _np(p0.y), _np(p2.x), _np(p2.y)
        f = (np.exp(-((x - .5) ** 2 + (y - .5) ** 2) / 0.1) + a1 ** 2
             + np.exp(-((u - .3) ** 2 + (v - .6) ** 2) / 0.2) + np.sin(3 * a3))
        return f.reshape(n, n, spp).mean(2)

    s = _sampler(mi, name, spp, n, n, mask_size=128, **({"pattern": pattern} if pattern else {}))
    ind = mi.load_dict({"type": "independent", "sample_count": spp})
    for seed in (0, 1):
        s.seed(seed, n * n * spp)
        assert _low_fraction(error_image(s)) < bound
        ind.seed(seed, n * n * spp)
        assert 0.03 < _low_fraction(error_image(ind)) < 0.07


# ---- bad input ------------------------------------------------------------------------------------

def test_bad_input(mi, vs, tmp_path):
    with pytest.raises(Exception, match="pattern"):
        _sampler(mi, "vcsampler", 4, pattern="halton")
    for retired in ("sobol", "mask", "bestcandidate"):
        with pytest.raises(Exception, match="retired"):
            _sampler(mi, "vcsampler", 4, pattern=retired)
    with pytest.raises(Exception, match="power-of-two"):
        _sampler(mi, "vcsampler", 3, pattern="net")
    with pytest.raises(Exception, match="unreferenced property"):  # a typo is not silently ignored
        _sampler(mi, "vcsampler", 4, mask_sise=64)
    with pytest.raises(Exception, match="vcsampler: property 'sample_count' must be an integer in"):
        _sampler(mi, "vcsampler", 0)
    with pytest.raises(Exception, match="vcsampler: property 'mask_seed' must be an integer >= 0"):
        _sampler(mi, "vcsampler", 4, mask_seed=-2)
    with pytest.raises(Exception, match="vcsampler: property 'sigma' must be a finite number > 0"):
        _sampler(mi, "vcsampler", 4, sigma=0.0)
    with pytest.raises(Exception, match="film_offset_x / film_offset_y need film_width and film_height"):
        mi.load_dict({"type": "vcsampler", "film_offset_x": 2})
    with pytest.raises(Exception, match="sample_count"):
        _sampler(mi, "bestcandidate", 0)
    with pytest.raises(Exception, match="does not exist"):
        _sampler(mi, "vcsampler", 4, mask=str(tmp_path / "missing.npy"))
    bad = tmp_path / "corrupt.npy"
    np.save(bad, np.zeros((8, 8), np.uint32))  # not a permutation
    with pytest.raises(Exception, match="corrupt"):
        _sampler(mi, "vcsampler", 4, mask=str(bad))
    (tmp_path / "junk.npy").write_bytes(b"not numpy")
    with pytest.raises(Exception, match="not a readable"):
        _sampler(mi, "vcsampler", 4, mask=str(tmp_path / "junk.npy"))
    with pytest.raises(Exception, match="mask_size"):
        _sampler(mi, "vcsampler", 4, mask_size=1)
    s = mi.load_dict({"type": "vcsampler", "sample_count": 4, "mask_size": 64})
    with pytest.raises(Exception, match="does not know the film"):
        s.seed(0, 64)
    with pytest.raises(Exception, match="seed"):
        s.next_1d()
    s = _sampler(mi, "vcsampler", 4, 5, 5, mask_size=64)
    with pytest.raises(Exception, match="binding is wrong"):
        s.seed(0, 64)  # 64 lanes are no whole number of samples per pixel of a 5x5 film
    with pytest.raises(ValueError, match="sample_count"):
        s.set_sample_count(0)


def test_hero_wavelengths_fill_the_strata(mi):
    """wavelength_samples = W: the n W hero wavelengths {x + i/W} of a pixel's n samples of a 1D dimension
    fill the n W strata of width 1/(n W) once each (W = 2, 3, 4, every count); W = 1 (the RGB default)
    keeps the plain stratified set, whose four hero wavelengths repeat in every sample at 4 spp."""
    def pixels(spp, **opts):
        s = _sampler(mi, "vcsampler", spp, 2, 1, **opts)
        s.seed(5, 2 * spp)
        return [_np(s.next_1d()).reshape(2, spp) for _ in range(3)]  # lanes are pixel-major

    for w in (2, 3, 4):
        for spp in (1, 2, 3, 4, 6, 8, 12, 16, 24):
            for dim in pixels(spp, wavelength_samples=w):
                for v in dim:
                    heroes = np.mod(v[:, None] + np.arange(w)[None, :] / w, 1.0).ravel()
                    assert len(np.unique(np.floor(heroes * spp * w))) == spp * w, (w, spp)
    assert all(np.array_equal(a, b) for a, b in zip(pixels(4), pixels(4, wavelength_samples=1)))
    assert _sampler(mi, "vcsampler", 4).wavelength_samples == 1  # an RGB variant
    plain = pixels(4)[0][0]
    assert np.ptp(np.mod(plain, 0.25)) < 1e-6  # (k + u)/4: the same offset mod 1/4 in every sample
    for w in (2, 4):  # odd counts: the plain set already fills the strata (gcd(n, W) = 1)
        assert all(np.array_equal(a, b) for a, b in zip(pixels(3), pixels(3, wavelength_samples=w)))
    with pytest.raises(Exception, match="wavelength_samples"):
        _sampler(mi, "vcsampler", 4, wavelength_samples=0)


def test_hero_wavelength_offsets_keep_samples_uniform(mi):
    """With wavelength_samples = 4, one fixed lane (pixel 1, sample 3 of 8) of a 1D dimension over 256
    seeds is uniform on [0, 1) (Kolmogorov-Smirnov, 1e-3 level): the block offset keeps each sample
    uniform in its stratum and the stratum uniform."""
    from scipy import stats
    vals = []
    s = _sampler(mi, "vcsampler", 8, 3, 1, wavelength_samples=4)
    for seed in range(256):
        s.seed(seed, 24)
        s.next_2d()
        vals.append(_np(s.next_1d())[8 + 3])
    assert stats.kstest(vals, "uniform").pvalue > 1e-3


@pytest.mark.parametrize("opts", [{}, {"rotations": "mask"}, {"pattern": "net"}, {"shading_set": "reversed"}])
def test_computed_lattices_give_the_gathered_values(mi, vs, opts, monkeypatch):
    """Lattice base points computed in the kernel (the default) and gathered from their tables: the same
    bits in 1D and 2D dimensions, the film's own base set (a net at 4 and 16 spp, a Latin set at 6) and the
    reversed lattice of 4 spp (``brev32(k)`` for ``rev(k) / n``) included."""
    from vcsampler.samplers import vcsampler as plugin
    for spp in (1, 4, 6, 12, 16, 100):
        if opts.get("pattern") == "net" and spp & (spp - 1):
            continue
        values = []
        for computed in (True, False):
            monkeypatch.setattr(plugin, "COMPUTE_LATTICES", computed)
            s = _sampler(mi, "vcsampler", spp, 8, 4, **opts)
            s.seed(3, 8 * 4 * spp)
            v = []
            for _ in range(5):
                p = s.next_2d()
                v += [np.array(p.x), np.array(p.y), np.array(s.next_1d())]
            values.append(np.stack(v))
        assert np.array_equal(*values), spp


def test_rotations_optimized_fallback_and_file(mi, vs, tmp_path):
    """The default reads the shipped optimised masks at a covered count, the rank-mask scheme at one the
    set lacks (then its values equal rotations=mask's); a file from `vcsampler optimize` is read."""
    from vcsampler.optimize import TrainingConfig, optimize_rotations
    x, y = np.meshgrid(np.arange(8), np.arange(8))
    for spp, covered in ((16, True), (100, False)):
        opt = _sampler(mi, "vcsampler", spp, 8, 8)
        old = _sampler(mi, "vcsampler", spp, 8, 8, rotations="mask")
        assert (opt.optimized_masks() is not None) == covered and old.optimized_masks() is None
        same = all(np.array_equal(a, b) for a, b in zip(opt.values_2d(x, y, 3, 2), old.values_2d(x, y, 3, 2)))
        assert same != covered
    path = optimize_rotations([2], TrainingConfig(side=16, masks=2, iterations=1000, edges=4, bumps=2,
                                                  axis_steps=2)).save(tmp_path / "r.npz")
    s = _sampler(mi, "vcsampler", 2, 4, 4, rotation_masks=str(path))
    assert s.optimized_masks().side == 16
    assert "optimized 2x16^2" in str(s)
    # optimized_dimensions=2: dimensions 0 and 1 as by default, dimension 2 as the rank-mask scheme
    opt = _sampler(mi, "vcsampler", 16, 8, 8)
    old = _sampler(mi, "vcsampler", 16, 8, 8, rotations="mask")
    cut = _sampler(mi, "vcsampler", 16, 8, 8, optimized_dimensions=2)
    for d, like in ((0, opt), (1, opt), (2, old), (5, old)):
        assert all(np.array_equal(a, b) for a, b in zip(cut.values_2d(x, y, 3, d), like.values_2d(x, y, 3, d)))
    with pytest.raises(Exception, match="optimized_dimensions"):
        _sampler(mi, "vcsampler", 4, optimized_dimensions=-1)
    with pytest.raises(Exception, match="rotations"):
        _sampler(mi, "vcsampler", 4, rotations="sobol")
    with pytest.raises(Exception, match="does not exist"):
        _sampler(mi, "vcsampler", 4, rotation_masks=str(tmp_path / "missing.npz"))


def test_mask_file_and_set_sample_count(mi, vs, tmp_path):
    """A mask file from save_mask is used as is; set_sample_count (mi.render(spp=...)) rebuilds tables."""
    import drjit as dr

    from vcsampler.masks import cached_mask, save_mask
    path = save_mask(cached_mask(64), tmp_path / "m.npy")
    s = _sampler(mi, "vcsampler", 4, 2, 2, mask=str(path))
    assert s.mask.shape == (64, 64) and np.array_equal(s.mask.ranks, cached_mask(64).ranks)
    t = _sampler(mi, "vcsampler", 4, 2, 2, mask_size=64)
    s.seed(0, 16)
    t.seed(0, 16)
    assert dr.all(s.next_2d().x == t.next_2d().x)
    s.set_sample_count(9)
    s.seed(0, 36)
    v = _np(s.next_1d()).reshape(4, 9)
    assert all(len(np.unique(np.floor(r * 9))) >= 8 for r in v)


def test_refused_sample_count_leaves_the_sampler_as_it_was(mi):
    """A count the pattern refuses (a net needs a power of two) raises and changes nothing: the sampler
    keeps its count and draws what it drew before."""
    import drjit as dr
    s = _sampler(mi, "vcsampler", 4, 2, 2, pattern="net", mask_size=64)
    s.seed(0, 16)
    before = _np(s.next_2d().x)
    with pytest.raises(ValueError, match="power-of-two"):
        s.set_sample_count(3)
    assert s.sample_count() == 4
    s.seed(0, 16)
    assert dr.all(mi.Float(before) == s.next_2d().x)


def test_render_command(mi, tmp_path, capsys):
    from vcsampler.cli import main
    scene = tmp_path / "s.xml"
    scene.write_text("""<scene version="3.0.0"><integrator type="path"/>
      <sensor type="perspective">
        <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="12"/></film>
        <sampler type="independent"><integer name="sample_count" value="2"/></sampler>
      </sensor><shape type="sphere"/><emitter type="constant"/></scene>""")
    out = tmp_path / "o.exr"
    assert main(["render", str(scene), "--sampler", "vcsampler", "--spp", "4", "-o", str(out)]) == 0
    assert out.exists() and "sampler vcsampler, 4 spp" in capsys.readouterr().out
    img = np.array(mi.Bitmap(str(out)))
    assert img.shape[:2] == (12, 16) and np.isfinite(img).all()
    assert main(["render", str(scene), "--sampler", "nosuchsampler"]) == 2
    assert "nosuchsampler" in capsys.readouterr().err
    assert main(["render", str(tmp_path / "missing.xml")]) == 2


@pytest.mark.parametrize("integrator", ["path", "direct", "volpath", "prb", "aov"])
def test_integrators(mi, vs, integrator):
    """vcsampler renders with Mitsuba's integrators (prb: the Python ADIntegrator, which clones the
    sampler); the aov depth image (smooth, bounded) matches the independent sampler's within 2 %."""
    d = mi.cornell_box()
    d["integrator"] = {"type": integrator} if integrator != "aov" else {"type": "aov", "aovs": "dd.y:depth"}
    d["sensor"]["film"].update(width=8, height=8)
    d["sensor"]["sampler"] = {"type": "vcsampler", "sample_count": 8, "mask_size": 64}
    img = _np(mi.render(vs.load_dict(d), seed=1))
    assert img.shape[:2] == (8, 8) and np.isfinite(img).all() and img.mean() > 0
    if integrator == "aov":
        d["sensor"]["sampler"] = {"type": "independent", "sample_count": 256}
        ref = _np(mi.render(mi.load_dict(d), seed=1))
        assert abs(img.mean() / ref.mean() - 1) < 0.02


def test_particle_tracer_binds_to_the_whole_film(mi, vs):
    """Mitsuba's particle tracer (``ptracer``) seeds the sampler with ``film.size() * spp`` lanes whatever the
    crop and border: the sampler numbers them over the whole film (``particle_grid``), so cropped films and
    films with ``sample_border`` render (they were refused: the lanes did not match the crop).  Its lanes
    are light paths, not pixels; the image mean over 24 seeds agrees with independent's over 24 (t < 4:
    the two means' standard error is ~1 % here, measured |t| < 1.5), and the vcsampler images differ
    between seeds."""
    def scene(sampler, **film):
        d = mi.cornell_box()
        d["integrator"] = {"type": "ptracer", "max_depth": 4}
        d["sensor"]["film"].update(width=32, height=32, **film)
        d["sensor"]["sampler"] = {"type": sampler, "sample_count": 4}
        return vs.load_dict(d, parallel=False)

    for film in ({"crop_offset_x": 8, "crop_offset_y": 4, "crop_width": 16, "crop_height": 16},
                 {"sample_border": True}):
        ours, ref = scene("vcsampler", **film), scene("independent", **film)
        assert ours.sensors()[0].sampler().film_grid == vs.binding.FilmGrid(32, 32, 0, 0)
        a = np.array([_np(mi.render(ours, seed=s)).mean() for s in range(24)])
        b = np.array([_np(mi.render(ref, seed=s)).mean() for s in range(24)])
        t = (a.mean() - b.mean()) / np.sqrt(a.var(ddof=1) / 24 + b.var(ddof=1) / 24)
        assert abs(t) < 4, (film, t)
        assert len(np.unique(a)) == 24
    # rendered with a per-pixel integrator (the harness's AOVs for the denoiser), the sampler is bound to
    # the film's pixels for that render, and to the whole film again afterwards
    ours = scene("vcsampler", crop_offset_x=8, crop_offset_y=4, crop_width=16, crop_height=8)
    aov = mi.load_dict({"type": "aov", "aovs": "dd:depth"})
    sampler = ours.sensors()[0].sampler()
    with vs.bound_for(ours, aov):
        assert sampler.film_grid == vs.binding.FilmGrid(16, 8, 8, 4)
        assert _np(mi.render(ours, integrator=aov, spp=4)).shape[:2] == (8, 16)
    assert sampler.film_grid == vs.binding.FilmGrid(32, 32, 0, 0)


@pytest.mark.parametrize("name", SAMPLERS)
def test_clone_replays_through_a_symbolic_loop(mi, vs, jit_variant, name):
    """What prb's adjoint pass relies on (``ADIntegrator.render_backward``: the primal pass on
    ``sampler.clone()``, then the adjoint pass on ``sampler``): a path traced with the clone inside
    Mitsuba's symbolic loop leaves the original where it was, so the original traces the same path.
    (Sharing the Dr.Jit array objects, the loop wrote its state into the original's counters.)"""
    import drjit as dr
    d = mi.cornell_box()
    d["integrator"] = {"type": "prb", "max_depth": 3}
    d["sensor"]["film"].update(width=8, height=8)
    d["sensor"]["sampler"] = {"type": name, "sample_count": 4}
    scene = vs.load_dict(d)
    integrator, sensor = scene.integrator(), scene.sensors()[0]
    with dr.suspend_grad():
        sampler, _ = integrator.prepare(sensor, 5, 4, [])
        ray, _, _ = integrator.sample_rays(scene, sensor, sampler)
        kw = dict(mode=dr.ADMode.Primal, scene=scene, ray=ray, depth=mi.UInt32(0), δL=None, δaovs=None,
                  state_in=None, active=mi.Bool(True))
        first = integrator.sample(sampler=sampler.clone(), **kw)[0]
        second = integrator.sample(sampler=sampler, **kw)[0]
        dr.eval(first, second)
    assert np.array_equal(_np(first), _np(second)) and _np(first).max() > 0


def test_clone_is_independent_of_set_sample_count(mi):
    import drjit as dr
    s = _sampler(mi, "vcsampler", 4, 2, 2, mask_size=64)
    s.seed(0, 16)
    c = s.clone()
    c.set_sample_count(16)
    assert s.sample_count() == 4 and c.sample_count() == 16
    s.seed(0, 16)
    t = _sampler(mi, "vcsampler", 4, 2, 2, mask_size=64)
    t.seed(0, 16)
    assert dr.all(s.next_2d().x == t.next_2d().x)


def test_swap_sampler_serves_each_request_from_the_chosen_sampler(mi, eval_script):
    """eval/swap_dimensions.py's diagnostic sampler, bit for bit: nothing swapped draws vcsampler's
    values, every request swapped zsobol's, one request swapped changes that request only."""
    mod = eval_script("swap_dimensions")
    assert mod.parse_set("0,3-5") == (0, 3, 4, 5)
    with pytest.raises(ValueError, match="--swap"):
        mod.parse_set("1-")
    kinds = (2, 1, 2, 2, 1)  # requests 0..4

    def draws(name):
        s = _sampler(mi, name, 4, 4, 4)
        s.seed(7, 64)
        return [[_np(s.next_1d())] if k == 1 else [_np(c) for c in (lambda p: (p.x, p.y))(s.next_2d())]
                for k in kinds]

    ours, theirs = draws("vcsampler"), draws("zsobol")
    assert not np.array_equal(ours[2][0], theirs[2][0])
    same = lambda a, b: all(np.array_equal(x, y) for x, y in zip(a, b))  # noqa: E731
    assert all(same(a, b) for a, b in zip(draws(mod.register(())), ours))
    assert all(same(a, b) for a, b in zip(draws(mod.register(tuple(range(8)))), theirs))
    assert not same(draws(mod.register(tuple(range(8)), 100))[0], theirs[0])
    one = draws(mod.register((2,)))
    assert all(same(one[r], theirs[r] if r == 2 else ours[r]) for r in range(len(kinds)))


def test_mirror_sampler_mirrors_the_chosen_requests_only(mi, jit_variant, eval_script):
    """eval/lattice_orientation.py: ``all`` returns ``1 - x`` (to the 2^-24 of the fixed-point rounding) of
    vcsampler's film value and the same ``y`` and later requests; ``hash`` mirrors about half of the
    lanes; the 8-point lattice's edge error peaks at the normal of its dual vector (2, 2), 45 degrees,
    and its mirror image's at 135 (a factor 2.3 at 24 edges, asserted at 1.5)."""
    mod = eval_script("lattice_orientation")
    kinds = (2, 1, 2)

    def draws(name):
        s = _sampler(mi, name, 8, 4, 4)
        s.seed(3, 128)
        return [[_np(s.next_1d())] if k == 1 else [_np(c) for c in (lambda p: (p.x, p.y))(s.next_2d())]
                for k in kinds]

    ours, mirrored, half = draws("vcsampler"), draws(mod.register("all", (0,))), draws(mod.register("hash", (0,)))
    assert np.abs((1.0 - ours[0][0]) % 1.0 - mirrored[0][0]).max() <= 2.0 ** -23
    assert np.array_equal(ours[0][1], mirrored[0][1])
    assert all(np.array_equal(a, b) for r in (1, 2) for a, b in zip(ours[r], mirrored[r]))
    flipped = np.abs(half[0][0] - ours[0][0]) > 2.0 ** -20
    assert 0.3 < flipped.mean() < 0.7 and np.array_equal(half[2][0], ours[2][0])
    with pytest.raises(ValueError, match="mode must be one of"):
        mod.mirror_class("some", (0,))
    t = mod.edge_error_by_angle(8, angles=(45, 135), edges=24, values=2048)
    lattice = next(v for k, v in t.items() if k.startswith("shipped"))
    assert lattice[0] > 1.5 * lattice[1] and t["mirrored"][1] > 1.5 * t["mirrored"][0]


def test_ramp_sampler_shifts_the_values_by_the_ramp(mi, jit_variant, eval_script):
    """eval/detile.py: at 1 spp a 2D value is the rotation itself, and the ramped sampler's differs from
    vcsampler's by ``k (x, y) / 128`` (mod 1) at pixel ``(x, y)`` of a film with origin 0; slopes outside
    [1, 128) are refused."""
    mod = eval_script("detile")
    w, h = 8, 4

    def film(name):
        s = _sampler(mi, name, 1, w, h)
        s.seed(5, w * h)
        p = s.next_2d()
        return _np(p.x), _np(p.y)

    (x0, y0), (x3, y3) = film("vcsampler"), film(mod.register(3))
    px, py = np.arange(w * h) % w, np.arange(w * h) // w
    for a, b, c in ((x3, x0, px), (y3, y0, py)):
        d = (a - b - 3 * c / 128) % 1.0
        assert np.minimum(d, 1 - d).max() < 1e-6
    with pytest.raises(ValueError, match="k must be an integer"):
        mod.ramp_class(128)


def test_jittered_strata_keep_the_strata_and_the_hero_blocks(mi, jit_variant, eval_script):
    """eval/jittered_strata.py: the jittered 1D strata put a pixel's n samples in its n strata once each, at
    offsets that differ between strata (the default's are one offset); with wavelength_samples = 2 or 4 the
    n W hero wavelengths still fill their strata (the shared block); one fixed lane over 256 seeds is
    uniform (Kolmogorov-Smirnov, 1e-3 level).  At the sampler level the rotated grid is exact on the waves
    of frequency <= 8 at 16 spp and the jittered strata are not, and on ramps at 4 spp the jittered strata
    are better (2.3x at 24 integrands; asserted at 1.5x with 6)."""
    from scipy import stats
    mod = eval_script("jittered_strata")
    name = mod.register()

    def pixels(spp, w=1, seed=5, width=4):
        s = mi.load_dict({"type": name, "sample_count": spp, "film_width": width, "film_height": 1,
                          "wavelength_samples": w})
        s.seed(seed, width * spp)
        return [_np(s.next_1d()).reshape(width, spp) for _ in range(3)]  # lanes are pixel-major

    for spp in (2, 4, 8):
        for dim in pixels(spp):
            for v in dim:
                assert sorted(np.floor(v * spp).astype(int)) == list(range(spp))
                assert np.ptp(np.mod(v * spp, 1.0)) > 1e-3  # the strata's own offsets
        for w in (2, 4):
            for dim in pixels(spp, w):
                for v in dim:
                    heroes = np.mod(v[:, None] + np.arange(w)[None, :] / w, 1.0).ravel()
                    assert len(np.unique(np.floor(heroes * spp * w))) == spp * w, (w, spp)
    lane = [pixels(8, seed=seed, width=3)[1][1, 3] for seed in range(256)]
    assert stats.kstest(lane, "uniform").pvalue > 1e-3
    t = mod.sampler_level(counts=(4, 16), integrands=6, shifts=2)
    assert np.isinf(t[16, "waves"]["rotated"][0]) and np.isfinite(t[16, "waves"]["jittered"][0])
    assert t[4, "ramps"]["jittered"][0] > 1.5 * t[4, "ramps"]["rotated"][0]


def test_pairing_masks_keep_the_lattice_and_uniformity(mi, jit_variant, eval_script):
    """eval/pairing_masks.py: the state mask is a permutation of its states; the diagnostic sampler changes
    dimension 1 only, whose points are still one lattice per pixel (one point in each x and y stratum of
    1/8 at 8 spp), and one fixed lane over 256 seeds is uniform in both coordinates (Kolmogorov-Smirnov,
    1e-3 level).  At the sampler level the arranged pairing beats the hashed one on products with the
    identity pairing (1.21x at the script's defaults; 1.06x with the small settings here, asserted 1.02x)."""
    from scipy import stats
    mod = eval_script("pairing_masks")
    n = 8
    mask, pi0, grid = mod.film_state_mask(n, products=16, iterations=20_000)
    assert np.array_equal(np.sort(mask.ravel()), np.arange(mask.size)) and sorted(pi0) == list(range(n))
    mod.STATE_MASKS[n] = (mask, pi0, grid)
    name = mod.register()

    def dims(entry, seed, width=4):
        s = mi.load_dict({"type": entry, "sample_count": n, "film_width": width, "film_height": 1})
        s.seed(seed, width * n)
        return [np.stack([_np(p.x), _np(p.y)], -1).reshape(width, n, 2) for p in (s.next_2d() for _ in range(3))]

    new, ref = dims(name, 3), dims("vcsampler", 3)
    assert np.array_equal(new[0], ref[0]) and np.array_equal(new[2], ref[2]) and not np.array_equal(new[1], ref[1])
    for px in new[1]:
        for c in (0, 1):
            assert sorted(np.floor(px[:, c] * n).astype(int)) == list(range(n))
    lane = np.array([dims(name, seed, 2)[1][1, 5] for seed in range(256)])
    assert min(stats.kstest(lane[:, c], "uniform").pvalue for c in (0, 1)) > 1e-3
    r = mod.run(n, "identity", 64, 32, 100_000, 1)
    assert r["delta hashed"][1] > 1.02 * r["arranged"][1]


def test_sampler_level_coupled_edges(eval_script):
    """eval/sampler_level.py's ``coupled 2-3`` family: its integrals (the edge's area averaged over the
    film offset) agree with a Monte Carlo estimate over the 4D cube (400 000 uniform points: standard
    error <= 0.0008, asserted at 0.004); without coupling its errors are the plain edges' on pair 2-3."""
    from vcsampler.optimize import integrands
    mod = eval_script("sampler_level")
    edges = integrands.edges(16, np.random.default_rng(3))
    coupled = mod.Coupled(edges, np.random.default_rng(4), mod.COUPLING)
    pts = np.random.default_rng(0).random((1, 400_000, 4))
    assert np.abs(coupled.errors(pts)).max() < 0.004
    plain = mod.Coupled(edges, np.random.default_rng(4), 0.0)
    sets = np.random.default_rng(1).random((8, 4, 4))
    want = integrands.error_table(sets[..., 2:4], edges).T
    assert np.allclose(plain.errors(sets), want, atol=1e-6)


def test_film_set_branch_only_where_dimension_0_can_occur(mi, vs):
    """The film's own base set is traced only for the first request since seed / advance; a path-traced
    render at a count whose film set differs from the shading set (4 spp: a net against the lattice,
    requests inside Mitsuba's symbolic loop) equals the render that traces it for every request."""
    import drjit as dr
    jit = bool(dr.is_jit_v(mi.Float))
    s = _sampler(mi, "vcsampler", 4, 4, 4)
    s.seed(1, 64)
    assert s._may_be_first()
    s.next_2d()
    assert s._may_be_first() == (not jit)
    s.advance()
    assert s._may_be_first()
    if not jit:
        pytest.skip("scalar variants compute every lane's value in numpy (no branch to skip)")

    def render(always):
        d = mi.cornell_box()
        d["integrator"] = {"type": "path", "max_depth": 4}
        d["sensor"]["film"].update(width=24, height=24)
        d["sensor"]["sampler"] = {"type": "vcsampler", "sample_count": 4}
        sc = vs.load_dict(d, parallel=False)
        if always:
            sc.sensors()[0].sampler()._may_be_first = lambda: True
        return np.array(mi.render(sc, seed=2))
    assert vs.load_dict({"type": "vcsampler", "sample_count": 4}).optimized_masks().film.box is not None
    np.testing.assert_allclose(render(False), render(True), rtol=1e-5, atol=1e-7)
