"""Dither-array environment light sets: exact inclusion, Horvitz-Thompson weights, baselines."""
import numpy as np
import pytest

from vcsampler import envlight as L
from vcsampler.envlight import envmap as E
from vcsampler.masks import cached_mask


@pytest.fixture(scope="module")
def sky():
    # small map with a sun in one texel: 16 x 32 texels, HDR
    return E.sky_envmap(32, 16, sun_radiance=3000.0, sun_radius=1.0, clouds=0.3, seed=1)


# ---------------------------------------------------------------- probabilities

def test_inclusion_probabilities_water_filling(sky):
    imp = E.importance(sky)
    for count in (1, 7, 64, 300):
        p = L.inclusion_probabilities(imp, count)
        assert p.sum() == pytest.approx(count, rel=1e-12)
        assert np.all((p >= 0) & (p <= 1))
        free = p < 1
        # unsaturated cells keep p proportional to the importance (one common scale)
        ratio = p[free] / imp[free]
        np.testing.assert_allclose(ratio, ratio[0], rtol=1e-12)
        # saturated cells are exactly those whose scaled importance would exceed 1
        assert np.all(imp[~free] >= imp[free].max())
    assert np.count_nonzero(L.inclusion_probabilities(imp, 64) == 1) >= 1   # the sun is always taken
    np.testing.assert_array_equal(L.inclusion_probabilities(imp, imp.size), 1.0)
    with pytest.raises(ValueError, match="count must be <= 512"):
        L.inclusion_probabilities(imp, imp.size + 1)


def test_eq6_with_jitter_is_exact_over_all_offsets():
    """Average the exact selection probability over every toroidal offset: it equals p (the proof).

    For one offset, P_u(selected) = clip(p K - rank, 0, 1); the mean over all K offsets must be p for
    every p, including p < 1/K, which the plain (rank + 0.5)/K thresholds would never select.
    """
    ranks = cached_mask((8, 16)).ranks.astype(np.float64)
    m, n = ranks.shape
    k = m * n
    rng = np.random.default_rng(0)
    p = rng.random((8, 16)) ** 3
    p[0, :4] = [0.0, 1.0, 0.3 / k, 1 - 0.2 / k]
    acc = np.zeros_like(p)
    for oy in range(m):
        for ox in range(n):
            r = np.roll(np.roll(ranks, -oy, axis=0), -ox, axis=1)   # r[y, x] = ranks[y + oy, x + ox]
            acc += np.clip(p * k - r, 0.0, 1.0)
    np.testing.assert_allclose(acc / k, p, atol=1e-12)


def test_inclusion_frequencies_match_probabilities(sky):
    """Empirical inclusion frequency of every texel over 3000 seeds vs its p (binomial tolerance)."""
    count, runs = 40, 3000
    p = L.inclusion_probabilities(E.importance(sky), count)
    ranks = cached_mask(sky.shape[:2]).ranks
    freq = np.zeros_like(p)
    for s in range(runs):
        freq += L.dither_selection(p, ranks, np.random.default_rng(s))
    freq /= runs
    se = np.sqrt(p * (1 - p) / runs) + 1e-12
    z = (freq - p) / se
    # 512 cells: max |z| of 512 standard normals exceeds 4.5 with probability ~ 0.3 %; cells with p = 0 or
    # 1 must be exact
    assert np.max(np.abs(z[(p > 0) & (p < 1)])) < 4.5
    np.testing.assert_array_equal(freq[p == 1], 1.0)
    np.testing.assert_array_equal(freq[p == 0], 0.0)
    # and the chi-square over all cells is near its mean (sum z^2 ~ 512 +- 32): a global check
    assert abs(np.sum(z[(p > 0) & (p < 1)] ** 2) / np.count_nonzero((p > 0) & (p < 1)) - 1) < 0.2


def test_selection_follows_offset_mapping():
    """dither_selection thresholds cell (y, x) with ranks[(y + oy) % M, (x + ox) % N] (tiled mask)."""
    ranks = cached_mask((4, 8)).ranks
    p = np.random.default_rng(5).random((10, 12))
    rng = np.random.default_rng(9)
    sel = L.dither_selection(p, ranks, np.random.default_rng(9))
    oy, ox, u = int(rng.integers(4)), int(rng.integers(8)), float(rng.random())
    y, x = np.mgrid[:10, :12]
    want = p > (ranks[(y + oy) % 4, (x + ox) % 8] + u) / 32
    np.testing.assert_array_equal(sel, want)


# ---------------------------------------------------------------- Horvitz-Thompson weights

@pytest.mark.parametrize("method,footprint", [("dither", False), ("dither", True), ("independent", False),
                                              ("iid", False), ("iid", True)])
def test_weights_sum_to_the_maps_power_in_expectation(sky, method, footprint):
    power = E.total_power(sky)
    tot = np.array([L.env_lights(sky, 48, seed=s, method=method, footprint=footprint).total
                    for s in range(1500)])
    mean, se = tot.mean(axis=0), tot.std(axis=0, ddof=1) / np.sqrt(len(tot))
    # unbiased: within 4.5 standard errors per channel (three channels: false alarm < 1e-4)
    assert np.all(np.abs(mean - power) < 4.5 * se), (mean / power, se / power)


def test_weight_of_each_light_is_radiance_times_solid_angle_over_p(sky):
    ls = L.env_lights(sky, 64, seed=3)
    y, x = ls.texels.T
    omega = E.texel_solid_angles(*sky.shape[:2])
    np.testing.assert_allclose(ls.weights, sky[y, x] * (omega[y, x] / ls.probabilities)[:, None], rtol=1e-12)
    np.testing.assert_allclose(ls.directions, E.texel_directions(*sky.shape[:2])[y, x])


def test_median_cut_keeps_power_exactly_and_has_count_lights(sky):
    power = E.total_power(sky)
    for count in (1, 2, 16, 64, 100):
        ls = L.median_cut_lights(sky, count)
        assert len(ls) == count
        np.testing.assert_allclose(ls.total, power, rtol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(ls.directions, axis=1), 1.0, atol=1e-12)
    # Debevec: every cut halves the energy; on a smooth map the 16 regions' energies are close
    smooth = E.sky_envmap(64, 32, sun_radiance=0.0)
    regions = L.median_cut_lights(smooth, 16).extra["regions"]
    e = E.importance(smooth)
    energies = np.array([e[y0:y1, x0:x1].sum() for y0, y1, x0, x1 in regions])
    assert energies.max() / energies.min() < 2.0
    assert sum((y1 - y0) * (x1 - x0) for y0, y1, x0, x1 in regions) == 64 * 32   # a partition


# ---------------------------------------------------------------- counts and uniformity

def test_count_tracks_request_and_dither_count_is_steadier(sky):
    for count in (16, 64, 200):
        nd = np.array([len(L.env_lights(sky, count, seed=s)) for s in range(300)])
        ni = np.array([len(L.env_lights(sky, count, seed=s, method="independent")) for s in range(300)])
        # E[count] is exact: the mean of 300 runs is within 4.5 standard errors of the request
        assert abs(nd.mean() - count) < 4.5 * nd.std(ddof=1) / np.sqrt(300) + 1e-9
        assert abs(ni.mean() - count) < 4.5 * ni.std(ddof=1) / np.sqrt(300) + 1e-9
        # blue noise: the dither array's count varies less than independent coin flips (whose variance is
        # sum p(1-p)); a ratio of 0.8 on the std is far outside the sampling noise of 300 runs (~4 %)
        assert nd.std() < 0.8 * ni.std()
    assert len(L.env_lights(sky, 50, method="iid").extra["multiplicity"]) <= 50
    assert L.env_lights(sky, 50, method="iid").extra["multiplicity"].sum() == 50


def test_constant_map_gives_a_uniform_set():
    img = E.constant_envmap(64, 33)
    for seed in range(3):
        ls = L.env_lights(img, 256, seed=seed)
        # equal weights: every light carries 4 pi / 256 of the power (p proportional to the solid angle)
        np.testing.assert_allclose(ls.weights, 4 * np.pi / 256, rtol=1e-9)
        # uniform over the sphere: as many lights up as down, and per band of equal area about equal counts
        z = ls.directions[:, 1]
        counts = np.histogram(z, bins=4, range=(-1, 1))[0]
        assert np.all(np.abs(counts - len(ls) / 4) < 16), counts   # sqrt(64) = 8 for independent; 2 sigma
    # spread: the smallest angle between lights of the dither set beats independent inclusion
    def min_angle(ls):
        d = ls.directions
        c = np.clip(d @ d.T, -1, 1) - 2 * np.eye(len(d))
        return np.arccos(c.max())
    md = np.mean([min_angle(L.env_lights(img, 256, seed=s)) for s in range(5)])
    mi_ = np.mean([min_angle(L.env_lights(img, 256, seed=s, method="independent")) for s in range(5)])
    assert md > 1.5 * mi_


# ---------------------------------------------------------------- errors and determinism

@pytest.mark.parametrize("bad,msg", [(np.zeros((8, 16, 3)), "all zero"), (-np.ones((8, 16, 3)), "negative"),
                                     (np.full((8, 16, 3), np.nan), "non-finite"), (np.ones((8, 16)), "shape")])
@pytest.mark.parametrize("method", L.METHODS)
def test_bad_maps_raise(bad, msg, method):
    with pytest.raises(ValueError, match=msg):
        L.env_lights(bad, 4, method=method)


def test_bad_arguments_raise(sky):
    for kw, msg in [(dict(count=0), "count"), (dict(count=2.5), "count"), (dict(count=10 ** 6), "count must be <="),
                    (dict(count=4, seed=-1), "seed"), (dict(count=4, method="halton"), "method"),
                    (dict(count=4, footprint=1), "footprint"), (dict(count=4, mask=np.zeros((4, 4))), "mask"),
                    (dict(count=4, importance=np.ones((3, 3))), "importance must have shape")]:
        with pytest.raises(ValueError, match=msg):
            L.env_lights(sky, **kw)
    imp = E.importance(sky)
    imp[3, 3] = 0.0
    with pytest.raises(ValueError, match="wherever the radiance"):
        L.env_lights(sky, 4, importance=imp)


def test_same_seed_same_bits(sky):
    for method in ("dither", "independent", "iid"):
        a = L.env_lights(sky, 64, seed=11, method=method, footprint=True)
        b = L.env_lights(sky, 64, seed=11, method=method, footprint=True)
        assert a.directions.tobytes() == b.directions.tobytes() and a.weights.tobytes() == b.weights.tobytes()
        c = L.env_lights(sky, 64, seed=12, method=method)
        assert len(c) != len(a) or not np.array_equal(c.texels, a.texels)


# ---------------------------------------------------------------- outputs

def test_mitsuba_outputs(tmp_path, sky, mi_variant):
    import mitsuba as mi
    ls = L.env_lights(sky, 32, seed=2)
    d = ls.to_dict()
    assert len(d) == len(ls)
    first = d[sorted(d)[0]]
    np.testing.assert_allclose(first["direction"], -ls.directions[0])      # light travels towards the scene
    np.testing.assert_allclose(first["irradiance"]["value"], ls.weights[0])
    scene = mi.load_dict({"type": "scene", **d})
    assert len(scene.emitters()) == len(ls)
    path = ls.write_xml(tmp_path / "lights.xml")
    assert len(mi.load_file(str(path)).emitters()) == len(ls)
    rot = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=float)
    np.testing.assert_allclose(ls.to_dict(to_world=rot)[sorted(d)[0]]["direction"], -(rot @ ls.directions[0]))


def test_cli_writes_lights_and_picture(tmp_path, sky):
    from vcsampler.cli import main
    E.write_envmap(tmp_path / "sky.exr", sky)
    assert main(["envlights", str(tmp_path / "sky.exr"), "--count", "32", "-o", str(tmp_path / "l.xml")]) == 0
    assert (tmp_path / "l.xml").read_text().count('type="directional"') > 10
    import matplotlib.image as mpimg
    pic = mpimg.imread(tmp_path / "l.png")
    assert pic.shape[1] == 1024 and pic.shape[0] == 512
    assert main(["envlights", str(tmp_path / "sky.exr"), "--count", "8", "--method", "median_cut",
                 "-o", str(tmp_path / "m.json"), "--png", "none"]) == 0
    import json
    assert len(json.loads((tmp_path / "m.json").read_text())) == 8
    assert not (tmp_path / "m.png").exists()
    # a grey map (one Y channel, which Mitsuba's envmap reads too) is read as grey RGB; an EXR without
    # colour or luminance channels is a clean error (exit 2), nothing written
    import OpenEXR
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"Y": np.ones((8, 16), np.float32)}) as f:
        f.write(str(tmp_path / "gray.exr"))
    assert main(["envlights", str(tmp_path / "gray.exr"), "--count", "8", "-o", str(tmp_path / "g.xml")]) == 0
    np.testing.assert_array_equal(E.read_envmap(tmp_path / "gray.exr"), np.ones((8, 16, 3), np.float32))
    with OpenEXR.File(header, {"Z": np.ones((8, 16), np.float32)}) as f:
        f.write(str(tmp_path / "depth.exr"))
    assert main(["envlights", str(tmp_path / "depth.exr"), "-o", str(tmp_path / "d.xml")]) == 2
    assert not (tmp_path / "d.xml").exists()


def test_cli_option_errors_name_the_option(tmp_path, capsys):
    """Every option out of range is one line naming the option and its range, before any work."""
    from vcsampler.cli import main
    out = tmp_path / "l.xml"
    for args, line in ((["--mask-size", "1"], "--mask-size: each side must be an integer in [2, 4096], got 1"),
                       (["--clamp", "0"], "--clamp must be a finite number > 0, got 0.0"),
                       (["--count", "0"], "--count must be an integer >= 1, got 0"),
                       (["--blur", "nan"], "--blur must be a finite number >= 0, got nan"),
                       (["--mask-sigma", "-1"], "--mask-sigma must be a finite number > 0"),
                       (["--seed", "-1"], "--seed must be an integer >= 0"),
                       (["--method", "median_cut", "--footprint"], "--method median_cut does not use it")):
        assert main(["envlights", "sky", "-o", str(out), *args]) == 2, args
        assert line in capsys.readouterr().err, args
        assert not out.exists()
