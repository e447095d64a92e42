"""Point-set measures against known answers."""
import math

import numpy as np
import pytest

import vcsampler as vc
from vcsampler.points import analysis as A


def _hex_lattice(nx=26, ny=30):
    # rows 1/ny apart, alternate rows shifted by half a spacing: a hexagonal lattice on the torus up
    # to a 0.07 % stretch (ny / nx = 30 / 26 ~ 2 / sqrt(3))
    pts = [((i + 0.5 * (j % 2)) / nx, j / ny) for j in range(ny) for i in range(nx)]
    return np.array(pts)


def test_relative_radius_known_lattices():
    assert A.relative_radius(_hex_lattice()) == pytest.approx(1.0, abs=0.003)
    sq = vc.threshold(np.arange(40 * 40).reshape(40, 40), 1600)
    assert A.relative_radius(sq) == pytest.approx(math.sqrt(math.sqrt(3) / 2), rel=1e-12)
    assert A.relative_radius(sq, kind="mean") == pytest.approx(math.sqrt(math.sqrt(3) / 2), rel=1e-12)


def test_relative_radius_torus_and_mean():
    p = np.array([[0.01, 0.5], [0.99, 0.5], [0.5, 0.1], [0.5, 0.9]])
    d = A.max_spacing(4)
    assert A.relative_radius(p) == pytest.approx(0.02 / d)
    assert A.relative_radius(p, torus=False) == pytest.approx(math.hypot(0.49, 0.4) / d)
    w = vc.white_noise(1000, 1)
    assert A.relative_radius(w, kind="mean") > A.relative_radius(w)
    # mean NN distance of a Poisson process: 1 / (2 sqrt(n)) -> rho_mean = 0.5 / sqrt(n) / d_max ~ 0.465
    assert A.relative_radius(w, kind="mean") == pytest.approx(0.5 / math.sqrt(1000) / A.max_spacing(1000), rel=0.05)


def test_relative_radius_bad_input():
    with pytest.raises(ValueError, match="kind"):
        A.relative_radius(vc.white_noise(10), kind="max")
    with pytest.raises(ValueError, match="at least 2"):
        A.relative_radius(np.array([[0.5, 0.5]]))
    with pytest.raises(ValueError, match=r"\[0, 1\)"):
        A.relative_radius(np.array([[0.5, 1.0], [0.1, 0.1]]))
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        A.relative_radius(np.zeros((5, 3)))


def test_periodogram_of_one_point_is_one():
    for size in (8, 15):
        P = A.periodogram(np.array([[0.123, 0.77]]), size)
        np.testing.assert_allclose(P, 1.0, atol=1e-12)


def test_periodogram_direct_equals_fft_on_grid_points():
    m = vc.cached_mask(64, 1.5, 0)
    p = vc.threshold(m, 400)
    for size in (32, 64, 96, 33):  # 96 > 64: beyond the grid the FFT values repeat, as the sum does
        np.testing.assert_allclose(A.periodogram(p, size, grid=64), A.periodogram(p, size), rtol=1e-9, atol=1e-9)
    P = A.periodogram(p, 32)
    assert P[16, 16] == pytest.approx(400)  # k = 0: n
    np.testing.assert_allclose(P[1:, 1:], P[1:, 1:][::-1, ::-1], atol=1e-9)  # P(k) = P(-k)
    with pytest.raises(ValueError, match="grid"):
        A.periodogram(vc.white_noise(10), 16, grid=64)


def test_periodogram_averages_instances():
    sets = [vc.white_noise(50, s) for s in range(3)]
    avg = A.periodogram(sets, 16)
    np.testing.assert_allclose(avg, np.mean([A.periodogram(s, 16) for s in sets], axis=0))
    np.testing.assert_allclose(A.periodogram(np.stack(sets), 16), avg)
    with pytest.raises(ValueError, match="size"):
        A.periodogram(sets[0], 1)


def test_white_noise_raps_flat_and_anisotropy():
    K, n = 20, 256
    P = A.periodogram([vc.white_noise(n, s) for s in range(K)], 64)
    f, r = A.raps(P)
    # E[P] = 1 for k != 0.  Each ring mean averages K * (ring size / 2) independent exponentials:
    # over rings 8..31 (>= 25 independent values x 20 sets) the ring means have sd <= 0.045, and their
    # overall mean has sd ~0.006: bounds at ~4-5 sd
    assert abs(r[7:].mean() - 1) < 0.03
    assert np.all(np.abs(r[7:] - 1) < 0.2)
    f, a = A.anisotropy(P)
    # Ulichney's reference: averaging K periodograms lowers the floor to -10 log10(K) dB; the log of
    # a noisy variance is biased low by ~0.5-1 dB at these ring sizes (measured -0.85 dB)
    assert a[7:].mean() == pytest.approx(-10 * math.log10(K), abs=1.5)
    f, a1 = A.anisotropy(A.periodogram(vc.white_noise(n, 99), 64))
    assert a1[7:].mean() == pytest.approx(0.0, abs=1.5)


def test_blue_noise_raps_shape():
    m = vc.cached_mask(64, 1.5, 0)
    P = A.periodogram(vc.threshold(m, 410), 64, grid=64)
    f, r = A.raps(P)
    fu = A.frequency_unit(410)
    low = r[f < 0.5 * fu]
    assert low.mean() < 0.1  # a void-and-cluster pattern has almost no low-frequency power


def test_radial_stats_counts_and_constant():
    P = np.full((32, 32), 3.0)
    f, mean, var, count = A.radial_stats(P)
    np.testing.assert_array_equal(f, np.arange(1, 16))
    np.testing.assert_allclose(mean, 3.0)
    np.testing.assert_allclose(var, 0.0, atol=1e-12)
    ky, kx = np.mgrid[-16:16, -16:16]
    ring = np.floor(np.hypot(ky, kx) + 0.5)
    np.testing.assert_array_equal(count, [(ring == r).sum() for r in range(1, 16)])


def test_image_periodogram():
    rng = np.random.default_rng(0)
    img = rng.normal(0, 2.0, (8, 128, 128))
    P = A.image_periodogram(img)
    f, r = A.raps(P)
    assert abs(r.mean() - 4.0) < 0.1  # white noise of variance s^2: E[P] = s^2 (8 x ~6000 values)
    m = vc.cached_mask(64, 1.5, 0)
    dots = m.dot_profile(300).astype(float)
    np.testing.assert_allclose(A.image_periodogram(dots, subtract_mean=False, normalize="points"),
                               A.periodogram(vc.threshold(m, 300), 64, grid=64), atol=1e-9)
    with pytest.raises(ValueError, match="finite"):
        A.image_periodogram(np.full((4, 4), np.nan))


def test_effective_nyquist_and_oscillation_on_synthetic_spectra():
    n = 1600  # sqrt(n) = 40
    f = np.arange(1, 400, dtype=float)
    step = np.where(f < 40, 0.0, 1.0)
    # C(f) = 1 - 40^2 / f^2 for f >= 40 stays below 0.1 up to f = 40 / sqrt(0.9) = 42.2
    assert A.effective_nyquist(f, step, n) == pytest.approx(42 / 40, abs=0.03)
    assert A.effective_nyquist(f, np.ones_like(f), n) == 0.0
    assert A.oscillation(f, step, n) == pytest.approx(0.0, abs=1e-12)
    wavy = np.where(f < 40, 0.0, 1.0 + 0.1 * np.sin(f))
    # 10 * rms(0.1 sin) = 10 * 0.1 / sqrt(2)
    assert A.oscillation(f, wavy, n) == pytest.approx(1 / math.sqrt(2), rel=0.05)
    with pytest.raises(ValueError, match="same length"):
        A.effective_nyquist(f, step[:-1], n)


def test_effective_nyquist_orders_patterns():
    m = vc.cached_mask(64, 1.5, 0)
    n = 410
    f, r = A.raps(A.periodogram(vc.threshold(m, n), 64, grid=64))
    fw, rw = A.raps(A.periodogram([vc.white_noise(n, s) for s in range(4)], 64))
    assert A.effective_nyquist(f, r, n) > 0.3 > A.effective_nyquist(fw, rw, n)


def test_diaphony():
    # one point: only the i = j term, so F^2 = 1 exactly
    assert A.diaphony(np.array([[0.3, 0.4]])) == pytest.approx(1.0)
    # white noise: E[F^2] = 1 / n; the mean of n F^2 over 12 sets has sd ~0.1 (measured): bound 0.3
    n = 300
    vals = [n * A.diaphony(vc.white_noise(n, s)) ** 2 for s in range(12)]
    assert np.mean(vals) == pytest.approx(1.0, abs=0.3)
    # shift invariance on the torus, and blue noise beats white noise
    p = vc.threshold(vc.cached_mask(64, 1.5, 0), n)
    assert A.diaphony((p + [0.37, 0.81]) % 1.0) == pytest.approx(A.diaphony(p), rel=1e-9)
    assert n * A.diaphony(p) ** 2 < 0.3
