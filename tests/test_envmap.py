"""Lat-long environment maps: convention vs Mitsuba's envmap emitter, solid angles, files, sky."""
import numpy as np
import pytest

from vcsampler.envlight import envmap as E

# ---------------------------------------------------------------- geometry

@pytest.mark.parametrize("h,w", [(3, 2), (9, 16), (64, 128), (33, 70)])
def test_solid_angles_partition_the_sphere(h, w):
    om = E.texel_solid_angles(h, w)
    assert om.shape == (h, w)
    assert np.all(om > 0)
    assert om.sum() == pytest.approx(4 * np.pi, rel=1e-12)


def test_solid_angles_are_sin_theta_jacobian_inside():
    h, w = 65, 128
    theta, _ = E.texel_angles(h, w)
    om = E.row_solid_angles(h, w)
    d = np.pi / (h - 1)
    # interior rows: 2 sin(theta)(1 - cos D)/D * dphi = sin(theta) D dphi (1 + O(D^2))
    np.testing.assert_allclose(om[1:-1], np.sin(theta[1:-1]) * d * 2 * np.pi / w, rtol=d * d)


def test_direction_roundtrip_and_convention():
    h, w = 9, 16
    d = E.texel_directions(h, w)
    np.testing.assert_allclose(np.linalg.norm(d, axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(d[0, :, 1], 1.0)        # row 0 = north pole +y
    np.testing.assert_allclose(d[-1, :, 1], -1.0)
    x, y = E.direction_to_texel(d[1:-1], h, w)           # the poles have no azimuth
    np.testing.assert_allclose(y, np.arange(1, h - 1)[:, None] + 0 * x, atol=1e-9)
    np.testing.assert_allclose(x, np.arange(w)[None, :] + 0 * y, atol=1e-9)
    # phi = 0 looks down -z, phi = 90 deg down +x
    np.testing.assert_allclose(E.angles_to_direction(np.pi / 2, 0.0), [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(E.angles_to_direction(np.pi / 2, np.pi / 2), [1, 0, 0], atol=1e-12)


def test_texel_centres_match_mitsuba_envmap(mi_variant):
    import drjit as dr
    import mitsuba as mi
    rng = np.random.default_rng(1)
    img = rng.random((9, 16, 3)).astype(np.float32) + 0.1
    em = mi.load_dict({"type": "envmap", "bitmap": mi.Bitmap(img)})
    d = E.texel_directions(9, 16)[1:-1].reshape(-1, 3)
    si = dr.zeros(mi.SurfaceInteraction3f, d.shape[0])
    si.wi = mi.Vector3f(-d.T.astype(np.float32))
    got = np.array(em.eval(si)).T.reshape(7, 16, 3)
    # the emitter interpolates bilinearly: at a texel centre it must return that texel (float32 rounding)
    np.testing.assert_allclose(got, img[1:-1], rtol=1e-4, atol=1e-5)


def test_total_power_is_the_emitters_integral(mi_variant):
    """sum L * Omega equals the integral of Mitsuba's (bilinear) envmap radiance over the sphere."""
    import drjit as dr
    import mitsuba as mi
    img = E.sky_envmap(32, 16, sun_radiance=0.0)
    n = 1 << 18
    rng = np.random.default_rng(2)
    z = rng.uniform(-1, 1, n)
    ph = rng.uniform(0, 2 * np.pi, n)
    r = np.sqrt(1 - z * z)
    d = np.stack([r * np.cos(ph), z, r * np.sin(ph)], axis=1)
    em = mi.load_dict({"type": "envmap", "bitmap": mi.Bitmap(img)})
    si = dr.zeros(mi.SurfaceInteraction3f, n)
    si.wi = mi.Vector3f(-d.T.astype(np.float32))
    vals = np.array(em.eval(si)).T.astype(np.float64) * 4 * np.pi
    mc, se = vals.mean(axis=0), vals.std(axis=0) / np.sqrt(n)
    # 5 standard errors of the uniform-sphere Monte Carlo estimate (a false alarm ~ 1e-6)
    assert np.all(np.abs(mc - E.total_power(img)) < 5 * se + 1e-6)


def test_directional_light_sign_matches_a_bright_texel(mi_variant):
    """A map with one bright texel lights a sphere like a directional light travelling along -d."""
    import mitsuba as mi
    h, w, y0, x0 = 17, 32, 5, 9
    one = np.zeros((h, w, 3), np.float32)
    one[y0, x0] = 100.0
    d = E.texel_directions(h, w)[y0, x0]
    irr = float(100.0 * E.texel_solid_angles(h, w)[y0, x0])

    def render(emitter, spp):
        scene = mi.load_dict({
            "type": "scene", "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
            "sensor": {"type": "perspective", "fov": 40,
                       "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0.01, 5], target=[0, 0, 0], up=[0, 1, 0]),
                       "film": {"type": "hdrfilm", "width": 12, "height": 12, "rfilter": {"type": "box"}},
                       "sampler": {"type": "independent"}},
            "ball": {"type": "sphere", "radius": 1.5, "bsdf": {"type": "diffuse"}}, "light": emitter})
        return np.array(mi.render(scene, spp=spp)).mean()

    env = render({"type": "envmap", "bitmap": mi.Bitmap(one)}, 256)
    right = render({"type": "directional", "direction": (-d).tolist(), "irradiance": {"type": "rgb", "value": irr}}, 16)
    wrong = render({"type": "directional", "direction": d.tolist(), "irradiance": {"type": "rgb", "value": irr}}, 16)
    # same mean brightness within 10 % (MC noise of the envmap render + the texel's tent width);
    # the opposite sign lights the other side of the sphere and is several times off
    assert right == pytest.approx(env, rel=0.1)
    assert abs(wrong - env) > 0.5 * env


def test_footprint_samples_are_unbiased_solid_angles():
    h, w = 9, 12
    rows = np.repeat(np.arange(h), 20000)
    cols = np.full(rows.size, 5)
    dirs, wt = E.sample_texel_footprint(rows, cols, h, w, np.random.default_rng(3))
    mean = wt.reshape(h, -1).mean(axis=1)
    se = wt.reshape(h, -1).std(axis=1) / np.sqrt(20000)
    assert np.all(np.abs(mean - E.row_solid_angles(h, w)) < 5 * se + 1e-12)
    x, y = E.direction_to_texel(dirs, h, w)
    assert np.all(np.abs(y - rows) <= 1 + 1e-9)             # within the tent: +-1 row
    dx = (x - cols + w / 2) % w - w / 2
    assert np.all(np.abs(dx) <= 1 + 1e-9)


# ---------------------------------------------------------------- importance

def test_importance_is_luminance_times_solid_angle():
    img = E.sky_envmap(32, 16)
    imp = E.importance(img)
    np.testing.assert_allclose(imp, E.luminance(img) * E.texel_solid_angles(16, 32))
    clamped = E.importance(img, clamp=1.0)
    assert np.all(clamped <= E.texel_solid_angles(16, 32) + 1e-15)
    blurred = E.importance(img, blur=2.0)
    assert blurred.max() < imp.max()                       # the sun is spread out
    for bad in (dict(blur=-1), dict(blur=np.nan), dict(clamp=0), dict(clamp="x")):
        with pytest.raises(ValueError):
            E.importance(img, **bad)


@pytest.mark.parametrize("bad,msg", [
    (np.ones((4, 4)), "shape"), (np.ones((4, 4, 4)), "shape"), (np.ones((2, 4, 3)), "at least"),
    (np.full((4, 4, 3), np.nan), "non-finite"), (-np.ones((4, 4, 3)), "negative"),
    (np.array([["a"]]), "numeric")])
def test_check_envmap_rejects(bad, msg):
    with pytest.raises(ValueError, match=msg):
        E.check_envmap(bad)


# ---------------------------------------------------------------- files

def test_exr_roundtrip(tmp_path):
    img = E.sky_envmap(40, 20, clouds=0.4, seed=2)
    p = E.write_envmap(tmp_path / "sky.exr", img)
    back = E.read_envmap(p)
    assert back.dtype == np.float32 and back.shape == (20, 40, 3)
    np.testing.assert_array_equal(back, img)
    assert [f.name for f in tmp_path.iterdir()] == ["sky.exr"]   # no temporary file left


@pytest.mark.parametrize("suffix", [".hdr", ".pfm"])
def test_hdr_and_pfm_roundtrip_and_agree_with_mitsuba(tmp_path, suffix):
    """Every format of Mitsuba's envmap emitter goes through the one image layer: PFM is exact, Radiance
    HDR (8-bit mantissas, shared exponent) within its 2**-8 relative quantum; Mitsuba reads what we wrote
    as the same image."""
    import mitsuba as mi
    img = E.sky_envmap(40, 20, clouds=0.4, seed=2)
    p = E.write_envmap(tmp_path / f"sky{suffix}", img)
    back = E.read_envmap(p)
    assert back.dtype == np.float32 and back.shape == (20, 40, 3)
    if suffix == ".pfm":
        np.testing.assert_array_equal(back, img)
    else:
        assert np.all(np.abs(back - img) <= img.max(axis=-1, keepdims=True) * 2.0 ** -7)
    theirs = np.array(mi.Bitmap(str(p)), dtype=np.float32).reshape(back.shape)
    np.testing.assert_array_equal(theirs, back)
    assert [f.name for f in tmp_path.iterdir()] == [p.name]   # no temporary file left
    (tmp_path / f"junk{suffix}").write_bytes(b"not an image")
    with pytest.raises(ValueError, match=f"not a readable \\{suffix} file"):
        E.read_envmap(tmp_path / f"junk{suffix}")


def test_envlights_cli_reads_every_format(tmp_path, capsys):
    from vcsampler.cli import main
    img = E.sky_envmap(64, 32, seed=1)
    counts = []
    for suffix in (".exr", ".pfm"):
        E.write_envmap(tmp_path / f"sky{suffix}", img)
        out = tmp_path / f"l{suffix}.json"
        assert main(["envlights", str(tmp_path / f"sky{suffix}"), "--count", "16", "-o", str(out),
                     "--png", "none"]) == 0
        counts.append(out.read_text())
    assert counts[0] == counts[1]   # the same map in two formats: the same lights


def _write_raw(path, channels):
    import OpenEXR
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, channels) as f:
        f.write(str(path))


def test_wrong_exr_files_raise(tmp_path):
    _write_raw(tmp_path / "depth.exr", {"Z": np.ones((8, 16), np.float32)})
    with pytest.raises(ValueError, match=r"R, G and B channels \(or Y alone\); it has Z"):
        E.read_envmap(tmp_path / "depth.exr")
    _write_raw(tmp_path / "gray.exr", {"Y": np.full((8, 16), 2.0, np.float32)})  # a grey map: grey RGB
    np.testing.assert_array_equal(E.read_envmap(tmp_path / "gray.exr"), np.full((8, 16, 3), 2.0, np.float32))
    _write_raw(tmp_path / "tiny.exr", {"RGB": np.ones((2, 4, 3), np.float32)})
    with pytest.raises(ValueError, match="at least 3 rows"):
        E.read_envmap(tmp_path / "tiny.exr")
    bad = np.ones((8, 16, 3), np.float32)
    bad[2, 3, 1] = np.nan
    _write_raw(tmp_path / "nan.exr", {"RGB": bad})
    with pytest.raises(ValueError, match="non-finite"):
        E.read_envmap(tmp_path / "nan.exr")
    (tmp_path / "junk.exr").write_bytes(b"not an exr")
    with pytest.raises(ValueError, match="not a readable OpenEXR"):
        E.read_envmap(tmp_path / "junk.exr")
    (tmp_path / "map.png").write_bytes(b"png")
    with pytest.raises(ValueError, match=r"\(\.exr\), Radiance HDR \(\.hdr\) or PFM \(\.pfm\)"):
        E.read_envmap(tmp_path / "map.png")
    with pytest.raises(FileNotFoundError):
        E.read_envmap(tmp_path / "missing.exr")
    with pytest.raises(ValueError):
        E.write_envmap(tmp_path / "x.exr", bad)
    assert not (tmp_path / "x.exr").exists()


# ---------------------------------------------------------------- procedural sky

def test_sky_is_deterministic_hdr_and_keeps_sun_power():
    a = E.sky_envmap(64, 32, seed=1, clouds=0.3)
    b = E.sky_envmap(64, 32, seed=1, clouds=0.3)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, E.sky_envmap(64, 32, seed=2, clouds=0.3))
    # the sun's power (radiance x disk solid angle) does not depend on the resolution
    sun = {}
    for w in (64, 256):
        with_sun = E.total_power(E.sky_envmap(w, w // 2, sun_radiance=5000.0, sun_radius=0.5))
        without = E.total_power(E.sky_envmap(w, w // 2, sun_radiance=0.0))
        sun[w] = (with_sun - without) @ E.LUMINANCE_WEIGHTS
    want = 5000.0 * 2 * np.pi * (1 - np.cos(np.radians(0.5))) * (np.array([1.0, 0.95, 0.88]) @ E.LUMINANCE_WEIGHTS)
    assert sun[64] == pytest.approx(want, rel=1e-5) and sun[256] == pytest.approx(want, rel=1e-5)
    lum = E.luminance(E.sky_envmap(256, 128, sun_radiance=5000.0, sun_radius=0.5))
    assert lum.max() / np.median(lum) > 1000                 # high dynamic range
    # the sun is where it was asked to be (elevation 35, azimuth 60)
    y, x = np.unravel_index(np.argmax(lum), lum.shape)
    assert abs(90 - 180 * y / 127 - 35) < 1.5 and abs(360 * (x + 0.5) / 256 - 60) < 1.5


@pytest.mark.parametrize("kw", [dict(width=1), dict(height=2), dict(sun_elevation=91), dict(turbidity=0.5),
                                dict(clouds=2), dict(seed=-1), dict(sun_radius=0), dict(sun_radiance=np.inf)])
def test_sky_rejects_bad_parameters(kw):
    with pytest.raises(ValueError):
        E.sky_envmap(**kw)
